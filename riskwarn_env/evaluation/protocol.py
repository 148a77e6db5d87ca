"""``riskwarn evaluate``: the paper's two-phase protocol (Sect. IV) over seeded scenario families.

1. **Estimation**: every driver type drives every family over the same seeds; each estimator runs on the
   same drives; per type, the average of the per-episode estimates (determined steps; and all steps)
   with its difference to the truth and standard deviation: the paper's Table I. Optionally the same for
   a grid of continuous risk factors (MAE of α̂).
2. **Warnings**: with each type's α̂ (``warning_estimator``'s profile pooling all the type's phase-1
   drives) fixed, the personalized, baseline
   and TTC systems run on fresh seeds; per family × type × system the episode-level TP/FP/FN/TN, step
   counts, FN and FP rates with Wilson 95 % intervals, McNemar's test personalized vs baseline on the
   paired episodes, and lead times.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from riskwarn_env.evaluation.backends import Progress, run_jobs
from riskwarn_env.evaluation.config import EvaluationConfig
from riskwarn_env.evaluation.episodes import Job, run_job
from riskwarn_env.evaluation.report import write_outputs
from riskwarn_env.evaluation.stats import mcnemar_exact, wilson_interval
from riskwarn_env.evaluation.store import ResultStore
from riskwarn_env.registration import FAMILY_NAMES
from riskwarn_env.validation import ConfigError
from riskwarn_env.warning.estimators import DriverProfile, make_estimator
from riskwarn_env.warning.metrics import SYSTEMS

__all__ = ["evaluate"]


def _check_out_dir(config: EvaluationConfig, out: Path) -> None:
    """Write ``config.json`` (the config the rows were made with), or refuse a directory of another config.

    The rows carry the config's fingerprint too, so a deleted ``config.json`` never mixes results.
    """
    path = out / "config.json"
    protocol = json.loads(json.dumps(config.protocol_dict()))
    try:
        out.mkdir(parents=True, exist_ok=True)
        if path.exists():
            try:
                previous = json.loads(path.read_text())
            except (UnicodeDecodeError, json.JSONDecodeError):
                raise ConfigError(f"{path} is not a config written by riskwarn evaluate; delete it") from None
            if previous != protocol:
                raise ConfigError(f"{out} holds results of a different config; choose another --out or delete it")
        else:
            path.write_text(json.dumps(protocol, indent=2) + "\n")
    except OSError as err:
        raise ConfigError(f"cannot write to --out {str(out)!r}: {err.strerror or err}") from None


def _run_phase(
    label: str, jobs: list, store: ResultStore, config: Any, show_progress: bool, runner: Callable = run_job
) -> None:
    """Run the ``jobs`` not in ``store`` yet (each row stored as it arrives), with a progress bar."""
    todo = [j for j in jobs if j.key not in store]
    progress = Progress(label, len(todo)) if show_progress and todo else None
    try:
        run_jobs(
            todo,
            config,
            store.add,
            backend=config.backend,
            workers=config.workers,
            ray_address=config.ray_address,
            progress=progress,
            runner=runner,
        )
    finally:
        if progress is not None:
            progress.close()


def _stats(values: list[float], truth: float) -> dict[str, float | int]:
    v = np.array([x for x in values if not math.isnan(x)])
    if not len(v):
        return {"truth": truth, "mean": math.nan, "diff": math.nan, "std": math.nan, "n": 0}
    mean = float(v.mean())
    return {"truth": truth, "mean": mean, "diff": abs(mean - truth), "std": float(v.std()), "n": len(v)}


def pooled_risk_factor(config: EvaluationConfig, estimator: str, rows: list[dict]) -> float:
    """The estimator's α̂ from a profile pooling all ``rows`` (drives) of one driver: what phase 2 fixes."""
    pooled = DriverProfile()
    for r in rows:
        pooled.merge(DriverProfile.from_dict(r["estimators"][estimator]["profile"]))
    if not pooled.count():
        return math.nan
    est = make_estimator(config.warning_config.replace(estimator=estimator))
    return float(est.personalized(pooled))


def estimation_tables(config: EvaluationConfig, rows: list[dict]) -> dict[str, Any]:
    """Table I per estimator, per type over both families.

    ``mean``/``diff``/``std``/``n``: over the per-episode estimates (each drive's own α̂ from its
    determined steps; ``all_steps``: undetermined steps counting as α_norm). ``profile``: the α̂ of one
    profile pooling all the type's drives (the posterior pools the evidence) — the value phase 2 fixes.
    """
    out: dict[str, Any] = {}
    for name in config.estimators:
        table, table_all = {}, {}
        for dtype, truth in config.driver_types.items():
            mine = [r for r in rows if r["phase"] == "estimation" and r["driver_type"] == dtype]
            table[dtype] = _stats([r["estimators"][name]["risk_factor_est"] for r in mine], truth)
            table_all[dtype] = _stats([r["estimators"][name]["risk_factor_est_all"] for r in mine], truth)
            table[dtype]["profile"] = pooled_risk_factor(config, name, mine)
            table[dtype]["crashes"] = sum(r["crashed"] for r in mine)
        out[name] = {"determined_steps": table, "all_steps": table_all}
    return out


def continuous_table(config: EvaluationConfig, rows: list[dict]) -> dict[str, Any]:
    """MAE of α̂ per estimator over the continuous grid (and per α)."""
    mine = [r for r in rows if r["phase"] == "continuous"]
    out: dict[str, Any] = {}
    for name in config.estimators:
        by_alpha = {}
        for alpha in config.continuous_risk_factors:
            values = [r["estimators"][name]["risk_factor_est"] for r in mine if r["risk_factor"] == alpha]
            by_alpha[f"{alpha:g}"] = _stats(values, alpha)
        errors = [
            abs(r["estimators"][name]["risk_factor_est"] - r["risk_factor"])
            for r in mine
            if not math.isnan(r["estimators"][name]["risk_factor_est"])
        ]
        out[name] = {
            "mae": float(np.mean(errors)) if errors else math.nan,
            "n": len(errors),
            "by_risk_factor": by_alpha,
        }
    return out


def warning_tables(config: EvaluationConfig, rows: list[dict]) -> dict[str, Any]:
    """Episode-level confusion counts, rates with Wilson intervals, McNemar, step counts, lead times."""
    counts: dict[str, Any] = {}
    details: dict[str, Any] = {}
    for family in config.families:
        fname = FAMILY_NAMES[family]
        counts[fname], details[fname] = {}, {}
        for dtype in config.driver_types:
            mine = sorted(
                (r for r in rows if r["phase"] == "warning" and r["family"] == family and r["driver_type"] == dtype),
                key=lambda r: r["seed"],
            )
            c, d = {}, {}
            for system in SYSTEMS:
                outcomes = [r["episode"][f"{system}_outcome"] for r in mine]
                cell = {k: outcomes.count(k) for k in ("tp", "fp", "fn", "tn")}
                c[system] = cell
                wanted, unwanted = cell["tp"] + cell["fn"], cell["fp"] + cell["tn"]
                leads = [r["episode"][f"{system}_lead_time_s"] for r in mine]
                leads = [x for x in leads if not math.isnan(x)]
                d[system] = {
                    "fn_rate": cell["fn"] / wanted if wanted else math.nan,
                    "fn_rate_ci95": wilson_interval(cell["fn"], wanted),
                    "fp_rate": cell["fp"] / unwanted if unwanted else math.nan,
                    "fp_rate_ci95": wilson_interval(cell["fp"], unwanted),
                    "step_counts": {
                        k: int(sum(r["steps_counts"][f"{system}_{k}"] for r in mine)) for k in ("tp", "fp", "fn", "tn")
                    },
                    "lead_time_s_mean": float(np.mean(leads)) if leads else math.nan,
                    "lead_time_s_n": len(leads),
                }
            correct = {
                s: [r["episode"][f"{s}_outcome"] in ("tp", "tn") for r in mine] for s in ("personalized", "baseline")
            }
            b = sum(p and not q for p, q in zip(correct["personalized"], correct["baseline"], strict=True))
            cc = sum(q and not p for p, q in zip(correct["personalized"], correct["baseline"], strict=True))
            d["mcnemar_personalized_vs_baseline"] = {
                "personalized_only_correct": b,
                "baseline_only_correct": cc,
                "p_value": mcnemar_exact(b, cc),
            }
            d["episodes"] = len(mine)
            d["crashes"] = sum(r["crashed"] for r in mine)
            d["personalized_risk_factor"] = mine[0]["personalized_risk_factor"] if mine else math.nan
            counts[fname][dtype], details[fname][dtype] = c, d
    return {"counts": counts, "details": details}


def run_in_directory(config: Any, out: str | Path, body: Callable, show_progress: bool) -> dict[str, Any]:
    """Open ``out`` for ``config`` and run ``body(config, out, store, show_progress)`` there.

    Opening takes the directory's lock, reads the rows of the config's fingerprint and checks or writes
    ``config.json``; ``body`` is an evaluation's phases and outputs.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {str(out)!r} is a file, not a directory")
    with ResultStore(out, config.fingerprint()) as store:  # the lock first: one run per directory
        _check_out_dir(config, out)
        return body(config, out, store, show_progress)


def evaluate(config: EvaluationConfig, out: str | Path, *, show_progress: bool = True) -> dict[str, Any]:
    """Run (or resume) the protocol into ``out``; write ``summary.json``, ``episodes.csv``, ``report.md``."""
    return run_in_directory(config, out, _evaluate, show_progress)


def _evaluate(config: EvaluationConfig, out: Path, store: ResultStore, show_progress: bool) -> dict[str, Any]:
    families, types = config.families, config.driver_types
    phase1 = [
        Job("estimation", f, t, a, config.estimation_first_seed + s)
        for f in families
        for t, a in types.items()
        for s in range(config.seeds)
    ]
    phase1 += [
        Job("continuous", f, f"alpha={a:g}", a, config.estimation_first_seed + s)
        for f in families
        for a in config.continuous_risk_factors
        for s in range(config.continuous_seeds)
    ]
    _run_phase("estimation", phase1, store, config, show_progress)
    rows = sorted(store.rows.values(), key=lambda r: r["key"])  # completion order must not matter
    estimation = estimation_tables(config, rows)
    personalized = {t: estimation[config.warning_estimator]["determined_steps"][t]["profile"] for t in types}
    # a type without any determined estimation step (e.g. all its drives failed) has no α̂: no warning phase
    skipped = [t for t, a in personalized.items() if math.isnan(a)]
    phase2 = [
        Job("warning", f, t, a, config.warning_first_seed + s, round(float(personalized[t]), 6))
        for f in families
        for t, a in types.items()
        if t not in skipped
        for s in range(config.seeds)
    ]
    _run_phase("warnings", phase2, store, config, show_progress)
    rows = sorted(store.rows.values(), key=lambda r: r["key"])
    expected = {j.key for j in phase1 + phase2}
    rows = [r for r in rows if r["key"] in expected]
    summary = {
        "estimation": {
            t: {k: v for k, v in row.items() if k in ("truth", "mean", "diff", "std", "n")}
            for t, row in estimation[config.warning_estimator]["determined_steps"].items()
        },
        "warning_estimator": config.warning_estimator,
        "estimation_by_estimator": estimation,
        "personalized_risk_factors": personalized,
        "continuous": continuous_table(config, rows) if config.continuous_risk_factors else {},
        "warnings": None,
        "failed_episodes": [{"key": e["key"], "seed": e["seed"], "error": e["error"]} for e in store.errors()],
        "skipped_warning_phase": skipped,
        "ignored_rows": {"other_config": store.foreign_rows, "quarantined_lines": store.quarantined},
        "episodes": len(rows),
        "config": config.protocol_dict(),
        "fingerprint": config.fingerprint(),
    }
    tables = warning_tables(config, rows)
    summary["warnings"] = tables["counts"]
    summary["warning_details"] = tables["details"]
    write_outputs(out, summary, rows, config)
    return summary
