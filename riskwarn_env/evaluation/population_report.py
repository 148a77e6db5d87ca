"""Outputs of the population evaluation: ``summary.json`` (schema 2), ``report.md`` and ``figures/``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from riskwarn_env.evaluation.population_config import CLOSED_LOOP_SYSTEMS, PopulationConfig
from riskwarn_env.evaluation.report import _atomic_write, _clean, _fmt

__all__ = ["population_figures", "population_markdown", "write_population_outputs"]

COLORS = {"personalized": "tab:orange", "baseline": "tab:blue", "adaptive": "tab:green", "ttc": "tab:red"}


def write_population_outputs(out: Path, summary: dict[str, Any], config: PopulationConfig) -> None:
    """Write ``summary.json`` and ``report.md`` (atomically), and the figures if configured."""
    _atomic_write(out / "summary.json", json.dumps(_clean(summary), indent=2) + "\n")
    _atomic_write(out / "report.md", population_markdown(summary, config))
    if config.figures:
        population_figures(out / "figures", summary)


def _rate(x: float, ci: list[float] | None = None) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.2f}" + (
        f" [{ci[0]:.2f}, {ci[1]:.2f}]" if ci and not any(v is None or math.isnan(v) for v in ci) else ""
    )


def population_markdown(summary: dict[str, Any], config: PopulationConfig) -> str:
    """The report's Markdown.

    Population, default operating points, the decisive comparison, lead times, closed loop, and which
    results hold by construction.
    """
    s = summary
    lines = [
        "# riskwarn evaluate — population report",
        "",
        f"Families: {', '.join(s['families'])}; {len(s['personas'])} personas; per family × persona "
        f"{config.estimation_seeds} estimation drives (seeds from {config.estimation_first_seed}), "
        f"{config.warning_seeds} warning drives (seeds from {config.warning_first_seed}, the same scenario "
        f"distribution), closed loop on the first {config.closed_loop_seeds} of them. Personalized = "
        f"`{s['warning_estimator']}` estimator. Episodes: {s['episodes']}; "
        f"failed: {len(s.get('failed_episodes', []))}.",
        "",
        "## Population: α̂ per persona (phase 1)",
        "",
        "| family | persona | "
        + " | ".join(f"{e} α̂ [90 % interval]" for e in config.estimators)
        + " | adaptive θ_d | label steps |",
        "|---|---|" + "---|" * len(config.estimators) + "---|---|",
    ]
    for fname, cells in s["population"].items():
        for p, cell in cells.items():
            ests = []
            for e in config.estimators:
                c = cell["estimators"].get(e, {})
                lo, hi = c.get("interval_90", [math.nan, math.nan])
                ests.append(f"{_fmt(c.get('personalized'))} [{_fmt(lo)}, {_fmt(hi)}]")
            lines.append(
                f"| {fname.split('/')[-1]} | `{p}` | "
                + " | ".join(ests)
                + f" | {cell['adaptive_threshold']:.2g} | {cell['label_positive_steps']}/{cell['steps']} |"
            )
    lines += [
        "",
        "## Warning errors at the default operating points (phase 2, episode level)",
        "",
        "FN rate = FN/(TP+FN), FP rate = FP/(FP+TN) against the driver's own wish; Wilson 95 % intervals. "
        "Personalized and baseline at R_thr = 1e-3, adaptive at each persona's θ_d, TTC at 2.1 s.",
        "",
    ]
    for fname, personas in s["warnings"].items():
        names = [*s["systems"], *(["learned"] if any("learned" in c for c in personas.values()) else [])]
        lines += [
            f"### {fname}",
            "",
            "| persona | " + " | ".join(f"{x} FN / FP" for x in names) + " |",
            "|---|" + "---|" * len(names),
        ]
        for p, systems in personas.items():
            cells = [
                f"{_rate(systems[x]['fn_rate'])} / {_rate(systems[x]['fp_rate'])}" if x in systems else "–"
                for x in names
            ]
            lines.append(f"| `{p}` | " + " | ".join(cells) + " |")
        lines.append("")
    lines += [
        "## The decisive comparison: does the personalized default beat every global threshold?",
        "",
        "Pooled population of each family, one global threshold per system. fn gap = the other system's lowest FN "
        "rate at an FP rate no higher than the personalized default's, minus the personalized FN rate (positive: no "
        f"threshold of the other system matches it), 95 % bootstrap CI over seeds ({config.bootstrap_resamples} "
        "resamples). 'beats every threshold': no threshold of the other system is as good in both rates and better in "
        "one (share of bootstrap resamples in brackets). 'curve dominates': every point of the other curve is matched "
        "by a point of the swept personalized curve.",
        "",
    ]
    scopes = {
        "pooled": "every persona",
        "pooled_tests": "without the clean Risk Maps personas, whose wish is the personalized formula itself",
    }
    for fname, by_scope in s["comparison"].items():
        for scope, levels in by_scope.items():
            for level, comp in levels.items():
                op = comp["personalized_default"]
                lines += [
                    f"**{fname}, {scopes[scope]}, {level} level** — personalized default: FN {_rate(op['fn_rate'])}, "
                    f"FP {_rate(op['fp_rate'])} (n = {op['n']})",
                    "",
                    "| against | fn gap [95 % CI] | beats every threshold (bootstrap share) "
                    "| curve dominates (share) |",
                    "|---|---|---|---|",
                ]
                for other, c in comp.items():
                    if other in ("personalized_default", "learned"):
                        continue
                    lines.append(
                        f"| {other} | {_rate(c['fn_gap'], c['fn_gap_ci95'])} | "
                        f"{'yes' if c['default_beats_every_threshold'] else 'no'} "
                        f"({_rate(c['default_beats_every_threshold_bootstrap_share'])}) | "
                        f"{'yes' if c['curve_dominates'] else 'no'} ({_rate(c['curve_dominates_bootstrap_share'])}) |"
                    )
                lines.append("")
                if "learned" in comp:
                    pt, vs = comp["learned"]["point"], comp["learned"]["against"]
                    gaps = "; ".join(
                        f"{x} {_rate(v['fn_gap'])}"
                        + (" (beats every threshold)" if v["learned_beats_every_threshold"] else "")
                        for x, v in vs.items()
                    )
                    lines += [
                        f"Learned warning policy: FN {_rate(pt['fn_rate'])}, FP {_rate(pt['fp_rate'])}; FN gap of the "
                        f"others at its FP: {gaps}.",
                        "",
                    ]
    lines += [
        "## Lead times (default operating points)",
        "",
        "lead = t(first wanted step) − t(first warning) (positive: the warning came first); before conflict = "
        "t(min TTC or crash) − t(first warning); episodes that wanted and got a warning; means with 95 % bootstrap "
        "CIs.",
        "",
        "| family | system | n | lead [s] | before conflict [s] |",
        "|---|---|---|---|---|",
    ]
    for fname, systems in s["lead_time"].items():
        for system, by in systems.items():
            if system == "personalized_earlier_than_baseline":
                continue
            pooled = by["pooled"]
            lines.append(
                f"| {fname} | {system} | {pooled['lead']['n']} | {_ci(pooled['lead'])} | "
                f"{_ci(pooled['before_conflict'])} |"
            )
    lines.append("")
    for fname, systems in s["lead_time"].items():
        e = systems["personalized_earlier_than_baseline"]
        lines.append(
            f"- {fname}: on the {e['n']} episodes where both warned, the personalized warning comes "
            f"{_ci(e)} s earlier than the baseline's (sibling paper arXiv 2410.03774: 1.55 s earlier than its "
            "baseline, on its own scenarios and drivers)."
        )
    lines += [
        "",
        "## Closed loop (personas hear one system; per 100 episodes)",
        "",
        "Only distracted personas react to a warning (it ends the distraction after 1 s); for the others the "
        "closed loop is the open-loop drive and only the warning counts differ.",
        "",
        "| family | persona | system | episodes | crashes | TTC < 1 s steps | hard brakes | warnings / episode |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for fname, personas in s["closed_loop"].items():
        for p, systems in personas.items():
            if not any(c["redriven"] for c in systems.values()):
                continue
            for system, c in systems.items():
                lines.append(
                    f"| {fname} | `{p}` | {system} | {c['episodes']} | {_fmt(c['crashes_per_100'], 0)} | "
                    f"{_fmt(c['ttc_below_1s_per_100'], 0)} | {_fmt(c['hard_brakes_per_100'], 0)} | "
                    f"{_fmt(c['warnings_per_episode'])} |"
                )
    lines += [
        "",
        "Warnings per episode of every persona (the annoyance side; open-loop drives):",
        "",
        "| family | persona | " + " | ".join(CLOSED_LOOP_SYSTEMS[1:]) + " |",
        "|---|---|" + "---|" * (len(CLOSED_LOOP_SYSTEMS) - 1),
    ]
    for fname, personas in s["closed_loop"].items():
        for p, systems in personas.items():
            cells = [_fmt(systems[x]["warnings_per_episode"]) if x in systems else "–" for x in CLOSED_LOOP_SYSTEMS[1:]]
            lines.append(f"| {fname} | `{p}` | " + " | ".join(cells) + " |")
    lines += [
        "",
        "## Which results hold by construction, and which test the method",
        "",
        "- **By construction**: a clean Risk Maps persona is the estimators' own planner; its wish is the "
        "personalized formula at its own α. Where its α̂ equals the truth, the personalized warning *is* its ground "
        "truth and its FN and FP are 0 by definition; the baseline's errors for it measure only how far its α is "
        "from 0.5.",
        "- **Tests of the method**: the IDM and HDM personas (their wish is their own model's braking demand, not "
        "a Risk Maps formula) and every imperfect persona (delay, noise, perception errors, distraction: the "
        "estimator must read them through behaviour it does not model exactly); the pooled comparison against "
        "every global threshold, the adaptive per-driver threshold and TTC; the lead times and the closed loop.",
        "- Phase 1 and phase 2 draw from the same scenario distribution on disjoint seeds; no condition was chosen "
        "after seeing these results. Scenario ranges and estimator settings were tuned on seeds ≥ 50000.",
        "",
    ]
    return "\n".join(lines)


def _ci(d: dict[str, Any]) -> str:
    m, ci = d.get("mean_s"), d.get("ci95") or [math.nan, math.nan]
    if m is None or (isinstance(m, float) and math.isnan(m)):
        return "–"
    return f"{m:+.2f} [{ci[0]:+.2f}, {ci[1]:+.2f}]" if ci[0] is not None and not math.isnan(ci[0]) else f"{m:+.2f}"


def population_figures(folder: Path, summary: dict[str, Any]) -> list[Path]:
    """The figures: per family the pooled ROC, the lead-time histograms, the closed-loop bars.

    ROC: FN vs FP rate of every system's sweep at episode and step level, default operating points marked.
    """
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for fname, systems in summary["roc"].items():
        short = fname.split("/")[-1]
        fig = Figure(figsize=(10, 8.5), layout="constrained")
        grid = fig.subplots(2, 2)
        panels = [
            (ax, scope, level)
            for row, scope in zip(grid, ("pooled", "pooled_tests"), strict=True)
            for ax, level in zip(row, ("episode", "step"), strict=True)
        ]
        for ax, scope, level in panels:
            for system, by in systems.items():
                pts = [p for p in by[scope][level] if p["fn_rate"] is not None and p["fp_rate"] is not None]
                pts = [p for p in pts if not (math.isnan(p["fn_rate"]) or math.isnan(p["fp_rate"]))]
                if not pts:
                    continue
                color = COLORS.get(system.split("-")[0], "0.5")
                style = "--" if system.startswith("personalized-") else "-"
                ax.plot(
                    [p["fp_rate"] for p in pts],
                    [p["fn_rate"] for p in pts],
                    style,
                    color=color,
                    label=system,
                    marker=".",
                    ms=3,
                )
                default = by["default_threshold"]
                op = min(pts, key=lambda p: abs(math.log(p["threshold"]) - math.log(default)))
                ax.plot(op["fp_rate"], op["fn_rate"], "o", color=color, ms=8, mec="k")
            learned = summary["comparison"][fname][scope][level].get("learned")
            if learned and learned["point"]["fp_rate"] is not None and learned["point"]["fn_rate"] is not None:
                pt = learned["point"]
                ax.plot(pt["fp_rate"], pt["fn_rate"], "*", color="k", ms=13, label="learned policy")
            ax.set_xlabel("FP rate")
            ax.set_ylabel("FN rate")
            ax.set_xlim(-0.02, 1.02)
            ax.set_ylim(-0.02, 1.02)
            who = "every persona" if scope == "pooled" else "no clean Risk Maps persona"
            ax.set_title(f"{level} level, {who} (● default point)", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"{fname}: threshold sweeps", fontsize=10)
        path = folder / f"roc-{short}.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    fig = Figure(figsize=(10, 3.8), layout="constrained")
    axes = fig.subplots(1, len(summary["lead_time"]), squeeze=False)[0]
    for ax, (fname, systems) in zip(axes, summary["lead_time"].items(), strict=True):
        for system, by in systems.items():
            if system == "personalized_earlier_than_baseline" or system.startswith("personalized-"):
                continue
            values = by["pooled"]["lead"]["values"]
            if values:
                ax.hist(
                    values,
                    bins=np.arange(-10, 10.5, 0.5),
                    histtype="step",
                    lw=1.5,
                    label=system,
                    color=COLORS.get(system, "0.5"),
                )
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("lead = t(first wanted) − t(first warning) [s]")
        ax.set_ylabel("episodes")
        ax.set_title(fname, fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    path = folder / "lead-times.png"
    fig.savefig(path, dpi=110)
    written.append(path)
    rows = [
        (f, p, c)
        for f, personas in summary["closed_loop"].items()
        for p, c in personas.items()
        if any(x["redriven"] for x in c.values())
    ]
    if rows:
        fig = Figure(figsize=(10, 1.6 + 1.4 * len(rows)), layout="constrained")
        axes = fig.subplots(len(rows), 1, squeeze=False)[:, 0]
        for ax, (fname, p, systems) in zip(axes, rows, strict=True):
            names = list(systems)
            x = np.arange(len(names))
            for k, (key, label) in enumerate(
                (
                    ("crashes_per_100", "crashes"),
                    ("ttc_below_1s_per_100", "TTC<1 s steps"),
                    ("hard_brakes_per_100", "hard brakes"),
                )
            ):
                ax.bar(x + (k - 1) * 0.27, [systems[n][key] for n in names], width=0.27, label=label)
            ax.set_xticks(x, [f"{n}\n{systems[n]['warnings_per_episode']:.1f} warn/ep" for n in names], fontsize=7)
            ax.set_ylabel("per 100 episodes", fontsize=8)
            ax.set_title(f"{fname}: {p}", fontsize=9)
            ax.legend(fontsize=7)
        path = folder / "closed-loop.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    return written
