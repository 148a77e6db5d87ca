"""The warning systems run together on one scene per step, with one planner call (plain NumPy).

Per step, after the driver acted:

1. **Estimate**: the estimator compares the driver's applied acceleration with the accelerations its
   risk factors planned on the *previous* scene (the one the driver acted on).
2. **Plan once** on the new scene for the estimator's risk factors, α_norm, the profile's α̂ and (when
   known) the driver's true α.

The personalized warning uses the profile's α̂ as it was when the episode started; the episode's
estimates enter the profile when the episode ends (:meth:`WarningSystem.end_episode`) — the paper's
"record the driving, then personalize". An episode abandoned by a reset is not recorded, so two
episodes started with the same seed and profile are identical.
3. **Warn**: personalized W = w(α̂)·R_cv(α̂); baseline W_base = w_norm·R_cv(α_norm); TTC < 2.1 s. Each
   warns when its signal crosses the threshold. The driver wants a warning when w(α_true)·R_cv(α_true)
   > threshold (SPEC §5).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from riskwarn_env.risk.config import RiskMapsConfig
from riskwarn_env.risk.planner import RiskMapsPlanner
from riskwarn_env.risk.scene import Scene
from riskwarn_env.warning.config import WarningConfig, check_driver_risk_factor
from riskwarn_env.warning.estimators import DriverProfile, StepEstimate, make_estimator
from riskwarn_env.warning.metrics import EpisodeWarnings
from riskwarn_env.warning.ttc import time_to_collision_s

__all__ = ["WarningStep", "WarningSystem"]


@dataclasses.dataclass(frozen=True)
class WarningStep:
    """Everything the systems computed for one step."""

    risk_factor_est: float
    """This step's estimate (α_norm when undetermined)."""
    estimate_undetermined: bool
    warning_risk_factor: float
    """The profile's α̂ that the personalized warning used."""
    warning_signal: float
    warning: bool
    baseline_signal: float
    baseline_warning: bool
    ttc: float
    ttc_warning: bool
    has_ground_truth: bool
    wanted_warning: bool
    wanted_signal: float
    """w(α_true)·R_cv(α_true); NaN without ground truth."""


class WarningSystem:
    """Estimator + personalized, baseline and TTC warnings + error counters, for one driver.

    Args:
        config: a :class:`WarningConfig` or a mapping of its fields.
        planner_config: the Risk Maps planner's config (the same model the warnings use for all α).
        profile: the driver's :class:`DriverProfile` (kept across episodes); a new one if None.
    """

    def __init__(
        self,
        config: WarningConfig | dict[str, Any] | None = None,
        planner_config: RiskMapsConfig | dict[str, Any] | None = None,
        profile: DriverProfile | None = None,
    ) -> None:
        self.config = config if isinstance(config, WarningConfig) else WarningConfig.from_dict(config)
        self.estimator = make_estimator(self.config)
        self.planner = RiskMapsPlanner(planner_config)
        self.profile = DriverProfile() if profile is None else profile
        self._n_est = len(self.estimator.risk_factors)
        self.reset_episode()

    def reset_episode(self) -> None:
        """Start a new episode from the current profile (an unfinished episode is dropped)."""
        self._pending: np.ndarray | None = None
        self.episode = EpisodeWarnings()
        self._episode_sum = np.zeros(2)  # estimates over [all, determined] steps
        self._episode_n = np.zeros(2)
        self._working = self.profile.copy()  # the profile plus this episode's estimates
        self._alpha_hat = float(self.estimator.personalized(self.profile))

    def end_episode(self) -> dict[str, Any]:
        """Record the episode's estimates in the profile and return :meth:`episode_summary`."""
        self.profile.assign(self._working)
        return self.episode_summary()

    def step(
        self,
        scene: Scene,
        time_s: float,
        applied_acceleration_mps2: float | None = None,
        driver_risk_factor: float | None = None,
    ) -> WarningStep:
        """Run the systems on ``scene``; ``applied_acceleration_mps2`` is what the driver did since the last call."""
        cfg = self.config
        if self._pending is not None and applied_acceleration_mps2 is not None:
            estimate = self.estimator.update(self._working, self._pending, float(applied_acceleration_mps2))
            weight = np.array([1.0, 0.0 if estimate.undetermined else 1.0])
            self._episode_n += weight
            self._episode_sum += weight * estimate.risk_factor
        else:  # nothing observed yet in this episode
            estimate = StepEstimate(cfg.risk_factor_normal, True)
        alpha_hat = self._alpha_hat
        truth = None if driver_risk_factor is None else check_driver_risk_factor(driver_risk_factor)
        alphas = [*self.estimator.risk_factors, cfg.risk_factor_normal, alpha_hat]
        if truth is not None:
            alphas.append(truth)
        plan = self.planner.plan(scene, alphas)
        self._pending = plan.first_step_acceleration_mps2(cfg.step_s)[: self._n_est]
        r_cv = plan.constant_velocity_risk
        n = self._n_est
        warning_signal = float(cfg.weight(alpha_hat) * r_cv[n + 1])
        baseline_signal = float(cfg.weight_normal * r_cv[n])
        wanted_signal = float(cfg.weight(truth) * r_cv[n + 2]) if truth is not None else math.nan
        ttc = time_to_collision_s(scene, cfg.ttc_cap_s)
        result = WarningStep(
            risk_factor_est=estimate.risk_factor,
            estimate_undetermined=estimate.undetermined,
            warning_risk_factor=float(alpha_hat),
            warning_signal=warning_signal,
            warning=warning_signal > cfg.threshold,
            baseline_signal=baseline_signal,
            baseline_warning=baseline_signal > cfg.threshold,
            ttc=ttc,
            ttc_warning=ttc < cfg.ttc_threshold_s,
            has_ground_truth=truth is not None,
            wanted_warning=bool(truth is not None and wanted_signal > cfg.threshold),
            wanted_signal=wanted_signal,
        )
        self.episode.add(
            time_s,
            result.wanted_warning if truth is not None else None,
            {"warning": result.warning, "baseline": result.baseline_warning, "ttc": result.ttc_warning},
        )
        return result

    def episode_summary(self) -> dict[str, Any]:
        """Episode-level outcomes, lead times and the episode's mean estimates."""
        out = self.episode.summary()
        with np.errstate(invalid="ignore", divide="ignore"):
            means = self._episode_sum / self._episode_n
        out["risk_factor_est_mean"] = float(means[1])  # determined steps only (NaN if none)
        out["risk_factor_est_mean_all"] = float(means[0])
        out["determined_steps"] = int(self._episode_n[1])
        return out
