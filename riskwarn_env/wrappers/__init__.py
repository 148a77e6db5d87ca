"""Gymnasium wrappers of the riskwarn environments.

- :class:`RiskWarningObservation`: estimator + personalized, baseline and TTC warnings, FP/FN counters.
- :class:`WarningPenaltyReward`: the reward minus a penalty per warning (drivers that avoid warnings).
"""

from riskwarn_env.wrappers.risk_warning import EPISODE_KEY, STEP_INFO_KEYS, RiskWarningObservation
from riskwarn_env.wrappers.warning_penalty import PENALIZED_SYSTEMS, WarningPenaltyReward

__all__ = ["EPISODE_KEY", "PENALIZED_SYSTEMS", "STEP_INFO_KEYS", "RiskWarningObservation", "WarningPenaltyReward"]
