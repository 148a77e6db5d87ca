import numpy as np
import pytest

from riskwarn_env.risk import Scene, Vehicle
from riskwarn_env.risk.demo_scenes import crossing_scene
from riskwarn_env.warning import time_to_collision_s


def test_lead_vehicle_ttc_is_gap_over_closing_speed():
    ego = Vehicle((0.0, 0.0), 0.0, 20.0)
    lead = Vehicle((34.5, 0.0), 0.0, 10.0)  # 30 m bumper gap (lengths 4.5 m), closing at 10 m/s
    assert time_to_collision_s(Scene(ego=ego, desired_speed_mps=20.0, others=(lead,))) == pytest.approx(3.0)
    slower_ego = Vehicle((0.0, 0.0), 0.0, 9.0)
    assert time_to_collision_s(Scene(ego=slower_ego, desired_speed_mps=20.0, others=(lead,)), cap_s=8.0) == 8.0


def test_vehicles_in_other_lanes_do_not_count():
    ego = Vehicle((0.0, 0.0), 0.0, 20.0)
    side = Vehicle((20.0, 3.5), 0.0, 5.0)
    assert time_to_collision_s(Scene(ego=ego, desired_speed_mps=20.0, others=(side,))) == 10.0


def test_crossing_ttc_when_the_crossing_car_occupies_the_conflict_point():
    scene = crossing_scene(ego_distance_m=20.0, other_delay_s=0.0)  # both arrive together in 2 s
    ttc = time_to_collision_s(scene)
    ego = scene.ego
    # time until the ego's front reaches the conflict zone of the first car
    assert 0.0 < ttc < 20.0 / ego.speed_mps
    late = crossing_scene(ego_distance_m=20.0, other_delay_s=4.0, second_delay_s=3.0)
    assert time_to_collision_s(late) == 10.0


def test_no_others_gives_the_cap():
    assert time_to_collision_s(Scene(ego=Vehicle((0.0, 0.0), 0.0, 5.0), desired_speed_mps=5.0), 7.5) == 7.5
    assert np.isfinite(time_to_collision_s(crossing_scene()))


@pytest.mark.parametrize(
    ("other", "overlapping"),
    [
        (Vehicle((3.0, 0.0), 0.0, 20.0), True),  # behind-and-into, even when not closing
        (Vehicle((4.4, 0.0), 0.0, 25.0), True),  # 0.1 m of overlap, moving away
        (Vehicle((4.6, 0.0), 0.0, 25.0), False),  # 0.1 m apart, moving away
        (Vehicle((0.0, 1.7), 0.0, 20.0), True),  # side by side, 0.1 m of overlap
        (Vehicle((3.0, 3.0), np.pi / 2, 5.0), True),  # crossing, corners overlap
        (Vehicle((3.0, 3.2), np.pi / 2, 5.0), False),  # crossing, 0.05 m apart
    ],
)
def test_a_collision_now_is_ttc_zero(other, overlapping):
    scene = Scene(ego=Vehicle((0.0, 0.0), 0.0, 20.0), desired_speed_mps=20.0, others=(other,))
    assert (time_to_collision_s(scene) == 0.0) is overlapping


def _arc(radius_m: float, start_rad: float, stop_rad: float, points: int = 60) -> np.ndarray:
    angles = np.linspace(start_rad, stop_rad, points)
    return np.stack([radius_m * np.cos(angles), radius_m * np.sin(angles)], axis=1)


def test_a_looping_path_projects_onto_its_first_pass():
    """A ring path passes every point once per lap: a vehicle 8 m ahead is 8 m ahead, not a lap later."""
    from riskwarn_env.risk.paths import PathSet

    radius_m = 50.0
    first, second = _arc(radius_m, 0.0, 2 * np.pi, 200), _arc(radius_m + 0.04, 2 * np.pi, 4 * np.pi, 200)[1:]
    paths = PathSet([np.concatenate([first, second])])  # the second lap drifted 4 cm outwards
    at = (radius_m + 0.05) * np.array([np.cos(8.0 / radius_m), np.sin(8.0 / radius_m)])
    point = at[None, :]  # nearer the second lap (1 cm) than the first (5 cm)
    arc, lateral = paths.project_onto(0, point)
    assert arc[0] == pytest.approx(8.0, abs=0.05) and abs(lateral[0]) < 0.06
