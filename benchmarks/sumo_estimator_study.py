"""Does the estimator's α̂ rank SUMO's drivers by their caution? α̂ against each vehicle's drawn vType.

Per scenario × car-following model: one seeded SUMO run (``riskwarn_env.sumo.simulate``, no SSM device; sizes:
:data:`SIZES`), every vehicle replayed as the ego (``riskwarn replay``'s protocol: robust estimator, a fresh
profile per driver, decision step 0.2 s, others' paths ``heading``, the scene radius of :data:`SIZES`), each
driver's ``alpha_hat`` (the robust posterior mean after its drive) and 90 % interval joined with its row of
``population.csv`` (track id → SUMO id → vehicle). Per case: drivers, drivers with an estimate (≥ 1 determined
step) and with an interval narrower than 0.5 (the robust cold-start width), and Spearman's ρ of α̂ against each
caution parameter of ``riskwarn_env.sumo.population.CAUTION_PARAMETERS`` (and ``speedFactor``, ``minGap``), over
the drivers with an estimate. Spearman is Pearson on average ranks (numpy; no scipy), and |ρ| > 1.96/√(n − 1) is
the two-sided 5 % level of its normal approximation under independence.

α is the Risk Maps risk factor: 1 defensive, 0.04 confident (``docs/warnings.md``), so a cautious driver should get
a **large** α̂. The expected sign of ρ per parameter is :data:`EXPECTED_SIGN`. Verdict per case: ``no estimate``
(fewer than 5 drivers with one), ``ranks`` (some caution parameter significant with the expected sign, none against
it; speedFactor and minGap count too), ``against`` (only significant ones against it), ``mixed`` (both), ``no
signal`` (none significant).

Resumable: SUMO reuses an ``--out`` holding the same config's run, the replay resumes its run directory (the
wall times in the result are this invocation's: a reused or resumed case shows only what was left to do).
``--table JSON`` prints the Markdown of a finished result.

Usage: ``python benchmarks/sumo_estimator_study.py [--scenarios following crossing stop-and-go all-way-stop]
[--models krauss idm eidm w99] [--vehicles N] [--seconds S] [--seed 0] [--workers 2]
[--out out/sumo-estimator-study]``
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_info, write_result

from riskwarn_env.evaluation import evaluate
from riskwarn_env.evaluation.replay import RecordingReplayConfig
from riskwarn_env.recordings import load_recording
from riskwarn_env.sumo import simulate
from riskwarn_env.sumo.installation import versions
from riskwarn_env.sumo.population import CAUTION_PARAMETERS, DRIVERSTATE_MODELS

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("following", "crossing", "stop-and-go", "all-way-stop")
MODELS = ("krauss", "idm", "eidm", "w99")
EXPECTED_SIGN = {
    "tau": +1,  # desired time gap: a cautious driver keeps a long one
    "cc1": +1,  # W99's time gap (it replaces tau)
    "minGap": +1,  # standstill gap
    "decel": -1,  # the deceleration the safe speed (Krauss) / the comfortable braking (IDM) assumes: a large one
    # lets a driver close in and brake late and hard; NB a hard braker can also look defensive to the estimator
    "accel": -1,  # IDM: gentle acceleration; a large one also shrinks IDM's dynamic gap term
    "speedFactor": -1,  # a cautious driver drives slower relative to the limit
    "sigma": -1,  # Krauss dawdling: an imperfection
    "treaction": -1,  # EIDM reaction time: an imperfection
    "sigmagap": -1,  # EIDM gap estimation error
    "sigmaerror": -1,  # EIDM driving error
    "initialAwareness": +1,  # the driver state device: awareness 1 is a perfect driver
}
"""Sign of ρ(α̂, parameter) a cautious driver (large α) would give."""
SIZES = {
    "following": {"vehicles": 30, "seconds": 120.0, "radius_m": 120.0},
    "crossing": {"vehicles": 30, "seconds": 120.0, "radius_m": 120.0},
    "all-way-stop": {"vehicles": 30, "seconds": 120.0, "radius_m": 120.0},
    "stop-and-go": {"vehicles": 20, "seconds": 90.0, "radius_m": 60.0},
}
"""Per scenario the run's size and the replay's scene radius. On the ring every vehicle is within the default
120 m of every other (30 vehicles: a 143 m wide ring), the far side's oncoming ones too, and a decision step
cost ~40 ms on this shared machine: 20 vehicles (a 95 m wide ring) and 60 m keep the leaders and followers near
the ego (at ring speeds, 6 s of the planner's horizon are < 60 m) and leave out the far side."""
MIN_ESTIMATES = 5
"""Fewer drivers with an estimate than this: no ρ, verdict ``no estimate``."""
NARROW_WIDTH = 0.5
"""An interval narrower than this is 'narrow' (the robust estimator's cold-start width)."""


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's ρ (Pearson on average ranks); nan when either side is constant."""
    rx, ry = _ranks(x), _ranks(y)
    if rx.std() == 0 or ry.std() == 0:
        return math.nan
    return float(np.corrcoef(rx, ry)[0, 1])


def _ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n, ties given their average rank."""
    order = np.argsort(values, kind="stable")
    ranks = np.empty(len(values))
    ranks[order] = np.arange(1, len(values) + 1)
    for value in np.unique(values):
        tied = values == value
        ranks[tied] = ranks[tied].mean()
    return ranks


def parameters_of(model: str, driverstate: bool) -> tuple[str, ...]:
    """The parameters ρ is computed for: the model's caution parameters, speedFactor and minGap (+ awareness)."""
    extra = ("speedFactor", "minGap") + (("initialAwareness",) if driverstate else ())
    return tuple(dict.fromkeys((*CAUTION_PARAMETERS[model], *extra)))


def run_case(scenario: str, model: str, args: argparse.Namespace, driverstate: bool = False) -> dict[str, Any]:
    """One SUMO run and its replay (each reused or resumed); the joined drivers and the correlations."""
    name = f"{scenario}-{model}" + ("-driverstate" if driverstate else "")
    out = Path(args.out) / name
    size = {**SIZES[scenario], **{k: v for k, v in (("vehicles", args.vehicles), ("seconds", args.seconds)) if v}}
    sumo_config = {
        "scenario": scenario,
        "model": model,
        "vehicles": size["vehicles"],
        "seconds": size["seconds"],
        "seed": args.seed,
        "ssm": False,
        "driverstate": driverstate,
    }
    start = time.perf_counter()
    run = simulate(sumo_config, out / "sumo")
    sumo_s = time.perf_counter() - start
    replay_config = RecordingReplayConfig.from_dict(
        {
            "recording": str(run.fcd_path),
            "replay": {"radius_m": size["radius_m"]},
            "workers": args.workers,
            "backend": "process",
            "figures": False,
        }
    )
    start = time.perf_counter()
    summary = evaluate(replay_config, out / "replay", show_progress=False)
    replay_s = time.perf_counter() - start
    names = parameters_of(model, driverstate)
    drivers = joined_drivers(run.fcd_path, run.out / "population.csv", summary.drivers, names)
    return {
        "case": name,
        "sumo": sumo_config,
        "replay_radius_m": size["radius_m"],
        "sumo_reused": run.reused,
        "sumo_wall_s": round(sumo_s, 2),
        "replay_wall_s": round(replay_s, 1),
        "decision_steps": summary.decision_steps,
        "colliding_vehicles": run.summary.get("colliding_vehicles"),
        **correlations(drivers, names),
        "drivers": drivers,
    }


def joined_drivers(fcd: Path, population: Path, records: list, names: tuple[str, ...]) -> list[dict[str, Any]]:
    """Per replayed driver: its track, SUMO id, α̂, interval, determined steps and drawn parameters."""
    sumo_ids = load_recording(fcd).metadata["sumo_ids"]
    with population.open(newline="") as file:
        rows = {row["vehicle"]: row for row in csv.DictReader(file)}
    out = []
    for record in records:
        vehicle = sumo_ids[str(record.track_id)]
        alpha = record.alpha_hat
        out.append(
            {
                "track_id": record.track_id,
                "vehicle": vehicle,
                "alpha_hat": None if alpha is None or math.isnan(alpha) else round(alpha, 4),
                "alpha_interval": [round(v, 4) for v in record.alpha_interval],
                "determined_steps": record.determined_steps,
                "steps": record.steps,
                **{name: round(float(rows[vehicle][name]), 4) for name in names},
            }
        )
    return out


def correlations(drivers: list[dict[str, Any]], names: tuple[str, ...]) -> dict[str, Any]:
    """Counts, ρ per parameter over the drivers with an estimate (and over the narrow ones), and the verdict."""
    estimated = [d for d in drivers if d["alpha_hat"] is not None]
    narrow = [d for d in estimated if d["alpha_interval"][1] - d["alpha_interval"][0] < NARROW_WIDTH]
    alpha = np.array([d["alpha_hat"] for d in estimated])
    rho: dict[str, Any] = {}
    for name in names:
        entry: dict[str, Any] = {"expected_sign": EXPECTED_SIGN[name]}
        for label, group in (("all", estimated), ("narrow", narrow)):
            if len(group) >= MIN_ESTIMATES:
                values = np.array([d[name] for d in group])
                a = np.array([d["alpha_hat"] for d in group])
                value = spearman(a, values)
                entry[label] = None if math.isnan(value) else round(value, 3)
            else:
                entry[label] = None
        rho[name] = entry
    n = len(estimated)
    critical = 1.96 / math.sqrt(n - 1) if n >= MIN_ESTIMATES else None
    return {
        "drivers_n": len(drivers),
        "estimated": n,
        "narrow": len(narrow),
        "alpha_hat_mean": round(float(alpha.mean()), 3) if n else None,
        "alpha_hat_range": [round(float(alpha.min()), 3), round(float(alpha.max()), 3)] if n else None,
        "critical_rho": None if critical is None else round(critical, 3),
        "rho": rho,
        "verdict": verdict(rho, critical),
    }


def verdict(rho: dict[str, Any], critical: float | None) -> str:
    """``ranks``, ``against``, ``mixed``, ``no signal`` or ``no estimate`` from the caution parameters' ρ."""
    if critical is None:
        return "no estimate"
    signs = [
        math.copysign(1, entry["all"]) * entry["expected_sign"]
        for entry in rho.values()
        if entry["all"] is not None and abs(entry["all"]) > critical
    ]
    if not signs:
        return "no signal"
    return "mixed" if len(set(signs)) == 2 else ("ranks" if signs[0] > 0 else "against")


def markdown(result: dict[str, Any]) -> str:
    """One table row per case: counts, each parameter's ρ (expected sign in its header cell), the verdict."""
    lines = [
        "| scenario | model | drivers | α̂ / narrow | α̂ mean [min, max] | ρ(α̂, parameter) (expected sign) | 5 % level"
        " | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for case in result["cases"]:
        cells = []
        for name, entry in case["rho"].items():
            sign = "+" if entry["expected_sign"] > 0 else "−"
            value = "–" if entry["all"] is None else f"{entry['all']:+.2f}"
            cells.append(f"{name} ({sign}) {value}")
        spread = (
            "–"
            if case["alpha_hat_mean"] is None
            else f"{case['alpha_hat_mean']:.2f} [{case['alpha_hat_range'][0]:.2f}, {case['alpha_hat_range'][1]:.2f}]"
        )
        model = case["sumo"]["model"] + (" + driverstate" if case["sumo"]["driverstate"] else "")
        level = "–" if case["critical_rho"] is None else f"{case['critical_rho']:.2f}"
        lines.append(
            f"| {case['sumo']['scenario']} | {model} | {case['drivers_n']} | {case['estimated']} / {case['narrow']} "
            f"| {spread} | {'; '.join(cells)} | {level} | {case['verdict']} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS[:3]), choices=SCENARIOS)
    parser.add_argument("--models", nargs="+", default=list(MODELS), choices=MODELS)
    parser.add_argument("--driverstate", nargs="*", default=[], choices=DRIVERSTATE_MODELS,
                        help="also these models with the driver state device (following only)")  # fmt: skip
    parser.add_argument("--vehicles", type=int, help="every run's vehicles (default: SIZES)")
    parser.add_argument("--seconds", type=float, help="every run's simulated seconds (default: SIZES)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="out/sumo-estimator-study", help="SUMO runs and replays (resumable)")
    parser.add_argument("--result", default=str(ROOT / "benchmarks" / "results" / "sumo_estimator_study.json"))
    parser.add_argument("--table", help="print the Markdown of a finished result JSON and exit")
    args = parser.parse_args()
    if args.table:
        print(markdown(json.loads(Path(args.table).read_text())))
        return
    cases = [(s, m, False) for s in args.scenarios for m in args.models]
    cases += [("following", m, True) for m in args.driverstate]
    result: dict[str, Any] = {
        "benchmark": "sumo_estimator_study",
        "replay": {"estimator": "robust", "step_s": 0.2, "others_path": "heading", "workers": args.workers},
        "sizes": SIZES,
        "cases": [],
    }
    for scenario, model, driverstate in cases:
        case = run_case(scenario, model, args, driverstate)
        print(
            case["case"],
            {k: case[k] for k in ("estimated", "narrow", "verdict", "sumo_wall_s", "replay_wall_s", "decision_steps")},
            {name: entry["all"] for name, entry in case["rho"].items()},
            flush=True,
        )
        result["cases"].append(case)
    result["versions"] = versions()
    result["machine"] = machine_info()
    print(markdown(result))
    print(f"wrote {write_result(args.result, result)}")


if __name__ == "__main__":
    main()
