"""Configuration of ``riskwarn evaluate``: the paper's two-phase protocol (Sect. IV). Plain Python."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from riskwarn_env.config_io import load_mapping
from riskwarn_env.drivers.risk_maps import DRIVER_TYPES
from riskwarn_env.registration import ENV_IDS
from riskwarn_env.risk.config import RiskMapsConfig
from riskwarn_env.validation import ConfigError, check_choice, config_from_mapping
from riskwarn_env.warning.config import ESTIMATORS, WarningConfig, check_driver_risk_factor

__all__ = ["BACKENDS", "EvaluationConfig", "load_evaluation_config"]

BACKENDS = ("serial", "process", "ray")
MEDIUM_RISK_ENV_CONFIG = {
    "riskwarn/Following-v0": {
        "scenario_ranges": {
            "lead_deceleration_mps2": [1.0, 3.0],
            "lead_undershoot_mps": [0.0, 2.0],
            "motorcycle_speed_delta_mps": [1.0, 3.0],
            "time_gap_s": [1.0, 2.0],
        }
    },
    "riskwarn/Intersection-v0": {"scenario_ranges": {"first_offset_s": [1.0, 2.5], "second_gap_s": [1.0, 2.0]}},
}
"""Default ranges of the warning phase (see :attr:`EvaluationConfig.warning_env_config`)."""
FAMILY_NAMES = {"riskwarn/Following-v0": "following", "riskwarn/Intersection-v0": "intersection"}


def _positive_int(key: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{key}={value!r} must be an integer >= {minimum}")
    return value


@dataclasses.dataclass(frozen=True, eq=False)
class EvaluationConfig:
    """Every option of ``riskwarn evaluate`` (each CLI flag has its key here)."""

    families: tuple[str, ...] = tuple(FAMILY_NAMES)
    """Env ids of the scenario families."""
    driver_types: Mapping[str, float] = dataclasses.field(default_factory=lambda: dict(DRIVER_TYPES))
    """Driver types and their true risk factors [paper: 1.0, 0.5, 0.04]."""
    seeds: int = 50
    """Seeds per family × driver type, in each phase."""
    estimation_first_seed: int = 0
    """Phase 1 uses seeds [estimation_first_seed, + seeds)."""
    warning_first_seed: int = 100_000
    """Phase 2 uses fresh seeds [warning_first_seed, + seeds)."""
    estimators: tuple[str, ...] = ("linear", "posterior")
    """Estimators evaluated side by side on the same phase-1 drives (``sigmoid`` may be added)."""
    warning_estimator: str = "posterior"
    """Whose phase-1 average α̂ fixes each type's profile in phase 2."""
    continuous_risk_factors: tuple[float, ...] = (0.04, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
    """Optional third table: estimation for a grid of continuous α (empty: skip)."""
    continuous_seeds: int = 3
    """Seeds per family × continuous α."""
    backend: str = "process"
    """``serial``, ``process`` (local worker processes) or ``ray``."""
    workers: int = 2
    """Parallel workers of the process and Ray backends."""
    ray_address: str | None = None
    """Ray cluster address (None: start a local Ray instance)."""
    figures: bool = True
    """Write the paper-style figures."""
    env_config: Mapping[str, Mapping[str, Any]] = dataclasses.field(default_factory=dict)
    """Per-family env config overrides for the estimation phase (and the base of the warning phase), by env id."""
    warning_env_config: Mapping[str, Mapping[str, Any]] = dataclasses.field(
        default_factory=lambda: {k: dict(v) for k, v in MEDIUM_RISK_ENV_CONFIG.items()}
    )
    """Per-family env config overrides applied on top of ``env_config`` in the warning phase. Default
    [choice]: medium-risk variations of the families (the paper's "medium-risk driving situations"):
    milder lead braking and later crossing cars, where the driver types disagree about a warning."""
    warning_config: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    """:class:`~riskwarn_env.warning.WarningConfig` overrides (threshold, weights, ...)."""
    planner_config: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    """:class:`~riskwarn_env.risk.RiskMapsConfig` overrides, for the drivers and the warnings alike."""

    def __post_init__(self) -> None:
        """Validate every key (nested configs included)."""
        set_ = object.__setattr__
        families = tuple(self.families)
        if not families:
            raise ConfigError("families must name at least one env id")
        for f in families:
            check_choice("families[]", f, ENV_IDS)
        set_(self, "families", families)
        if not isinstance(self.driver_types, Mapping) or not self.driver_types:
            raise ConfigError(
                f"driver_types must be a non-empty mapping name -> risk factor, got {self.driver_types!r}"
            )
        set_(
            self,
            "driver_types",
            {str(k): check_driver_risk_factor(v, f"driver_types.{k}") for k, v in self.driver_types.items()},
        )
        for key in ("seeds", "continuous_seeds", "workers"):
            set_(self, key, _positive_int(key, getattr(self, key)))
        for key in ("estimation_first_seed", "warning_first_seed"):
            set_(self, key, _positive_int(key, getattr(self, key), minimum=0))
        a, b = self.estimation_first_seed, self.warning_first_seed
        if a < b + self.seeds and b < a + self.seeds:
            raise ConfigError("the estimation and warning seed ranges overlap; the warning phase must use fresh seeds")
        estimators = tuple(self.estimators)
        if not estimators:
            raise ConfigError("estimators must name at least one estimator")
        for e in estimators:
            check_choice("estimators[]", e, ESTIMATORS)
        set_(self, "estimators", estimators)
        check_choice("warning_estimator", self.warning_estimator, estimators)
        set_(
            self,
            "continuous_risk_factors",
            tuple(check_driver_risk_factor(x, "continuous_risk_factors[]") for x in self.continuous_risk_factors),
        )
        check_choice("backend", self.backend, BACKENDS)
        if self.ray_address is not None and not isinstance(self.ray_address, str):
            raise ConfigError(f"ray_address={self.ray_address!r} must be a string")
        if not isinstance(self.figures, bool):
            raise ConfigError(f"figures={self.figures!r} must be a bool")
        for key in ("env_config", "warning_env_config"):
            value = getattr(self, key)
            if not isinstance(value, Mapping):
                raise ConfigError(f"{key} must be a mapping env id -> config, got {value!r}")
            unknown = sorted(set(value) - set(ENV_IDS))
            if unknown:
                raise ConfigError(f"{key} keys {unknown} are not env ids; valid: {sorted(ENV_IDS)}")
        WarningConfig.from_dict(self.warning_config)  # validated here, built again where used
        RiskMapsConfig.from_dict(self.planner_config)
        from riskwarn_env.envs import ENV_CONFIG_CLASSES as classes

        for family in families:
            classes[family].from_dict(self.env_config.get(family)).updated(self.warning_env_config.get(family))

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any] | None = None) -> EvaluationConfig:
        """Build from a mapping; unknown keys raise :class:`ConfigError` listing the valid ones."""
        return config_from_mapping(cls, mapping)

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON/YAML-serialisable dict of every key."""
        d = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    def replace(self, **changes: Any) -> EvaluationConfig:
        """A validated copy with ``changes``."""
        return EvaluationConfig.from_dict({**self.to_dict(), **changes})

    def protocol_dict(self) -> dict[str, Any]:
        """The keys that determine the results (not how they are computed): resuming must match them."""
        d = self.to_dict()
        for key in ("backend", "workers", "ray_address", "figures"):
            d.pop(key)
        return d


def load_evaluation_config(path: str | Path | None) -> EvaluationConfig:
    """The config in YAML/JSON file ``path`` (None: the built-in default)."""
    return EvaluationConfig.from_dict(load_mapping(path, "--config"))
