"""Batch evaluation of warning errors: a driver population (the default) and the paper's two-phase protocol.

- :class:`PopulationConfig`, :func:`evaluate_population`: the population evaluation beyond the paper
  (threshold sweeps, adaptive threshold, lead times, closed loop).
- :class:`EvaluationConfig`, :func:`evaluate`: the paper's protocol, its tables and figures.
- :func:`load_evaluation_config`: a config file of either (its ``protocol`` key).
- :func:`record_episode`: one episode with its time series (figures, ``riskwarn rollout``).
"""

from riskwarn_env.evaluation.config import BACKENDS, EvaluationConfig, load_paper_config
from riskwarn_env.evaluation.config_files import PROTOCOLS, load_evaluation_config
from riskwarn_env.evaluation.episodes import Job, record_episode, run_job
from riskwarn_env.evaluation.population import evaluate_population
from riskwarn_env.evaluation.population_config import PopulationConfig
from riskwarn_env.evaluation.protocol import evaluate

__all__ = [
    "BACKENDS",
    "PROTOCOLS",
    "EvaluationConfig",
    "Job",
    "PopulationConfig",
    "evaluate",
    "evaluate_population",
    "load_evaluation_config",
    "load_paper_config",
    "record_episode",
    "run_job",
]
