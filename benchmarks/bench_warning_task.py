"""The warning task: a learned when-to-warn policy (PPO) against rule policies on the same held-out drives.

Per task id: trains PPO with its ``configs/ppo.yml`` block (``observe_estimate``: the policy sees the
running robust α̂ and the Risk Maps signal at it, besides the scene, the applied accelerations, the
baseline signal and TTC), then runs on ``--seeds`` held-out seeds (from 900000; each seed draws the
persona): ``ppo`` (deterministic), ``personalized_online`` (warn while W(α̂ of this drive so far) > 10⁻³:
the personalized Risk Maps warning with the robust estimator learning within the episode, on the same
information the policy has), ``baseline`` (warn while W(α_norm) > 10⁻³), ``always`` and ``never``.
Reported per policy, per persona and pooled: mean task reward, episode- and step-level FN and FP rates
against the driver's own wish, crashes; the two rule policies also over a threshold sweep (10⁻⁶…1), and
where the learned policy sits against those curves (the lowest rule FN rate at an FP rate no higher than
the policy's, minus the policy's). Writes JSON with the training time and steps/s.

Usage: ``python benchmarks/bench_warning_task.py [--tasks ID ...] [--timesteps N] [--seeds 30]``
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_info, write_result

from agents.train import load_hyperparameters, train
from riskwarn_env import TASK_IDS
from riskwarn_env.envs.warning_task import LOG_SIGNAL_RANGE
from riskwarn_env.evaluation.sweeps import error_rates

FIRST_SEED = 900_000


SWEEP = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)
"""Thresholds of the rule policies' sweeps (R_thr = 10⁻³ among them)."""


def scaled(threshold: float) -> float:
    """A threshold on W as the observation's scaled log10 signal."""
    lo, hi = LOG_SIGNAL_RANGE
    return (np.log10(threshold) - lo) / (hi - lo)


def rule(index: int, threshold: float = 1e-3):
    """Warn while the observed (scaled log10) signal at ``index`` exceeds ``threshold``."""
    level = scaled(threshold)
    return lambda obs: int(obs[index] > level)


def run(env: gym.Env, policy, seeds: range) -> list[dict]:
    """One row per held-out drive: persona, reward, episode outcome, step counts, crash."""
    rows = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        total, wanted_any, warned_any = 0.0, False, False
        while True:
            wanted_any |= info["wanted_warning"]  # the wish on the scene the action is for
            action = policy(obs)
            warned_any |= bool(action)
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            if terminated or truncated:
                break
        counts = {k: info[k] for k in ("tp", "fp", "fn", "tn")}
        rows.append(
            {
                "seed": seed,
                "persona": info["persona"],
                "reward": total,
                "wanted": wanted_any,
                "warned": warned_any,
                "crashed": info["crashed"],
                **counts,
            }
        )
    return rows


def summarise(rows: list[dict]) -> dict:
    """Mean reward, episode- and step-level FN/FP rates, crashes."""
    ep = {"tp": 0, "fp": 0, "fn": 0, "tn": 0}
    for r in rows:
        ep[("tp" if r["wanted"] else "fp") if r["warned"] else ("fn" if r["wanted"] else "tn")] += 1
    steps = {k: sum(r[k] for r in rows) for k in ("tp", "fp", "fn", "tn")}
    fn_e, fp_e = error_rates(ep["tp"], ep["fp"], ep["fn"], ep["tn"])
    fn_s, fp_s = error_rates(steps["tp"], steps["fp"], steps["fn"], steps["tn"])
    return {
        "episodes": len(rows),
        "mean_reward": float(np.mean([r["reward"] for r in rows])),
        "episode_fn_rate": fn_e,
        "episode_fp_rate": fp_e,
        "step_fn_rate": fn_s,
        "step_fp_rate": fp_s,
        "crashes": sum(r["crashed"] for r in rows),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=sorted(TASK_IDS))
    parser.add_argument("--timesteps", type=float, help="override the YAML's n_timesteps")
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "warning_task.json"))
    args = parser.parse_args()
    result: dict = {"benchmark": "warning_task", "first_seed": FIRST_SEED, "seeds": args.seeds, "tasks": {}}
    for task_id in args.tasks:
        hp = load_hyperparameters("ppo", task_id)
        overrides = {} if args.timesteps is None else {"n_timesteps": args.timesteps}
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            model = train(task_id, "ppo", tmp, seed=0, overrides=overrides)
            train_s = time.perf_counter() - start
        steps = int(float(overrides.get("n_timesteps", hp["n_timesteps"])))
        env = gym.make(task_id, **hp["env_kwargs"])
        n = env.observation_space.shape[0]
        policies = {
            "ppo": lambda obs, model=model: int(model.predict(obs, deterministic=True)[0]),
            "personalized_online": rule(n - 1),
            "baseline": rule(n - 4),
            "always": lambda obs: 1,
            "never": lambda obs: 0,
        }
        seeds = range(FIRST_SEED, FIRST_SEED + args.seeds)
        out: dict = {
            "timesteps": steps,
            "train_time_s": round(train_s, 1),
            "train_steps_per_s": round(steps / train_s, 1),
            "policies": {},
        }
        for name, policy in policies.items():
            rows = run(env, policy, seeds)
            personas = sorted({r["persona"] for r in rows})
            out["policies"][name] = {
                "pooled": summarise(rows),
                "per_persona": {p: summarise([r for r in rows if r["persona"] == p]) for p in personas},
            }
            print(task_id, name, {k: round(v, 3) for k, v in out["policies"][name]["pooled"].items()}, flush=True)
        # the rule policies' step-level curves on the same drives, and where the learned policy sits
        ppo = out["policies"]["ppo"]["pooled"]
        out["sweeps"], out["ppo_vs_rule_curves"] = {}, {}
        for name, index in (("personalized_online", n - 1), ("baseline", n - 4)):
            curve = []
            for threshold in SWEEP:
                pooled = summarise(run(env, rule(index, threshold), seeds))
                curve.append(
                    {"threshold": threshold, **{k: pooled[k] for k in ("step_fn_rate", "step_fp_rate", "mean_reward")}}
                )
            out["sweeps"][name] = curve
            reachable = [c["step_fn_rate"] for c in curve if c["step_fp_rate"] <= ppo["step_fp_rate"] + 1e-12]
            best = min(reachable) if reachable else float("nan")
            out["ppo_vs_rule_curves"][name] = {
                "best_rule_fn_at_ppo_fp": best,
                "fn_gap": best - ppo["step_fn_rate"],
                "best_rule_reward": max(c["mean_reward"] for c in curve),
            }
            print(task_id, name, "sweep", curve, out["ppo_vs_rule_curves"][name], flush=True)
        result["tasks"][task_id] = out
    result["machine"] = machine_info()
    print("wrote", write_result(args.out, result))


if __name__ == "__main__":
    main()
