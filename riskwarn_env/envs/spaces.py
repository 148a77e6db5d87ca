"""Action and observation types of the riskwarn environments (NumPy only, no pandas in the step path).

Action: the ego's longitudinal acceleration, normalised linearly to a ``Box(-1, 1, (1,))`` over the
configured ``acceleration_range_mps2`` (default −6…+3 m/s², the planner's fan): −1 is the strongest
braking, +1 the strongest acceleration, and :func:`acceleration_to_action` maps an acceleration in
m/s² to the action (:mod:`riskwarn_env.action_mapping`). ``gymnasium.wrappers.RescaleAction(env,
low, high)`` with the same range turns the action into m/s² exactly. Actions outside [−1, 1] are
clipped (as highway-env does).

Observation: a float32 vector with real bounds. First the ego::

    0 ego_speed_mps            [0, 40]
    1 ego_acceleration_mps2    [-10, 10]   mean acceleration over the last step
    2 ego_distance_to_goal_m   [0, 500]

then, for each of the ``observed_vehicles`` nearest other vehicles (nearest first; absent ones are
all zeros), 7 features in the ego frame (x forward, y left)::

    present {0, 1}, dx_m [-150, 150], dy_m [-150, 150], dvx_mps [-80, 80], dvy_mps [-80, 80],
    length_m [0, 10], width_m [0, 5]

Values are clipped into these bounds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from gymnasium import spaces
from highway_env.envs.common.action import ActionType
from highway_env.envs.common.observation import ObservationType

from riskwarn_env.action_mapping import action_to_acceleration

if TYPE_CHECKING:
    from riskwarn_env.envs.base import RiskWarnEnv

__all__ = ["OBSERVATION_FEATURES", "AccelerationAction", "EgoRelativeObservation"]

EGO_FEATURES = (
    ("ego_speed_mps", 0.0, 40.0),
    ("ego_acceleration_mps2", -10.0, 10.0),
    ("ego_distance_to_goal_m", 0.0, 500.0),
)
OTHER_FEATURES = (
    ("present", 0.0, 1.0),
    ("dx_m", -150.0, 150.0),
    ("dy_m", -150.0, 150.0),
    ("dvx_mps", -80.0, 80.0),
    ("dvy_mps", -80.0, 80.0),
    ("length_m", 0.0, 10.0),
    ("width_m", 0.0, 5.0),
)
OBSERVATION_FEATURES = {"ego": EGO_FEATURES, "other": OTHER_FEATURES}
"""Names and bounds of the observation features (documented in the README)."""


class AccelerationAction(ActionType):
    """The ego's longitudinal acceleration, normalised to ``Box(-1, 1, (1,))`` over a range in m/s²."""

    def __init__(self, env: RiskWarnEnv, acceleration_range_mps2: tuple[float, float]) -> None:
        super().__init__(env)
        self.acceleration_range_mps2 = acceleration_range_mps2

    def space(self) -> spaces.Box:
        """``Box(-1, 1, (1,))``."""
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    @property
    def vehicle_class(self) -> type:
        """The ego class."""
        from riskwarn_env.envs.vehicles import EgoVehicle

        return EgoVehicle

    def act(self, action: np.ndarray) -> None:
        """Hold the acceleration of ``action`` on the ego for the coming step."""
        self.controlled_vehicle.commanded_acceleration_mps2 = action_to_acceleration(
            action, self.acceleration_range_mps2
        )


class EgoRelativeObservation(ObservationType):
    """Ego state and the nearest other vehicles in the ego frame (see the module docstring)."""

    def __init__(self, env: RiskWarnEnv, observed_vehicles: int) -> None:
        super().__init__(env)
        self.observed_vehicles = observed_vehicles
        low = [f[1] for f in EGO_FEATURES] + [f[1] for f in OTHER_FEATURES] * observed_vehicles
        high = [f[2] for f in EGO_FEATURES] + [f[2] for f in OTHER_FEATURES] * observed_vehicles
        self.low = np.array(low, dtype=np.float32)
        self.high = np.array(high, dtype=np.float32)

    def space(self) -> spaces.Box:
        """The bounded float32 Box."""
        return spaces.Box(self.low, self.high, dtype=np.float32)

    def observe(self) -> np.ndarray:
        """The current observation vector."""
        env = self.env
        ego = self.observer_vehicle
        out = np.zeros(len(self.low), dtype=np.float64)
        out[0] = ego.speed
        out[1] = env.last_acceleration_mps2
        out[2] = env.distance_to_goal_m()
        others = [v for v in env.road.vehicles if v is not ego]
        if others:
            pos = np.array([v.position for v in others]) - ego.position
            vel = np.array([v.velocity for v in others]) - ego.velocity
            size = np.array([(v.LENGTH, v.WIDTH) for v in others])
            c, s = np.cos(ego.heading), np.sin(ego.heading)
            rot = np.array([[c, s], [-s, c]])  # world -> ego frame
            rel_pos = pos @ rot.T
            rel_vel = vel @ rot.T
            order = np.argsort(np.hypot(pos[:, 0], pos[:, 1]), kind="stable")[: self.observed_vehicles]
            rows = np.column_stack((np.ones(len(order)), rel_pos[order], rel_vel[order], size[order]))
            out[3 : 3 + rows.size] = rows.ravel()
        return np.clip(out, self.low, self.high).astype(np.float32)
