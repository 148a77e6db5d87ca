"""``RiskWarningObservation``: the estimator and the three warning systems around any riskwarn env.

Every step (and at reset) the wrapper reads ``env.unwrapped.scene()`` and the applied acceleration
(``info["acceleration_mps2"]``), runs :class:`~riskwarn_env.warning.WarningSystem`, appends the
warning features to the observation and writes the info keys below. The driver's true risk factor
(for the ground truth "does the driver want a warning", SPEC §5) is given to the constructor or per
episode with ``reset(options={"driver_risk_factor": α})``; without it warnings are still emitted,
``has_ground_truth`` is False and the counters stay 0.

Observation: ``Dict(obs=<env obs>, risk_factor_est=Box(0, 1, (1,)), warning_signal=Box(0, w_def, (1,)),
baseline_signal=Box(0, 1, (1,)), ttc_s=Box(0, cap, (1,)), warnings=MultiBinary(3))`` — the warnings
are (personalized, baseline, TTC); with ``flatten=True`` the same values concatenated into one
float32 ``Box`` (env obs first).

Per-step info keys (fixed Python types, present from ``reset()`` on): ``risk_factor_est`` (float),
``estimate_undetermined`` (bool), ``warning_risk_factor`` (float), ``warning_signal`` (float),
``warning`` (bool), ``baseline_signal`` (float), ``baseline_warning`` (bool), ``ttc`` (float),
``ttc_warning`` (bool), ``has_ground_truth`` (bool), ``driver_risk_factor`` (float, NaN if unknown),
``wanted_warning`` (bool), the cumulative episode counters ``warning_tp`` … ``ttc_tn`` (int) and the
steps each system warned so far ``warning_warned_steps``, ``baseline_warned_steps``,
``ttc_warned_steps`` (int, counted with or without ground truth). On
the last step only: ``warning_episode`` (dict, see :meth:`WarningSystem.episode_summary`).

The profile (``wrapper.profile``) persists across resets: an episode's estimates enter it when the
episode terminates or is truncated, and the personalized warning of an episode uses the profile's α̂
from the episode's start (:mod:`riskwarn_env.warning.system`).

Change log:
    * v0 — initial version.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from riskwarn_env.validation import ConfigError
from riskwarn_env.warning.config import WarningConfig, check_driver_risk_factor
from riskwarn_env.warning.estimators import DriverProfile
from riskwarn_env.warning.metrics import SYSTEMS
from riskwarn_env.warning.system import WarningStep, WarningSystem

__all__ = ["EPISODE_KEY", "STEP_INFO_KEYS", "RiskWarningObservation"]

STEP_INFO_KEYS = {
    "risk_factor_est": float,
    "estimate_undetermined": bool,
    "warning_risk_factor": float,
    "warning_signal": float,
    "warning": bool,
    "baseline_signal": float,
    "baseline_warning": bool,
    "ttc": float,
    "ttc_warning": bool,
    "has_ground_truth": bool,
    "driver_risk_factor": float,
    "wanted_warning": bool,
    **{f"{s}_{k}": int for s in SYSTEMS for k in ("tp", "fp", "fn", "tn")},
    **{f"{s}_warned_steps": int for s in SYSTEMS},
}
"""Every per-step info key the wrapper writes, with its Python type."""
EPISODE_KEY = "warning_episode"
"""Info key of the end-of-episode summary (last step only)."""
WRAPPER_OPTIONS = ("driver_risk_factor",)


class RiskWarningObservation(
    gym.ObservationWrapper[dict[str, Any] | np.ndarray, Any, np.ndarray], gym.utils.RecordConstructorArgs
):
    """Personalized Risk Maps warning with FP/FN counters (see the module docstring).

    Args:
        env: a riskwarn env (anything whose ``unwrapped`` has ``scene()`` and whose info has
            ``acceleration_mps2`` and ``time_s``).
        driver_risk_factor: the driver's true α in [0.04, 1] (ground truth), or None.
        estimator: ``"linear"``, ``"sigmoid"`` or ``"posterior"`` (overrides ``warning_config``).
        threshold: warning threshold R_thr (overrides ``warning_config``).
        profile: a :class:`DriverProfile`, a path to a saved one, or None for a new one. It persists
            across resets; fix it with ``wrapper.profile.fix(α)`` for the paper's second phase.
        flatten: return one float32 Box instead of a Dict.
        warning_config: further :class:`WarningConfig` fields.
        planner_config: the Risk Maps planner's config for the warnings (defaults of the core).

    Example:
        >>> import gymnasium as gym, riskwarn_env
        >>> from riskwarn_env.wrappers import RiskWarningObservation
        >>> env = RiskWarningObservation(gym.make("riskwarn/Following-v0"), driver_risk_factor=1.0)
        >>> obs, info = env.reset(seed=0)
        >>> sorted(obs), info["has_ground_truth"]
        (['baseline_signal', 'obs', 'risk_factor_est', 'ttc_s', 'warning_signal', 'warnings'], True)
    """

    def __init__(
        self,
        env: gym.Env,
        driver_risk_factor: float | None = None,
        *,
        estimator: str | None = None,
        threshold: float | None = None,
        profile: DriverProfile | str | Path | None = None,
        flatten: bool = False,
        warning_config: dict[str, Any] | None = None,
        planner_config: dict[str, Any] | None = None,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self,
            driver_risk_factor=driver_risk_factor,
            estimator=estimator,
            threshold=threshold,
            profile=str(profile) if isinstance(profile, (str, Path)) else None,
            flatten=flatten,
            warning_config=warning_config,
            planner_config=planner_config,
        )
        gym.ObservationWrapper.__init__(self, env)
        if not callable(getattr(env.unwrapped, "scene", None)):
            raise ConfigError(f"{type(env.unwrapped).__name__} has no scene(); wrap a riskwarn env")
        if not isinstance(flatten, bool):
            raise ConfigError(f"flatten={flatten!r} must be a bool")
        overrides = {k: v for k, v in (("estimator", estimator), ("threshold", threshold)) if v is not None}
        config = WarningConfig.from_dict({**(warning_config or {}), **overrides})
        if isinstance(profile, (str, Path)):
            profile = DriverProfile.load(profile)
        elif profile is not None and not isinstance(profile, DriverProfile):
            raise ConfigError(f"profile must be a DriverProfile, a path or None, got {type(profile).__name__}")
        self.system = WarningSystem(config, planner_config, profile)
        self.default_driver_risk_factor = (
            None if driver_risk_factor is None else check_driver_risk_factor(driver_risk_factor)
        )
        self.driver_risk_factor = self.default_driver_risk_factor
        self.flatten = flatten
        self.last_step: WarningStep | None = None
        self._dict_space = spaces.Dict(
            {
                "obs": env.observation_space,
                "risk_factor_est": spaces.Box(0.0, 1.0, (1,), np.float32),
                "warning_signal": spaces.Box(0.0, max(config.weight_defensive, config.weight_normal), (1,), np.float32),
                "baseline_signal": spaces.Box(0.0, config.weight_normal, (1,), np.float32),
                "ttc_s": spaces.Box(0.0, config.ttc_cap_s, (1,), np.float32),
                "warnings": spaces.MultiBinary(3),
            }
        )
        if flatten:
            if not isinstance(env.observation_space, spaces.Box):
                raise ConfigError("flatten=True needs a Box observation space in the wrapped env")
            base = env.observation_space
            extra_low = np.zeros(7, np.float32)
            extra_high = np.array(
                [1.0, self._dict_space["warning_signal"].high[0], config.weight_normal, config.ttc_cap_s, 1, 1, 1],
                np.float32,
            )
            self.observation_space = spaces.Box(
                np.concatenate([base.low.ravel(), extra_low]).astype(np.float32),
                np.concatenate([base.high.ravel(), extra_high]).astype(np.float32),
                dtype=np.float32,
            )
        else:
            self.observation_space = self._dict_space

    @property
    def profile(self) -> DriverProfile:
        """The driver profile the estimator accumulates into (persists across resets)."""
        return self.system.profile

    # -- gym.Wrapper API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset the env and the episode counters; ``options["driver_risk_factor"]`` sets this episode's α."""
        options = dict(options or {})
        if "driver_risk_factor" in options:
            value = options.pop("driver_risk_factor")
            self.driver_risk_factor = None if value is None else check_driver_risk_factor(value)
        else:
            self.driver_risk_factor = self.default_driver_risk_factor
        obs, info = self.env.reset(seed=seed, options=options or None)
        self.system.reset_episode()
        step = self.system.step(
            self.env.unwrapped.scene(), float(info.get("time_s", 0.0)), None, self.driver_risk_factor
        )
        return self._finish(obs, info, step, done=False)

    def step(self, action: Any):
        """Step the env, then estimate and warn on the new state."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        step = self.system.step(
            self.env.unwrapped.scene(), float(info["time_s"]), float(info["acceleration_mps2"]), self.driver_risk_factor
        )
        obs, info = self._finish(obs, info, step, done=terminated or truncated)
        return obs, reward, terminated, truncated, info

    def observation(self, observation: Any) -> dict[str, Any] | np.ndarray:
        """Append the last step's warning features to ``observation``."""
        s = self.last_step
        features = {
            "obs": observation,
            "risk_factor_est": np.array([s.risk_factor_est], np.float32),
            "warning_signal": np.array([min(s.warning_signal, self._dict_space["warning_signal"].high[0])], np.float32),
            "baseline_signal": np.array(
                [min(s.baseline_signal, self._dict_space["baseline_signal"].high[0])], np.float32
            ),
            "ttc_s": np.array([s.ttc], np.float32),
            "warnings": np.array([s.warning, s.baseline_warning, s.ttc_warning], np.int8),
        }
        if not self.flatten:
            return features
        return np.concatenate(
            [np.asarray(observation, np.float32).ravel()]
            + [
                features[k].astype(np.float32)
                for k in ("risk_factor_est", "warning_signal", "baseline_signal", "ttc_s", "warnings")
            ]
        )

    def _finish(self, obs: Any, info: dict[str, Any], step: WarningStep, done: bool):
        self.last_step = step
        clash = sorted(set(STEP_INFO_KEYS) & set(info))
        if clash:
            raise ConfigError(f"the wrapped env already writes info keys {clash}; wrap it only once")
        info = dict(info)
        info.update(
            risk_factor_est=float(step.risk_factor_est),
            estimate_undetermined=bool(step.estimate_undetermined),
            warning_risk_factor=float(step.warning_risk_factor),
            warning_signal=float(step.warning_signal),
            warning=bool(step.warning),
            baseline_signal=float(step.baseline_signal),
            baseline_warning=bool(step.baseline_warning),
            ttc=float(step.ttc),
            ttc_warning=bool(step.ttc_warning),
            has_ground_truth=bool(step.has_ground_truth),
            driver_risk_factor=math.nan if self.driver_risk_factor is None else float(self.driver_risk_factor),
            wanted_warning=bool(step.wanted_warning),
        )
        info.update(self.system.episode.counters())
        info.update(self.system.episode.warned())
        if done:
            info[EPISODE_KEY] = self.system.end_episode()
        return self.observation(obs), info

    # -- rendering ---------------------------------------------------------------------------------
    def render(self) -> Any:
        """The env's frame with the warning state drawn on top (``rgb_array``).

        Three bars at the top left: personalized W and baseline W on a log scale from 1e-6 to 1 with a
        white tick at the threshold, then TTC from 0 to the cap with a tick at its threshold; a bar is
        red while its system warns, green otherwise. A yellow square at the right means the driver
        wants a warning (when the ground truth is known).
        """
        frame = self.env.render()
        if not isinstance(frame, np.ndarray) or self.last_step is None:
            return frame
        return draw_warning_bars(frame, self.last_step, self.system.config)


def draw_warning_bars(frame: np.ndarray, step: WarningStep, config: WarningConfig) -> np.ndarray:
    """Draw the three warning bars (see :meth:`RiskWarningObservation.render`) on a copy of ``frame``."""
    out = frame.copy()
    h, w = out.shape[:2]
    bar_w, bar_h, pad = max(60, w // 4), max(4, h // 40), 4

    def log_fraction(x: float) -> float:
        return float(np.clip((np.log10(max(x, 1e-6)) + 6.0) / 6.0, 0.0, 1.0))

    rows = (
        (log_fraction(step.warning_signal), log_fraction(config.threshold), step.warning),
        (log_fraction(step.baseline_signal), log_fraction(config.threshold), step.baseline_warning),
        (1.0 - step.ttc / config.ttc_cap_s, 1.0 - config.ttc_threshold_s / config.ttc_cap_s, step.ttc_warning),
    )
    for i, (fill, tick, warn) in enumerate(rows):
        y0 = pad + i * (bar_h + pad)
        out[y0 : y0 + bar_h, pad : pad + bar_w] = (40, 40, 40)
        out[y0 : y0 + bar_h, pad : pad + int(fill * bar_w)] = (220, 30, 30) if warn else (40, 180, 40)
        x = pad + int(tick * bar_w)
        out[y0 : y0 + bar_h, max(x - 1, 0) : x + 1] = (255, 255, 255)
    if step.wanted_warning:
        out[pad : pad + 3 * bar_h, w - pad - 3 * bar_h : w - pad] = (240, 200, 0)
    return out
