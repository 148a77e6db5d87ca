"""The driver interface: a policy that maps the planner's scene to the ego's acceleration."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from riskwarn_env.risk.scene import Scene

__all__ = ["Driver"]


@runtime_checkable
class Driver(Protocol):
    """Anything with ``reset(seed=None)`` and ``act(scene) -> np.ndarray``: the env action, shape (1,).

    Drivers also expose ``last_acceleration_mps2``, the acceleration they asked for.
    """

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode."""

    def act(self, scene: Scene) -> np.ndarray:
        """The env action for this step: the normalised acceleration, shape (1,), float32."""
