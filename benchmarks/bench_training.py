"""Training throughput (env steps/s including PPO's updates), before vs after, side by side in one run.

Three cases per calm-start family, each ``python -m agents.train`` in its own subprocess for the same
budget, interleaved ``--repeat`` times (machine noise hits all alike):

- ``before``: the tree at ``--against`` (a git worktree) with its ``configs/ppo.yml`` ``default`` block
  — the recipe the committed ``-v0`` drivers were trained with: the env inside ``RiskWarning`` +
  ``RiskWarningObservation`` (warnings observed), 4 envs;
- ``this tree, old recipe``: the same hyperparameters on this tree's code (what the code changes alone
  bring: e.g. the lane look-up);
- ``this tree``: this tree's ``configs/ppo.yml`` block of the family (the bare env, VecNormalize, 8 envs).

Reads each run's ``train_time_s`` from the ``config.json`` that ``agents.train`` writes.

Usage: ``python benchmarks/bench_training.py [--against 96f075c] [--timesteps 2e4] [--repeat 2]
[--out benchmarks/results/training.json]``
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_info, ref_worktree, write_result

ROOT = Path(__file__).resolve().parents[1]
ENV_IDS = ("riskwarn/Following-v1", "riskwarn/Intersection-v1")


def old_recipe(tree: Path, path: Path) -> Path:
    """A hyperparameter file: ``tree``'s ``default`` block, and an empty block for each family."""
    data = yaml.safe_load((tree / "configs" / "ppo.yml").read_text())
    path.write_text(yaml.safe_dump({"default": data["default"], **{e: {} for e in ENV_IDS}}))
    return path


def train_steps_per_s(tree: Path, env_id: str, config: Path, timesteps: float, out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1"}
    command = [sys.executable, "-m", "agents.train", "--env", env_id, "--algo", "ppo", "--config", str(config)]
    command += ["--timesteps", str(timesteps), "--out", str(out)]
    subprocess.run(command, cwd=tree, env=env, check=True, capture_output=True, text=True)
    return timesteps / json.loads((out / "config.json").read_text())["train_time_s"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="96f075c", help="git ref of 'before'")
    parser.add_argument("--timesteps", type=float, default=2e4)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "training.json"))
    args = parser.parse_args()
    with ref_worktree(ROOT, args.against) as (ref, worktree, tmp):
        recipe = old_recipe(worktree, tmp / "old_recipe.yml")
        cases = {
            f"before ({ref}, old recipe)": (worktree, recipe),
            "this tree, old recipe": (ROOT, recipe),
            "this tree (configs/ppo.yml)": (ROOT, ROOT / "configs" / "ppo.yml"),
        }
        runs = {env_id: {name: [] for name in cases} for env_id in ENV_IDS}
        for r in range(args.repeat):
            for env_id in ENV_IDS:
                for i, (name, (tree, config)) in enumerate(cases.items()):
                    out = tmp / f"run{r}_{env_id.split('/')[-1]}_{i}"
                    rate = train_steps_per_s(tree, env_id, config, args.timesteps, out)
                    runs[env_id][name].append(rate)
                    print(f"{env_id} {name}: {rate:.0f} steps/s", flush=True)
    rows = {}
    for env_id, by_case in runs.items():
        medians = {name: round(float(np.median(v)), 1) for name, v in by_case.items()}
        before = medians[f"before ({ref}, old recipe)"]
        rows[env_id] = {
            "steps_per_s_median": medians,
            "runs": {name: [round(x, 1) for x in v] for name, v in by_case.items()},
            "speedup_vs_before": {name: round(m / before, 2) for name, m in medians.items()},
        }
    result = {
        "benchmark": "training",
        "against": ref,
        "timesteps": args.timesteps,
        "repeat": args.repeat,
        "rows": rows,
        "machine": machine_info(),
    }
    out = write_result(args.out, result)
    print(json.dumps(rows, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
