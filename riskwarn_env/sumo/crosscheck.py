"""The project's TTC against SUMO's SSM device, pair by pair, on the same recorded states.

:func:`ttc_crosscheck` takes a SUMO run's ``fcd.xml`` and ``ssm.xml`` and compares, at every step where both
are defined, SSM's TTC of a following pair with the project's TTC of the same ego to the same foe:

- **the pairs**: the steps of an SSM conflict whose type says the ego follows the foe (``FOLLOWING_FOLLOWER``)
  with a finite TTC, at which the FCD names the foe as the ego's leader (``leaderID``) with a positive
  ``leaderGap``;
- **the project's TTC**: :func:`riskwarn_env.warning.ttc.time_to_collision_s` (capped at ``cap_s``) on the
  replay scene of the ego (:func:`riskwarn_env.recordings.drive` over the FCD recording, one decision step per
  FCD frame) with the others restricted to the foe: the TTC warning's own computation, to that one vehicle;
- **agreement**: ``|Δ| <= max(tolerance_s, tolerance_rel · TTC_SSM)`` (0.1 s, 10 %: FCD and SSM write two
  decimals; SSM's TTC recomputed from FCD's rounded ``leaderGap`` and speeds differs from SSM's by up to
  0.04 s (0.4 %) on the straight road, 0.19 s (2 %) at the ring's closing speeds down to 0.3 m/s), on the
  pairs where at least one of the two is below the cap (beyond it both mean "no conflict");
- **causes** of every disagreement, from the scene's own gap and closing speed
  (:func:`riskwarn_env.risk.interactions.interactions`) against FCD's ``leaderGap`` and speeds: :data:`CAUSES`.

``python -m riskwarn_env.sumo.crosscheck RUN_DIR`` prints the report of a finished run (``--scenario`` etc.
run one first). No SUMO is needed to check a finished run.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from riskwarn_env.outputs import check_writable_directory, write_csv
from riskwarn_env.recordings import Recording, ReplayConfig, drive, load_recording
from riskwarn_env.risk.interactions import interactions
from riskwarn_env.risk.scene import Scene
from riskwarn_env.sumo.simulation import simulate
from riskwarn_env.sumo.ssm import FOLLOWING_FOLLOWER, SsmLog, read_ssm
from riskwarn_env.validation import ConfigError, check_range
from riskwarn_env.warning.ttc import time_to_collision_s

__all__ = [
    "CAUSES",
    "GAP_TOLERANCE_M",
    "LAP_GAP_M",
    "SPEED_TOLERANCE_MPS",
    "TOLERANCE_REL",
    "TOLERANCE_S",
    "CrossCheck",
    "ttc_crosscheck",
]

TOLERANCE_S, TOLERANCE_REL = 0.1, 0.1
"""Agreement: ``|TTC − TTC_SSM| <= max(TOLERANCE_S, TOLERANCE_REL · TTC_SSM)`` (module docstring)."""
GAP_TOLERANCE_M = 0.05
"""The scene's gap and FCD's ``leaderGap`` agree within this [m] (two positions rounded to 0.01 m, centre
conversion with the vType length)."""
SPEED_TOLERANCE_MPS = 0.02
"""The scene's and FCD's closing speeds agree within this [m/s] (two speeds rounded to 0.01 m/s)."""
LAP_GAP_M = 10.0
"""A scene gap longer than FCD's by this [m] is the foe found on a later pass of the ego's logged path."""
CAUSES = {
    "later_lap": (
        "ours",
        "the foe is projected onto a later lap of the ego's logged path (a ring): the gap is a lap too long",
    ),
    "path_end": (
        "recording",
        "the ego's logged path ends (its track does) before the foe: the scene extends it straight, off the lane",
    ),
    "ego_lane_change": (
        "definition",
        "the ego changes lanes within the cap: its logged path (the project's corridor) leaves the foe's lane, "
        "SSM's lane still holds it",
    ),
    "off_corridor": ("definition", "the foe is outside the corridor along the ego's logged path"),
    "crossing_term": (
        "ours",
        "the crossing term (the foe's straight heading path crossing the ego's curved one) undercuts the "
        "leader's TTC of a same-lane leader",
    ),
    "gap_geometry": ("definition", "the gap along the ego's logged path differs from SSM's gap along the lane"),
    "closing_speed": ("definition", "the foe's speed along the ego's path differs from its lane speed (heading)"),
    "fcd_rounding": ("rounding", "FCD's two decimals: SSM's TTC recomputed from FCD disagrees by as much"),
    "cap": ("definition", "one TTC is at the cap (10 s), the other below it"),
    "other": ("unexplained", "none of the above"),
}
"""Cause -> (whose: ``ours`` a weak spot of the project, ``definition`` a difference of definitions,
``recording`` the end of a finite recording, ``rounding``), what. Checked in this order; the first that holds
names a disagreement."""
_LANE_PREFIX = "_"
_PROJECT_COLUMNS = ("ttc_s", "lead_ttc_s", "gap_m", "closing_mps")


@dataclasses.dataclass(frozen=True, eq=False)
class _Fcd:
    """One vehicle's FCD series: times, leader, ``leaderGap``, speeds, lane index."""

    time_s: np.ndarray
    leader: np.ndarray
    gap_m: np.ndarray
    speed_mps: np.ndarray
    leader_speed_mps: np.ndarray
    lane_index: np.ndarray


def _lane_index(lane: str) -> int:
    head, _, index = lane.rpartition(_LANE_PREFIX)
    return int(index) if head and index.isdigit() else -1


def _read_fcd(path: Path) -> dict[str, _Fcd]:
    """Per SUMO id its leader series (``--fcd-output.max-leader-distance`` must have been set)."""
    rows: dict[str, list[tuple[float, str, float, float, float, int]]] = {}
    time_s = math.nan
    try:
        for event, element in ET.iterparse(path, events=("start", "end")):
            if event == "start":
                if element.tag == "timestep":
                    time_s = float(element.get("time", "nan"))
                continue
            if element.tag == "vehicle":
                a = element.attrib
                rows.setdefault(a["id"], []).append(
                    (time_s, a.get("leaderID", ""), float(a.get("leaderGap", "-1")), float(a["speed"]),
                     float(a.get("leaderSpeed", "-1")), _lane_index(a.get("lane", "")))
                )  # fmt: skip
            elif element.tag == "timestep":
                element.clear()
    except (ET.ParseError, OSError, KeyError, ValueError) as error:
        raise ConfigError(f"{path}: cannot read the FCD's leaders ({error})") from None
    if rows and all(not leader for values in rows.values() for _, leader, *_ in values):
        raise ConfigError(f"{path}: no vehicle has a leaderID: run SUMO with --fcd-output.max-leader-distance")
    series = {}
    for vehicle, values in rows.items():
        t, leader, gap, speed, leader_speed, lane = zip(*values, strict=True)
        series[vehicle] = _Fcd(np.array(t), np.array(leader, dtype=str), np.array(gap), np.array(speed),
                               np.array(leader_speed), np.array(lane))  # fmt: skip
    return series


def _frames(fcd: _Fcd, time_s: np.ndarray, period_s: float) -> np.ndarray:
    """Each time's row in ``fcd`` (-1 where it has none within a tenth of a period)."""
    j = np.clip(np.searchsorted(fcd.time_s, time_s - 0.1 * period_s), 0, len(fcd.time_s) - 1)
    return np.where(np.abs(fcd.time_s[j] - time_s) <= 0.1 * period_s, j, -1)


def _lane_change_within(fcd: _Fcd, rows: np.ndarray, horizon_s: float) -> np.ndarray:
    """Whether the vehicle's lane index changes within ``horizon_s`` after each row."""
    changes = np.flatnonzero(fcd.lane_index[1:] != fcd.lane_index[:-1]) + 1
    if not changes.size:
        return np.zeros(rows.size, dtype=bool)
    k = np.searchsorted(changes, rows, side="right")
    nxt = changes[np.minimum(k, changes.size - 1)]
    return (k < changes.size) & (fcd.time_s[nxt] - fcd.time_s[rows] <= horizon_s)


@dataclasses.dataclass(frozen=True, eq=False)
class _Pairs:
    """The candidate pairs of one ego (SSM following steps with FCD's agreement), all (P,)."""

    foe: np.ndarray
    time_s: np.ndarray
    ssm_ttc_s: np.ndarray
    fcd_gap_m: np.ndarray
    fcd_closing_mps: np.ndarray
    ego_lane_change: np.ndarray


def _pairs(log: SsmLog, fcd: Mapping[str, _Fcd], period_s: float, cap_s: float) -> tuple[dict[str, _Pairs], dict]:
    """Per ego its candidate pairs, and the counts of following steps left out (by reason)."""
    parts: dict[str, list[tuple]] = {}
    excluded = {"ssm_ttc_na": 0, "fcd_leader_differs": 0, "fcd_gap_not_positive": 0}
    for c in log:
        follows = c.encounter_type == FOLLOWING_FOLLOWER
        if c.ttc_s is None or not follows.any():
            continue
        finite = follows & np.isfinite(c.ttc_s)
        excluded["ssm_ttc_na"] += int(follows.sum() - finite.sum())
        ego = fcd.get(c.ego)
        if ego is None:
            excluded["fcd_leader_differs"] += int(finite.sum())
            continue
        rows = _frames(ego, c.time_s[finite], period_s)
        same = (rows >= 0) & (ego.leader[np.maximum(rows, 0)] == c.foe)
        positive = same & (ego.gap_m[np.maximum(rows, 0)] > 0.0)
        excluded["fcd_leader_differs"] += int((~same).sum())
        excluded["fcd_gap_not_positive"] += int((same & ~positive).sum())
        if not positive.any():
            continue
        r = rows[positive]
        part = (np.full(r.size, c.foe), c.time_s[finite][positive], c.ttc_s[finite][positive], ego.gap_m[r],
                ego.speed_mps[r] - ego.leader_speed_mps[r], _lane_change_within(ego, r, cap_s))  # fmt: skip
        parts.setdefault(c.ego, []).append(part)
    return {ego: _Pairs(*(np.concatenate(col) for col in zip(*p, strict=True))) for ego, p in parts.items()}, excluded


def _project(
    recording: Recording, track_id: int, foe_ids: np.ndarray, times_s: np.ndarray, config: ReplayConfig, cap_s: float
) -> np.ndarray:
    """(P, 4) per pair: the project's TTC to the foe alone, its leader term, the scene's gap and closing speed.

    NaN rows where the ego has no decision step at that time or the foe is not in its scene.
    """
    out = np.full((times_s.size, 4), np.nan)
    order = np.argsort(times_s, kind="stable")
    period = config.step_s
    k = 0
    for step in drive(recording, track_id, config):
        while k < order.size and times_s[order[k]] < step.time_s - 0.1 * period:
            k += 1
        while k < order.size and abs(times_s[order[k]] - step.time_s) <= 0.1 * period:
            i = order[k]
            j = np.flatnonzero(step.other_ids == foe_ids[i])
            if j.size:
                scene = step.scene
                alone = Scene(scene.ego, scene.desired_speed_mps, (scene.others[int(j[0])],), actuator=scene.actuator)
                inter = interactions(alone)
                closing = scene.ego.speed_mps - float(inter.speed_along_mps[0])
                gap = float(inter.gap_ahead_m[0])
                # the leader term alone, to tell which term decided (diagnosis; the TTC is the project's own)
                lead = max(gap, 0.0) / closing if closing > 1e-6 and math.isfinite(gap) else math.inf
                out[i] = (time_to_collision_s(alone, cap_s), min(lead, cap_s), gap, closing)
            k += 1
        if k >= order.size:
            break
    return out


@dataclasses.dataclass(frozen=True, eq=False)
class CrossCheck:
    """The pairs of a cross-check (all arrays (P,), one row per pair) and their verdicts.

    Attributes:
        ego, foe: SUMO ids; ``time_s`` the step [s].
        ssm_ttc_s: SSM's TTC; ``ttc_s`` the project's (to the foe alone, capped); ``lead_ttc_s`` its leader
            term alone (gap / closing speed of the scene, capped).
        gap_m, closing_mps: the scene's gap to the foe along the ego's path and closing speed;
            ``fcd_gap_m``, ``fcd_closing_mps`` FCD's ``leaderGap`` and speed − ``leaderSpeed``.
        compared: the pair counts (one of the two TTCs below the cap); ``within`` it agrees.
        cause: per pair the first of :data:`CAUSES` that explains a disagreement ("" where it agrees or is
            not compared).
        excluded: SSM following steps not made pairs, by reason.
    """

    ego: np.ndarray
    foe: np.ndarray
    time_s: np.ndarray
    ssm_ttc_s: np.ndarray
    ttc_s: np.ndarray
    lead_ttc_s: np.ndarray
    gap_m: np.ndarray
    closing_mps: np.ndarray
    fcd_gap_m: np.ndarray
    fcd_closing_mps: np.ndarray
    compared: np.ndarray
    within: np.ndarray
    cause: np.ndarray
    excluded: Mapping[str, int]
    tolerance_s: float
    tolerance_rel: float
    cap_s: float

    @property
    def pairs(self) -> int:
        """The number of compared pairs."""
        return int(self.compared.sum())

    @property
    def fraction(self) -> float:
        """The share of compared pairs within the tolerance (NaN without pairs)."""
        return float(self.within[self.compared].mean()) if self.pairs else math.nan

    def fraction_without(self, *causes: str) -> float:
        """The share within the tolerance among the compared pairs not put down to ``causes`` (NaN if none)."""
        unknown = sorted(set(causes) - set(CAUSES))
        if unknown:
            raise ConfigError(f"unknown cause(s) {unknown}; choose from {list(CAUSES)}")
        kept = self.compared & ~np.isin(self.cause, list(causes))
        return float(self.within[kept].mean()) if kept.any() else math.nan

    def causes(self) -> list[dict[str, Any]]:
        """One row per cause that occurs: pairs, share of the compared, median and largest |Δ| [s], whose, what."""
        delta = np.abs(self.ttc_s - np.minimum(self.ssm_ttc_s, self.cap_s))
        rows = []
        for name, (whose, what) in CAUSES.items():
            hit = self.cause == name
            if hit.any():
                rows.append({
                    "cause": name, "pairs": int(hit.sum()), "share": float(hit.sum() / max(self.pairs, 1)),
                    "median_abs_delta_s": float(np.median(delta[hit])), "max_abs_delta_s": float(delta[hit].max()),
                    "whose": whose, "what": what,
                })  # fmt: skip
        return rows

    def summary(self) -> dict[str, Any]:
        """The numbers as plain data: pairs, agreement, tolerance, causes, exclusions."""
        delta = self.ttc_s - np.minimum(self.ssm_ttc_s, self.cap_s)
        agreeing = self.compared & self.within
        return {
            "pairs": self.pairs, "within": int(agreeing.sum()), "fraction": self.fraction,
            "candidates": int(self.compared.size), "both_beyond_cap": int((~self.compared).sum()),
            "tolerance_s": self.tolerance_s, "tolerance_rel": self.tolerance_rel, "cap_s": self.cap_s,
            "median_abs_delta_agreeing_s": float(np.median(np.abs(delta[agreeing]))) if agreeing.any() else math.nan,
            "causes": self.causes(), "excluded": dict(self.excluded),
        }  # fmt: skip

    def write_pairs(self, path: str | os.PathLike[str]) -> Path:
        """Every pair as a CSV row (atomically): ids, time, both TTCs, the scene's and FCD's gap and closing."""
        names = ("ego", "foe", "time_s", "ssm_ttc_s", "ttc_s", "lead_ttc_s", "gap_m", "fcd_gap_m", "closing_mps",
                 "fcd_closing_mps", "compared", "within", "cause")  # fmt: skip
        columns = [getattr(self, name).tolist() for name in names]
        return write_csv(path, names, (dict(zip(names, row, strict=True)) for row in zip(*columns, strict=True)))

    def markdown(self) -> str:
        """The summary and the table of causes as Markdown."""
        s = self.summary()
        head = (
            f"{s['pairs']} pairs compared ({s['candidates']} candidates, {s['both_beyond_cap']} with both TTCs at "
            f"or beyond the {self.cap_s:g} s cap); **{s['within']} within max({self.tolerance_s:g} s, "
            f"{self.tolerance_rel:.0%}): {s['fraction']:.1%}**; median |Δ| of those "
            f"{s['median_abs_delta_agreeing_s']:.3f} s."
        )
        rows = "\n".join(
            f"| `{r['cause']}` | {r['pairs']} | {r['share']:.1%} | {r['median_abs_delta_s']:.2f} | "
            f"{r['max_abs_delta_s']:.2f} | {r['whose']} | {r['what']} |"
            for r in s["causes"]
        )
        table = (
            "| cause | pairs | share | median abs Δ [s] | max abs Δ [s] | whose | what |\n|---|---|---|---|---|---|---|"
        )
        excluded = ", ".join(f"{k} {v}" for k, v in s["excluded"].items())
        return f"{head}\n\n{table}\n{rows}\n\nSSM following steps not made pairs: {excluded}.\n"


def _causes(t: dict[str, np.ndarray], bad: np.ndarray, tol: np.ndarray, cap_s: float) -> np.ndarray:
    """The first cause of :data:`CAUSES` that holds for each disagreeing pair ("" elsewhere)."""
    ssm = np.minimum(t["ssm_ttc_s"], cap_s)
    with np.errstate(divide="ignore", invalid="ignore"):
        fcd_ttc = np.where(t["fcd_closing_mps"] > 0, t["fcd_gap_m"] / t["fcd_closing_mps"], np.inf)
    gap_error = t["gap_m"] - t["fcd_gap_m"]
    gap_off = ~(np.abs(gap_error) <= GAP_TOLERANCE_M)  # inf and NaN too
    closing_off = np.abs(t["closing_mps"] - t["fcd_closing_mps"]) > SPEED_TOLERANCE_MPS
    tests = {
        "later_lap": np.isfinite(t["gap_m"]) & (gap_error > LAP_GAP_M),
        "path_end": t["path_ends"] & (gap_off | closing_off),
        "ego_lane_change": ~np.isfinite(t["gap_m"]) & t["ego_lane_change"],
        "off_corridor": ~np.isfinite(t["gap_m"]),
        "crossing_term": (t["ttc_s"] < t["lead_ttc_s"] - 1e-6) & (np.abs(t["lead_ttc_s"] - ssm) <= tol),
        "gap_geometry": gap_off,
        "closing_speed": closing_off,
        "fcd_rounding": np.abs(np.minimum(fcd_ttc, cap_s) - ssm) > tol,
        "cap": (t["ttc_s"] >= cap_s) | (t["ssm_ttc_s"] >= cap_s),
        "other": np.ones(bad.size, dtype=bool),
    }
    cause = np.full(bad.size, "", dtype=object)
    open_ = bad.copy()
    for name in CAUSES:
        hit = open_ & tests[name]
        cause[hit] = name
        open_ &= ~hit
    return cause.astype(str)


def _path_ends(recording: Recording, ego_id: int, foe_ids: np.ndarray, p: _Pairs) -> np.ndarray:
    """Whether the ego's logged path (to its last frame) ends before the foe's centre (FCD's gap ahead)."""
    track = recording.track(ego_id)
    along = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(track.x_m), np.diff(track.y_m)))))
    frame = np.clip(np.searchsorted(track.t_s, p.time_s - 1e-6), 0, len(track) - 1)
    index = np.searchsorted(recording.track_id, foe_ids)
    foe_length = recording.length_m[np.clip(index, 0, len(recording) - 1)]
    return along[-1] - along[frame] < p.fcd_gap_m + 0.5 * (track.length_m + foe_length)


def _columns(recording: Recording, per_ego: Mapping[str, _Pairs], config: ReplayConfig, cap_s: float) -> dict:
    """Every pair's columns: the SSM/FCD side and the project's side (ego by ego, in SUMO id order)."""
    ids = {sumo: int(track) for track, sumo in recording.metadata.get("sumo_ids", {}).items()}
    cols: dict[str, list[np.ndarray]] = {}
    for ego in sorted(per_ego):
        p = per_ego[ego]
        if ego not in ids:
            raise ConfigError(f"the FCD recording has no track of SSM's ego {ego!r} (metadata sumo_ids)")
        foe_ids = np.array([ids.get(f, -1) for f in p.foe.tolist()], dtype=np.int64)
        project = _project(recording, ids[ego], foe_ids, p.time_s, config, cap_s)
        values = {"ego": np.full(p.time_s.size, ego), **dataclasses.asdict(p)}
        values |= dict(zip(_PROJECT_COLUMNS, project.T, strict=True))
        values["path_ends"] = _path_ends(recording, ids[ego], foe_ids, p)
        for name, column in values.items():
            cols.setdefault(name, []).append(column)
    names = ("ego", *(f.name for f in dataclasses.fields(_Pairs)), *_PROJECT_COLUMNS, "path_ends")
    return {n: np.concatenate(cols[n]) if n in cols else np.zeros(0) for n in names}


def _replay_config(recording: Recording, replay_config: ReplayConfig | Mapping[str, Any] | None) -> ReplayConfig:
    period = 1.0 / recording.frame_rate_hz
    if replay_config is None:
        return ReplayConfig(step_s=period)
    if isinstance(replay_config, ReplayConfig):
        return replay_config
    return ReplayConfig.from_dict({"step_s": period, **replay_config})


def ttc_crosscheck(
    fcd_path: str | os.PathLike[str],
    ssm_path: str | os.PathLike[str],
    *,
    replay_config: ReplayConfig | Mapping[str, Any] | None = None,
    tolerance_s: float = TOLERANCE_S,
    tolerance_rel: float = TOLERANCE_REL,
    cap_s: float = 10.0,
    vtypes: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
) -> CrossCheck:
    """SSM's TTC against the project's on every following pair of a SUMO run (module docstring).

    Args:
        fcd_path: the run's ``fcd.xml`` (written with ``--fcd-output.max-leader-distance``).
        ssm_path: the run's ``ssm.xml`` (with ``device.ssm.trajectories`` and the TTC measure).
        replay_config: the replay's :class:`ReplayConfig` (or keys of it); default one step per FCD frame.
        tolerance_s: agreement within ``max(tolerance_s, tolerance_rel · TTC_SSM)`` [s].
        tolerance_rel: see ``tolerance_s``.
        cap_s: the project's TTC cap [s] (the TTC warning's 10 s).
        vtypes: the files of the vehicles' vTypes (default: the route files the FCD's configuration names).

    Raises:
        ConfigError: a file cannot be read or is wrong; an SSM log without per-step TTC; a bad tolerance.
    """
    tolerance_s = check_range("tolerance_s", tolerance_s, 0.0, None)
    tolerance_rel = check_range("tolerance_rel", tolerance_rel, 0.0, None)
    cap_s = check_range("cap_s", cap_s, 0.0, None, lo_open=True)
    log = read_ssm(ssm_path)
    if any(c.ttc_s is None for c in log) or any(c.time_s.size == 0 for c in log):
        raise ConfigError(f"{ssm_path}: needs per-step TTC (device.ssm.trajectories true, measures with TTC)")
    recording = load_recording(fcd_path, format="sumo", vtypes=vtypes)
    config = _replay_config(recording, replay_config)
    per_ego, excluded = _pairs(log, _read_fcd(Path(fcd_path)), 1.0 / recording.frame_rate_hz, cap_s)
    t = _columns(recording, per_ego, config, cap_s)
    missing = np.isnan(t["ttc_s"])
    excluded["no_scene_with_the_foe"] = int(missing.sum())
    t = {name: column[~missing] for name, column in t.items()}
    ssm = np.minimum(t["ssm_ttc_s"], cap_s)
    compared = (ssm < cap_s) | (t["ttc_s"] < cap_s)
    tol = np.maximum(tolerance_s, tolerance_rel * ssm)
    within = np.abs(t["ttc_s"] - ssm) <= tol
    cause = _causes(t, compared & ~within, tol, cap_s)
    fields = {f.name for f in dataclasses.fields(CrossCheck)}
    return CrossCheck(
        **{k: v for k, v in t.items() if k in fields},
        compared=compared, within=within, cause=cause, excluded=excluded,
        tolerance_s=tolerance_s, tolerance_rel=tolerance_rel, cap_s=cap_s,
    )  # fmt: skip


def _arguments(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m riskwarn_env.sumo.crosscheck", description="The project's TTC against SUMO's SSM device."
    )
    parser.add_argument("run", help="a SUMO run directory (fcd.xml, ssm.xml); made first with --scenario")
    parser.add_argument("--scenario", help="run this scenario into RUN first (riskwarn_env.sumo.simulate)")
    parser.add_argument("--model", help="with --scenario (default: eidm)")
    parser.add_argument("--vehicles", type=int, help="with --scenario (default: 40)")
    parser.add_argument("--seconds", type=float, help="with --scenario (default: 300)")
    parser.add_argument("--seed", type=int, help="with --scenario (default: 0)")
    parser.add_argument("--pairs", help="also write every pair to this CSV file")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m riskwarn_env.sumo.crosscheck RUN [--scenario S --model M ...]``: print the report.

    Bad input is one line (``error: ...``) and exit 2; ``--pairs`` is checked before any work.
    """
    args = _arguments(argv)
    try:
        return _main(args)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


def _main(args: argparse.Namespace) -> int:
    run = Path(args.run)
    run_keys = [k for k in ("model", "vehicles", "seconds", "seed") if getattr(args, k) is not None]
    if run_keys and not args.scenario:
        raise ConfigError(f"--{', --'.join(run_keys)} only make a run with --scenario; RUN is read as it is")
    if args.pairs:
        check_writable_directory(Path(args.pairs).parent or Path("."), "--pairs")
    if args.scenario:
        defaults = {"model": "eidm", "vehicles": 40, "seconds": 300.0, "seed": 0}
        keys = {k: getattr(args, k) if getattr(args, k) is not None else v for k, v in defaults.items()}
        simulate({"scenario": args.scenario, **keys}, run)
    check = ttc_crosscheck(run / "fcd.xml", run / "ssm.xml")
    if args.pairs:
        check.write_pairs(args.pairs)
    print(f"## {run}\n\n{check.markdown()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
