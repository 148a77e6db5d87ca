"""Driver populations from SUMO's car-following models: one vType per vehicle, its parameters drawn per vehicle.

Every parameter of every vType is written explicitly (SUMO's defaults differ between its documentation and
its generated attribute lists for some of them): a :data:`POPULATIONS` entry is either a fixed value or a
``(low, high)`` range drawn uniformly per vehicle from the run's seeded generator. Names are SUMO's vType
attributes; values, ranges and their sources: ``docs/sumo.md``. Overrides (``--param NAME=VALUE`` or
``NAME=LOW:HIGH``) must name a parameter of the model (or a common one) and stay inside :data:`LIMITS`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from riskwarn_env.validation import ConfigError, check_range

__all__ = [
    "CAUTION_PARAMETERS",
    "COMMON",
    "DRIVERSTATE",
    "DRIVERSTATE_MODELS",
    "LIMITS",
    "MODELS",
    "POPULATIONS",
    "Driver",
    "draw_population",
    "parse_param",
]

Value = float | tuple[float, float]

MODELS = {"krauss": "Krauss", "idm": "IDM", "eidm": "EIDM", "w99": "W99"}
"""The project's model names -> SUMO's ``carFollowModel``."""
COMMON: dict[str, Value] = {
    "accel": (1.5, 3.0),
    "decel": (3.5, 5.5),
    "emergencyDecel": 9.0,
    "tau": (0.8, 2.0),
    "minGap": (1.5, 3.0),
    "length": (4.2, 5.0),
    "width": 1.8,
    "height": 1.5,
    "maxSpeed": 55.56,
    "speedFactor": (0.85, 1.15),
    "speedDev": 0.0,
}
"""Every model's vType attributes (``speedFactor`` drawn here, so ``speedDev`` 0: SUMO draws nothing more).
Written beside them: ``apparentDecel`` = the drawn ``decel`` and ``actionStepLength`` = the step (SUMO's defaults)."""
POPULATIONS: dict[str, dict[str, Value]] = {
    "krauss": {"sigma": (0.0, 0.8)},
    "idm": {"delta": 4.0, "stepping": 0.25},
    "eidm": {
        "delta": 4.0,
        "stepping": 0.25,
        "treaction": (0.3, 1.2),
        "tpreview": 4.0,
        "tPersDrive": 3.0,
        "tPersEstimate": 10.0,
        "ccoolness": 0.99,
        "sigmaleader": (0.0, 0.05),
        "sigmagap": (0.0, 0.2),
        "sigmaerror": (0.0, 0.2),
        "jerkmax": 3.0,
        "epsilonacc": 1.0,
        "taccmax": 1.2,
        "Mflatness": 2.0,
        "Mbegin": 0.7,
        "maxvehpreview": 0.0,
        "vehdynamics": 0.0,
    },
    "w99": {
        "cc1": (0.9, 1.5),
        "cc2": 8.0,
        "cc3": -12.0,
        "cc4": -0.25,
        "cc5": 0.35,
        "cc6": 6.0,
        "cc7": 0.25,
        "cc8": 2.0,
        "cc9": 1.5,
    },
}
"""Each model's own parameters."""
DRIVERSTATE: dict[str, Value] = {
    "initialAwareness": (0.3, 1.0),
    "errorTimeScaleCoefficient": 100.0,
    "errorNoiseIntensityCoefficient": 0.2,
    "speedDifferenceErrorCoefficient": 0.15,
    "headwayErrorCoefficient": 0.75,
    "freeSpeedErrorCoefficient": 0.0,
    "speedDifferenceChangePerceptionThreshold": 0.1,
    "headwayChangePerceptionThreshold": 0.1,
    "minAwareness": 0.1,
}
"""The driver state device's parameters (``device.driverstate.<name>``)."""
DRIVERSTATE_MODELS = ("krauss", "idm")
"""The models SUMO's driver state device acts on (of :data:`MODELS`): in SUMO 1.28 EIDM's and W99's perception
hooks are commented out (``MSCFModel_EIDM::followSpeed``), so the device has no effect on them."""
NOT_WRITTEN = {"w99": ("tau", "accel")}
"""Common attributes a model replaces by its own: W99 sets ``tau`` := ``cc1`` and ``accel`` := ``cc8``."""
CAUTION_PARAMETERS = {
    "krauss": ("tau", "decel", "sigma"),
    "idm": ("tau", "decel", "accel"),
    "eidm": ("tau", "decel", "treaction", "sigmagap", "sigmaerror"),
    "w99": ("cc1", "decel"),
}
"""Per model, the parameters a cautious driver would have large (time gaps) or small (errors): the estimator study's."""
LIMITS: dict[str, tuple[float, float]] = {
    "accel": (0.1, 10.0), "decel": (0.5, 15.0), "emergencyDecel": (0.5, 20.0),
    "tau": (0.1, 5.0), "minGap": (0.0, 20.0), "length": (1.0, 30.0), "width": (0.5, 4.0), "height": (0.5, 5.0),
    "maxSpeed": (1.0, 80.0), "speedFactor": (0.2, 3.0), "speedDev": (0.0, 1.0),
    "sigma": (0.0, 1.0), "delta": (1.0, 10.0), "stepping": (0.01, 1.0),
    "treaction": (0.0, 3.0), "tpreview": (0.0, 10.0), "tPersDrive": (0.1, 30.0), "tPersEstimate": (0.1, 60.0),
    "ccoolness": (0.0, 1.0), "sigmaleader": (0.0, 1.0), "sigmagap": (0.0, 1.0), "sigmaerror": (0.0, 1.0),
    "jerkmax": (0.1, 30.0), "epsilonacc": (0.0, 10.0), "taccmax": (0.0, 10.0), "Mflatness": (0.0, 10.0),
    "Mbegin": (0.0, 5.0), "maxvehpreview": (0.0, 10.0), "vehdynamics": (0.0, 1.0),
    "cc1": (0.1, 5.0), "cc2": (0.0, 50.0), "cc3": (-50.0, 0.0), "cc4": (-5.0, 0.0), "cc5": (0.0, 5.0),
    "cc6": (0.0, 50.0), "cc7": (0.0, 5.0), "cc8": (0.0, 10.0), "cc9": (0.0, 10.0),
    "initialAwareness": (0.1, 1.0), "errorTimeScaleCoefficient": (0.1, 1000.0),
    "errorNoiseIntensityCoefficient": (0.0, 5.0), "speedDifferenceErrorCoefficient": (0.0, 5.0),
    "headwayErrorCoefficient": (0.0, 5.0), "freeSpeedErrorCoefficient": (0.0, 5.0),
    "speedDifferenceChangePerceptionThreshold": (0.0, 5.0), "headwayChangePerceptionThreshold": (0.0, 5.0),
    "minAwareness": (0.01, 1.0),
}  # fmt: skip
"""The allowed values of every parameter (inclusive): overrides outside them are refused."""
_INTEGRAL = ("maxvehpreview", "vehdynamics")


def parse_param(text: str) -> tuple[str, Value]:
    """``NAME=VALUE`` or ``NAME=LOW:HIGH`` (the CLI's ``--param``) as ``(name, value)``; bounds checked later."""
    name, sep, value = str(text).partition("=")
    try:
        if not sep or not name:
            raise ValueError
        parts = [float(v) for v in value.split(":")]
        if len(parts) not in (1, 2):
            raise ValueError
    except ValueError:
        raise ConfigError(f"--param {text!r} must be NAME=VALUE or NAME=LOW:HIGH (numbers)") from None
    return name.strip(), parts[0] if len(parts) == 1 else (parts[0], parts[1])


def _check_value(name: str, value: Any) -> Value:
    lo, hi = LIMITS[name]
    if name in _INTEGRAL:
        if isinstance(value, (list, tuple)) or not float(check_range(name, value, lo, hi)).is_integer():
            raise ConfigError(f"{name}={value!r} must be one whole number in [{lo:g}, {hi:g}] (SUMO reads an integer)")
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ConfigError(f"{name}={list(value)!r} must be a number or a [low, high] range")
        low, high = (check_range(name, v, lo, hi) for v in value)
        if low > high:
            raise ConfigError(f"{name}=[{low}, {high}]: low must be <= high")
        return (low, high)
    return check_range(name, value, lo, hi)


def parameters(model: str, driverstate: bool, overrides: Mapping[str, Any]) -> dict[str, dict[str, Value]]:
    """The population's ``{"vtype": ..., "driverstate": ...}`` values with ``overrides`` applied and checked."""
    common = {k: v for k, v in COMMON.items() if k not in NOT_WRITTEN.get(model, ())}
    table = {"vtype": {**common, **POPULATIONS[model]}, "driverstate": dict(DRIVERSTATE) if driverstate else {}}
    for name, value in overrides.items():
        part = next((key for key, values in table.items() if name in values), None)
        if part is None:
            allowed = sorted(table["vtype"]) + sorted(table["driverstate"])
            where = f"model {model!r}" + (" with the driver state device" if driverstate else "")
            raise ConfigError(f"parameter {name!r} is not one of {where}; allowed: {allowed}")
        table[part][name] = _check_value(name, value)
    _check_decelerations(table["vtype"])
    return table


def _check_decelerations(vtype: Mapping[str, Value]) -> None:
    """A driver's comfortable ``decel`` may not exceed its ``emergencyDecel`` (SUMO warns and may collide)."""
    decel, emergency = vtype["decel"], vtype["emergencyDecel"]
    high = decel[1] if isinstance(decel, tuple) else decel
    low = emergency[0] if isinstance(emergency, tuple) else emergency
    if high > low:
        raise ConfigError(f"decel={decel!r} may exceed emergencyDecel={emergency!r}; decel must be <= emergencyDecel")


@dataclasses.dataclass(frozen=True)
class Driver:
    """One vehicle's drawn vType: its SUMO attributes and driver-state parameters."""

    vtype_id: str
    model: str
    attributes: dict[str, float]
    driverstate: dict[str, float]

    def xml(self) -> str:
        """The ``<vType>`` element (with ``<param>`` children for the driver state device)."""
        attrs = " ".join(f"{k}={quoteattr(_text(k, v))}" for k, v in self.attributes.items())
        head = f'<vType id={quoteattr(self.vtype_id)} vClass="passenger" carFollowModel="{MODELS[self.model]}" {attrs}'
        if not self.driverstate:
            return head + "/>"
        params = "".join(
            f'\n        <param key="device.driverstate.{k}" value="{_text(k, v)}"/>'
            for k, v in self.driverstate.items()
        )
        return head + ">" + '\n        <param key="has.driverstate.device" value="true"/>' + params + "\n    </vType>"

    def row(self) -> dict[str, float | str]:
        """The driver as one flat row (``population.csv``)."""
        return {"vtype": self.vtype_id, "model": self.model, **self.attributes, **self.driverstate}


def _text(name: str, value: float) -> str:
    return str(int(value)) if name in _INTEGRAL else f"{value:.6g}"


def _draw(values: Mapping[str, Value], rng: np.random.Generator, count: int) -> dict[str, np.ndarray]:
    """Per name, ``count`` values: fixed ones repeated, ranges uniform (drawn in a fixed name order)."""
    out = {}
    for name in sorted(values):
        value = values[name]
        out[name] = rng.uniform(value[0], value[1], count) if isinstance(value, tuple) else np.full(count, value)
    return out


def draw_population(
    model: str,
    count: int,
    rng: np.random.Generator,
    *,
    driverstate: bool = False,
    overrides: Mapping[str, Any] = {},
    action_step_s: float = 0.1,
) -> list[Driver]:
    """``count`` drivers of ``model`` (one of :data:`MODELS`), their parameters drawn from ``rng``.

    ``action_step_s`` is every driver's ``actionStepLength`` (decide every step: SUMO's default, and the only
    setting under which the 1.28 driver state device's reaction-time update is sound).
    """
    if model not in MODELS:
        raise ConfigError(f"model={model!r} is not allowed; choose one of {list(MODELS)}")
    if driverstate and model not in DRIVERSTATE_MODELS:
        raise ConfigError(
            f"driverstate: SUMO's driver state device acts on the models {list(DRIVERSTATE_MODELS)}, not {model!r}"
        )
    table = parameters(model, driverstate, overrides)
    vtype, state = _draw(table["vtype"], rng, count), _draw(table["driverstate"], rng, count)
    return [
        Driver(
            f"driver{k}",
            model,
            {
                **{name: float(vtype[name][k]) for name in table["vtype"]},
                "apparentDecel": float(vtype["decel"][k]),  # what followers assume: SUMO's default, = decel
                "actionStepLength": action_step_s,
                **({"sigmaStep": action_step_s} if model == "krauss" else {}),  # dawdle every step: SUMO's default
            },
            {name: float(state[name][k]) for name in table["driverstate"]},
        )
        for k in range(count)
    ]


SUMO_DEFAULTS: dict[str, float | str] = {
    "accel": 2.6, "decel": 4.5, "emergencyDecel": 9.0, "tau": 1.0, "minGap": 2.5, "length": 5.0, "width": 1.8,
    "height": 1.5, "maxSpeed": 55.56, "speedFactor": "normc(1, 0.1, 0.2, 2)", "speedDev": 0.1,
    "sigma": 0.5, "delta": 4.0, "stepping": 0.25,
    "treaction": 0.5, "tpreview": 4.0, "tPersDrive": 3.0, "tPersEstimate": 10.0, "ccoolness": 0.99,
    "sigmaleader": 0.02, "sigmagap": 0.1, "sigmaerror": 0.04, "jerkmax": 3.0, "epsilonacc": 1.0, "taccmax": 1.2,
    "Mflatness": 2.0, "Mbegin": 0.7, "maxvehpreview": 0.0, "vehdynamics": 0.0,
    "cc1": 1.3, "cc2": 8.0, "cc3": -12.0, "cc4": -0.25, "cc5": 0.35, "cc6": 6.0, "cc7": 0.25, "cc8": 2.0, "cc9": 1.5,
    "initialAwareness": 1.0, "errorTimeScaleCoefficient": 100.0, "errorNoiseIntensityCoefficient": 0.2,
    "speedDifferenceErrorCoefficient": 0.15, "headwayErrorCoefficient": 0.75, "freeSpeedErrorCoefficient": 0.0,
    "speedDifferenceChangePerceptionThreshold": 0.1, "headwayChangePerceptionThreshold": 0.1, "minAwareness": 0.1,
}  # fmt: skip
"""SUMO 1.28's own defaults for a passenger car (read from its source and confirmed by runs: ``docs/sumo.md``;
EIDM's ``sigmaerror`` is 0.04 in the source and the binary, 0.1 in SUMO's documentation table)."""
SOURCES = {
    "COMMON": "SUMO's vType attributes (sumo.dlr.de/docs/Definition_of_Vehicles,_Vehicle_Types,_and_Routes.html)",
    "krauss": "Krauss (1998); SUMO's default model, `sigma` its dawdling (MSCFModel_Krauss::dawdle2)",
    "idm": "Treiber, Hennecke & Helbing (2000); SUMO's MSCFModel_IDM",
    "eidm": "Salles, Kaufmann & Reuss (2020), the Extended IDM; SUMO's MSCFModel_EIDM",
    "w99": "Wiedemann 99 as in PTV Vissim; SUMO's MSCFModel_W99",
    "driverstate": "SUMO's driver state device (MSDriverState: OU perception errors; sumo.dlr.de/docs/Driver_State)",
}
"""Where each table of :func:`population_markdown` comes from."""


def _cell(value: Value) -> str:
    return f"U({value[0]:g}, {value[1]:g})" if isinstance(value, tuple) else f"{value:g}"


def _default(key: str) -> str:
    value = SUMO_DEFAULTS[key]
    return value if isinstance(value, str) else f"{value:g}"


def population_markdown() -> str:
    """The populations as Markdown tables (``docs/sumo.md`` holds exactly this; a test checks it)."""
    parts = []
    tables = {"COMMON": COMMON, **POPULATIONS, "driverstate": DRIVERSTATE}
    for name, table in tables.items():
        title = {"COMMON": "every model", "driverstate": "`--driverstate` (`device.driverstate.<name>`)"}.get(
            name, f"`{name}` (carFollowModel `{MODELS.get(name, '')}`)"
        )
        rows = "\n".join(
            f"| `{key}` | {_cell(value)} | {_default(key)} | [{LIMITS[key][0]:g}, {LIMITS[key][1]:g}] |"
            for key, value in table.items()
        )
        head = "| parameter | drawn per driver | SUMO's default | allowed |\n|---|---|---|---|"
        parts.append(f"**{title}** — {SOURCES[name]}\n\n{head}\n{rows}\n")
    return "\n".join(parts)
