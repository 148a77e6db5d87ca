"""The Risk Maps driver: plans every step with the core planner at its own risk factor."""

from __future__ import annotations

from typing import Any

import numpy as np

from riskwarn_env.action_mapping import DEFAULT_ACCELERATION_RANGE_MPS2, acceleration_to_action
from riskwarn_env.risk.config import RiskMapsConfig
from riskwarn_env.risk.planner import Plan, RiskMapsPlanner
from riskwarn_env.risk.scene import Scene
from riskwarn_env.validation import check_choice, check_range

__all__ = ["DRIVER_TYPES", "RISK_FACTOR_RANGE", "RiskMapsDriver", "risk_factor_of"]

RISK_FACTOR_RANGE = (0.04, 1.0)
"""Risk factors a simulated driver may have: from confident (0.04) to defensive (1.0) (paper)."""
DRIVER_TYPES = {"defensive": 1.0, "normal": 0.5, "confident": 0.04}
"""The paper's driver types and their risk factors."""


class RiskMapsDriver:
    """A simulated driver that is a Risk Maps planner with risk factor α (paper Sect. IV).

    Each step it plans on the scene and applies the first step of the chosen behaviour: its
    acceleration, reduced when the behaviour reaches its target speed within the step, returned as
    the env action (normalised over ``acceleration_range_mps2``, see :mod:`riskwarn_env.action_mapping`).

    Args:
        risk_factor: α in [0.04, 1]: 1.0 defensive, 0.5 normal, 0.04 confident.
        step_s: the env's policy step [s], for the reduction near the target speed.
        acceleration_range_mps2: the env's ``acceleration_range_mps2``.
        config: a :class:`~riskwarn_env.risk.RiskMapsConfig` or a mapping of its fields.
        **planner_config: fields overriding ``config``.

    Example:
        >>> from riskwarn_env.risk.demo_scenes import crossing_scene
        >>> driver = RiskMapsDriver(risk_factor=1.0)
        >>> action = driver.act(crossing_scene())
        >>> driver.last_acceleration_mps2  # the defensive driver brakes
        -3.5
    """

    def __init__(
        self,
        risk_factor: float,
        *,
        step_s: float = 0.1,
        acceleration_range_mps2: tuple[float, float] = DEFAULT_ACCELERATION_RANGE_MPS2,
        config: RiskMapsConfig | dict[str, Any] | None = None,
        **planner_config: Any,
    ) -> None:
        self.risk_factor = check_range("risk_factor", risk_factor, *RISK_FACTOR_RANGE)
        self.step_s = check_range("step_s", step_s, 0.0, None, lo_open=True)
        self.acceleration_range_mps2 = acceleration_range_mps2
        self.planner = RiskMapsPlanner(config, **planner_config)
        self.last_plan: Plan | None = None
        self.last_acceleration_mps2 = 0.0

    def __repr__(self) -> str:
        """Show the risk factor."""
        return f"RiskMapsDriver(risk_factor={self.risk_factor:g})"

    def reset(self, seed: int | None = None) -> None:
        """Forget the last plan (the planner is deterministic)."""
        self.last_plan = None
        self.last_acceleration_mps2 = 0.0

    def act(self, scene: Scene) -> np.ndarray:
        """Plan on ``scene`` and return the env action for the next step, shape (1,)."""
        plan = self.planner.plan(scene, self.risk_factor)
        self.last_plan = plan
        a = float(plan.first_step_acceleration_mps2(self.step_s)[0])
        self.last_acceleration_mps2 = a
        return acceleration_to_action(a, self.acceleration_range_mps2)


def risk_factor_of(driver_type: str) -> float:
    """The risk factor of a named driver type (see :data:`DRIVER_TYPES`)."""
    return float(DRIVER_TYPES[check_choice("driver_type", driver_type, DRIVER_TYPES)])
