"""The driver interface: a policy that maps the planner's scene to the ego's acceleration."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from riskwarn_env.risk.scene import Scene

__all__ = ["Driver", "as_action"]


@runtime_checkable
class Driver(Protocol):
    """Anything with ``reset(seed=None)`` and ``act(scene) -> np.ndarray`` of shape (1,) [m/s²]."""

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode."""

    def act(self, scene: Scene) -> np.ndarray:
        """The ego's longitudinal acceleration [m/s²] for this step, shape (1,), float32."""


def as_action(acceleration_mps2: float) -> np.ndarray:
    """An acceleration as the envs' action array."""
    return np.array([acceleration_mps2], dtype=np.float32)
