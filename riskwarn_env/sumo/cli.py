"""``riskwarn sumo SCENARIO ...``: run a SUMO scenario and write its recording (``riskwarn replay`` reads it)."""

from __future__ import annotations

import argparse
from typing import Any

from riskwarn_env.sumo.config import SumoConfig
from riskwarn_env.sumo.population import MODELS, parse_param
from riskwarn_env.sumo.scenarios import SCENARIOS
from riskwarn_env.sumo.simulation import simulate
from riskwarn_env.validation import ConfigError

__all__ = ["add_parser"]

SYSTEMS_UNDER_TEST = ("none", "personalized", "baseline", "ttc")
"""``riskwarn_env.sumo.cosim.SYSTEMS_UNDER_TEST`` (tested equal; the co-simulation is imported when it runs)."""
DEFAULT_EQUIPPED = 10
"""``riskwarn_env.sumo.cosim.DEFAULT_EQUIPPED`` (tested equal)."""


def add_parser(sub: Any) -> None:
    """Add ``riskwarn sumo`` to the subcommands ``sub``."""
    sp = sub.add_parser("sumo", help="run a SUMO scenario with SUMO's drivers; FCD + SSM recorded (the sumo extra)")
    sp.add_argument("scenario", choices=tuple(SCENARIOS), help="the scenario (docs/sumo.md)")
    sp.add_argument("--model", choices=tuple(MODELS), default="eidm", help="car-following model (default: eidm)")
    sp.add_argument("--vehicles", type=int, default=40, help="vehicles in the run, in [2, 5000] (default: 40)")
    sp.add_argument("--seconds", type=float, default=300.0, help="simulated time [s] (default: 300)")
    sp.add_argument("--seed", type=int, default=0, help="SUMO's --seed and the project's draws (default: 0)")
    sp.add_argument("--step-s", type=float, default=0.1, help="SUMO's step length [s] (default: 0.1)")
    sp.add_argument("--sigma", type=float, help="Krauss's driver imperfection for every driver (= --param sigma=X)")
    sp.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE|NAME=LOW:HIGH",
        help="override a population parameter (SUMO's name; a value or a uniform range); repeatable",
    )
    sp.add_argument("--driverstate", action="store_true", help="SUMO's driver state device (krauss, idm)")
    sp.add_argument("--no-ssm", action="store_true", help="do not record SUMO's SSM device")
    sp.add_argument(
        "--warn",
        choices=SYSTEMS_UNDER_TEST,
        help="co-simulation: this warning system watches the equipped drivers and ends their distractions "
        "(needs --driverstate; none: the same loop without warnings)",
    )
    sp.add_argument(
        "--equipped",
        type=int,
        default=DEFAULT_EQUIPPED,
        help=f"with --warn: equipped vehicles (default: {DEFAULT_EQUIPPED})",
    )
    sp.add_argument("--out", help="output directory (default: out/sumo-SCENARIO); refused if it holds another run")
    sp.set_defaults(func=run)


def _params(args: argparse.Namespace) -> dict[str, Any]:
    """``--param`` and ``--sigma`` as the population overrides; a parameter given twice is refused."""
    pairs = [parse_param(text) for text in args.param]
    if args.sigma is not None:
        pairs.append(("sigma", args.sigma))
    names = [name for name, _ in pairs]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ConfigError(f"population parameter(s) {twice} given twice (--param, --sigma): give each once")
    return dict(pairs)


def _report_missing(summary: dict[str, Any], vehicles: int) -> None:
    if summary["vehicles_departed"] < vehicles:
        print(
            f"note: only {summary['vehicles_departed']} of {vehicles} vehicles entered the network (SUMO found no "
            "room for the others in time: see sumo.log)"
        )


def run(args: argparse.Namespace) -> int:
    """Build the config from the flags, run it, print where the recording is."""
    params = _params(args)
    if args.warn is None and args.equipped != DEFAULT_EQUIPPED:
        raise ConfigError("--equipped is for the co-simulation: give --warn SYSTEM too")
    config = SumoConfig(
        scenario=args.scenario,
        model=args.model,
        vehicles=args.vehicles,
        seconds=args.seconds,
        seed=args.seed,
        step_s=args.step_s,
        params=params,
        driverstate=args.driverstate,
        ssm=not args.no_ssm,
    )
    out = args.out if args.out is not None else f"out/sumo-{args.scenario}"
    if args.warn is None:
        done = simulate(config, out)
    else:
        from riskwarn_env.sumo.cosim import cosimulate  # the warning systems: only when they run

        done = cosimulate(config, out, system=args.warn, equipped=args.equipped)
    summary = done.summary
    if done.reused:
        print(f"{done.out} holds this run already: nothing rerun")
    _report_missing(summary, config.vehicles)
    print(
        f"{summary['scenario']}: {summary['vehicles_departed']} vehicles, {config.seconds:g} s simulated in "
        f"{summary['wall_s']:g} s ({summary['real_time_factor']:g}x real time), "
        f"{summary['colliding_vehicles']} colliding vehicles"
    )
    if "cosim" in summary:
        counts = summary["cosim"]["counts"]["equipped"]
        print(
            f"{args.warn} warning on {args.equipped} equipped drivers: {counts['distractions']} distractions, "
            f"{counts['distractions_ended_by_warning']} ended by a warning; per 100 vehicle-km "
            f"{counts['hard_brakes_per_100km']:.1f} hard brakes, {counts['leader_conflicts_per_100km']:.1f} conflicts, "
            f"{counts['collisions_per_100km']:.1f} collisions (summary.json: every count)"
        )
    print(f"recording: {done.fcd_path}  (riskwarn replay {done.fcd_path} --out {done.out / 'replay'})")
    return 0
