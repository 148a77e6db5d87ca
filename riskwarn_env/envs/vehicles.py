"""highway-env vehicles of the riskwarn scenarios: the action-driven ego and scripted traffic."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from highway_env.vehicle.controller import ControlledVehicle
from highway_env.vehicle.kinematics import Vehicle

__all__ = ["EGO_COLOR", "OTHER_COLOR", "EgoVehicle", "RouteLaneTracking", "ScriptedVehicle", "SpeedCommand"]

EGO_COLOR = (50, 200, 0)
"""Green, as in the paper's figures."""
OTHER_COLOR = (220, 50, 50)
"""Red."""


class RouteLaneTracking:
    """``lane_index`` from the lanes a route-following vehicle can be on, not from the whole network.

    highway-env's ``Vehicle.on_state_update`` looks the closest lane up over every lane of the network at
    every frame (``RoadNetwork.get_closest_lane_index``: 30 % of an intersection step). A vehicle of these
    scenarios steers along its target lane and its route, so the closest lane is one of: the lane it is on,
    its target lane, the lanes of its route ahead (``route`` is popped as it goes). The same measure
    (``distance_with_heading``) picks among them. Nothing in the dynamics reads ``lane_index`` (steering
    follows ``target_lane_index``), so trajectories are unchanged.
    """

    def on_state_update(self) -> None:
        """Track ``lane_index``/``lane`` among the candidate lanes; record the history as highway-env does."""
        road = self.road
        if not road:
            return
        net = road.network
        candidates = {self.lane_index: None, self.target_lane_index: None}
        for index in (self.route or ())[:2]:
            candidates.setdefault(index if index[2] is not None else (*index[:2], 0))
        best, best_lane, best_distance = self.lane_index, None, np.inf
        for index in candidates:
            lane = net.get_lane(index)
            distance = lane.distance_with_heading(self.position, self.heading)
            if distance < best_distance:
                best, best_lane, best_distance = index, lane, distance
        self.lane_index, self.lane = best, best_lane
        if road.record_history:
            self.history.appendleft(self.create_from(self))


class EgoVehicle(RouteLaneTracking, ControlledVehicle):
    """The ego: its longitudinal acceleration is the env's action, its steering follows its route.

    The command is held for all frames of a step and clipped so that the ego never drives backwards
    (it stops at 0 m/s exactly) nor exceeds ``MAX_SPEED``.
    """

    def __init__(
        self, road, position, heading: float = 0.0, speed: float = 0.0, *, frame_dt_s: float, **kwargs
    ) -> None:
        super().__init__(road, position, heading, speed, **kwargs)
        self.frame_dt_s = frame_dt_s
        self.commanded_acceleration_mps2 = 0.0
        self.color = EGO_COLOR

    @classmethod
    def create_from(cls, vehicle: Vehicle) -> Vehicle:
        """A snapshot for highway-env's trajectory history (``show_trajectories``): a kinematic vehicle."""
        return _snapshot(vehicle)

    def act(self, action: dict | str | None = None) -> None:
        """Steer along the route and apply the commanded acceleration (``action`` is ignored)."""
        self.follow_road()
        steering = _clip(self.steering_control(self.target_lane_index), self.MAX_STEERING_ANGLE)
        acc = min(
            max(self.commanded_acceleration_mps2, -self.speed / self.frame_dt_s),
            (self.MAX_SPEED - self.speed) / self.frame_dt_s,
        )
        Vehicle.act(self, {"steering": steering, "acceleration": acc})


@dataclass(frozen=True)
class SpeedCommand:
    """From ``time_s`` on, approach ``target_speed_mps`` with at most ``max_deceleration_mps2`` of braking."""

    time_s: float
    target_speed_mps: float
    max_deceleration_mps2: float
    max_acceleration_mps2: float = 2.0


class ScriptedVehicle(RouteLaneTracking, ControlledVehicle):
    """Traffic that follows its route at scripted speeds and never yields (nor sees the ego).

    ``speed_commands`` are applied in time order: the vehicle tracks the target speed with a
    proportional controller whose output is clipped to the command's limits. ``lane_change`` =
    (time, lane index) switches the target lane once; highway-env's steering controller performs it.
    """

    def __init__(
        self,
        road,
        position,
        heading: float = 0.0,
        speed: float = 0.0,
        *,
        frame_dt_s: float,
        speed_commands: tuple[SpeedCommand, ...] = (),
        lane_change: tuple | None = None,
        length_m: float | None = None,
        width_m: float | None = None,
        **kwargs,
    ) -> None:
        super().__init__(road, position, heading, speed, **kwargs)
        if length_m is not None:
            self.LENGTH = length_m
        if width_m is not None:
            self.WIDTH = width_m
        self.diagonal = float(np.hypot(self.LENGTH, self.WIDTH))
        self.frame_dt_s = frame_dt_s
        self.clock_s = 0.0
        self.speed_commands = tuple(sorted(speed_commands, key=lambda c: c.time_s))
        self.lane_change = lane_change
        self.target_speed = speed
        self.color = OTHER_COLOR

    def _command(self) -> SpeedCommand | None:
        active = None
        for command in self.speed_commands:
            if command.time_s <= self.clock_s + 1e-9:
                active = command
        return active

    def act(self, action: dict | str | None = None) -> None:
        """Track the scripted speed and lane."""
        if self.lane_change is not None and self.clock_s + 1e-9 >= self.lane_change[0]:
            self.target_lane_index = self.lane_change[1]
            self.lane_change = None
        self.follow_road()
        command = self._command()
        target = self.target_speed if command is None else command.target_speed_mps
        acc = self.KP_A * (target - self.speed)
        if command is not None:
            acc = min(max(float(acc), -command.max_deceleration_mps2), command.max_acceleration_mps2)
        acc = max(acc, -self.speed / self.frame_dt_s)
        steering = _clip(self.steering_control(self.target_lane_index), self.MAX_STEERING_ANGLE)
        Vehicle.act(self, {"steering": steering, "acceleration": acc})

    @classmethod
    def create_from(cls, vehicle: Vehicle) -> Vehicle:
        """A snapshot for highway-env's trajectory history (``show_trajectories``): a kinematic vehicle."""
        return _snapshot(vehicle)

    def step(self, dt: float) -> None:
        """Advance the vehicle and its script clock."""
        super().step(dt)
        self.clock_s += dt


def _clip(x: float, limit: float) -> float:
    """``x`` clipped to [−limit, limit] (np.clip's value, without its per-call cost on a scalar)."""
    return min(max(float(x), -limit), limit)


def _snapshot(vehicle: Vehicle) -> Vehicle:
    """A kinematic copy of ``vehicle``'s state, size and colour.

    highway-env's own ``create_from`` would call our constructors without their keyword-only arguments.
    """
    copy = Vehicle(vehicle.road, vehicle.position, vehicle.heading, vehicle.speed)
    copy.LENGTH, copy.WIDTH = vehicle.LENGTH, vehicle.WIDTH
    copy.color = getattr(vehicle, "color", None)
    return copy
