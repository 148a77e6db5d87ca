"""The population evaluation, ``riskwarn evaluate``'s default: a test of personalization, beyond the paper.

Can personalization be told apart from a better global threshold, a per-driver threshold, an earlier
warning, a safer closed loop?

1. **Estimation** (phase 1): every persona drives every family; per family × persona the pooled α̂ of each
   estimator (with its interval) and the adaptive baseline's threshold θ_d (Youden's J of the baseline
   signal against the persona's own later hard braking, observable behaviour only).
2. **Warnings** (phase 2, open loop, fresh seeds of the same distribution): every system watches the
   same drives. Default operating points (FN/FP per persona), threshold sweeps (episode and step level, per
   persona and pooled with one global threshold), the decisive comparison (does the personalized default
   beat every threshold of the others? bootstrap over seeds), lead times.
3. **Closed loop**: personas hear one system each; crashes, TTC < 1 s steps, hard brakes, warnings.
"""

from __future__ import annotations

import functools
import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np

from riskwarn_env.drivers.personas import make_driver
from riskwarn_env.drivers.risk_maps import RiskMapsDriver
from riskwarn_env.evaluation.population_config import CLOSED_LOOP_SYSTEMS, PopulationConfig
from riskwarn_env.evaluation.population_episodes import PopulationJob, closed_loop_counts, responds, run_population_job
from riskwarn_env.evaluation.population_report import write_population_outputs
from riskwarn_env.evaluation.protocol import _run_phase, run_in_directory
from riskwarn_env.evaluation.stats import wilson_interval
from riskwarn_env.evaluation.store import ResultStore
from riskwarn_env.evaluation.sweeps import (
    Episode,
    adaptive_threshold,
    bootstrap_ci,
    confusion,
    deceleration_label,
    lead_times,
    log_thresholds,
    rates,
    sweep,
)
from riskwarn_env.registration import FAMILY_NAMES
from riskwarn_env.warning.estimators import DriverProfile, make_estimator

__all__ = ["SCHEMA", "by_construction", "evaluate_population", "summarise_population", "system_names"]

SCHEMA = 2
"""Version of ``summary.json``'s layout (the paper protocol's summary has no schema key)."""


def system_names(config: PopulationConfig) -> list[str]:
    """The compared systems' names.

    ``personalized`` (the warning estimator's), ``personalized-<estimator>`` for the others, ``baseline``,
    ``adaptive``, ``ttc``.
    """
    others = [f"personalized-{e}" for e in config.estimators if e != config.warning_estimator]
    return ["personalized", *others, "baseline", "adaptive", "ttc"]


def evaluate_population(config: PopulationConfig, out: str | Path, *, show_progress: bool = True) -> dict[str, Any]:
    """Run (or resume) the population evaluation into ``out``; write ``summary.json`` and ``report.md``."""
    return run_in_directory(config, out, _evaluate, show_progress)


def _run(label: str, jobs: list[PopulationJob], store: ResultStore, config: PopulationConfig, progress: bool) -> None:
    _run_phase(label, jobs, store, config, progress, runner=run_population_job)


def _evaluate(config: PopulationConfig, out: Path, store: ResultStore, show_progress: bool) -> dict[str, Any]:
    cells = [(f, p) for f in config.families for p in config.personas]
    phase1 = [
        PopulationJob("estimation", f, p, config.estimation_first_seed + s)
        for f, p in cells
        for s in range(config.estimation_seeds)
    ]
    _run("estimation", phase1, store, config, show_progress)
    rows1 = {j.key: store.rows[j.key] for j in phase1 if j.key in store}
    population = population_table(config, [rows1[j.key] for j in phase1 if j.key in rows1])
    phase2, closed = [], []
    for f, p in cells:
        cell = population[f][p]
        if cell["drives"] == 0:
            continue  # every phase-1 drive failed: no α̂, no phase 2 (reported)
        alphas = tuple((e, cell["estimators"][e]["personalized"]) for e in config.estimators)
        for s in range(config.warning_seeds):
            seed = config.warning_first_seed + s
            phase2.append(PopulationJob("warning", f, p, seed, "", alphas, cell["adaptive_threshold"]))
            if s < config.closed_loop_seeds and responds(p):
                closed += [
                    PopulationJob("closed_loop", f, p, seed, system, alphas, cell["adaptive_threshold"])
                    for system in CLOSED_LOOP_SYSTEMS[1:]
                ]
    _run("warnings", phase2, store, config, show_progress)
    _run("closed loop", closed, store, config, show_progress)
    digests = {f: file_digest(path) for f, path in config.warning_policies.items()}  # a new model: new episodes
    learned = [
        PopulationJob("learned", j.family, j.persona, j.seed, digests[j.family])
        for j in phase2
        if j.family in config.warning_policies
    ]
    _run("learned policy", learned, store, config, show_progress)
    expected = [j.key for j in phase1 + phase2 + closed + learned]
    rows = [store.rows[k] for k in expected if k in store]
    summary = summarise_population(config, rows, population)
    summary["failed_episodes"] = [{"key": e["key"], "seed": e["seed"], "error": e["error"]} for e in store.errors()]
    summary["ignored_rows"] = {"other_config": store.foreign_rows, "quarantined_lines": store.quarantined}
    write_population_outputs(out, summary, config)
    return summary


def file_digest(path: str) -> str:
    """A short content hash of a file (the learned episodes' key names the model they were made with)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def population_table(config: PopulationConfig, rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per family × persona: the pooled α̂ of each estimator and the adaptive threshold θ_d.

    Per estimator the α̂ the warning uses (after the cold-start rule), the estimate, the 90 % interval and
    the determined steps; θ_d from Youden's J over the persona's phase-1 steps.
    """
    out: dict[str, dict[str, Any]] = {f: {} for f in config.families}
    for f in config.families:
        for p in config.personas:
            mine = sorted((r for r in rows if r["family"] == f and r["persona"] == p), key=lambda r: r["seed"])
            cell: dict[str, Any] = {"drives": len(mine), "estimators": {}}
            for name in config.estimators:
                estimator = make_estimator(config.warning_config.replace(estimator=name))
                pooled = DriverProfile()
                for r in mine:
                    pooled.merge(DriverProfile.from_dict(r["estimators"][name]["profile"]))
                lo, hi = estimator.interval(pooled) if hasattr(estimator, "interval") else (math.nan, math.nan)
                cell["estimators"][name] = {
                    "personalized": round(float(estimator.personalized(pooled)), 6),
                    "estimate": float(estimator.estimate(pooled)),
                    "interval_90": [float(lo), float(hi)],
                    "determined_steps": pooled.count(),
                }
            labels = [
                deceleration_label(
                    r["acceleration_mps2"], r["time_s"], config.adaptive_deceleration_mps2, config.adaptive_horizon_s
                )
                for r in mine
            ]
            theta = adaptive_threshold([r["baseline_signal"] for r in mine], labels, config.warning_config.threshold)
            cell["adaptive_threshold"] = float(f"{theta:.6g}")
            cell["label_positive_steps"] = int(sum(x.sum() for x in labels))
            cell["steps"] = int(sum(len(x) for x in labels))
            out[f][p] = cell
    return out


def _episodes(config: PopulationConfig, rows: list[dict[str, Any]], system: str) -> list[Episode]:
    """Each phase-2 row as the sweep's episode of ``system``.

    Adaptive: the baseline signal scaled by R_thr/θ_d, so that its default threshold is R_thr and one global
    scale sweeps every persona's own threshold.
    """
    out = []
    for r in rows:
        s = r["series"]
        if system == "ttc":
            out.append(Episode(s["ttc_s"], s["wanted"], s["time_s"], below=True))
        elif system == "baseline":
            out.append(Episode(s["baseline_signal"], s["wanted"], s["time_s"]))
        elif system == "adaptive":
            scale = config.warning_config.threshold / r["adaptive_threshold"]
            out.append(Episode(np.asarray(s["baseline_signal"]) * scale, s["wanted"], s["time_s"]))
        else:
            name = config.warning_estimator if system == "personalized" else system.split("-", 1)[1]
            out.append(Episode(s["personalized_signal"][name], s["wanted"], s["time_s"]))
    return out


def _thresholds(config: PopulationConfig, system: str) -> tuple[np.ndarray, float]:
    """A system's sweep and its default threshold (in the sweep)."""
    if system == "ttc":
        default = config.warning_config.ttc_threshold_s
        grid = np.unique(np.append(np.linspace(0.1, config.ttc_sweep_max_s, config.sweep_points), default))
        return grid, default
    default = config.warning_config.threshold
    grid = np.unique(np.append(log_thresholds(default, config.sweep_decades, config.sweep_points), default))
    return grid, default


def _compact(points: list[dict]) -> list[dict]:
    return [{k: p[k] for k in ("threshold", "fn_rate", "fp_rate", "n")} for p in points]


def best_fn_at(points: list[dict], fp_rate: float) -> float:
    """The lowest FN rate a curve reaches with an FP rate no higher than ``fp_rate`` (NaN if none)."""
    ok = [p["fn_rate"] for p in points if not math.isnan(p["fp_rate"]) and p["fp_rate"] <= fp_rate + 1e-12]
    ok = [x for x in ok if not math.isnan(x)]
    return min(ok) if ok else math.nan


def dominated_by(point: dict, curve: list[dict]) -> bool:
    """Whether some threshold of ``curve`` is at least as good as ``point`` in both rates and better in one."""
    fn, fp = point["fn_rate"], point["fp_rate"]
    for q in curve:
        if math.isnan(q["fn_rate"]) or math.isnan(q["fp_rate"]):
            continue
        if q["fn_rate"] <= fn and q["fp_rate"] <= fp and (q["fn_rate"] < fn or q["fp_rate"] < fp):
            return True
    return False


def curve_dominates(mine: list[dict], other: list[dict]) -> bool:
    """Whether every point of ``other`` is matched or beaten by some point of ``mine`` (both rates ≤)."""
    good = [q for q in mine if not (math.isnan(q["fn_rate"]) or math.isnan(q["fp_rate"]))]
    for p in other:
        if math.isnan(p["fn_rate"]) or math.isnan(p["fp_rate"]):
            continue
        if not any(q["fn_rate"] <= p["fn_rate"] + 1e-12 and q["fp_rate"] <= p["fp_rate"] + 1e-12 for q in good):
            return False
    return True


def summarise_population(
    config: PopulationConfig, rows: list[dict[str, Any]], population: dict[str, dict[str, Any]] | None = None
) -> dict[str, Any]:
    """The summary (schema 2) of the rows of all phases.

    ``population``: :func:`population_table` of phase 1, if already made.
    """
    phase1 = [r for r in rows if r["phase"] == "estimation"]
    phase2 = [r for r in rows if r["phase"] == "warning"]
    closed = [r for r in rows if r["phase"] == "closed_loop"]
    systems = system_names(config)
    summary: dict[str, Any] = {
        "schema": SCHEMA,
        "protocol": "population",
        "families": list(config.families),
        "personas": list(config.personas),
        "systems": systems,
        "warning_estimator": config.warning_estimator,
        "population": {FAMILY_NAMES.get(f, f): v for f, v in (population or population_table(config, phase1)).items()},
        "warnings": {},
        "roc": {},
        "comparison": {},
        "lead_time": {},
        "closed_loop": {},
        "episodes": len(rows),
        "config": config.protocol_dict(),
        "fingerprint": config.fingerprint(),
    }
    for f in config.families:
        fname = FAMILY_NAMES.get(f, f)
        mine = sorted((r for r in phase2 if r["family"] == f), key=lambda r: (r["persona"], r["seed"]))
        groups = {p: [r for r in mine if r["persona"] == p] for p in config.personas}
        groups = {p: g for p, g in groups.items() if g}
        summary["warnings"][fname] = _default_tables(config, systems, groups)
        tests = [r for r in mine if not by_construction(r["persona"])]
        summary["roc"][fname] = _roc(config, systems, groups, {"pooled": mine, "pooled_tests": tests})
        summary["comparison"][fname] = {
            scope: _comparison(config, systems, scoped) for scope, scoped in (("pooled", mine), ("pooled_tests", tests))
        }
        summary["lead_time"][fname] = _lead_times(config, systems, groups, mine)
        summary["closed_loop"][fname] = _closed_loop(config, groups, [r for r in closed if r["family"] == f])
        policy_rows = [r for r in rows if r["phase"] == "learned" and r["family"] == f]
        if policy_rows:
            _add_learned(config, summary, fname, policy_rows, {"pooled": mine, "pooled_tests": tests})
    return summary


def _learned_counts(rows: list[dict], level: str) -> dict[str, Any]:
    """Confusion counts and rates of the learned policy's recorded warnings (episode or step level)."""
    episodes = [
        Episode(np.asarray(r["series"]["warned"], float), r["series"]["wanted"], np.arange(r["steps"])) for r in rows
    ]
    point = sweep(episodes, [0.5], level)[0]
    return {k: point[k] for k in ("tp", "fp", "fn", "tn", "fn_rate", "fp_rate", "n")}


def _add_learned(config: PopulationConfig, summary: dict, fname: str, rows: list[dict], scopes: dict) -> None:
    """The learned warning policy as one more system.

    Per persona tables, its operating point against every other system's curve (pooled scopes, both
    levels; ``fn_gap`` positive: that system's thresholds cannot match it) and its closed-loop counts.
    """
    by_persona: dict[str, list[dict]] = {}
    for r in sorted(rows, key=lambda r: (r["persona"], r["seed"])):
        by_persona.setdefault(r["persona"], []).append(r)
    for p, g in by_persona.items():
        ep, st = _learned_counts(g, "episode"), _learned_counts(g, "step")
        summary["warnings"][fname].setdefault(p, {})["learned"] = {
            **{k: ep[k] for k in ("tp", "fp", "fn", "tn", "fn_rate", "fp_rate")},
            "fn_rate_ci95": wilson_interval(ep["fn"], ep["tp"] + ep["fn"]),
            "fp_rate_ci95": wilson_interval(ep["fp"], ep["fp"] + ep["tn"]),
            "steps": {k: st[k] for k in ("tp", "fp", "fn", "tn")},
        }
        n = len(g)
        totals = {k: sum(r[k] for r in g) for k in ("crashes", "ttc_below_1s", "hard_brakes", "warnings")}
        summary["closed_loop"][fname].setdefault(p, {})["learned"] = {
            "episodes": n,
            **{k: totals[k] for k in ("crashes", "ttc_below_1s", "hard_brakes")},
            **{f"{k}_per_100": 100.0 * totals[k] / n for k in ("crashes", "ttc_below_1s", "hard_brakes")},
            "warnings_per_episode": totals["warnings"] / n,
            "redriven": True,
        }
    for scope, scope_rows in scopes.items():
        keys = {(r["persona"], r["seed"]) for r in scope_rows}
        mine = [r for r in rows if (r["persona"], r["seed"]) in keys]
        for level in ("episode", "step"):
            point = _learned_counts(mine, level)
            against = {}
            for system in summary["systems"]:
                curve = summary["roc"][fname][system][scope][level]
                against[system] = {
                    "fn_gap": best_fn_at(curve, point["fp_rate"]) - point["fn_rate"],
                    "learned_beats_every_threshold": not dominated_by(point, curve),
                }
            summary["comparison"][fname][scope][level]["learned"] = {
                "point": {k: point[k] for k in ("fn_rate", "fp_rate", "n")},
                "against": against,
            }


def _default_tables(config: PopulationConfig, systems: list[str], groups: dict[str, list[dict]]) -> dict:
    """Per persona × system at the default operating point: episode TP/FP/FN/TN, rates with Wilson CIs, steps."""
    out: dict[str, Any] = {}
    for p, g in groups.items():
        out[p] = {}
        for system in systems:
            threshold = _thresholds(config, system)[1]
            ep = sweep(_episodes(config, g, system), [threshold])[0]
            st = sweep(_episodes(config, g, system), [threshold], level="step")[0]
            wanted, unwanted = ep["tp"] + ep["fn"], ep["fp"] + ep["tn"]
            out[p][system] = {
                **{k: ep[k] for k in ("tp", "fp", "fn", "tn")},
                "fn_rate": ep["fn_rate"],
                "fp_rate": ep["fp_rate"],
                "fn_rate_ci95": wilson_interval(ep["fn"], wanted),
                "fp_rate_ci95": wilson_interval(ep["fp"], unwanted),
                "steps": {k: st[k] for k in ("tp", "fp", "fn", "tn")},
            }
    return out


def _roc(
    config: PopulationConfig, systems: list[str], groups: dict[str, list[dict]], pooled: dict[str, list[dict]]
) -> dict:
    """Per system: per persona and pooled (one global threshold), episode- and step-level sweeps.

    ``pooled`` is every persona; ``pooled_tests`` leaves out the personas whose wish is the personalized
    formula itself (see :func:`by_construction`).
    """
    out: dict[str, Any] = {}
    for system in systems:
        grid, default = _thresholds(config, system)
        out[system] = {"default_threshold": default}
        for name, g in [*groups.items(), *pooled.items()]:
            eps = _episodes(config, g, system)
            out[system][name] = {"episode": _compact(sweep(eps, grid)), "step": _compact(sweep(eps, grid, "step"))}
    return out


def by_construction(persona: str) -> bool:
    """Whether the persona's wish for a warning is the personalized formula at its own α.

    True for a clean Risk Maps driver (the estimators' own planner): with α̂ = α its personalized warning
    *is* its ground truth.
    """
    return isinstance(make_driver(persona), RiskMapsDriver)


def _comparison(config: PopulationConfig, systems: list[str], rows: list[dict]) -> dict:
    """The decisive comparison on the pooled population, with bootstrap CIs over seeds.

    The personalized default operating point against every threshold of each other system (episode and
    step level).

    ``fn_gap`` = (the other system's lowest FN rate at an FP rate no higher than personalized's) − personalized's
    FN rate: positive means no threshold of the other system matches the personalized warning.
    ``default_beats_every_threshold``: no threshold of the other system is at least as good in both rates and
    better in one; its bootstrap share is how often that holds over resampled seeds.
    """
    seeds = sorted({r["seed"] for r in rows})
    seed_of = np.searchsorted(seeds, [r["seed"] for r in rows])
    rng = np.random.default_rng(config.bootstrap_seed)
    resamples = [rng.integers(0, len(seeds), len(seeds)) for _ in range(config.bootstrap_resamples)]
    out: dict[str, Any] = {}
    for level in ("episode", "step"):
        per_seed = {}  # system -> (seeds, thresholds, 4): the confusion counts of each seed's episodes
        for system in systems:
            grid = _thresholds(config, system)[0]
            counts = confusion(_episodes(config, rows, system), grid, level)
            per_seed[system] = np.stack([counts[seed_of == k].sum(0) for k in range(len(seeds))])
        grids = {system: _thresholds(config, system)[0] for system in systems}
        default_index = int(np.argmin(np.abs(np.log(grids["personalized"] / config.warning_config.threshold))))
        compare = functools.partial(_compare, per_seed, grids, default_index)

        everything = np.arange(len(seeds))
        point = rates(per_seed["personalized"].sum(0), grids["personalized"])[default_index]
        out[level] = {"personalized_default": {k: point[k] for k in ("threshold", "fn_rate", "fp_rate", "n")}}
        for other in systems[1:]:
            gap, undominated, dominates = compare(everything, other)
            boot = [compare(idx, other) for idx in resamples]
            gaps = np.array([b[0] for b in boot], dtype=float)
            gaps = gaps[~np.isnan(gaps)]
            out[level][other] = {
                "fn_gap": gap,
                "fn_gap_ci95": [float(x) for x in np.quantile(gaps, [0.025, 0.975])] if len(gaps) else [math.nan] * 2,
                "default_beats_every_threshold": undominated,
                "default_beats_every_threshold_bootstrap_share": float(np.mean([b[1] for b in boot]))
                if boot
                else math.nan,
                "curve_dominates": dominates,
                "curve_dominates_bootstrap_share": float(np.mean([b[2] for b in boot])) if boot else math.nan,
            }
    return out


def _compare(
    per_seed: dict[str, np.ndarray], grids: dict[str, np.ndarray], default_index: int, chosen: np.ndarray, other: str
) -> tuple[float, bool, bool]:
    """On the seeds ``chosen``: (FN gap, personalized default undominated by ``other``, curve dominance)."""
    mine_curve = rates(per_seed["personalized"][chosen].sum(0), grids["personalized"])
    theirs = rates(per_seed[other][chosen].sum(0), grids[other])
    mine = mine_curve[default_index]
    gap = best_fn_at(theirs, mine["fp_rate"]) - mine["fn_rate"]
    return gap, not dominated_by(mine, theirs), curve_dominates(mine_curve, theirs)


def _first_warnings(config: PopulationConfig, system: str, rows: list[dict]) -> list[tuple[float, float] | None]:
    grid_default = _thresholds(config, system)[1]
    out = []
    for r, e in zip(rows, _episodes(config, rows, system), strict=True):
        out.append(lead_times(e.warns(grid_default), e.wanted, e.time_s, r["conflict_time_s"]))
    return out


def _mean_ci(values: list[float], config: PopulationConfig) -> dict[str, Any]:
    v = np.asarray(values, dtype=float)
    if not len(v):
        return {"n": 0, "mean_s": math.nan, "ci95": [math.nan, math.nan]}
    ci = bootstrap_ci(lambda idx: float(v[idx].mean()), len(v), config.bootstrap_resamples, config.bootstrap_seed)
    return {"n": len(v), "mean_s": float(v.mean()), "ci95": list(ci)}


def _lead_times(config: PopulationConfig, systems: list[str], groups: dict[str, list[dict]], rows: list[dict]) -> dict:
    """Lead times per system × persona (and pooled) at the default operating points.

    lead = first wanted − first warning, and time before the conflict (min TTC or crash) − first warning,
    means with bootstrap 95 % CIs; plus the paired difference of the times before the conflict,
    personalized − baseline, on the episodes where both warned.
    """
    out: dict[str, Any] = {}
    for system in systems:
        out[system] = {}
        for name, g in [*groups.items(), ("pooled", rows)]:
            pairs = [x for x in _first_warnings(config, system, g) if x is not None]
            out[system][name] = {
                "lead": {**_mean_ci([a for a, _ in pairs], config), "values": [round(a, 3) for a, _ in pairs]},
                "before_conflict": _mean_ci([b for _, b in pairs], config),
            }
    earlier = [  # personalized's time before the conflict minus the baseline's, where both warned
        p[1] - b[1]
        for p, b in zip(
            _first_warnings(config, "personalized", rows), _first_warnings(config, "baseline", rows), strict=True
        )
        if p is not None and b is not None
    ]
    out["personalized_earlier_than_baseline"] = _mean_ci(earlier, config)
    return out


def _closed_loop(config: PopulationConfig, groups: dict[str, list[dict]], closed: list[dict]) -> dict:
    """Closed-loop outcomes per persona × system.

    Episodes, crashes, TTC < 1 s steps, hard brakes (also per 100 episodes) and warnings per episode.
    ``none`` and personas without a warning response use the open-loop drive (identical to a re-drive).
    """
    out: dict[str, Any] = {}
    for p, g in groups.items():
        g = g[: config.closed_loop_seeds]
        if not g:
            continue
        out[p] = {}
        for system in CLOSED_LOOP_SYSTEMS:
            if system != "none" and responds(p):
                counts = [r for r in closed if r["persona"] == p and r["system"] == system]
                counts = [{k: r[k] for k in ("crashes", "ttc_below_1s", "hard_brakes", "warnings")} for r in counts]
                redriven = True
            else:
                counts = [_open_loop_counts(config, r, system) for r in g]
                redriven = False
            n = len(counts)
            total = {k: sum(c[k] for c in counts) for k in ("crashes", "ttc_below_1s", "hard_brakes", "warnings")}
            out[p][system] = {
                "episodes": n,
                "crashes": total["crashes"],
                "ttc_below_1s": total["ttc_below_1s"],
                "hard_brakes": total["hard_brakes"],
                "crashes_per_100": 100.0 * total["crashes"] / n if n else math.nan,
                "ttc_below_1s_per_100": 100.0 * total["ttc_below_1s"] / n if n else math.nan,
                "hard_brakes_per_100": 100.0 * total["hard_brakes"] / n if n else math.nan,
                "warnings_per_episode": total["warnings"] / n if n else math.nan,
                "redriven": redriven,
            }
    return out


def _open_loop_counts(config: PopulationConfig, row: dict, system: str) -> dict[str, int]:
    s = row["series"]
    if system == "none":
        warned = np.zeros(len(s["time_s"]), dtype=bool)
    else:
        e = _episodes(config, [row], system)[0]
        warned = e.warns(_thresholds(config, system)[1])
    return closed_loop_counts(s["ttc_s"], s["acceleration_mps2"], warned, row["crashed"])
