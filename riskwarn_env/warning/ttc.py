"""Time-to-collision baseline (``docs/warnings.md``): warn when TTC < 2.1 s, NHTSA's FCW alert time.

- Lead vehicle: bumper gap / closing speed to the nearest vehicle in the ego's corridor ahead,
  at constant velocities (infinite when not closing).
- Crossing: the time until the ego enters a conflict zone, if at constant speeds the crossing vehicle
  would occupy it while the ego does (their occupancy intervals overlap); infinite otherwise.

The TTC is the smallest of these, capped at ``ttc_cap_s`` so that it stays finite; 0 when a footprint
overlaps the ego's already (a collision now). Plain NumPy.
"""

from __future__ import annotations

import numpy as np

from riskwarn_env.risk.interactions import footprints_overlap, interactions
from riskwarn_env.risk.scene import Scene

__all__ = ["time_to_collision_s"]


def time_to_collision_s(scene: Scene, cap_s: float = 10.0) -> float:
    """The scene's time-to-collision [s], capped at ``cap_s``.

    Example:
        >>> from riskwarn_env.risk import Scene, Vehicle
        >>> scene = Scene(ego=Vehicle((0.0, 0.0), 0.0, 15.0), desired_speed_mps=15.0,
        ...               others=(Vehicle((24.5, 0.0), 0.0, 5.0),))  # 20 m bumper gap, closing at 10 m/s
        >>> time_to_collision_s(scene)
        2.0
    """
    if not scene.others:
        return float(cap_s)
    if footprints_overlap(scene).any():
        return 0.0
    inter = interactions(scene)
    v = scene.ego.speed_mps
    closing = v - inter.speed_along_mps
    with np.errstate(divide="ignore", invalid="ignore"):
        lead = np.where(
            (closing > 1e-6) & np.isfinite(inter.gap_ahead_m), np.maximum(inter.gap_ahead_m, 0.0) / closing, np.inf
        )
        ego_in, ego_out = inter.ego_occupancy_s(v)
        other_in, other_out = inter.other_occupancy_s(scene.arrays.speed_mps[1:])
        overlap = (ego_in < other_out) & (other_in < ego_out) & (ego_out > 0.0) & (other_out > 0.0)
        # a vehicle ahead in the ego's corridor is a leader, judged by the closing speed alone: on a curve its
        # straight heading path crosses the ego's path at its own position, which is no crossing conflict
        crossing = np.where(
            overlap & np.isfinite(ego_in) & ~np.isfinite(inter.gap_ahead_m), np.maximum(ego_in, 0.0), np.inf
        )
    return float(min(np.min(lead), np.min(crossing), cap_s))
