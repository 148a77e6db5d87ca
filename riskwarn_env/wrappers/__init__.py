"""Gymnasium wrappers of the riskwarn environments.

- :class:`RiskWarningObservation`: estimator + personalized, baseline and TTC warnings, FP/FN counters.
"""

from riskwarn_env.wrappers.risk_warning import EPISODE_KEY, STEP_INFO_KEYS, RiskWarningObservation

__all__ = ["EPISODE_KEY", "STEP_INFO_KEYS", "RiskWarningObservation"]
