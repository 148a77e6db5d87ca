"""Train an SB3 driver: ``python -m agents.train --env riskwarn/Following-v0 --algo ppo``.

Hyperparameters come from ``configs/<algo>.yml`` (RL-Zoo style: keyed by env id, ``default`` merged
under it). Writes the RL Zoo's layout: ``<out>/model.zip``, ``<out>/config.json`` (every hyperparameter,
the seed, the training time and steps/s), ``<out>/vecnormalize.pkl`` when trained with ``normalize``
(VecNormalize's statistics, applied by :func:`riskwarn_env.evaluation.saved_policy.load_policy`), and
``<out>/monitor/`` (per-episode return, length, crashes and warning counters via
``Monitor(info_keywords=...)``). Same seed, same hyperparameters: the same model.
"""

from __future__ import annotations

import argparse
import inspect
import json
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from agents.envs import REWARDS, env_factory
from riskwarn_env import TASK_IDS
from riskwarn_env.evaluation.saved_policy import NORMALIZATION_FILE
from riskwarn_env.validation import ConfigError, check_choice

ALGOS = ("ppo", "sac")
CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs"
EPISODE_KEYWORDS = (
    "crashed",
    "personalized_warned_steps",
    "baseline_warned_steps",
    "ttc_warned_steps",
    "personalized_fp",
    "personalized_fn",
    "baseline_fp",
    "baseline_fn",
)
TASK_EPISODE_KEYWORDS = ("crashed", "tp", "fp", "fn", "tn")
"""What ``Monitor`` logs per episode of a warning task (its info keys)."""
BARE_EPISODE_KEYWORDS = ("crashed", "arrived")
"""What ``Monitor`` logs per episode of the bare env (``warning_wrapper: false``, or ``auto`` without warnings)."""
ENV_KEYS = (
    "n_timesteps",
    "policy",
    "n_envs",
    "vec_env",
    "reward",
    "warning_penalty",
    "observe_warnings",
    "warning_wrapper",
    "normalize",
    "env_kwargs",
)
NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward")
"""What ``normalize`` may set of VecNormalize (``true`` = its defaults; gamma is the algorithm's)."""


def normalize_kwargs(value: Any) -> dict[str, Any] | None:
    """``normalize``: false/absent → None; true → VecNormalize's defaults; a mapping of :data:`NORMALIZE_KEYS`."""
    if value is None or value is False:
        return None
    if value is True:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"normalize={value!r} must be a bool or a mapping of {list(NORMALIZE_KEYS)}")
    unknown = sorted(set(value) - set(NORMALIZE_KEYS))
    if unknown:
        raise ConfigError(f"normalize has unknown key(s) {unknown}; allowed: {list(NORMALIZE_KEYS)}")
    return dict(value)


def episode_keywords(env_id: str, hp: dict[str, Any]) -> tuple[str, ...]:
    """The info keys ``Monitor`` logs per episode for this env and these hyperparameters."""
    if env_id in TASK_IDS:
        return TASK_EPISODE_KEYWORDS
    wrapper = hp.get("warning_wrapper", True)
    if wrapper == "auto":
        wrapper = hp["reward"] != "env" or hp["observe_warnings"]
    return EPISODE_KEYWORDS if wrapper else BARE_EPISODE_KEYWORDS


def load_hyperparameters(algo: str, env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """The ``default`` block of the algo's YAML with the env id's block on top."""
    path = Path(path) if path else CONFIG_DIR / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    if env_id not in data:
        raise ConfigError(f"{path} has no block for {env_id!r}; blocks: {sorted(k for k in data if k != 'default')}")
    return {**data.get("default", {}), **(data[env_id] or {})}


def train(
    env_id: str,
    algo: str,
    out: str | Path,
    *,
    config: str | Path | None = None,
    seed: int = 0,
    overrides: dict[str, Any] | None = None,
    verbose: int = 0,
):
    """Train and save; returns the model."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    check_choice("algo", algo, ALGOS)
    hp = {**load_hyperparameters(algo, env_id, config), **(overrides or {})}
    check_choice("reward", hp["reward"], REWARDS)
    vec_cls = {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}[
        check_choice("vec_env", hp["vec_env"], ("dummy", "subproc"))
    ]
    normalize = normalize_kwargs(hp.get("normalize"))
    thunk = env_factory(
        env_id,
        reward=hp["reward"],
        warning_penalty=float(hp["warning_penalty"]),
        observe_warnings=hp["observe_warnings"],
        env_kwargs=hp["env_kwargs"],
        warning_wrapper=hp.get("warning_wrapper", True),
    )
    thunk().close()  # a bad key fails here, before a directory or worker processes exist
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / NORMALIZATION_FILE).unlink(missing_ok=True)  # never leave an older run's statistics beside a new model
    venv = make_vec_env(
        thunk,
        n_envs=int(hp["n_envs"]),
        seed=seed,
        vec_env_cls=vec_cls,
        monitor_dir=str(out / "monitor"),
        monitor_kwargs={"info_keywords": episode_keywords(env_id, hp)},
    )
    if normalize is not None:
        venv = VecNormalize(venv, gamma=float(hp.get("gamma", 0.99)), **normalize)
    algo_kwargs = {k: v for k, v in hp.items() if k not in ENV_KEYS}
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    allowed = set(inspect.signature(cls.__init__).parameters) - {"self", "policy", "env", "seed", "device", "verbose"}
    unknown = sorted(set(algo_kwargs) - allowed)
    if unknown:
        raise ConfigError(
            f"unknown {algo} hyperparameter(s) {unknown}; env keys: {list(ENV_KEYS)}; {algo} keys: {sorted(allowed)}"
        )
    model = cls(hp["policy"], venv, seed=seed, device="cpu", verbose=verbose, **algo_kwargs)
    timesteps = int(float(hp["n_timesteps"]))
    start = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    elapsed_s = time.perf_counter() - start
    model.save(out / "model.zip")
    if normalize is not None:
        venv.save(str(out / NORMALIZATION_FILE))
    venv.close()
    (out / "config.json").write_text(
        json.dumps(
            {
                "env_id": env_id,
                "algo": algo,
                "seed": seed,
                **hp,
                "train_time_s": round(elapsed_s, 1),
                "train_steps_per_s": round(timesteps / elapsed_s, 1),
            },
            indent=2,
        )
    )
    return model


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", required=True, help="riskwarn env id")
    parser.add_argument("--algo", choices=ALGOS, default="ppo")
    parser.add_argument("--config", help="hyperparameter YAML (default: configs/<algo>.yml)")
    parser.add_argument("--reward", choices=sorted(REWARDS), help="reward variant (overrides the YAML)")
    parser.add_argument("--timesteps", type=float, help="n_timesteps (overrides the YAML)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", help="output directory (default: models/<algo>_<env>_<reward>)")
    args = parser.parse_args(argv)
    overrides = {k: v for k, v in (("reward", args.reward), ("n_timesteps", args.timesteps)) if v is not None}
    try:
        hp = {**load_hyperparameters(args.algo, args.env, args.config), **overrides}
        out = args.out or f"models/{args.algo}_{args.env.split('/')[-1]}_{hp['reward']}"
        train(args.env, args.algo, out, config=args.config, seed=args.seed, overrides=overrides, verbose=1)
    except ConfigError as err:
        print(f"agents.train: error: {err}", file=sys.stderr)
        return 2
    print(f"saved {out}/model.zip")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
