"""Every environment id of the package, registered once (idempotent, safe in subprocess workers).

``import riskwarn_env`` registers them; ``gym.make("riskwarn_env:riskwarn/Following-v0")`` imports the
package first, which is what spawn/forkserver vector-env workers need. Entry points are strings, so
registering does not import highway-env.
"""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

ENV_IDS = {
    # -- car following with a motorcycle cut-in -------------------------------------------------
    "riskwarn/Following-v0": "riskwarn_env.envs.following:FollowingEnv",
    # -- unsignalised intersection with two crossing cars ---------------------------------------
    "riskwarn/Intersection-v0": "riskwarn_env.envs.intersection:IntersectionCrossingEnv",
}
"""Registered ids and their entry points. Any change to trajectories, rewards or observations bumps -vN."""


def register_envs() -> None:
    """Register every id not yet in the Gymnasium registry."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, disable_env_checker=False)
