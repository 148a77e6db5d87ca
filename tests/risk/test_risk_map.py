import numpy as np
from matplotlib.figure import Figure

from riskwarn_env.plotting import plot_risk_map, risk_map_figure
from riskwarn_env.risk import RiskMapsPlanner
from riskwarn_env.risk.demo_scenes import crossing_scene, following_scene
from riskwarn_env.risk.risk_map import compute_risk_map, rasterise


def test_rasterise_keeps_the_largest_indicator_of_each_cell():
    plan = RiskMapsPlanner().plan(following_scene(), [1.0, 0.04])
    edges, grid = rasterise(plan, risk_factor_index=1, speed_bin_mps=0.5)
    indicator = plan.event_rate_per_s[1] / plan.max_event_rate_per_s
    v_idx = np.clip((plan.speed_mps / 0.5).astype(int), 0, len(edges) - 2)
    for k in (0, 10, 35, 59):
        for v in np.unique(v_idx[:, k]):
            assert grid[k, v] == indicator[v_idx[:, k] == v, k].max()
        unvisited = np.setdiff1d(np.arange(grid.shape[1]), v_idx[:, k])
        assert np.all(np.isnan(grid[k, unvisited]))


def test_defensive_map_has_larger_risk_spots():
    scene = crossing_scene()
    defensive = compute_risk_map(scene, 1.0)
    confident = compute_risk_map(scene, 0.04)
    assert defensive.indicator.shape == confident.indicator.shape
    spot = lambda m: np.sum(np.nan_to_num(m.indicator) > 1e-3)  # noqa: E731
    assert spot(defensive) > spot(confident) > 0
    assert defensive.plan.acceleration_mps2[0] < 0.0 < confident.plan.acceleration_mps2[0]


def test_plot_risk_map_draws_on_a_given_axes():
    rm = compute_risk_map(following_scene(), 1.0)
    fig = Figure()
    ax = fig.subplots()
    driver_speed = np.linspace(15.0, 10.0, 30)
    plot_risk_map(ax, rm, driver_speed_mps=driver_speed, show_fan=False)
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels[0] == "constant velocity" and labels[1].startswith("planned a = ") and labels[2] == "driver"
    np.testing.assert_allclose(ax.get_lines()[2].get_ydata(), driver_speed)
    assert len(ax.collections) >= 2  # the risk mesh and the threshold contour


def test_figure_has_one_panel_per_risk_factor(tmp_path):
    maps = [compute_risk_map(crossing_scene(), a) for a in (1.0, 0.5, 0.04)]
    fig = risk_map_figure(maps, title="crossing")
    assert len([ax for ax in fig.axes if ax.get_label() != "<colorbar>"]) == 3
    out = tmp_path / "map.png"
    fig.savefig(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
