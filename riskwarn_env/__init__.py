"""riskwarn-env: personalized Risk Maps driver warning as Gymnasium environments.

The risk model and planner live in :mod:`riskwarn_env.risk` (plain NumPy); the environments in
:mod:`riskwarn_env.envs` (registered at import, see :mod:`riskwarn_env.registration`); the ego drivers
in :mod:`riskwarn_env.drivers`; the warning systems in :mod:`riskwarn_env.warning` and
:mod:`riskwarn_env.wrappers`; the one episode loop in :mod:`riskwarn_env.episode`. Design:
``docs/architecture.md``.
"""

from riskwarn_env.registration import ENV_IDS, TASK_IDS, register_envs
from riskwarn_env.validation import ConfigError

__version__ = "0.1.0"

register_envs()

__all__ = ["ENV_IDS", "TASK_IDS", "ConfigError", "__version__", "register_envs"]
