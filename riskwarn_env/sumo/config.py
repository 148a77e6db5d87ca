"""The configuration of one SUMO run (``riskwarn sumo``): scenario, drivers, length, seed, devices."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from typing import Any

from riskwarn_env.sumo.population import DRIVERSTATE_MODELS, MODELS, parameters
from riskwarn_env.sumo.scenarios import SCENARIOS
from riskwarn_env.validation import Config, ConfigError, check_bool, check_choice, check_int, check_range

__all__ = ["SumoConfig"]


@dataclasses.dataclass(frozen=True)
class SumoConfig(Config):
    """One SUMO run: which scenario, which drivers, how long, which seed (``docs/sumo.md``).

    Args:
        scenario: one of ``following``, ``crossing``, ``all-way-stop``, ``stop-and-go``.
        model: the car-following model of every driver: ``krauss``, ``idm``, ``eidm``, ``w99``.
        vehicles: how many vehicles the run inserts, in [2, 5000].
        seconds: simulated time [s], in [1, 86400].
        seed: SUMO's ``--seed`` and the seed of the project's draws (drivers, departures, events).
        step_s: SUMO's step length [s], in [0.01, 1]; the FCD has one frame per step.
        params: overrides of the population, SUMO parameter name -> a value or a ``[low, high]`` range.
        driverstate: give every driver SUMO's driver state device (Krauss and IDM only).
        ssm: record SUMO's SSM device (TTC, DRAC, PET) for every vehicle.
    """

    scenario: str = "following"
    model: str = "eidm"
    vehicles: int = 40
    seconds: float = 300.0
    seed: int = 0
    step_s: float = 0.1
    params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    driverstate: bool = False
    ssm: bool = True

    def __post_init__(self) -> None:
        """Validate every key; :class:`ConfigError` names the first bad one and the allowed values."""
        set_ = object.__setattr__
        check_choice("scenario", self.scenario, tuple(SCENARIOS))
        check_choice("model", self.model, tuple(MODELS))
        set_(self, "vehicles", check_int("vehicles", self.vehicles, 2, 5000))
        set_(self, "seconds", check_range("seconds", self.seconds, 1.0, 86400.0))
        set_(self, "seed", check_int("seed", self.seed, 0, 2**31 - 1))
        set_(self, "step_s", check_range("step_s", self.step_s, 0.01, 1.0))
        self._check_clock()
        set_(self, "driverstate", check_bool("driverstate", self.driverstate))
        set_(self, "ssm", check_bool("ssm", self.ssm))
        if self.driverstate and self.model not in DRIVERSTATE_MODELS:
            raise ConfigError(
                f"driverstate=True: SUMO's driver state device acts on the models {list(DRIVERSTATE_MODELS)}, "
                f"not model={self.model!r}"
            )
        if not isinstance(self.params, Mapping):
            raise ConfigError(f"params={self.params!r} must be a mapping of SUMO parameter -> value or [low, high]")
        table = parameters(self.model, self.driverstate, self.params)  # checks names and ranges
        checked = {name: next(part[name] for part in table.values() if name in part) for name in self.params}
        set_(self, "params", {k: list(v) if isinstance(v, tuple) else v for k, v in sorted(checked.items())})

    def _check_clock(self) -> None:
        """SUMO counts whole milliseconds: the step must be a number of them, and the run a number of steps (≥ 2)."""
        step_ms, steps = self.step_s * 1000.0, self.seconds / self.step_s
        if abs(step_ms - round(step_ms)) > 1e-6:
            raise ConfigError(f"step_s={self.step_s!r} must be a whole number of milliseconds (SUMO's clock)")
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 2:
            raise ConfigError(
                f"seconds={self.seconds!r} must be a whole number (at least 2) of steps of step_s={self.step_s!r}"
            )

    @property
    def fingerprint(self) -> str:
        """A hash of every key: the same config and SUMO version make the same run."""
        text = json.dumps(self.to_dict(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
