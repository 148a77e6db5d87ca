"""Reading ``riskwarn evaluate`` config files: their ``protocol`` key picks the evaluation."""

from __future__ import annotations

from pathlib import Path

from riskwarn_env.config_io import load_mapping
from riskwarn_env.evaluation.config import EvaluationConfig
from riskwarn_env.evaluation.population_config import PopulationConfig
from riskwarn_env.validation import check_choice

__all__ = ["PROTOCOLS", "load_evaluation_config"]

PROTOCOLS = ("population", "paper")
"""``population``: the evaluation beyond the paper (:class:`PopulationConfig`, the default); ``paper``: the
paper's two-phase protocol (:class:`EvaluationConfig`)."""


def load_evaluation_config(path: str | Path | None) -> PopulationConfig | EvaluationConfig:
    """The config in YAML/JSON file ``path`` (None: the built-in default, the population evaluation).

    The file's ``protocol`` key picks the evaluation: ``population`` (:class:`PopulationConfig`) or ``paper``
    (:class:`EvaluationConfig`); a file without it is a paper config (as before the population evaluation).
    """
    data = load_mapping(path, "--config")
    protocol = data.pop("protocol", "population" if path is None else "paper")
    check_choice("protocol", protocol, PROTOCOLS)
    if protocol == "population":
        return PopulationConfig.from_dict(data)
    return EvaluationConfig.from_dict(data)
