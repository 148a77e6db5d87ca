"""The riskwarn Gymnasium environments on highway-env (registered as ``riskwarn/<Name>-v<N>``)."""

from riskwarn_env.envs.base import RiskWarnEnv
from riskwarn_env.envs.config import EnvConfig, FollowingConfig, IntersectionConfig
from riskwarn_env.envs.following import FollowingEnv
from riskwarn_env.envs.intersection import IntersectionCrossingEnv

ENV_CONFIG_CLASSES = {"riskwarn/Following-v0": FollowingConfig, "riskwarn/Intersection-v0": IntersectionConfig}
"""The config class of every registered id."""

__all__ = [
    "ENV_CONFIG_CLASSES",
    "EnvConfig",
    "FollowingConfig",
    "FollowingEnv",
    "IntersectionConfig",
    "IntersectionCrossingEnv",
    "RiskWarnEnv",
]
