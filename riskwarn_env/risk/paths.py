"""Several polylines prepared for vectorised arc-length lookup (one ``np.interp`` call for all of them)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["EXTENSION_M", "PathSet"]

EXTENSION_M = 1.0e4
"""Each path is extended straight by this length [m] before its start and past its end, so that
vehicles predicted beyond the ends of their polyline keep their last heading."""


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


FIRST_PASS_SLACK_M = 1.0
"""A path that passes a point more than once (a ring, a loop) projects it onto its first pass: the first run
of segments within this much of the nearest distance [m]. A path that passes once: its nearest segment."""


def _first_pass(distance2_m2: np.ndarray) -> np.ndarray:
    """Per point (row of (P, S) squared distances to the segments): the nearest segment of the path's first pass."""
    best = np.argmin(distance2_m2, axis=1)
    rows = np.arange(distance2_m2.shape[0])
    reach_m2 = (np.sqrt(distance2_m2[rows, best]) + FIRST_PASS_SLACK_M) ** 2
    near = distance2_m2 <= reach_m2[:, None]
    first = np.argmax(near, axis=1)
    gaps = np.cumsum(~near, axis=1)
    later = np.flatnonzero(gaps[rows, best] > gaps[rows, first])
    if later.size:  # a gap between the first near segment and the nearest: the nearest is on a later pass
        index = np.arange(near.shape[1])
        sub = near[later]
        breaks = ~sub & (index >= first[later, None])
        end = np.where(breaks.any(axis=1), np.argmax(breaks, axis=1), near.shape[1])[:, None]
        run = (index >= first[later, None]) & (index < end)
        best[later] = np.argmin(np.where(run, distance2_m2[later], np.inf), axis=1)
    return best


class PathSet:
    """N polylines, each extended at both ends, padded to one length and laid end to end.

    Arc length 0 is the first point of each given polyline.
    """

    def __init__(self, paths: Sequence[np.ndarray]) -> None:
        """Prepare ``paths``: a sequence of (M_i, 2) arrays, M_i >= 2, without zero-length segments."""
        lengths = np.fromiter((len(p) for p in paths), dtype=np.intp, count=len(paths))
        n, m = len(paths), int(lengths.max())
        flat = np.concatenate(paths)
        starts = np.concatenate(([0], np.cumsum(lengths)[:-1]))
        ends = starts + lengths - 1
        dir_first = _unit(flat[starts + 1] - flat[starts])
        dir_last = _unit(flat[ends] - flat[ends - 1])
        col = np.arange(m + 1)
        points = flat[starts[:, None] + np.minimum(col, lengths[:, None] - 1)]  # (n, m + 1, 2)
        beyond = col - (lengths[:, None] - 1)  # >= 1 past the last given point
        extension = np.where(beyond > 0, EXTENSION_M + beyond - 1.0, 0.0)
        points = points + extension[..., None] * dir_last[:, None, :]
        points = np.concatenate(((flat[starts] - EXTENSION_M * dir_first)[:, None, :], points), axis=1)
        segments = np.diff(points, axis=1)  # (n, m + 1, 2)
        seg_len = np.hypot(segments[..., 0], segments[..., 1])
        cum = np.concatenate((np.zeros((n, 1)), np.cumsum(seg_len, axis=1)), axis=1) - EXTENSION_M
        directions = segments / seg_len[..., None]
        self.num_paths = n
        self.length_m = cum[np.arange(n), lengths]  # arc length of the last given point of each path
        self._points = points
        self._segments = segments
        self._seg_len = seg_len
        self._cum = cum
        self._directions = directions
        stride = float(cum[:, -1].max()) + EXTENSION_M + 1.0
        self._offset = np.arange(n) * stride
        self._flat_cum = (cum + self._offset[:, None]).ravel()
        self._flat_x = points[..., 0].ravel()
        self._flat_y = points[..., 1].ravel()
        # Heading at each point: the mean of its two segments' (unwrapped) headings, interpolated in
        # between, so that the heading turns smoothly along curved routes.
        seg_heading = np.unwrap(np.arctan2(segments[..., 1], segments[..., 0]), axis=1)
        point_heading = np.concatenate(
            (seg_heading[:, :1], 0.5 * (seg_heading[:, 1:] + seg_heading[:, :-1]), seg_heading[:, -1:]), axis=1
        )
        self._flat_heading = point_heading.ravel()

    def project_onto(self, row: int, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc length and signed lateral offset of many points (P, 2) on the one path ``row``."""
        a = self._points[row, :-1]  # (S, 2)
        seg = self._segments[row]
        rel = points_m[:, None, :] - a  # (P, S, 2)
        t = np.clip(np.einsum("psk,sk->ps", rel, seg) / self._seg_len[row] ** 2, 0.0, 1.0)
        gap = rel - t[..., None] * seg
        best = _first_pass(np.einsum("psk,psk->ps", gap, gap))
        cols = np.arange(len(points_m))
        arc = self._cum[row, best] + t[cols, best] * self._seg_len[row, best]
        d = self._directions[row, best]
        r = rel[cols, best]
        return arc, d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]

    def crossings(self, row: int = 0) -> np.ndarray:
        """Where path ``row`` first crosses each path (within the given polylines, not their extensions).

        Returns (N, 2): arc length on ``row`` and on path j of the first crossing along ``row``; NaN
        where they do not cross (and for ``row`` itself). Cached per row.
        """
        cache = self.__dict__.setdefault("_crossings", {})
        if row in cache:
            return cache[row]
        a0 = self._points[row, :-1][None, :, None]  # (1, Sa, 1, 2)
        da = self._segments[row][None, :, None]
        b0 = self._points[:, None, :-1]  # (N, 1, Sb, 2)
        db = self._segments[:, None]
        denom = da[..., 0] * db[..., 1] - da[..., 1] * db[..., 0]
        rel = b0 - a0
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (rel[..., 0] * db[..., 1] - rel[..., 1] * db[..., 0]) / denom
            u = (rel[..., 0] * da[..., 1] - rel[..., 1] * da[..., 0]) / denom
        arc_a = self._cum[row, :-1][None, :, None] + t * self._seg_len[row][None, :, None]
        arc_b = self._cum[:, None, :-1] + u * self._seg_len[:, None]
        hit = (np.abs(denom) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        hit &= (arc_a >= 0) & (arc_a <= self.length_m[row]) & (arc_b >= 0) & (arc_b <= self.length_m[:, None, None])
        hit[row] = False
        arc_a = np.where(hit, arc_a, np.inf).reshape(self.num_paths, -1)
        first = np.argmin(arc_a, axis=1)
        rows = np.arange(self.num_paths)
        out = np.column_stack((arc_a[rows, first], arc_b.reshape(self.num_paths, -1)[rows, first]))
        out[~np.isfinite(out[:, 0])] = np.nan
        cache[row] = out
        return out

    def project(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc length and signed lateral offset (left positive) of point i on path i. Shapes (N, 2) -> (N,), (N,)."""
        a = self._points[:, :-1]
        rel = points_m[:, None, :] - a
        t = np.clip(np.einsum("nsk,nsk->ns", rel, self._segments) / self._seg_len**2, 0.0, 1.0)
        gap = rel - t[..., None] * self._segments
        best = np.argmin(np.einsum("nsk,nsk->ns", gap, gap), axis=1)
        rows = np.arange(self.num_paths)
        arc = self._cum[rows, best] + t[rows, best] * self._seg_len[rows, best]
        d = self._directions[rows, best]
        r = rel[rows, best]
        lateral = d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]
        return arc, lateral

    def lookup(
        self, rows: np.ndarray, arc_m: np.ndarray, lateral_m: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions and unit directions at arc lengths ``arc_m`` (B, K) on paths ``rows`` (B,).

        Returns ``x, y, cos, sin``, each (B, K); positions are shifted by ``lateral_m`` (B,) to the left.
        The heading is interpolated between the points' headings (the mean of their two segments).
        """
        q = arc_m + self._offset[rows][:, None]
        x = np.interp(q, self._flat_cum, self._flat_x)
        y = np.interp(q, self._flat_cum, self._flat_y)
        heading = np.interp(q, self._flat_cum, self._flat_heading)
        cos = np.cos(heading)
        sin = np.sin(heading)
        if lateral_m is not None:
            lat = lateral_m[:, None]
            x = x - lat * sin
            y = y + lat * cos
        return x, y, cos, sin
