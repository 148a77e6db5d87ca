"""Validated configuration of the riskwarn environments and their seeded scenario families.

Plain Python; no Gymnasium. ``gym.make(id, config={...})`` and ``reset(options={"config": {...}})``
accept a plain dict of these keys (a partial update); unknown keys and bad values raise
:class:`~riskwarn_env.validation.ConfigError` naming them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from riskwarn_env.validation import Config, ConfigError, check_bool, check_int, check_range, check_ranges

__all__ = [
    "ENV_CONFIG_CLASSES",
    "PAPER_ENV_IDS",
    "CalmFollowingConfig",
    "CalmIntersectionConfig",
    "EnvConfig",
    "FollowingConfig",
    "IntersectionConfig",
    "ScenarioParameter",
]


INT_RANGES = {
    "simulation_frequency_hz": (1, 200),
    "policy_frequency_hz": (1, 100),
    "observed_vehicles": (1, 50),
    "screen_width_px": (1, 4096),
    "screen_height_px": (1, 4096),
}
"""Allowed values of the integer keys (inclusive)."""
FLOAT_RANGES = {
    "duration_s": (0.0, 600.0, True),
    "progress_weight": (0.0, 1000.0, False),
    "collision_penalty": (0.0, 1000.0, False),
    "comfort_weight": (0.0, 1000.0, False),
    "arrival_weight": (0.0, 1000.0, False),
    "speeding_weight": (0.0, 1000.0, False),
    "scaling_px_per_m": (0.0, 100.0, True),
}
"""Allowed values of the real keys: (low, high, low excluded)."""


@dataclasses.dataclass(frozen=True)
class ScenarioParameter:
    """One seeded scenario parameter: drawn uniformly from ``default_range`` unless configured or pinned."""

    default_range: tuple[float, float]
    limits: tuple[float, float]
    """Hard limits for any configured range or pinned value."""
    doc: str


@dataclasses.dataclass(frozen=True, eq=False)
class EnvConfig(Config):
    """Keys shared by every riskwarn environment (see each env's subclass for its scenario parameters).

    Each subclass is the one table entry of its env id: ``ENV_ID``, ``ENTRY_POINT`` (registered by
    :mod:`riskwarn_env.registration`), ``FAMILY`` (its name in tables), ``SCENARIO_PARAMETERS`` and
    ``MEDIUM_RISK_RANGES`` (the evaluation's warning-phase ranges).
    """

    ENV_ID: ClassVar[str] = ""
    ENTRY_POINT: ClassVar[str] = ""
    FAMILY: ClassVar[str] = ""
    SCENARIO_PARAMETERS: ClassVar[dict[str, ScenarioParameter]] = {}
    MEDIUM_RISK_RANGES: ClassVar[dict[str, tuple[float, float]]] = {}
    MERGED_KEYS: ClassVar[tuple[str, ...]] = ("scenario_ranges",)

    simulation_frequency_hz: int = 20
    """Simulation frames per second; an integer multiple of ``policy_frequency_hz``."""
    policy_frequency_hz: int = 10
    """Actions (env steps) per second."""
    duration_s: float = 15.0
    """Episode length before truncation [s]."""
    acceleration_range_mps2: tuple[float, float] = (-6.0, 3.0)
    """The ego accelerations [m/s²] that the actions −1 and +1 apply; the default covers the planner's fan."""
    observed_vehicles: int = 3
    """Other vehicles in the observation (nearest first; absent ones are zero rows)."""
    progress_weight: float = 1.0
    """Reward per step for driving at the desired speed along the route (scaled by the distance made)."""
    collision_penalty: float = 10.0
    """Reward −collision_penalty on the step the ego crashes."""
    comfort_weight: float = 0.05
    """Reward −comfort_weight·(a / 3 m/s²)² per step."""
    arrival_weight: float = 1.0
    """Reward +arrival_weight × (fraction of the duration left) on reaching the goal."""
    speeding_weight: float = 0.0
    """Reward −speeding_weight per metre made beyond the desired speed's (scaled as the progress); ``-v1``: 2."""
    scenario_ranges: Mapping[str, tuple[float, float]] = dataclasses.field(default_factory=dict)
    """Ranges of the scenario parameters drawn at reset, as a partial update of the env's defaults."""
    screen_width_px: int = 800
    screen_height_px: int = 200
    scaling_px_per_m: float = 5.5
    centering_position: tuple[float, float] = (0.3, 0.5)
    """Ego position on screen, as fractions of the width and height."""
    show_trajectories: bool = False
    real_time_rendering: bool = False

    def __post_init__(self) -> None:
        """Validate every key; raise :class:`ConfigError` naming the first bad one."""
        set_ = object.__setattr__
        for key, (lo, hi) in INT_RANGES.items():
            set_(self, key, check_int(key, getattr(self, key), lo, hi))
        if self.simulation_frequency_hz % self.policy_frequency_hz:
            raise ConfigError(
                f"simulation_frequency_hz={self.simulation_frequency_hz} must be an integer multiple of "
                f"policy_frequency_hz={self.policy_frequency_hz}"
            )
        check_ranges(self, FLOAT_RANGES)
        set_(
            self,
            "acceleration_range_mps2",
            self._pair("acceleration_range_mps2", self.acceleration_range_mps2, (-20.0, 20.0)),
        )
        lo, hi = self.acceleration_range_mps2
        if not lo < 0.0 < hi:
            raise ConfigError(f"acceleration_range_mps2={[lo, hi]} must contain 0 strictly inside")
        set_(self, "centering_position", self._pair("centering_position", self.centering_position, (0.0, 1.0)))
        for key in ("show_trajectories", "real_time_rendering"):
            set_(self, key, check_bool(key, getattr(self, key)))
        set_(self, "scenario_ranges", self._scenario_ranges(self.scenario_ranges))

    @staticmethod
    def _pair(key: str, value: Any, limits: tuple[float, float]) -> tuple[float, float]:
        try:
            lo, hi = value
        except (TypeError, ValueError):
            raise ConfigError(f"{key}={value!r} must be a pair [low, high]") from None
        lo = check_range(f"{key}[0]", lo, *limits)
        hi = check_range(f"{key}[1]", hi, *limits)
        if lo > hi:
            raise ConfigError(f"{key}={[lo, hi]} has low > high")
        return lo, hi

    def _scenario_ranges(self, ranges: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
        params = self.SCENARIO_PARAMETERS
        if not isinstance(ranges, Mapping):
            raise ConfigError(f"scenario_ranges must be a mapping of parameter -> [low, high], got {ranges!r}")
        unknown = sorted(set(ranges) - set(params))
        if unknown:
            raise ConfigError(f"unknown scenario parameter(s) {unknown}; valid: {sorted(params)}")
        out = {}
        for name, p in params.items():
            out[name] = self._pair(f"scenario_ranges.{name}", ranges.get(name, p.default_range), p.limits)
        return out

    def draw_scenario(self, rng: np.random.Generator, pinned: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Draw every scenario parameter in a fixed order, then apply the ``pinned`` values.

        All parameters are always drawn, so pinning one does not change the others of the same seed.
        """
        params = self.SCENARIO_PARAMETERS
        pinned = dict(pinned or {})
        unknown = sorted(set(pinned) - set(params))
        if unknown:
            raise ConfigError(f"unknown scenario parameter(s) {unknown}; valid: {sorted(params)}")
        drawn = {name: float(rng.uniform(*self.scenario_ranges[name])) for name in params}
        for name, value in pinned.items():
            drawn[name] = check_range(f"scenario.{name}", value, *params[name].limits)
        return drawn


@dataclasses.dataclass(frozen=True, eq=False)
class FollowingConfig(EnvConfig):
    """Config of ``riskwarn/Following-v0``: ego behind a lead car that brakes for a cutting-in motorcycle."""

    ENV_ID: ClassVar[str] = "riskwarn/Following-v0"
    ENTRY_POINT: ClassVar[str] = "riskwarn_env.envs.following:FollowingEnv"
    FAMILY: ClassVar[str] = "following"
    MEDIUM_RISK_RANGES: ClassVar[dict[str, tuple[float, float]]] = {
        "lead_deceleration_mps2": (1.0, 3.0),
        "lead_undershoot_mps": (0.0, 2.0),
        "motorcycle_speed_delta_mps": (1.0, 3.0),
        "time_gap_s": (1.0, 2.0),
    }
    """Milder lead braking and longer gaps: the evaluation's warning phase [choice]."""

    SCENARIO_PARAMETERS: ClassVar[dict[str, ScenarioParameter]] = {
        "ego_speed_mps": ScenarioParameter((12.0, 18.0), (2.0, 35.0), "initial ego speed = its desired speed [m/s]"),
        "lead_speed_delta_mps": ScenarioParameter((-1.0, 1.0), (-10.0, 10.0), "lead speed − ego speed [m/s]"),
        "time_gap_s": ScenarioParameter((0.8, 1.3), (0.3, 6.0), "initial ego–lead bumper gap / ego speed [s]"),
        "motorcycle_speed_delta_mps": ScenarioParameter(
            (4.0, 7.0), (0.0, 15.0), "lead speed − motorcycle speed (the motorcycle is slower) [m/s]"
        ),
        "cutin_time_s": ScenarioParameter((0.5, 2.0), (0.0, 10.0), "time the motorcycle starts its lane change [s]"),
        "cutin_gap_m": ScenarioParameter(
            (3.0, 10.0), (0.5, 40.0), "lead–motorcycle bumper gap at the cut-in, beyond the lead's stopping need [m]"
        ),
        "lead_reaction_s": ScenarioParameter((0.3, 1.0), (0.0, 3.0), "lead's delay from cut-in start to braking [s]"),
        "lead_deceleration_mps2": ScenarioParameter((3.0, 5.0), (0.5, 9.0), "lead's braking deceleration [m/s²]"),
        "lead_undershoot_mps": ScenarioParameter(
            (3.0, 6.0), (0.0, 15.0), "how far below the motorcycle's speed the lead brakes [m/s]"
        ),
    }

    duration_s: float = 15.0


@dataclasses.dataclass(frozen=True, eq=False)
class IntersectionConfig(EnvConfig):
    """Config of ``riskwarn/Intersection-v0``: ego crossing while two cars approach on the crossing road."""

    ENV_ID: ClassVar[str] = "riskwarn/Intersection-v0"
    ENTRY_POINT: ClassVar[str] = "riskwarn_env.envs.intersection:IntersectionCrossingEnv"
    FAMILY: ClassVar[str] = "intersection"
    MEDIUM_RISK_RANGES: ClassVar[dict[str, tuple[float, float]]] = {
        "first_offset_s": (1.0, 2.5),
        "second_gap_s": (1.0, 2.0),
    }
    """Later crossing cars: the evaluation's warning phase [choice]."""

    SCENARIO_PARAMETERS: ClassVar[dict[str, ScenarioParameter]] = {
        "ego_speed_mps": ScenarioParameter((8.0, 11.0), (2.0, 20.0), "initial ego speed [m/s]"),
        "ego_speed_headroom_mps": ScenarioParameter(
            (2.5, 3.5), (0.0, 15.0), "ego's desired speed − its initial speed [m/s]"
        ),
        "ego_time_to_conflict_s": ScenarioParameter(
            (3.5, 5.0), (1.0, 20.0), "ego's time to the first conflict point at constant speed [s]"
        ),
        "first_speed_mps": ScenarioParameter((8.0, 11.0), (2.0, 20.0), "speed of the first crossing car [m/s]"),
        "first_offset_s": ScenarioParameter(
            (0.4, 0.65), (-3.0, 5.0), "first car's arrival at its conflict point − the ego's (constant speed) [s]"
        ),
        "second_speed_mps": ScenarioParameter((8.0, 11.0), (2.0, 20.0), "speed of the second crossing car [m/s]"),
        "second_gap_s": ScenarioParameter(
            (0.6, 1.6), (0.0, 6.0), "second car's arrival at its conflict point − the first car's [s]"
        ),
        "first_from_west": ScenarioParameter(
            (0.0, 1.0), (0.0, 1.0), "≥ 0.5: the first car comes from the west (left), else from the east"
        ),
    }

    duration_s: float = 13.0
    screen_width_px: int = 600
    screen_height_px: int = 600
    centering_position: tuple[float, float] = (0.5, 0.6)
    scaling_px_per_m: float = 7.0


def _with_ranges(
    params: dict[str, ScenarioParameter], ranges: dict[str, tuple[float, float]]
) -> dict[str, ScenarioParameter]:
    """``params`` with new default ranges (limits and docs kept)."""
    return {k: dataclasses.replace(p, default_range=ranges[k]) if k in ranges else p for k, p in params.items()}


@dataclasses.dataclass(frozen=True, eq=False)
class CalmFollowingConfig(FollowingConfig):
    """Config of ``riskwarn/Following-v1``: the same scene after a calm drive at a comfortable gap.

    No driver wants a warning at the start: the lead drives at the ego's speed (16–20 m/s) 2.0–2.6 s
    ahead; the motorcycle cuts in at a seeded onset (``cutin_time_s`` 3–7 s) and the lead brakes to
    2.5–4.5 m/s (``lead_final_speed_mps``, replacing ``-v0``'s ``lead_undershoot_mps``). Ranges tuned on
    seeds never reported (``docs/environments.md``).
    """

    ENV_ID: ClassVar[str] = "riskwarn/Following-v1"
    ENTRY_POINT: ClassVar[str] = "riskwarn_env.envs.following:CalmFollowingEnv"
    FAMILY: ClassVar[str] = "following-v1"
    MEDIUM_RISK_RANGES: ClassVar[dict[str, tuple[float, float]]] = {}
    """None: both evaluation phases draw from the same ranges."""

    SCENARIO_PARAMETERS: ClassVar[dict[str, ScenarioParameter]] = {
        **_with_ranges(
            {k: v for k, v in FollowingConfig.SCENARIO_PARAMETERS.items() if k != "lead_undershoot_mps"},
            {
                "ego_speed_mps": (16.0, 20.0),
                "lead_speed_delta_mps": (-0.5, 0.5),
                "time_gap_s": (2.0, 2.6),
                "motorcycle_speed_delta_mps": (3.0, 6.0),
                "cutin_time_s": (3.0, 7.0),
                "cutin_gap_m": (1.0, 4.0),
                "lead_deceleration_mps2": (2.5, 3.5),
            },
        ),
        "lead_final_speed_mps": ScenarioParameter(
            (2.5, 4.5), (0.0, 30.0), "the speed the lead brakes to (at most the motorcycle's) [m/s]"
        ),
    }
    """As ``-v0``, but the lead brakes to a set final speed: the slowdown that separates cautious from
    confident drivers (a lead that stops makes everyone brake hard, a mild one nobody)."""

    duration_s: float = 16.0
    speeding_weight: float = 2.0
    """Progress beyond the desired speed earns nothing net and costs as much again (``docs/environments.md``)."""


@dataclasses.dataclass(frozen=True, eq=False)
class CalmIntersectionConfig(IntersectionConfig):
    """Config of ``riskwarn/Intersection-v1``: the same crossing after a calm approach at the desired speed.

    The ego starts 10–13 s (at constant speed) before the first conflict point, near its desired speed, so
    the crossing cars enter the drivers' horizon at a seeded time; at constant speed the ego would reach
    the first conflict 0.9–1.6 s before the first car: a confident driver keeps going, a cautious one
    yields. Ranges tuned on seeds never reported (``docs/environments.md``).
    """

    ENV_ID: ClassVar[str] = "riskwarn/Intersection-v1"
    ENTRY_POINT: ClassVar[str] = "riskwarn_env.envs.intersection:CalmIntersectionCrossingEnv"
    FAMILY: ClassVar[str] = "intersection-v1"
    MEDIUM_RISK_RANGES: ClassVar[dict[str, tuple[float, float]]] = {}
    """None: both evaluation phases draw from the same ranges."""

    SCENARIO_PARAMETERS: ClassVar[dict[str, ScenarioParameter]] = _with_ranges(
        IntersectionConfig.SCENARIO_PARAMETERS,
        {"ego_time_to_conflict_s": (10.0, 13.0), "ego_speed_headroom_mps": (0.0, 0.5), "first_offset_s": (0.9, 1.6)},
    )

    duration_s: float = 19.0
    speeding_weight: float = 2.0
    """Progress beyond the desired speed earns nothing net and costs as much again (``docs/environments.md``)."""


ENV_CONFIG_CLASSES: dict[str, type[EnvConfig]] = {
    cls.ENV_ID: cls for cls in (FollowingConfig, IntersectionConfig, CalmFollowingConfig, CalmIntersectionConfig)
}
"""Every env id of the package and its config class: the one table the others derive from."""
PAPER_ENV_IDS = (FollowingConfig.ENV_ID, IntersectionConfig.ENV_ID)
"""The paper's scenario families (``-v0``: they start critical), the paper reproduction's default."""
