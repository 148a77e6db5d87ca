"""The env an RL driver trains on: a riskwarn env, the warning wrapper and the chosen reward variant."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import riskwarn_env  # noqa: F401  (registers the ids)
from riskwarn_env.validation import ConfigError, check_choice
from riskwarn_env.wrappers import RiskWarningObservation, WarningPenaltyReward

REWARDS = {"env": None, "personalized_penalty": "personalized", "baseline_penalty": "baseline"}
"""Reward variants: the env's own; minus a penalty per personalized warning; per baseline warning."""
WARNING_FEATURES = 7
"""Features RiskWarningObservation(flatten=True) appends to the env observation."""


def make_env(
    env_id: str,
    reward: str = "env",
    warning_penalty: float = 0.02,
    observe_warnings: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    driver_risk_factor: float | None = None,
) -> gym.Env:
    """``gym.make(env_id)`` → ``RiskWarningObservation(flatten=True)`` → optional warning penalty.

    Without ``observe_warnings`` the policy sees the env observation only (the warnings still run, for
    the reward and the counters that ``Monitor(info_keywords=...)`` logs).
    """
    check_choice("reward", reward, REWARDS)
    if not isinstance(observe_warnings, bool):
        raise ConfigError(f"observe_warnings={observe_warnings!r} must be a bool")
    env = gym.make(env_id, **(env_kwargs or {}))
    env = RiskWarningObservation(env, driver_risk_factor=driver_risk_factor, flatten=True)
    if REWARDS[reward] is not None:
        env = WarningPenaltyReward(env, REWARDS[reward], warning_penalty)
    if not observe_warnings:
        box = env.observation_space
        n = box.shape[0] - WARNING_FEATURES
        space = gym.spaces.Box(box.low[:n], box.high[:n], dtype=np.float32)
        env = gym.wrappers.TransformObservation(env, lambda obs: obs[:n], space)
    return env


def env_factory(env_id: str, **kwargs: Any) -> Callable[[], gym.Env]:
    """A picklable thunk for vector envs."""

    def thunk() -> gym.Env:
        return make_env(env_id, **kwargs)

    return thunk
