"""The ``riskwarn`` command line.

Subcommands:
    riskmap   plan in a built-in demo scene and write its Risk Map picture (PNG) and plan summary (JSON).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from riskwarn_env.config_io import load_mapping
from riskwarn_env.risk.config import RiskMapsConfig, check_risk_factors
from riskwarn_env.risk.demo_scenes import DEMO_SCENES
from riskwarn_env.risk.risk_map import compute_risk_map
from riskwarn_env.validation import ConfigError, check_range

__all__ = ["main"]


def _riskmap(args: argparse.Namespace) -> int:
    from riskwarn_env.plotting import risk_map_figure

    alphas = check_risk_factors(args.risk_factor or [1.0, 0.04])
    check_range("--threshold", args.threshold, 0.0, None, lo_open=True)
    config = RiskMapsConfig.from_dict(load_mapping(args.planner_config, "--planner-config"))
    scene = DEMO_SCENES[args.scene]()
    maps = [compute_risk_map(scene, float(a), config) for a in alphas]
    fig = risk_map_figure(maps, threshold=args.threshold, title=f"demo scene: {args.scene}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=args.dpi)
    summary = {
        "scene": args.scene,
        "planner_config": config.to_dict(),
        "plans": [
            {
                "risk_factor": rm.risk_factor,
                "planned_acceleration_mps2": float(rm.plan.acceleration_mps2[0]),
                "constant_velocity_risk": float(rm.plan.constant_velocity_risk[0]),
                "planned_risk": float(rm.plan.risk[0, rm.plan.best_index[0]]),
                "warning": bool(rm.plan.constant_velocity_risk[0] > args.threshold),
            }
            for rm in maps
        ],
        "figure": str(out),
    }
    out.with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    for p in summary["plans"]:
        print(
            f"alpha={p['risk_factor']:.2f}  planned a={p['planned_acceleration_mps2']:+.1f} m/s^2  "
            f"R_cv={p['constant_velocity_risk']:.2e}  warning={p['warning']}"
        )
    print(f"wrote {out} and {out.with_suffix('.json')}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``riskwarn``."""
    parser = argparse.ArgumentParser(prog="riskwarn", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    rm = sub.add_parser("riskmap", help="Risk Map picture of a built-in demo scene")
    rm.add_argument("--scene", choices=sorted(DEMO_SCENES), default="following", help="demo scene (default: following)")
    rm.add_argument(
        "--risk-factor",
        type=float,
        action="append",
        help="risk factor α in (0, 1]; repeat for panels (default: 1.0 0.04)",
    )
    rm.add_argument("--threshold", type=float, default=1e-3, help="warning threshold R_thr (default: 1e-3)")
    rm.add_argument(
        "--planner-config",
        help="RiskMapsConfig overrides: YAML/JSON file (e.g. configs/risk_maps.yaml) or inline '{horizon_s: 5}'",
    )
    rm.add_argument("--out", default="riskmap.png", help="PNG path; a JSON summary is written beside it")
    rm.add_argument("--dpi", type=int, default=120)
    rm.set_defaults(func=_riskmap)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``riskwarn`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ConfigError as err:
        print(f"riskwarn: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
