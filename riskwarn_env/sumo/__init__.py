"""Drivers and traffic nobody here wrote: Eclipse SUMO scenarios, driver populations and runs (the ``sumo`` extra).

- :class:`SumoConfig`, :func:`simulate`: build a scenario's network and routes from code, draw one vType per
  vehicle from a SUMO car-following model's population, run SUMO in this process (libsumo) with its scripted
  events, and write ``fcd.xml`` (read by :func:`riskwarn_env.recordings.load_recording`), ``ssm.xml`` and a
  ``summary.json``.
- :func:`cosimulate` (:class:`CosimConfig`, :class:`DistractionConfig`, :class:`CosimHook`): the warning systems
  in the loop of a SUMO run; a warning ends a distracted driver's distraction through the driver state device.
- :data:`SCENARIOS`, :data:`MODELS`: what can be run.

Importing this package needs no SUMO; running does (:class:`SumoMissing` says which extra to install).
Design, parameters and their sources: ``docs/sumo.md``.
"""

import importlib

from riskwarn_env.sumo.config import SumoConfig
from riskwarn_env.sumo.installation import SumoMissing
from riskwarn_env.sumo.population import MODELS, draw_population
from riskwarn_env.sumo.scenarios import SCENARIOS
from riskwarn_env.sumo.simulation import SumoRun, simulate

__all__ = [
    "MODELS",
    "SCENARIOS",
    "CosimConfig",
    "CosimHook",
    "DistractionConfig",
    "SumoConfig",
    "SumoMissing",
    "SumoRun",
    "cosimulate",
    "draw_population",
    "simulate",
]

_COSIM = ("CosimConfig", "CosimHook", "DistractionConfig", "cosimulate")


def __getattr__(name: str) -> object:
    """The co-simulation's names, imported on first access.

    It runs the warning systems, whose imports ``riskwarn --help`` and the SSM reader need not pay.
    """
    if name in _COSIM:
        return getattr(importlib.import_module("riskwarn_env.sumo.cosim"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
