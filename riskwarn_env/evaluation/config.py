"""Configuration of ``riskwarn evaluate``: the paper's two-phase protocol (Sect. IV). Plain Python."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from riskwarn_env.config_io import load_mapping
from riskwarn_env.drivers.risk_maps import DRIVER_TYPES
from riskwarn_env.envs.config import ENV_CONFIG_CLASSES, PAPER_ENV_IDS, EnvConfig
from riskwarn_env.risk.config import RiskMapsConfig
from riskwarn_env.validation import Config, ConfigError, check_bool, check_choice, check_finite_sequence, check_int
from riskwarn_env.warning.config import ESTIMATORS, WarningConfig, check_driver_risk_factor

__all__ = ["BACKENDS", "PHASES", "EvaluationConfig", "load_paper_config"]

BACKENDS = ("serial", "process", "ray")
PHASES = ("estimation", "continuous", "warning")


INT_RANGES = {
    "seeds": (1, 100_000),
    "continuous_seeds": (1, 100_000),
    "workers": (1, 256),
    "estimation_first_seed": (0, 2**31 - 1),
    "warning_first_seed": (0, 2**31 - 1),
}
"""Allowed values of the integer keys (inclusive)."""


def _names(key: str, values: Any) -> tuple[str, ...]:
    """A non-empty list of distinct names (a string is not a list of its letters)."""
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, (list, tuple)):
        raise ConfigError(f"{key}={values!r} must be a list of names")
    names = tuple(values)
    if not names:
        raise ConfigError(f"{key} must name at least one")
    if len(set(names)) != len(names):
        raise ConfigError(f"{key}={list(names)} names one twice")
    return names


def check_disjoint_seeds(first_a: int, count_a: int, first_b: int, count_b: int) -> None:
    """Raise :class:`ConfigError` if the estimation seeds [a, a + n) and the warning seeds [b, b + m) overlap."""
    if first_a < first_b + count_b and first_b < first_a + count_a:
        raise ConfigError("the estimation and warning seed ranges overlap; the warning phase must use fresh seeds")


def check_shared_keys(config: Any) -> None:
    """Validate and set the keys every evaluation config has.

    The estimators, where episodes run, the figures flag, and the nested warning and planner configs
    (typed once validated).
    """
    set_ = object.__setattr__
    estimators = _names("estimators", config.estimators)
    for e in estimators:
        check_choice("estimators[]", e, ESTIMATORS)
    set_(config, "estimators", estimators)
    check_choice("warning_estimator", config.warning_estimator, estimators)
    check_choice("backend", config.backend, BACKENDS)
    if config.ray_address is not None and not isinstance(config.ray_address, str):
        raise ConfigError(f"ray_address={config.ray_address!r} must be a string")
    set_(config, "figures", check_bool("figures", config.figures))
    for key, cls in (("warning_config", WarningConfig), ("planner_config", RiskMapsConfig)):
        value = getattr(config, key)
        set_(config, key, value if isinstance(value, cls) else cls.from_dict(value))


def _medium_risk_overrides() -> dict[str, dict[str, Any]]:
    """The default warning-phase overrides: each family's ``MEDIUM_RISK_RANGES``."""
    return {
        env_id: {"scenario_ranges": {k: list(v) for k, v in cls.MEDIUM_RISK_RANGES.items()}}
        for env_id, cls in ENV_CONFIG_CLASSES.items()
        if cls.MEDIUM_RISK_RANGES
    }


@dataclasses.dataclass(frozen=True, eq=False)
class EvaluationConfig(Config):
    """Every option of ``riskwarn evaluate`` (each CLI flag has its key here).

    The nested configs are typed once validated: ``warning_config`` a :class:`WarningConfig`,
    ``planner_config`` a :class:`RiskMapsConfig`, and ``env_config`` / ``warning_env_config`` one
    :class:`~riskwarn_env.envs.EnvConfig` per family (the warning phase's already including the estimation
    phase's); given as mappings, they are partial updates of the defaults.
    """

    families: tuple[str, ...] = PAPER_ENV_IDS
    """Env ids of the scenario families (default: the paper's ``-v0`` families)."""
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
    warning_env_config: Mapping[str, Mapping[str, Any]] = dataclasses.field(default_factory=_medium_risk_overrides)
    """Per-family env config overrides applied on top of ``env_config`` in the warning phase. Default
    [choice]: medium-risk variations of the families (the paper's "medium-risk driving situations"):
    milder lead braking and later crossing cars, where the driver types disagree about a warning."""
    warning_config: WarningConfig | Mapping[str, Any] = dataclasses.field(default_factory=WarningConfig)
    """:class:`~riskwarn_env.warning.WarningConfig` overrides (threshold, weights, ...)."""
    planner_config: RiskMapsConfig | Mapping[str, Any] = dataclasses.field(default_factory=RiskMapsConfig)
    """:class:`~riskwarn_env.risk.RiskMapsConfig` overrides, for the drivers and the warnings alike."""

    def __post_init__(self) -> None:
        """Validate every key (nested configs included)."""
        set_ = object.__setattr__
        families = _names("families", self.families)
        for f in families:
            check_choice("families[]", f, ENV_CONFIG_CLASSES)
        set_(self, "families", families)
        if not isinstance(self.driver_types, Mapping) or not self.driver_types:
            raise ConfigError(
                f"driver_types must be a non-empty mapping name -> risk factor, got {self.driver_types!r}"
            )
        for name in self.driver_types:
            if not isinstance(name, str) or not name or "|" in name:
                raise ConfigError(f"driver_types name {name!r} must be a non-empty string without '|'")
        set_(
            self,
            "driver_types",
            {k: check_driver_risk_factor(v, f"driver_types.{k}") for k, v in self.driver_types.items()},
        )
        for key, (lo, hi) in INT_RANGES.items():
            set_(self, key, check_int(key, getattr(self, key), lo, hi))
        check_disjoint_seeds(self.estimation_first_seed, self.seeds, self.warning_first_seed, self.seeds)
        check_shared_keys(self)
        grid = check_finite_sequence(
            "continuous_risk_factors", self.continuous_risk_factors, min_length=0, max_length=100, unique=True
        )
        set_(
            self,
            "continuous_risk_factors",
            tuple(check_driver_risk_factor(x, "continuous_risk_factors[]") for x in grid),
        )
        envs, warning_envs = {}, {}
        for key in ("env_config", "warning_env_config"):
            value = getattr(self, key)
            if not isinstance(value, Mapping):
                raise ConfigError(f"{key} must be a mapping env id -> config, got {value!r}")
            unknown = sorted(set(value) - set(ENV_CONFIG_CLASSES))
            if unknown:
                raise ConfigError(f"{key} keys {unknown} are not env ids; valid: {sorted(ENV_CONFIG_CLASSES)}")
        for env_id in dict.fromkeys([*families, *self.env_config, *self.warning_env_config]):
            base = self.env_config.get(env_id)
            cls = ENV_CONFIG_CLASSES[env_id]
            envs[env_id] = base if isinstance(base, cls) else cls.from_dict(base)
            extra = self.warning_env_config.get(env_id)
            warning_envs[env_id] = extra if isinstance(extra, cls) else envs[env_id].replace(extra)
        set_(self, "env_config", envs)
        set_(self, "warning_env_config", warning_envs)

    def env_config_for(self, family: str, phase: str) -> EnvConfig:
        """The env config of ``family`` in ``phase`` (the warning phase: with ``warning_env_config``)."""
        check_choice("phase", phase, PHASES)
        return (self.warning_env_config if phase == "warning" else self.env_config)[family]

    def fingerprint(self) -> str:
        """A short hash of :meth:`protocol_dict`: every stored row carries the fingerprint of its config."""
        text = json.dumps(self.protocol_dict(), sort_keys=True, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def protocol_dict(self) -> dict[str, Any]:
        """The keys that determine the results (not how they are computed): resuming must match them."""
        d = self.to_dict()
        for key in ("backend", "workers", "ray_address", "figures"):
            d.pop(key)
        return d


def load_paper_config(path: str | Path | None) -> EvaluationConfig:
    """The paper-protocol config in YAML/JSON file ``path`` (None: the defaults, = ``configs/paper.yaml``)."""
    data = load_mapping(path, "--config")
    check_choice("protocol", data.pop("protocol", "paper"), ("paper",))
    return EvaluationConfig.from_dict(data)
