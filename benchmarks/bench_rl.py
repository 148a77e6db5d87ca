"""RL drivers on the calm-start families (not run in CI): quality, the warning trade-off, training time.

Per ``-v1`` family, trains the variants of :data:`VARIANTS` with ``configs/<algo>.yml`` (the family's
block, the variant on top; into ``models/``), two trainings at a time on the 2 cores, then runs on
``--seeds`` held-out seeds (from ``--first-seed``; never used for tuning) with ``agents.compare``:
every variant, the three Risk Maps personas and Risk Maps drivers over :data:`ALPHA_GRID`, and IDM.

Reports per family: each driver's mean return, crash rate, personalized warnings per episode and the α̂
the estimator reads from its driving; the quality check (the ``env`` variant's return ≥ 90 % of the best
Risk Maps persona's, crash rate ≤ 1 %, training ≤ 20 min); which RL variants lie on the Pareto front of
(mean return ↑, personalized warnings per episode ↓) among all drivers; and the figure
``docs/figures/pareto-<family>.png``.

``--paper-families`` runs the earlier benchmark of the ``-v0`` models instead (→ ``rl.json``).

Usage: ``python benchmarks/bench_rl.py [--seeds 50] [--first-seed 5000] [--workers 2] [--skip-training]
[--out benchmarks/results/rl_v1.json]``
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT))
from _common import machine_info, write_result  # noqa: E402

from agents.compare import compare  # noqa: E402
from agents.train import train  # noqa: E402

FAMILIES = ("riskwarn/Following-v1", "riskwarn/Intersection-v1")
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "env": ("ppo", {}),
    "personalized_penalty": (
        "ppo",
        {"reward": "personalized_penalty", "warning_wrapper": True, "observe_warnings": False},
    ),
    "personalized_penalty_observed": (
        "ppo",
        {"reward": "personalized_penalty", "warning_wrapper": True, "observe_warnings": True},
    ),
}
"""name: (algo, overrides of the family's block). ``env``: the env reward on the bare env (the quality
target); the penalty variants lose ``warning_penalty`` per step the personalized system warns, with the
warnings unseen or observed (``RiskWarningObservation``)."""
PERSONAS = ("risk_maps:defensive", "risk_maps:normal", "risk_maps:confident")
ALPHA_GRID = (0.04, 0.1, 0.2, 0.3, 0.5, 0.7, 0.85, 1.0)
QUALITY_SHARE = 0.9
MAX_CRASH_RATE = 0.01
MAX_TRAIN_S = 20 * 60
PAPER_FAMILIES = ("riskwarn/Following-v0", "riskwarn/Intersection-v0")
ROW_KEYS = ("return", "crash_rate", "personalized_warnings", "baseline_warnings", "mean_speed_mps", "risk_factor_est")
"""What the JSON keeps of each ``agents.compare`` row."""


def model_dir(env_id: str, variant: str) -> Path:
    return ROOT / "models" / f"{VARIANTS[variant][0]}_{env_id.split('/')[-1]}_{variant}"


def training_record(env_id: str, variant: str) -> dict[str, Any]:
    """What the model's ``config.json`` says of its training."""
    config = json.loads((model_dir(env_id, variant) / "config.json").read_text())
    return {
        "env_id": env_id,
        "variant": variant,
        "algo": config["algo"],
        "timesteps": config["n_timesteps"],
        "train_time_s": config["train_time_s"],
        "train_steps_per_s": config["train_steps_per_s"],
    }


def train_one(job: tuple[str, str, float | None]) -> dict[str, Any]:
    import torch

    torch.set_num_threads(1)  # one core per training: two run side by side
    env_id, variant, timesteps = job
    algo, overrides = VARIANTS[variant]
    overrides = {**overrides, **({"n_timesteps": timesteps} if timesteps else {})}
    train(env_id, algo, model_dir(env_id, variant), overrides=overrides)
    return training_record(env_id, variant)


def pareto_front(points: dict[str, tuple[float, float]]) -> list[str]:
    """Names not dominated in (return ↑, warnings ↓): no other point is at least as good in both and better in one."""
    front = []
    for name, (ret, warn) in points.items():
        dominated = any(
            r >= ret and w <= warn and (r > ret or w < warn) for other, (r, w) in points.items() if other != name
        )
        if not dominated:
            front.append(name)
    return front


def pareto_figure(env_id: str, rows: dict[str, dict[str, Any]], front: list[str], path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    grid = [rows[f"risk_maps:{a:g}"] for a in ALPHA_GRID]
    ax.plot([r["personalized_warnings"] for r in grid], [r["return"] for r in grid], "o-", color="0.45", ms=4)
    for a, r in zip(ALPHA_GRID, grid, strict=True):
        ax.annotate(
            f"α={a:g}",
            (r["personalized_warnings"], r["return"]),
            fontsize=7,
            color="0.35",
            xytext=(3, -9),
            textcoords="offset points",
        )
    ax.plot([], [], "o-", color="0.45", ms=4, label="Risk Maps drivers (α grid)")
    markers = iter("s^Dvp")
    for variant in VARIANTS:
        r = rows[variant]
        on = " (front)" if variant in front else ""
        ax.plot(
            r["personalized_warnings"],
            r["return"],
            next(markers),
            ms=8,
            label=f"PPO {variant}{on}: α̂ {r['risk_factor_est']:.2f}",
        )
    r = rows["idm:normal"]
    ax.plot(r["personalized_warnings"], r["return"], "x", color="k", ms=7, label="IDM normal")
    ax.set_xlabel("personalized warnings per episode (steps warned)")
    ax.set_ylabel("mean return (env reward)")
    ax.set_title(f"{env_id}: return vs warnings (held-out seeds)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def run_v1(args: argparse.Namespace) -> None:
    if not args.skip_training:
        jobs = [(e, v, args.timesteps) for e in reversed(FAMILIES) for v in reversed(VARIANTS)]  # longest first
        with ProcessPoolExecutor(args.workers) as pool:
            for t in pool.map(train_one, jobs):
                print("trained", t, flush=True)
    # every training's record from its model's config.json: a rerun with --skip-training (e.g. after an
    # interrupted evaluation) reports the same trainings
    trained = [training_record(e, v) for e in FAMILIES for v in VARIANTS]
    seeds = list(range(args.first_seed, args.first_seed + (args.seeds or 50)))
    results, checks, fronts = {}, {}, {}
    for env_id in FAMILIES:
        drivers = {v: str(model_dir(env_id, v) / "model.zip") for v in VARIANTS}
        drivers |= {p: p for p in PERSONAS} | {f"risk_maps:{a:g}": f"risk_maps:{a:g}" for a in ALPHA_GRID}
        drivers["idm:normal"] = "idm:normal"
        specs = list(dict.fromkeys(drivers.values()))
        by_spec = {r["driver"]: r for r in compare(specs, [env_id], seeds)}
        rows = {name: {k: by_spec[spec][k] for k in ROW_KEYS} for name, spec in drivers.items()}
        results[env_id] = rows
        best = max(PERSONAS, key=lambda p: rows[p]["return"])
        rl = rows["env"]
        train_s = next(t["train_time_s"] for t in trained if t["env_id"] == env_id and t["variant"] == "env")
        points = {n: (r["return"], r["personalized_warnings"]) for n, r in rows.items()}
        front = pareto_front(points)
        fronts[env_id] = front
        checks[env_id] = {
            "best_persona": best,
            "best_persona_return": rows[best]["return"],
            "rl_return": rl["return"],
            "rl_share_of_best": rl["return"] / rows[best]["return"],
            "rl_crash_rate": rl["crash_rate"],
            "quality_met": rl["return"] >= QUALITY_SHARE * rows[best]["return"] and rl["crash_rate"] <= MAX_CRASH_RATE,
            "train_time_s": train_s,
            "train_time_met": train_s <= MAX_TRAIN_S,
            "rl_variants_on_front": [v for v in VARIANTS if v in front],
        }
        pareto_figure(env_id, rows, front, ROOT / "docs" / "figures" / f"pareto-{env_id.split('/')[-1]}.png")
    out = {
        "benchmark": "rl_v1",
        "eval_seeds": [seeds[0], seeds[-1]],
        "variants": {v: {"algo": a, "overrides": o} for v, (a, o) in VARIANTS.items()},
        "alpha_grid": list(ALPHA_GRID),
        "targets": {"quality_share": QUALITY_SHARE, "max_crash_rate": MAX_CRASH_RATE, "max_train_s": MAX_TRAIN_S},
        "training": trained,
        "results": results,
        "pareto_front": fronts,
        "checks": checks,
        "machine": machine_info(),
    }
    write_result(args.out, out)
    print(json.dumps({"checks": checks}, indent=2))


def run_v0(args: argparse.Namespace) -> None:
    """The earlier benchmark: PPO (1e5 steps, the default block) on each -v0 family, plain and penalised."""
    rewards = ("env", "personalized_penalty")

    def v0_dir(env_id: str, reward: str) -> Path:
        return ROOT / "models" / f"ppo_{env_id.split('/')[-1]}_{reward}"

    trained = []
    if not args.skip_training:
        with ProcessPoolExecutor(args.workers) as pool:
            futures = [
                pool.submit(
                    train, e, "ppo", v0_dir(e, r), overrides={"reward": r, "n_timesteps": args.timesteps or 1e5}
                )
                for e in PAPER_FAMILIES
                for r in rewards
            ]
            for f in futures:
                f.result()
        trained = [
            {
                "env_id": e,
                "reward": r,
                "train_time_s": json.loads((v0_dir(e, r) / "config.json").read_text())["train_time_s"],
            }
            for e in PAPER_FAMILIES
            for r in rewards
        ]
    seeds = list(range(2000, 2000 + (args.seeds or 20)))
    results = {}
    for env_id in PAPER_FAMILIES:
        drivers = [str(v0_dir(env_id, r) / "model.zip") for r in rewards] + ["random", "constant"]
        names = [f"ppo ({r})" for r in rewards] + ["random", "constant"]
        rows = compare(drivers, [env_id], seeds)
        results[env_id] = {n: {k: row[k] for k in ROW_KEYS} for n, row in zip(names, rows, strict=True)}
    checks = {
        env_id: {
            "plain_beats_random": r["ppo (env)"]["return"] > r["random"]["return"],
            "plain_beats_constant": r["ppo (env)"]["return"] > r["constant"]["return"],
            "penalty_fewer_personalized_warnings": r["ppo (personalized_penalty)"]["personalized_warnings"]
            < r["ppo (env)"]["personalized_warnings"],
        }
        for env_id, r in results.items()
    }
    out = {
        "benchmark": "rl",
        "eval_seeds": seeds,
        "training": trained,
        "results": results,
        "checks": checks,
        "machine": machine_info(),
    }
    write_result(args.out, out)
    print(json.dumps({"results": results, "checks": checks}, indent=2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=float, help="override every training's n_timesteps")
    parser.add_argument("--seeds", type=int, help="held-out seeds (default 50; 20 with --paper-families)")
    parser.add_argument("--first-seed", type=int, default=5000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--skip-training", action="store_true", help="evaluate the models already in models/")
    parser.add_argument("--paper-families", action="store_true", help="the -v0 benchmark (rl.json) instead")
    parser.add_argument("--out")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    results = Path(__file__).parent / "results"
    if args.paper_families:
        args.out = args.out or str(results / "rl.json")
        run_v0(args)
    else:
        args.out = args.out or str(results / "rl_v1.json")
        run_v1(args)


if __name__ == "__main__":
    main()
