"""The riskwarn Gymnasium environments on highway-env (registered as ``riskwarn/<Name>-v<N>``)."""

from riskwarn_env.envs.base import RiskWarnEnv
from riskwarn_env.envs.config import EnvConfig, FollowingConfig, IntersectionConfig
from riskwarn_env.envs.following import FollowingEnv
from riskwarn_env.envs.intersection import IntersectionCrossingEnv

__all__ = [
    "EnvConfig",
    "FollowingConfig",
    "FollowingEnv",
    "IntersectionConfig",
    "IntersectionCrossingEnv",
    "RiskWarnEnv",
]
