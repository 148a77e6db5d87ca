"""Built-in demo scenes (plain NumPy): the paper's following and crossing situations at one instant.

They serve the ``riskwarn riskmap`` command, the tests and the benchmarks; the Gymnasium envs build
their scenes from the simulator instead.
"""

from __future__ import annotations

import numpy as np

from riskwarn_env.risk.scene import Scene, Vehicle

__all__ = ["DEMO_SCENES", "crossing_scene", "following_scene", "multi_lane_scene"]

LANE_WIDTH_M = 4.0
MOTORCYCLE_LENGTH_M = 2.2
MOTORCYCLE_WIDTH_M = 0.8


def _lane(y_m: float, heading_rad: float = 0.0, start_m: float = -200.0, end_m: float = 1000.0) -> np.ndarray:
    c, s = np.cos(heading_rad), np.sin(heading_rad)
    return np.array([[start_m * c - y_m * s, start_m * s + y_m * c], [end_m * c - y_m * s, end_m * s + y_m * c]])


def following_scene(
    ego_speed_mps: float = 15.0,
    lead_speed_mps: float = 12.0,
    lead_acceleration_mps2: float = -4.0,
    gap_m: float = 20.0,
    motorcycle: bool = True,
    desired_speed_mps: float = 15.0,
) -> Scene:
    """Ego behind a braking lead car on a straight road; a motorcycle cuts in ahead of the lead.

    ``gap_m`` is the bumper-to-bumper gap to the lead [m].
    """
    lane = _lane(0.0)
    ego = Vehicle((0.0, 0.0), 0.0, ego_speed_mps, path_m=lane)
    lead_x = gap_m + ego.length_m
    others = [Vehicle((lead_x, 0.0), 0.0, lead_speed_mps, path_m=lane, acceleration_mps2=lead_acceleration_mps2)]
    if motorcycle:
        others.append(
            Vehicle(
                (lead_x + 8.0, 0.5 * LANE_WIDTH_M),
                -0.1,
                lead_speed_mps - 1.0,
                length_m=MOTORCYCLE_LENGTH_M,
                width_m=MOTORCYCLE_WIDTH_M,
                path_m=lane,
            )
        )
    return Scene(ego=ego, desired_speed_mps=desired_speed_mps, others=tuple(others))


def crossing_scene(
    ego_distance_m: float = 30.0,
    ego_speed_mps: float = 10.0,
    other_speed_mps: float = 10.0,
    other_delay_s: float = 0.5,
    second_delay_s: float = 1.0,
    desired_speed_mps: float = 14.0,
) -> Scene:
    """Ego going straight (+x) towards an unsignalised crossing; two cars cross on the other road.

    The first crossing car (from the right, heading +y) reaches the conflict point ``other_delay_s``
    after the ego would at constant speed; the second (from the left, heading −y, far lane) another
    ``second_delay_s`` later.
    """
    half = 0.5 * LANE_WIDTH_M
    ego_lane = _lane(-half)
    ego = Vehicle((-ego_distance_m, -half), 0.0, ego_speed_mps, path_m=ego_lane)
    t_ego = ego_distance_m / max(ego_speed_mps, 0.1)
    d1 = other_speed_mps * (t_ego + other_delay_s)
    d2 = other_speed_mps * (t_ego + other_delay_s + second_delay_s)
    up = _lane(-half, np.pi / 2)  # x = +half, heading +y
    down = _lane(-half, -np.pi / 2)  # x = -half, heading −y
    first = Vehicle((half, -half - d1), np.pi / 2, other_speed_mps, path_m=up)
    second = Vehicle((-half, -half + d2 + LANE_WIDTH_M), -np.pi / 2, other_speed_mps, path_m=down)
    return Scene(ego=ego, desired_speed_mps=desired_speed_mps, others=(first, second))


def multi_lane_scene(num_others: int, ego_speed_mps: float = 15.0, desired_speed_mps: float = 15.0) -> Scene:
    """Ego on the middle of three lanes among ``num_others`` cars spread ahead (benchmark scene)."""
    idx = np.arange(num_others)
    lane_y = LANE_WIDTH_M * (idx % 3 - 1.0)
    x = 15.0 + 12.0 * idx
    speed = 10.0 + 2.0 * (idx % 4)
    others = tuple(
        Vehicle((float(xi), float(yi)), 0.0, float(vi), path_m=_lane(float(yi)))
        for xi, yi, vi in zip(x, lane_y, speed, strict=True)
    )
    ego = Vehicle((0.0, 0.0), 0.0, ego_speed_mps, path_m=_lane(0.0))
    return Scene(ego=ego, desired_speed_mps=desired_speed_mps, others=others)


DEMO_SCENES = {"following": following_scene, "crossing": crossing_scene}
"""Demo scene builders by name (``riskwarn riskmap --scene NAME``)."""
