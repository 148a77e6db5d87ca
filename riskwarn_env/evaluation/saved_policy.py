"""A trained SB3 policy as ``agents.train`` saves it: ``model.zip``, ``config.json``, ``vecnormalize.pkl``.

The directory layout follows the RL Zoo's: the model, the hyperparameters it was trained with (and the
env kwargs), and — when it was trained with ``normalize`` — VecNormalize's running observation
statistics, which :meth:`SavedPolicy.predict` applies, so that a normalised policy is never fed raw
observations. Needs the ``rl`` extra (stable-baselines3).
"""

from __future__ import annotations

import dataclasses
import json
import pickle
from pathlib import Path
from typing import Any

import numpy as np

from riskwarn_env.validation import ConfigError

__all__ = ["NORMALIZATION_FILE", "SavedPolicy", "load_policy"]

NORMALIZATION_FILE = "vecnormalize.pkl"
"""VecNormalize's statistics beside ``model.zip`` (the RL Zoo's name)."""


@dataclasses.dataclass(frozen=True, eq=False)
class SavedPolicy:
    """A loaded model, its ``config.json`` and its observation normaliser (or None)."""

    model: Any
    config: dict[str, Any]
    normalizer: Any = None

    def predict(self, obs: Any, deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The model's action for a raw observation (normalised first with the training statistics)."""
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(np.asarray(obs))
        return self.model.predict(obs, deterministic=deterministic)


_CACHE: dict[tuple, SavedPolicy] = {}


def _version(path: Path) -> int:
    return path.stat().st_mtime_ns if path.is_file() else 0


def load_policy(path: str | Path) -> SavedPolicy:
    """Load ``model.zip`` with the ``config.json`` and ``vecnormalize.pkl`` beside it (cached per file version)."""
    path = Path(path)
    key = (
        str(path),
        _version(path),
        _version(path.with_name("config.json")),
        _version(path.with_name(NORMALIZATION_FILE)),
    )
    if key in _CACHE:
        return _CACHE[key]
    try:
        import stable_baselines3 as sb3  # the optional rl extra
    except ImportError:
        raise ConfigError('trained policies need stable-baselines3: pip install "riskwarn-env[rl]"') from None
    if not path.is_file():
        raise ConfigError(f"model {path} does not exist")
    try:
        config = json.loads(path.with_name("config.json").read_text())
        algo = config["algo"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ConfigError(f"model {path}: no readable config.json with 'algo' beside it ({err})") from None
    algos = {"ppo": sb3.PPO, "sac": sb3.SAC}
    if algo not in algos:
        raise ConfigError(f"model {path}: algo={algo!r} is not allowed; choose one of {sorted(algos)}")
    normalizer = None
    stats = path.with_name(NORMALIZATION_FILE)
    if stats.is_file():
        with stats.open("rb") as f:
            normalizer = pickle.load(f)  # a VecNormalize without its venv: only its statistics are used
        normalizer.training = False
    elif config.get("normalize"):
        raise ConfigError(f"model {path} was trained with normalize but {NORMALIZATION_FILE} is missing beside it")
    try:
        model = algos[algo].load(path, device="cpu")
    except (OSError, ValueError, KeyError) as err:
        raise ConfigError(f"model {path} could not be loaded as a {algo} model: {err}") from None
    policy = SavedPolicy(model, config, normalizer)
    _CACHE[key] = policy
    return policy
