"""The closed loop with SUMO: do the warnings help drivers nobody here wrote? Counts with and without each system.

Per scenario (``following``, ``all-way-stop``), population (Krauss, IDM: the models SUMO's driver state device
acts on) and seed, five runs of the same SUMO traffic (:func:`riskwarn_env.sumo.cosim.cosimulate`): ``undistracted``
(no distraction, no warnings: what distraction costs), ``none`` (distracted drivers, the systems watch and act on
nothing) and ``baseline``, ``personalized``, ``ttc`` (the equipped drivers hear that system: a rising warning ends a
distraction 1 s later). Counted per 100 vehicle-km: hard brakes (< −4 m/s², the scripted lead-vehicle brakes left
out), TTC conflicts (< 1.5 s: to SUMO's leader, on the project's scenes, SUMO's SSM device; DRAC > 3.4 m/s² and PET
< 1.5 s from the SSM too) and collisions, for the equipped vehicles and for all. Paired per warned episode: the
equipped driver's hardest braking, hard brakes and smallest TTC from the warning to 3 s after the distraction's
planned end, against the same driver in the same window of the ``none`` run (same seed: the same traffic until
warnings differ). Writes ``benchmarks/results/sumo_closed_loop.json``; the runs' small files stay in ``--work``.

Usage: ``python benchmarks/sumo_closed_loop.py [--seeds 3] [--vehicles 40] [--seconds 300] [--equipped 10]
[--workers 2] [--work DIR]``
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import multiprocessing
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np
from _common import machine_info, write_result

from riskwarn_env.sumo.cosim import DEFAULT_EQUIPPED, WARNING_REACTION_TIME_S, cosimulate
from riskwarn_env.sumo.installation import versions

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("following", "all-way-stop")
MODELS = ("krauss", "idm")
ARMS = ("undistracted", "none", "baseline", "personalized", "ttc")
PARAMS = {"initialAwareness": 1.0}
"""Attentive drivers are fully aware (the population draws 0.3–1): the scripted distraction is the only
inattention, and a warning returns a driver to awareness 1 [choice]."""
AFTER_S = 3.0
"""A paired window ends this long after the distraction's planned end [s] (the unwarned driver's catching up)."""
EVENTS = ("hard_brakes", "leader_conflicts", "scene_conflicts", "ssm_ttc_conflicts", "ssm_drac_conflicts")
EVENTS += ("ssm_pet_conflicts", "collisions")


def _run(task: dict[str, Any]) -> dict[str, Any]:
    """One co-simulation in this (fresh) process: libsumo holds one simulation per process."""
    config = {
        "scenario": task["scenario"], "model": task["model"], "vehicles": task["vehicles"],
        "seconds": task["seconds"], "seed": task["seed"], "driverstate": True, "params": PARAMS,
    }  # fmt: skip
    arm = task["arm"]
    system = "none" if arm == "undistracted" else arm
    equipped = 0 if arm == "undistracted" else task["equipped"]
    distraction = {"rate_per_min": 0.0} if arm == "undistracted" else None
    started = time.perf_counter()
    run = cosimulate(config, task["out"], system, equipped, distraction)
    for big in ("fcd.xml", "ssm.xml"):  # their counts are in the summary; the small files stay
        (run.out / big).unlink(missing_ok=True)
    return {**task, "wall_s": time.perf_counter() - started, "summary": run.summary}


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as file:
        return list(csv.DictReader(file))


def _window(rows: list[dict[str, str]], onsets: list[dict[str, str]], vehicle: str, lo: float, hi: float) -> dict:
    """One equipped driver's hardest braking, smallest scene TTC and counted events within [lo, hi] [s]."""
    own = [r for r in rows if r["vehicle"] == vehicle and lo - 1e-9 <= float(r["time_s"]) <= hi + 1e-9]
    applied = [float(r["applied_acceleration_mps2"]) for r in own if r["applied_acceleration_mps2"]]
    events = [o["kind"] for o in onsets if o["vehicle"] == vehicle and lo - 1e-9 <= float(o["time_s"]) <= hi + 1e-9]
    return {
        "present": bool(own),
        "min_acceleration_mps2": min(applied) if applied else float("nan"),
        "min_ttc_s": min((float(r["ttc_s"]) for r in own), default=float("nan")),
        "hard_brakes": events.count("hard_brake"),
        "conflicts": sum(kind.endswith("conflict") for kind in events),
    }


def paired(arm_dir: Path, none_dir: Path) -> list[dict[str, Any]]:
    """Every distraction a warning ended in ``arm_dir``: the driver's window there and in the ``none`` run."""
    arm = (_rows(arm_dir / "warnings.csv"), _rows(arm_dir / "onsets.csv"))
    none = (_rows(none_dir / "warnings.csv"), _rows(none_dir / "onsets.csv"))
    out = []
    for episode in _rows(arm_dir / "distraction.csv"):
        if episode["ended_by_warning"] != "1":
            continue
        lo = float(episode["end_s"]) - WARNING_REACTION_TIME_S  # the warning's onset
        hi = float(episode["planned_end_s"]) + AFTER_S
        warned, unwarned = _window(*arm, episode["vehicle"], lo, hi), _window(*none, episode["vehicle"], lo, hi)
        if warned["present"] and unwarned["present"]:
            out.append({"vehicle": episode["vehicle"], "warning_s": lo, "warned": warned, "unwarned": unwarned})
    return out


def hard_brake_split(arm_dir: Path, none_dir: Path) -> dict[str, list[int]]:
    """The equipped drivers' hard brakes [in the arm, in ``none``]: before, inside and outside the warned windows.

    Before the first warning that ended a distraction the traffic of both runs is the same; inside the windows
    the warning acts; elsewhere afterwards the two runs differ only because the traffic diverged.
    """
    episodes = [e for e in _rows(arm_dir / "distraction.csv") if e["ended_by_warning"] == "1"]
    windows = [
        (e["vehicle"], float(e["end_s"]) - WARNING_REACTION_TIME_S, float(e["planned_end_s"]) + AFTER_S)
        for e in episodes
    ]
    first_s = min((lo for _, lo, _ in windows), default=float("inf"))
    out = {"before": [0, 0], "in_warned_windows": [0, 0], "elsewhere_after": [0, 0]}
    for side, directory in enumerate((arm_dir, none_dir)):
        for onset in _rows(directory / "onsets.csv"):
            if onset["kind"] != "hard_brake" or onset["equipped"] != "1":
                continue
            t = float(onset["time_s"])
            inside = any(onset["vehicle"] == v and lo - 1e-9 <= t <= hi + 1e-9 for v, lo, hi in windows)
            out["before" if t < first_s else "in_warned_windows" if inside else "elsewhere_after"][side] += 1
    return out


def _mean_ci(values: list[float], seed: int = 0) -> dict[str, Any]:
    """Mean and a bootstrap 95 % interval (2000 resamples, seeded) of the finite values."""
    x = np.asarray([v for v in values if np.isfinite(v)], dtype=float)
    if x.size == 0:
        return {"n": 0, "mean": None, "ci95": None}
    means = np.random.default_rng(seed).choice(x, (2000, x.size)).mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return {"n": int(x.size), "mean": round(float(x.mean()), 4), "ci95": [round(float(low), 4), round(float(high), 4)]}


def _paired_summary(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """Warned − unwarned over the episodes: hardest braking, smallest TTC, hard brakes, conflicts."""
    out: dict[str, Any] = {"episodes": len(episodes)}
    for key in ("min_acceleration_mps2", "min_ttc_s", "hard_brakes", "conflicts"):
        diff = [float(e["warned"][key]) - float(e["unwarned"][key]) for e in episodes]
        out[f"{key}_warned_minus_unwarned"] = _mean_ci(diff)
    for key in ("hard_brakes", "conflicts"):
        for side in ("warned", "unwarned"):
            out[f"episodes_with_{key}_{side}"] = sum(e[side][key] > 0 for e in episodes)
    return out


def _rates(results: list[dict[str, Any]], group: str) -> dict[str, Any]:
    """Counts summed over the seeds and per 100 vehicle-km of the group (``all`` or ``equipped``)."""
    counts = [r["summary"]["cosim"]["counts"][group] for r in results]
    km = sum(c["vehicle_km"] for c in counts)
    out: dict[str, Any] = {"vehicle_km": round(km, 2)}
    for key in EVENTS:
        if all(key in c for c in counts):
            total = sum(c[key] for c in counts)
            per_seed = [round(100.0 * c[key] / c["vehicle_km"], 2) if c["vehicle_km"] else None for c in counts]
            out[key] = {"count": total, "per_100km": round(100.0 * total / km, 2) if km else None, "per_seed": per_seed}
    for key in ("distractions", "distracted_s", "distractions_ended_by_warning"):
        out[key] = round(sum(c[key] for c in counts), 2)
    for key in ("personalized_warnings", "baseline_warnings", "ttc_warnings"):
        if all(key in c for c in counts):
            out[key] = sum(c[key] for c in counts)
    return out


def _coverage(none_dir: Path) -> dict[str, float]:
    """In a ``none`` run, the share of the equipped drivers' distractions during which each system's warning rose."""
    rows = _rows(none_dir / "warnings.csv")
    episodes = [e for e in _rows(none_dir / "distraction.csv") if e["equipped"] == "1"]
    out = {}
    for system in ("personalized", "baseline", "ttc"):
        hit = 0
        for e in episodes:
            own = [r for r in rows if r["vehicle"] == e["vehicle"]]
            rises = {
                float(b["time_s"])
                for a, b in itertools.pairwise(own)
                if b[f"{system}_warning"] == "1" and a[f"{system}_warning"] == "0"
            }
            hit += any(float(e["start_s"]) <= t < float(e["planned_end_s"]) for t in rises)
        out[system] = round(hit / len(episodes), 4) if episodes else None
    return out


def _tasks(args: argparse.Namespace, work: Path) -> list[dict[str, Any]]:
    """Every run, the long ones (following) first so that the pool ends together."""
    tasks = [
        {"scenario": s, "model": m, "seed": seed, "arm": arm, "vehicles": args.vehicles, "seconds": args.seconds,
         "equipped": args.equipped, "out": str(work / f"{s}-{m}-{seed}-{arm}")}
        for s in SCENARIOS for m in MODELS for seed in range(args.seeds) for arm in ARMS
    ]  # fmt: skip
    return sorted(tasks, key=lambda t: (t["scenario"] != "following", t["arm"] == "undistracted"))


def _report(done: list[dict[str, Any]], args: argparse.Namespace, work: Path) -> dict[str, Any]:
    table: dict[str, Any] = {}
    for scenario in SCENARIOS:
        for model in MODELS:
            cell: dict[str, Any] = {}
            for arm in ARMS:
                runs = [r for r in done if (r["scenario"], r["model"], r["arm"]) == (scenario, model, arm)]
                groups = ("all",) if arm == "undistracted" else ("equipped", "all")
                cell[arm] = {group: _rates(runs, group) for group in groups}
                if arm not in ("undistracted", "none"):
                    dirs = [
                        (work / f"{scenario}-{model}-{seed}-{arm}", work / f"{scenario}-{model}-{seed}-none")
                        for seed in range(args.seeds)
                    ]
                    episodes = [e for warned, unwarned in dirs for e in paired(warned, unwarned)]
                    cell[arm]["paired"] = _paired_summary(episodes)
                    splits = [hard_brake_split(warned, unwarned) for warned, unwarned in dirs]
                    cell[arm]["paired"]["equipped_hard_brakes_arm_vs_none"] = {
                        key: [sum(split[key][side] for split in splits) for side in (0, 1)] for key in splits[0]
                    }
            coverage = [_coverage(work / f"{scenario}-{model}-{seed}-none") for seed in range(args.seeds)]
            cell["none"]["warning_during_distraction"] = {
                s: round(float(np.mean([c[s] for c in coverage if c[s] is not None])), 4) for s in coverage[0]
            }
            table[f"{scenario}/{model}"] = cell
    return table


def _median(runs: list[dict[str, Any]], *keys: str) -> float:
    """The median over ``runs`` of the value at ``keys`` (a path into a run's result)."""
    values = []
    for run in runs:
        value: Any = run
        for key in keys:
            value = value[key]
        values.append(value)
    return float(np.median(values))


def _cost(done: list[dict[str, Any]]) -> dict[str, Any]:
    """Wall times and the planner's cost per equipped vehicle and decision step (runs with equipped vehicles)."""
    planned = [r for r in done if r["summary"]["cosim"]["cost"]["planned_steps"]]
    ms = [r["summary"]["cosim"]["cost"]["ms_per_planned_step"] for r in planned]
    by = {}
    for scenario in SCENARIOS:
        runs = [r for r in planned if r["scenario"] == scenario]
        by[scenario] = {
            "runs": len(runs),
            "wall_s_median": round(_median(runs, "wall_s"), 1),
            "sumo_wall_s_median": round(_median(runs, "summary", "wall_s"), 1),
            "planned_steps_median": int(_median(runs, "summary", "cosim", "cost", "planned_steps")),
            "ms_per_planned_step_median": round(_median(runs, "summary", "cosim", "cost", "ms_per_planned_step"), 2),
        }
    return {
        "ms_per_planned_step": {"median": round(float(np.median(ms)), 2), "min": min(ms), "max": max(ms)},
        "by_scenario": by,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--vehicles", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=300.0)
    parser.add_argument("--equipped", type=int, default=DEFAULT_EQUIPPED)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--work", default=None, help="keep the runs here (a rerun reuses the finished ones)")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "sumo_closed_loop.json"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(args.work) if args.work else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        done = []
        with multiprocessing.get_context("spawn").Pool(args.workers, maxtasksperchild=1) as pool:
            for result in pool.imap_unordered(_run, _tasks(args, work)):
                done.append(result)
                cost = result["summary"]["cosim"]["cost"]
                print(result["scenario"], result["model"], result["seed"], result["arm"], round(result["wall_s"], 1),
                      cost, flush=True)  # fmt: skip
        total_s = time.perf_counter() - started
        table = _report(done, args, work)
    result = {
        "benchmark": "sumo_closed_loop",
        "command": f"python benchmarks/sumo_closed_loop.py --seeds {args.seeds} --vehicles {args.vehicles} "
        f"--seconds {args.seconds:g} --equipped {args.equipped} --workers {args.workers}",
        "runs": {
            "scenarios": list(SCENARIOS),
            "models": list(MODELS),
            "arms": list(ARMS),
            "seeds": args.seeds,
            "vehicles": args.vehicles,
            "seconds": args.seconds,
            "equipped": args.equipped,
            "params": PARAMS,
            "distraction": next(r for r in done if r["arm"] == "none")["summary"]["cosim"]["config"]["distraction"],
        },
        "total_wall_s": round(total_s, 1),
        "workers": args.workers,
        "cost": _cost(done),
        "table": table,
        "sumo": versions(),
        "machine": machine_info(),
    }
    print(json.dumps(result["table"], indent=1)[:4000])
    print(f"wrote {write_result(args.out, result)}")


if __name__ == "__main__":
    main()
