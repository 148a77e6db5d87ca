"""The closed loop with SUMO: warnings that end the distractions of SUMO's drivers (the driver state device).

The project's warning systems watch equipped vehicles of a SUMO run, and a warning ends a distracted driver's
distraction through SUMO's driver state device.

:func:`cosimulate` runs :func:`~riskwarn_env.sumo.simulate` with a :class:`CosimHook`. Every SUMO step the hook
gives each driver its scripted distraction (``device.driverstate.awareness`` drops to a low value for a drawn
duration, Poisson onsets, drawn per vehicle from the run's seed) and counts hard brakes; every decision step it
builds each equipped ego's :class:`~riskwarn_env.risk.Scene` from the live SUMO states (the ego on the centre
line of its route's lanes ahead, the others within the radius straight along their heading: replay's honest
``others_path="heading"``) and steps a :class:`~riskwarn_env.warning.WarningSystem` (personalized, baseline and
TTC together). When the system under test warns (false -> true) while that driver is distracted, its awareness
returns to its attentive level ``warning_reaction_time_s`` later (the envs' t_w). ``system="none"`` computes
the same signals and acts on nothing. Outputs beside simulate's: ``warnings.csv`` (the equipped vehicles' signals
per decision step), ``distraction.csv`` (every episode), ``onsets.csv`` (every counted event: hard brakes, conflicts)
and a ``cosim`` block in ``summary.json`` (the counts).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
import xml.etree.ElementTree as ElementTree
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType
from typing import Any, ClassVar

import numpy as np

from riskwarn_env.drivers.imperfect import Imperfections
from riskwarn_env.evaluation.population.jobs import HARD_BRAKE_MPS2
from riskwarn_env.outputs import write_csv
from riskwarn_env.recordings.events import TTC_CONFLICT_S
from riskwarn_env.recordings.scenes import PATH_SPACING_M, STRAIGHT_PATH_M, ReplayConfig, polyline_vertices
from riskwarn_env.risk.scene import Actuator, Scene, Vehicle
from riskwarn_env.sumo.config import SumoConfig
from riskwarn_env.sumo.population import DRIVERSTATE_MODELS
from riskwarn_env.sumo.simulation import SPEED_MODE_HARD_BRAKE, SumoRun, simulate
from riskwarn_env.sumo.ssm import read_ssm, ssm_conflicts
from riskwarn_env.validation import Config, ConfigError, check_choice, check_int, check_range
from riskwarn_env.warning.config import WarningConfig
from riskwarn_env.warning.metrics import SYSTEMS
from riskwarn_env.warning.system import WarningStep, WarningSystem

__all__ = [
    "DEFAULT_EQUIPPED",
    "SYSTEMS_UNDER_TEST",
    "CosimConfig",
    "CosimHook",
    "DistractionConfig",
    "cosimulate",
    "distraction_schedule",
    "equipped_vehicles",
]

SYSTEMS_UNDER_TEST = ("none", *SYSTEMS)
"""The warning a driver hears: ``none`` (signals computed, nothing acts), ``personalized``, ``baseline``, ``ttc``."""
DEFAULT_EQUIPPED = 10
"""Equipped vehicles by default: a 300 s, 40-vehicle following run then plans 15 000 scenes, 45–90 s at 3–6 ms each."""
WARNING_REACTION_TIME_S = Imperfections().warning_reaction_time_s
"""t_w: the envs' closed loop (``docs/drivers.md``): a rising warning ends a distraction this much later [s]."""
AWARENESS_KEY = "device.driverstate.awareness"
INITIAL_AWARENESS_KEY = "device.driverstate.initialAwareness"
LEADER_RANGE_M = 200.0
"""The leader TTC looks this far ahead along the route [m] (1.5 s at any closing speed below 130 m/s)."""
_SALT_EQUIPPED, _SALT_DISTRACTION = 0x45515550, 0x44495354
"""Stream keys: the equipped vehicles and each driver's distractions are drawn from (seed, key[, vehicle])."""
WARNING_COLUMNS = (
    "time_s", "vehicle", "speed_mps", "applied_acceleration_mps2", "others", "distracted", "awareness",
    "ttc_s", "personalized_signal", "baseline_signal", "personalized_risk_factor", "risk_factor_est",
    "personalized_warning", "baseline_warning", "ttc_warning",
)  # fmt: skip
"""``warnings.csv``: one row per equipped vehicle and decision step (awareness read back from SUMO)."""
DISTRACTION_COLUMNS = ("vehicle", "equipped", "start_s", "planned_end_s", "end_s", "ended_by_warning")
"""``distraction.csv``: every episode that began while its vehicle drove (``end_s`` earlier when a warning ended it)."""
ONSET_COLUMNS = ("time_s", "vehicle", "equipped", "kind")
"""``onsets.csv``: every counted event as it began: ``hard_brake``, ``leader_conflict``, ``scene_conflict`` and SUMO's
SSM conflicts ``ssm_ttc_conflict``, ``ssm_drac_conflict``, ``ssm_pet_conflict``."""
SSM_MEASURES = ("ttc", "drac", "pet")


@dataclasses.dataclass(frozen=True)
class DistractionConfig(Config):
    """Scripted distraction episodes (``docs/sumo.md``, the closed loop).

    Args:
        rate_per_min: onsets per minute of attentive driving (alternating renewal: Poisson onsets while
            attentive), in [0, 60]; 4 as the project's ``+distracted`` persona [choice].
        mean_duration_s: mean of the exponentially drawn duration [s], in [0.1, 60]; 3 s as ``+distracted``
            (beyond the 2 s eyes-off-road glances that doubled near-crash risk, Klauer et al. 2006) [choice].
        awareness: the driver state device's awareness while distracted, in [0.01, 1]; 0.1, SUMO's default
            ``minAwareness`` (the device's lowest) [choice].
        warning_reaction_time_s: t_w, from a rising warning to the distraction's end [s], in [0, 5]; the
            envs' value (``Imperfections.warning_reaction_time_s``, 1 s).
        drivers: who is distracted: ``all`` drivers or only the ``equipped`` ones.
    """

    rate_per_min: float = 4.0
    mean_duration_s: float = 3.0
    awareness: float = 0.1
    warning_reaction_time_s: float = WARNING_REACTION_TIME_S
    drivers: str = "all"

    def __post_init__(self) -> None:
        """Validate every key; :class:`ConfigError` names the bad one."""
        set_ = object.__setattr__
        set_(self, "rate_per_min", check_range("distraction.rate_per_min", self.rate_per_min, 0.0, 60.0))
        set_(self, "mean_duration_s", check_range("distraction.mean_duration_s", self.mean_duration_s, 0.1, 60.0))
        set_(self, "awareness", check_range("distraction.awareness", self.awareness, 0.01, 1.0))
        reaction = check_range("distraction.warning_reaction_time_s", self.warning_reaction_time_s, 0.0, 5.0)
        set_(self, "warning_reaction_time_s", reaction)
        check_choice("distraction.drivers", self.drivers, ("all", "equipped"))


def _nested(cls: type[Config], key: str, value: Any) -> Config:
    if isinstance(value, cls):
        return value
    if value is not None and not isinstance(value, Mapping):
        raise ConfigError(f"{key}={value!r} must be a mapping of {cls.__name__} keys")
    return cls.from_dict(value)


@dataclasses.dataclass(frozen=True)
class CosimConfig(Config):
    """What the co-simulation adds to a :class:`~riskwarn_env.sumo.SumoConfig` (``docs/sumo.md``).

    Args:
        system: the warning the equipped drivers hear, one of :data:`SYSTEMS_UNDER_TEST`.
        equipped: how many vehicles carry the warning systems (drawn from the seed), in [0, vehicles].
        distraction: a :class:`DistractionConfig` or a mapping of its keys.
        estimator: the personalized system's estimator (``robust``, as the population evaluation's).
        personalize_every_s: each equipped driver's profile takes in its estimates this often [s] (the
            personalized warning uses the α̂ of the last update; before any, α_norm), in [1, 86400].
        scenes: replay's :class:`~riskwarn_env.recordings.ReplayConfig` keys: ``step_s`` (the decision step,
            a whole number of SUMO steps), ``radius_m``, ``acceleration_range_mps2``, ``desired_speed_mps``
            (None: the network's speed limit); ``others_path`` must be ``heading`` (a live run has no future).
        warning_config: :class:`~riskwarn_env.warning.WarningConfig` keys (its ``estimator`` is ``estimator``).
    """

    system: str = "personalized"
    equipped: int = DEFAULT_EQUIPPED
    distraction: DistractionConfig = dataclasses.field(default_factory=DistractionConfig)
    estimator: str = "robust"
    personalize_every_s: float = 30.0
    scenes: ReplayConfig = dataclasses.field(default_factory=ReplayConfig)
    warning_config: WarningConfig = dataclasses.field(default_factory=WarningConfig)

    MERGED_KEYS: ClassVar[tuple[str, ...]] = ("distraction", "scenes", "warning_config")

    def __post_init__(self) -> None:
        """Validate every key; :class:`ConfigError` names the bad one."""
        set_ = object.__setattr__
        check_choice("system", self.system, SYSTEMS_UNDER_TEST)
        set_(self, "equipped", check_int("equipped", self.equipped, 0, 5000))
        set_(self, "distraction", _nested(DistractionConfig, "distraction", self.distraction))
        set_(self, "personalize_every_s", check_range("personalize_every_s", self.personalize_every_s, 1.0, 86400.0))
        scenes = _nested(ReplayConfig, "scenes", self.scenes)
        if scenes.others_path != "heading":
            raise ConfigError(
                f"scenes.others_path={scenes.others_path!r}: a live SUMO run has no logged future; only 'heading'"
            )
        set_(self, "scenes", scenes)
        warning = _nested(WarningConfig, "warning_config", self.warning_config)
        set_(self, "warning_config", warning.replace(estimator=self.estimator))

    def check_against(self, config: SumoConfig) -> None:
        """:class:`ConfigError` unless this co-simulation fits the SUMO run ``config``."""
        if not config.driverstate:
            raise ConfigError(
                "driverstate=False: the co-simulation acts on SUMO's driver state device; set driverstate=True "
                f"(models {list(DRIVERSTATE_MODELS)})"
            )
        if self.equipped > config.vehicles:
            raise ConfigError(f"equipped={self.equipped} is out of range; allowed: [0, {config.vehicles}] (vehicles)")
        self.scenes.frames_per_step(1.0 / config.step_s)  # step_s a whole number of SUMO steps

    def fingerprint(self, config: SumoConfig) -> str:
        """A hash of the SUMO run's and this co-simulation's keys (the run directory's identity)."""
        text = json.dumps({"sumo": config.to_dict(), "cosim": self.to_dict()}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def equipped_vehicles(config: SumoConfig, equipped: int) -> list[int]:
    """The indices k of the equipped vehicles (``veh<k>``), ascending: the first ``equipped`` of a seeded shuffle."""
    order = np.random.default_rng([config.seed, _SALT_EQUIPPED]).permutation(config.vehicles)
    return sorted(int(k) for k in order[:equipped])


def distraction_schedule(
    config: SumoConfig, distraction: DistractionConfig, drivers: list[int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Each vehicle's distraction episodes: starts and ends [s], (vehicles, E), unused slots at +inf.

    Alternating renewal per vehicle from its own stream (seed, key, k): attentive gaps ~ Exp(60 / rate), then
    a distraction ~ Exp(mean duration). ``drivers``: the vehicles distracted (None: all).
    """
    count = config.vehicles
    if distraction.rate_per_min == 0.0:
        return np.full((count, 0), np.inf), np.full((count, 0), np.inf)
    cycle_s = 60.0 / distraction.rate_per_min + distraction.mean_duration_s
    slots = math.ceil(2.0 * config.seconds / cycle_s) + 8
    starts, ends = np.full((count, slots), np.inf), np.full((count, slots), np.inf)
    for k in range(count) if drivers is None else drivers:
        rng = np.random.default_rng([config.seed, _SALT_DISTRACTION, k])
        gaps = rng.exponential(60.0 / distraction.rate_per_min, slots)
        durations = rng.exponential(distraction.mean_duration_s, slots)
        start = np.cumsum(gaps + durations) - durations
        inside = start < config.seconds
        starts[k, inside], ends[k, inside] = start[inside], (start + durations)[inside]
    return starts, ends


class _Lanes:
    """The network's lane centre lines (cached) and an ego's path along its route's lanes ahead."""

    def __init__(self, ts: ModuleType) -> None:
        self.ts = ts
        self._paths: dict[tuple[str, tuple[str, ...], int], tuple[np.ndarray, np.ndarray]] = {}

    def _next(self, lane: str, route: tuple[str, ...], index: int) -> tuple[str, int] | None:
        """The lane after ``lane`` along the route (internal junction lanes included) and its route index."""
        links = self.ts.lane.getLinks(lane)
        if lane.startswith(":"):  # inside a junction: its one link leads on
            return (links[0][0], index + (0 if links[0][0].startswith(":") else 1)) if links else None
        if index + 1 >= len(route):
            return None
        for link in links:
            if self.ts.lane.getEdgeID(link[0]) == route[index + 1]:
                return (link[4], index) if link[4] else (link[0], index + 1)
        return None

    def ahead(self, lane: str, route: tuple[str, ...], index: int) -> tuple[np.ndarray, np.ndarray]:
        """The centre line from the start of ``lane`` along the route: points (P, 2) and their arc [m] (cached).

        It reaches :data:`STRAIGHT_PATH_M` beyond the lane's end or the route's end; its points are at least
        :data:`PATH_SPACING_M` apart.
        """
        key = (lane, route, index)
        cached = self._paths.get(key)
        if cached is None:
            parts, length, step = [], 0.0, (lane, index)
            first = self.ts.lane.getLength(lane)
            while step is not None and length < first + STRAIGHT_PATH_M and len(parts) < 64:
                parts.append(np.asarray(self.ts.lane.getShape(step[0]), dtype=float))
                length += self.ts.lane.getLength(step[0])
                step = self._next(step[0], route, step[1])
            xy = np.concatenate(parts)
            xy = xy[polyline_vertices(xy, PATH_SPACING_M)]
            arc = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
            cached = (xy, arc)
            self._paths[key] = cached
        return cached


def _straight(x_m: float, y_m: float, heading_rad: float) -> np.ndarray:
    """A straight path of :data:`STRAIGHT_PATH_M` from (x, y) along the heading (replay's ``heading`` paths)."""
    return np.array(
        [[x_m, y_m], [x_m + STRAIGHT_PATH_M * math.cos(heading_rad), y_m + STRAIGHT_PATH_M * math.sin(heading_rad)]]
    )


@dataclasses.dataclass
class _Present:
    """The vehicles in the network at one decision step, as arrays (centres, not SUMO's front bumpers)."""

    ids: list[str]
    index: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    heading_rad: np.ndarray
    speed_mps: np.ndarray
    acceleration_mps2: np.ndarray
    """Over the previous decision step, (speed now − then) / step; NaN for a vehicle not present then."""


class CosimHook:
    """The per-step hook of :func:`~riskwarn_env.sumo.simulate`: distraction, warnings, their response, counts.

    Args:
        config: the SUMO run.
        cosim: the co-simulation (:class:`CosimConfig`, checked against ``config``).
    """

    def __init__(self, config: SumoConfig, cosim: CosimConfig) -> None:
        cosim.check_against(config)
        self.config, self.cosim = config, cosim
        self.frames = cosim.scenes.frames_per_step(1.0 / config.step_s)
        self.step_s = cosim.scenes.step_s
        count = config.vehicles
        self.names = [f"veh{k}" for k in range(count)]
        self.number = {name: k for k, name in enumerate(self.names)}
        self.equipped = equipped_vehicles(config, cosim.equipped)
        self.is_equipped = np.isin(np.arange(count), self.equipped)
        who = self.equipped if cosim.distraction.drivers == "equipped" else None
        self.starts, self.planned_ends = distraction_schedule(config, cosim.distraction, who)
        self.ends = self.planned_ends.copy()
        self.by_warning = np.zeros(self.starts.shape, dtype=bool)
        self.low = np.zeros(count, dtype=bool)  # awareness set to the distracted value now
        self.attentive = np.full(count, np.nan)  # each driver's own awareness (its initialAwareness)
        self.first_s, self.last_s = np.full(count, np.nan), np.full(count, np.nan)
        self.size = np.full((count, 2), np.nan)  # length, width [m]
        self.odometer_m = np.zeros(count)
        self.speed_before = np.full(count, np.nan)
        self.braking = np.zeros(count, dtype=bool)
        self.close = np.zeros(count, dtype=bool)  # leader TTC below the conflict threshold
        self.scene_close = np.zeros(count, dtype=bool)
        self.warned = np.zeros((count, len(SYSTEMS)), dtype=bool)
        self.counts = {"hard_brakes": np.zeros(count, int), "leader_conflicts": np.zeros(count, int)}
        self.counts |= {f"ssm_{m}_conflicts": np.zeros(count, int) for m in SSM_MEASURES}
        self.counts |= {
            "scene_conflicts": np.zeros(count, int),
            **{f"{s}_warnings": np.zeros(count, int) for s in SYSTEMS},
        }
        self.systems: dict[int, WarningSystem] = {}
        self.episode_start_s: dict[int, float] = {}
        self.rows: list[tuple] = []
        self.onsets: list[dict[str, Any]] = []
        self.planner_s, self.planned = 0.0, 0
        self.lanes: _Lanes | None = None
        self.desired_speed_mps = cosim.scenes.desired_speed_mps
        self.actuator = Actuator(cosim.scenes.acceleration_range_mps2, self.step_s)

    def __call__(self, ts: ModuleType, time_s: float) -> None:
        """Before SUMO's step at ``time_s``: distraction and hard brakes every step, warnings every decision step."""
        if self.lanes is None:
            self._start(ts)
        ids = list(ts.vehicle.getIDList())
        index = np.array([self.number[v] for v in ids], dtype=int)
        self._see(ts, ids, index, time_s)
        self._distract(ts, ids, index, time_s)
        self._count_hard_brakes(ts, ids, index, time_s)
        if round(time_s / self.config.step_s) % self.frames == 0:  # a warning acts from the next SUMO step on
            present = self._present(ts, ids, index)
            self._count_leader_conflicts(ts, present, time_s)
            self._warn(ts, present, time_s)

    def _start(self, ts: ModuleType) -> None:
        self.lanes = _Lanes(ts)
        if self.desired_speed_mps is None:  # the network's speed limit
            lanes = [lane for lane in ts.lane.getIDList() if not lane.startswith(":")]
            self.desired_speed_mps = max(ts.lane.getMaxSpeed(lane) for lane in lanes)

    def _see(self, ts: ModuleType, ids: list[str], index: np.ndarray, time_s: float) -> None:
        """Remember what is constant per vehicle when it first appears; its presence and odometer."""
        for vehicle, k in zip(ids, index.tolist(), strict=True):
            if math.isnan(self.first_s[k]):
                self.first_s[k] = time_s
                self.size[k] = ts.vehicle.getLength(vehicle), ts.vehicle.getWidth(vehicle)
                self.attentive[k] = float(ts.vehicle.getParameter(vehicle, INITIAL_AWARENESS_KEY))
            self.odometer_m[k] = ts.vehicle.getDistance(vehicle)
        self.last_s[index] = time_s
        gone = np.ones(len(self.names), dtype=bool)
        gone[index] = False
        self.braking[gone] = self.close[gone] = False

    def _distract(self, ts: ModuleType, ids: list[str], index: np.ndarray, time_s: float) -> None:
        """Set the awareness of every present driver whose distraction began or ended."""
        now = time_s + 1e-9
        distracted = ((self.starts[index] <= now) & (now < self.ends[index])).any(axis=1)
        for j in np.flatnonzero(distracted != self.low[index]).tolist():
            k = int(index[j])
            value = self.cosim.distraction.awareness if distracted[j] else self.attentive[k]
            ts.vehicle.setParameter(ids[j], AWARENESS_KEY, f"{min(value, self.attentive[k]):.6g}")
            self.low[k] = bool(distracted[j])

    def _onsets(self, kind: str, time_s: float, vehicles: np.ndarray) -> None:
        """Count events of ``kind`` (``hard_brake``, ``leader_conflict``, ``scene_conflict``) beginning now."""
        for k in vehicles.tolist():
            self.counts[f"{kind}s"][k] += 1
            row = {"time_s": round(time_s, 6), "vehicle": self.names[k], "equipped": int(self.is_equipped[k])}
            self.onsets.append({**row, "kind": kind})

    def _count_hard_brakes(self, ts: ModuleType, ids: list[str], index: np.ndarray, time_s: float) -> None:
        """Onsets of an acceleration below :data:`HARD_BRAKE_MPS2` over the last SUMO step (not scripted brakes)."""
        acceleration = np.array([ts.vehicle.getAcceleration(v) for v in ids])
        below = acceleration < HARD_BRAKE_MPS2
        onset = below & ~self.braking[index]
        for j in np.flatnonzero(onset).tolist():
            if ts.vehicle.getSpeedMode(ids[j]) == SPEED_MODE_HARD_BRAKE:  # the scenario's lead-vehicle event
                onset[j] = False
        self._onsets("hard_brake", time_s, index[onset])
        self.braking[index] = below

    def _present(self, ts: ModuleType, ids: list[str], index: np.ndarray) -> _Present:
        """The present vehicles' centres, headings, speeds and accelerations over the last decision step."""
        front = np.array([ts.vehicle.getPosition(v) for v in ids], dtype=float).reshape(-1, 2)
        heading = np.radians(90.0 - np.array([ts.vehicle.getAngle(v) for v in ids], dtype=float))
        heading = np.arctan2(np.sin(heading), np.cos(heading))
        speed = np.array([ts.vehicle.getSpeed(v) for v in ids], dtype=float)
        half = 0.5 * self.size[index, 0]
        acceleration = (speed - self.speed_before[index]) / self.step_s
        self.speed_before[:] = np.nan
        self.speed_before[index] = speed
        x, y = front[:, 0] - half * np.cos(heading), front[:, 1] - half * np.sin(heading)
        return _Present(ids, index, x, y, heading, speed, acceleration)

    def _count_leader_conflicts(self, ts: ModuleType, present: _Present, time_s: float) -> None:
        """Onsets of a TTC to the leader below :data:`TTC_CONFLICT_S` (bumper gap / closing speed, SUMO's leader)."""
        ttc = np.full(len(present.ids), np.inf)
        speed_of = dict(zip(present.ids, present.speed_mps.tolist(), strict=True))
        for j, vehicle in enumerate(present.ids):
            leader = ts.vehicle.getLeader(vehicle, LEADER_RANGE_M)
            if leader and leader[0] in speed_of:
                closing = present.speed_mps[j] - speed_of[leader[0]]
                gap = leader[1] + ts.vehicle.getMinGap(vehicle)  # getLeader's gap excludes the follower's minGap
                ttc[j] = max(gap, 0.0) / closing if closing > 1e-6 else np.inf
        close = ttc < TTC_CONFLICT_S
        self._onsets("leader_conflict", time_s, present.index[close & ~self.close[present.index]])
        self.close[present.index] = close

    def _ego_path(self, ts: ModuleType, vehicle: str, j: int, present: _Present) -> np.ndarray:
        """The ego's path: its centre, then its route's lane centre line from half a length behind its front on."""
        xy, arc = self.lanes.ahead(
            ts.vehicle.getLaneID(vehicle), tuple(ts.vehicle.getRoute(vehicle)), ts.vehicle.getRouteIndex(vehicle)
        )
        centre_arc = ts.vehicle.getLanePosition(vehicle) - 0.5 * self.size[present.index[j], 0]
        ahead = xy[arc > centre_arc + PATH_SPACING_M]
        x, y = float(present.x_m[j]), float(present.y_m[j])
        if len(ahead) == 0:
            return _straight(x, y, float(present.heading_rad[j]))
        return np.concatenate(([[x, y]], ahead))

    def _scene(self, ts: ModuleType, j: int, present: _Present) -> Scene:
        """Equipped vehicle ``j``'s scene: it on its lanes ahead, the others within the radius along their heading."""
        k = int(present.index[j])
        acceleration = np.clip(np.nan_to_num(present.acceleration_mps2, nan=0.0), -50.0, 50.0)
        near = np.hypot(present.x_m - present.x_m[j], present.y_m - present.y_m[j]) <= self.cosim.scenes.radius_m
        near[j] = False
        others = tuple(
            Vehicle(
                (float(present.x_m[m]), float(present.y_m[m])), float(present.heading_rad[m]),
                float(present.speed_mps[m]), *(float(v) for v in self.size[present.index[m]]),
                _straight(float(present.x_m[m]), float(present.y_m[m]), float(present.heading_rad[m])),
                float(acceleration[m]),
            )
            for m in np.flatnonzero(near).tolist()
        )  # fmt: skip
        ego = Vehicle(
            (float(present.x_m[j]), float(present.y_m[j])), float(present.heading_rad[j]), float(present.speed_mps[j]),
            float(self.size[k, 0]), float(self.size[k, 1]), self._ego_path(ts, present.ids[j], j, present),
            float(acceleration[j]),
        )  # fmt: skip
        return Scene(ego, self.desired_speed_mps, others, actuator=self.actuator)

    def _system(self, k: int, time_s: float) -> WarningSystem:
        """Vehicle k's warning system (a fresh profile when first seen); a new episode every ``personalize_every_s``."""
        system = self.systems.get(k)
        if system is None:
            system = self.systems[k] = WarningSystem(self.cosim.warning_config)
            self.episode_start_s[k] = time_s
        elif time_s - self.episode_start_s[k] >= self.cosim.personalize_every_s - 1e-9:
            system.end_episode()  # the profile takes in the estimates so far: α̂ for the next episode
            system.reset_episode()
            self.episode_start_s[k] = time_s
        return system

    def _warn(self, ts: ModuleType, present: _Present, time_s: float) -> None:
        """Step every present equipped vehicle's warning system; a rising heard warning ends its distraction."""
        started = time.perf_counter()
        for j in np.flatnonzero(self.is_equipped[present.index]).tolist():
            k = int(present.index[j])
            applied = present.acceleration_mps2[j]
            scene = self._scene(ts, j, present)
            step = self._system(k, time_s).step(scene, time_s, None if math.isnan(applied) else float(applied))
            self._respond(k, step, time_s)
            self._record(ts, present, j, scene, step, time_s)
            self.planned += 1
        self.planner_s += time.perf_counter() - started

    def _respond(self, k: int, step: WarningStep, time_s: float) -> None:
        """Count each system's warning onsets and scene conflicts; the heard system's onset ends a distraction."""
        warned = np.array([bool(getattr(step, f"{name}_warning")) for name in SYSTEMS])
        rising = warned & ~self.warned[k]
        self.warned[k] = warned
        for name, rose in zip(SYSTEMS, rising.tolist(), strict=True):
            self.counts[f"{name}_warnings"][k] += int(rose)
        close = step.ttc_s < TTC_CONFLICT_S
        if close and not self.scene_close[k]:
            self._onsets("scene_conflict", time_s, np.array([k]))
        self.scene_close[k] = close
        if self.cosim.system == "none" or not rising[SYSTEMS.index(self.cosim.system)]:
            return
        now = time_s + 1e-9
        end_s = time_s + self.cosim.distraction.warning_reaction_time_s
        shorten = (self.starts[k] <= now) & (now < self.ends[k]) & (self.ends[k] > end_s)
        self.ends[k, shorten] = end_s
        self.by_warning[k, shorten] = True

    def _record(
        self, ts: ModuleType, present: _Present, j: int, scene: Scene, step: WarningStep, time_s: float
    ) -> None:
        """One row of ``warnings.csv`` (the awareness as SUMO's device reports it)."""
        k = int(present.index[j])
        applied = present.acceleration_mps2[j]
        self.rows.append(
            (
                round(time_s, 6), self.names[k], round(float(present.speed_mps[j]), 6),
                "" if math.isnan(applied) else round(float(applied), 6), len(scene.others), int(self.low[k]),
                float(ts.vehicle.getParameter(self.names[k], AWARENESS_KEY)), round(step.ttc_s, 6),
                step.personalized_signal, step.baseline_signal, step.personalized_risk_factor, step.risk_factor_est,
                int(step.personalized_warning), int(step.baseline_warning), int(step.ttc_warning),
            )
        )  # fmt: skip

    def finish(self, directory: Path) -> dict[str, Any]:
        """Write ``warnings.csv`` and ``distraction.csv`` into ``directory``; the summary's ``cosim`` block."""
        rows = (dict(zip(WARNING_COLUMNS, row, strict=True)) for row in self.rows)
        write_csv(directory / "warnings.csv", WARNING_COLUMNS, rows)
        self._count_ssm(directory / "ssm.xml")
        onsets = sorted(self.onsets, key=lambda row: (row["time_s"], row["vehicle"], row["kind"]))
        write_csv(directory / "onsets.csv", ONSET_COLUMNS, onsets)
        episodes = self._episodes()
        write_csv(directory / "distraction.csv", DISTRACTION_COLUMNS, episodes)
        collisions = _collisions(directory / "collisions.xml")
        counts = _counts(self, episodes, collisions)
        cost = {
            "planner_wall_s": round(self.planner_s, 3),
            "planned_steps": self.planned,
            "ms_per_planned_step": round(1000.0 * self.planner_s / self.planned, 3) if self.planned else None,
        }
        return {
            "fingerprint": self.cosim.fingerprint(self.config),
            "cosim": {
                "config": self.cosim.to_dict(),
                "equipped_vehicles": [self.names[k] for k in self.equipped],
                "counts": counts,
                "cost": cost,
            },
        }

    def _count_ssm(self, path: Path) -> None:
        """Count SUMO's SSM conflicts: TTC < 1.5 s, DRAC > 3.4 m/s², PET < 1.5 s (``ssm.ssm_conflicts``)."""
        if not path.is_file():
            return
        for ego, events in ssm_conflicts(read_ssm(path)).items():
            for event in events:
                self._onsets(f"ssm_{event.measure.lower()}_conflict", event.time_s, np.array([self.number[ego]]))

    def _episodes(self) -> list[dict[str, Any]]:
        """Every distraction episode its driver had in the network (one drawn before it entered included).

        ``start_s`` is the drawn start or the entry, ``end_s`` the end (a warning's, the drawn one, or the exit).
        """
        rows, dt = [], self.config.step_s
        for k, slot in zip(*np.nonzero(np.isfinite(self.starts)), strict=True):
            start, end = float(self.starts[k, slot]), float(self.ends[k, slot])
            if math.isnan(self.first_s[k]):
                continue  # the vehicle never drove
            first_step_s = max(math.ceil((start - 1e-9) / dt) * dt, float(self.first_s[k]))
            if first_step_s > self.last_s[k] + 1e-9 or first_step_s + 1e-9 >= end:
                continue  # no SUMO step of it while the vehicle drove
            rows.append(
                {
                    "vehicle": self.names[k], "equipped": int(self.is_equipped[k]),
                    "start_s": round(max(start, float(self.first_s[k])), 6),
                    "planned_end_s": round(float(self.planned_ends[k, slot]), 6),
                    "end_s": round(min(end, float(self.last_s[k]) + dt), 6),
                    "ended_by_warning": int(self.by_warning[k, slot]),
                }
            )  # fmt: skip
        return sorted(rows, key=lambda r: (r["start_s"], r["vehicle"]))


def _collisions(path: Path) -> list[tuple[str, str]]:
    """(collider, victim) of every collision in SUMO's ``collisions.xml`` (none if it is missing)."""
    if not path.is_file():
        return []
    root = ElementTree.parse(path).getroot()
    return [(c.get("collider", ""), c.get("victim", "")) for c in root.iter("collision")]


def _counts(hook: CosimHook, episodes: list[dict[str, Any]], collisions: list[tuple[str, str]]) -> dict[str, Any]:
    """The run's events, over all vehicles and over the equipped ones, and per 100 vehicle-km."""
    equipped = hook.is_equipped
    names = {hook.names[k] for k in hook.equipped}
    out: dict[str, Any] = {}
    for group, mask in (("all", np.ones(equipped.size, dtype=bool)), ("equipped", equipped)):
        km = float(hook.odometer_m[mask].sum()) / 1000.0
        events = {name: int(values[mask].sum()) for name, values in hook.counts.items()}
        if group == "all":
            events = {k: v for k, v in events.items() if k in _OF_ALL}
            events["collisions"] = len(collisions)
        else:
            events["collisions"] = sum(1 for pair in collisions if names & set(pair))
        chosen = [e for e in episodes if group == "all" or e["equipped"]]
        events["distractions"] = len(chosen)
        events["distracted_s"] = round(sum(e["end_s"] - e["start_s"] for e in chosen), 3)
        events["distractions_ended_by_warning"] = sum(e["ended_by_warning"] for e in chosen)
        per_100 = {
            f"{k}_per_100km": round(100.0 * v / km, 4) if km > 0 else None for k, v in events.items() if k in _RATED
        }
        out[group] = {"vehicle_km": round(km, 4), **events, **per_100}
    return out


_OF_ALL = ("hard_brakes", "leader_conflicts", *(f"ssm_{m}_conflicts" for m in SSM_MEASURES))
"""The counts of every vehicle (the others need the warning systems: the equipped vehicles' only)."""
_RATED = (*_OF_ALL, "scene_conflicts", "collisions")
"""The counts also given per 100 vehicle-km."""


def cosimulate(
    config: SumoConfig | Mapping[str, Any],
    out: str | os.PathLike[str],
    system: str = "personalized",
    equipped: int = DEFAULT_EQUIPPED,
    distraction: DistractionConfig | Mapping[str, Any] | None = None,
    **options: Any,
) -> SumoRun:
    """Run ``config`` in SUMO with the warning systems in the loop (see the module docstring) into ``out``.

    Args:
        config: a :class:`~riskwarn_env.sumo.SumoConfig` or a mapping of its keys; ``driverstate`` must be True.
        out: the output directory (as :func:`~riskwarn_env.sumo.simulate`'s); a finished co-simulation of the same
            keys there is returned as it is.
        system: the warning the equipped drivers hear (:data:`SYSTEMS_UNDER_TEST`).
        equipped: how many vehicles carry the warning systems, in [0, ``config.vehicles``].
        distraction: :class:`DistractionConfig` keys (None: its defaults).
        **options: the other :class:`CosimConfig` keys (``estimator``, ``personalize_every_s``, ``scenes``,
            ``warning_config``).

    Raises:
        ConfigError: a bad key (named), an ``out`` holding another run; SumoMissing: no SUMO.
    """
    config = config if isinstance(config, SumoConfig) else SumoConfig.from_dict(config)
    cosim = CosimConfig.from_dict({"system": system, "equipped": equipped, "distraction": distraction, **options})
    hook = CosimHook(config, cosim)
    summary_path = Path(out) / "summary.json"
    if summary_path.is_file():
        try:
            summary = json.loads(summary_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = {}
        if summary.get("fingerprint") == cosim.fingerprint(config):
            return SumoRun(Path(out), config, summary, reused=True)
    return simulate(config, out, hook=hook)
