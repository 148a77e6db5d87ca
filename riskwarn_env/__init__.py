"""riskwarn-env: personalized Risk Maps driver warning as Gymnasium environments.

The risk model and planner live in :mod:`riskwarn_env.risk` (plain NumPy).
"""

from riskwarn_env.validation import ConfigError

__version__ = "0.1.0"

__all__ = ["ConfigError", "__version__"]
