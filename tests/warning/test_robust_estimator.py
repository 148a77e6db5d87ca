"""The robust estimator: continuous α, a latent reaction time, unknown noise, a cold-start rule."""

import gymnasium as gym
import numpy as np
import pytest

import riskwarn_env  # noqa: F401
from riskwarn_env import ConfigError
from riskwarn_env.drivers import make_driver
from riskwarn_env.episode import run_episode
from riskwarn_env.warning import DriverProfile, WarningConfig, WarningSystem
from riskwarn_env.warning.estimators import RobustEstimator

GRID = np.asarray(WarningConfig().posterior_grid)


def plans(t):
    """Grid plans that tell α apart and change over time: a(α, t) = −3α·(1 + sin(t/7))."""
    return -3.0 * GRID * (1.0 + np.sin(t / 7.0))


def feed(alpha, delay_steps=0, noise=0.0, steps=300, seed=0, profile=None):
    """A driver like a planner with discrete behaviours: between two grid points its plan is one of theirs,
    the upper one with probability linear in α (the step's behaviour switches at a random α in the cell)."""
    est, profile = RobustEstimator(WarningConfig(estimator="robust")), profile or DriverProfile()
    rng = np.random.default_rng(seed)
    i = min(int(np.searchsorted(GRID, alpha, side="right")) - 1, len(GRID) - 2)
    frac = (alpha - GRID[i]) / (GRID[i + 1] - GRID[i])
    for t in range(steps):
        upper = rng.random() < frac
        applied = float(plans(max(t - delay_steps, 0))[i + upper]) + noise * rng.standard_normal()
        est.update(profile, plans(t), applied, 0.1)
    return est, profile


def test_the_mean_of_two_plans_is_not_read_as_the_alpha_between_them():
    """A planner picks one behaviour: applying the mean of two grid plans fits no α well, so the robust
    estimator explains it with noise (wider interval) rather than with the α between them."""
    est, profile = RobustEstimator(WarningConfig(estimator="robust")), DriverProfile()
    for t in range(300):
        est.update(profile, plans(t), float(np.interp(0.35, GRID, plans(t))), 0.1)
    lo, hi = est.interval(profile)
    _, clean = feed(0.35)
    clean_lo, clean_hi = est.interval(clean)
    assert hi - lo > clean_hi - clean_lo


@pytest.mark.parametrize(("alpha", "delay_steps"), [(0.37, 0), (0.37, 3), (0.83, 5), (0.05, 0)])
def test_a_continuous_alpha_and_the_reaction_time_are_recovered(alpha, delay_steps):
    est, profile = feed(alpha, delay_steps)
    assert est.estimate(profile) == pytest.approx(alpha, abs=0.02)
    assert int(np.argmax(est.reaction_time_posterior(profile))) == delay_steps
    lo, hi = est.interval(profile)
    assert lo <= alpha <= hi and hi - lo <= 0.12


def test_noise_widens_the_interval_around_the_truth():
    est, profile = feed(0.6, noise=0.5, seed=3)
    lo, hi = est.interval(profile)
    assert lo <= 0.6 <= hi
    clean_lo, clean_hi = feed(0.6)[0].interval(feed(0.6)[1])
    assert hi - lo > clean_hi - clean_lo
    assert est.estimate(profile) == pytest.approx(0.6, abs=0.1)


def test_undetermined_steps_are_not_accumulated():
    est, profile = RobustEstimator(WarningConfig(estimator="robust")), DriverProfile()
    for _ in range(20):
        step = est.update(profile, np.full(len(GRID), -1.0), -1.0, 0.1)
        assert step.undetermined
    assert profile.log_likelihood is None and profile.count() == 0


def test_cold_start_is_the_baseline_and_evidence_personalizes():
    est = RobustEstimator(WarningConfig(estimator="robust"))
    lo, hi = est.interval(DriverProfile())
    assert est.personalized(DriverProfile()) == 0.5 and hi - lo >= 0.8  # no data: (nearly) the whole range
    _, few = feed(0.9, steps=3)
    assert est.personalized(few) == 0.5  # three steps: the interval is still wide
    _, many = feed(0.9)
    assert est.personalized(many) == pytest.approx(0.9, abs=0.02)


def test_a_fresh_robust_system_warns_exactly_like_the_baseline():
    system = WarningSystem({"estimator": "robust"})
    steps = [
        s.warnings["warning"]
        for s in run_episode(gym.make("riskwarn/Following-v1"), make_driver("idm:confident"), system, seed=1)
    ]
    assert all(s.personalized_warning == s.baseline_warning for s in steps)
    assert all(s.personalized_signal == pytest.approx(s.baseline_signal) for s in steps)


def test_the_profile_round_trips_and_refuses_another_estimators_grid(tmp_path):
    est, profile = feed(0.4)
    profile.save(tmp_path / "p.json")
    loaded = DriverProfile.load(tmp_path / "p.json")
    assert est.estimate(loaded) == pytest.approx(est.estimate(profile))
    with pytest.raises(ConfigError, match=r"made on the grid \[3773 cells, 0.04 … 1\], not on \[0.04, 0.1"):
        WarningSystem({"estimator": "posterior"}, profile=loaded)
    posterior_profile = DriverProfile()
    WarningSystem({"estimator": "posterior"}, profile=posterior_profile).estimator.update(
        posterior_profile, plans(0), -1.0
    )
    with pytest.raises(ConfigError, match=r"made on the grid \[0.04, 0.1.*not on \[49 cells"):
        WarningSystem({"estimator": "robust"}, profile=posterior_profile)


@pytest.mark.slow
def test_a_delayed_risk_maps_driver_is_read_right():
    """The failure the robust estimator is for: a normal driver with a 0.5 s delay (the posterior reads 0.04)."""
    systems = {name: WarningSystem({"estimator": name}) for name in ("posterior", "robust")}
    for seed in range(930_000, 930_004):
        for _ in run_episode(gym.make("riskwarn/Following-v1"), make_driver("risk_maps:0.5+delay"), systems, seed=seed):
            pass
    robust = systems["robust"]
    assert robust.estimator.estimate(robust.profile) == pytest.approx(0.5, abs=0.1)
    assert systems["posterior"].estimator.personalized(systems["posterior"].profile) < 0.3


def test_the_interval_is_in_the_info_and_narrows_with_evidence():
    from riskwarn_env.wrappers import RiskWarningObservation

    driver = make_driver("risk_maps:0.5+delay")
    widths = {}
    for estimator in ("linear", "posterior", "robust"):
        env = RiskWarningObservation(gym.make("riskwarn/Following-v1"), driver=driver, estimator=estimator)
        seen = []
        for seed in range(3):
            _, info = env.reset(seed=seed)
            seen.append((info["risk_factor_lo"], info["risk_factor_hi"]))
            while True:
                *_, terminated, truncated, info = env.step(driver.act(env.unwrapped.scene()))
                assert (info["risk_factor_lo"], info["risk_factor_hi"]) == seen[-1]  # fixed within an episode
                if terminated or truncated:
                    break
        widths[estimator] = [hi - lo for lo, hi in seen]
    assert widths["linear"] == [pytest.approx(0.96)] * 3  # no uncertainty model: the whole range
    assert widths["robust"][0] > 0.8 and widths["robust"][2] < 0.15  # wide without data, narrow after two drives
    lo, hi = seen[-1]
    assert lo <= 0.5 <= hi  # the robust interval holds the delayed driver's α
    fixed = WarningSystem({"estimator": "robust"}, profile=DriverProfile(fixed_risk_factor=0.3))
    assert fixed._interval == (0.3, 0.3)
