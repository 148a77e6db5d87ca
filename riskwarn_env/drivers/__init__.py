"""Ego drivers: policies from the planner's :class:`~riskwarn_env.risk.Scene` to an acceleration.

``driver.act(env.unwrapped.scene())`` gives the action of a riskwarn env; ``driver.reset(seed)`` starts
an episode.
"""

from riskwarn_env.drivers.base import Driver
from riskwarn_env.drivers.idm import IDMDriver
from riskwarn_env.drivers.risk_maps import DRIVER_TYPES, RISK_FACTOR_RANGE, RiskMapsDriver, risk_factor_of

__all__ = ["DRIVER_TYPES", "RISK_FACTOR_RANGE", "Driver", "IDMDriver", "RiskMapsDriver", "risk_factor_of"]
