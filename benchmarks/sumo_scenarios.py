"""What SUMO's scenarios make: traffic statistics per scenario × model from the runs' FCD (no warnings).

For every scenario of ``riskwarn_env.sumo.SCENARIOS`` and every model of ``MODELS`` (plus the string-unstable
IDM population of ``docs/sumo.md``: ``accel`` 0.7–1.0 m/s² on the ring), one seeded SUMO run (``--vehicles``,
``--seconds``), read back with ``load_recording``: mean speed, the share of vehicle-frames standing
(< 0.5 m/s), the speed's standard deviation, hard-braking onsets (< −3 m/s², ``hard_braking_onsets``) per
vehicle-hour, vehicle-km, colliding vehicles, the scripted events applied, and SUMO's wall time. Writes
``benchmarks/results/sumo_scenarios.json``; ``docs/sumo.md`` quotes it.

Usage: ``python benchmarks/sumo_scenarios.py [--vehicles 40] [--seconds 300] [--seed 0]``
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np
from _common import machine_info, write_result

from riskwarn_env.recordings import hard_braking_onsets, load_recording
from riskwarn_env.sumo import MODELS, SCENARIOS, simulate
from riskwarn_env.sumo.installation import versions

ROOT = Path(__file__).resolve().parents[1]
STANDING_MPS = 0.5
EXTRA = {("stop-and-go", "idm"): {"accel": [0.7, 1.0]}}
"""Populations beyond the defaults: the ring with string-unstable IDM drivers."""


def statistics(fcd: Path) -> dict[str, float]:
    """Traffic statistics of one run's recording."""
    recording = load_recording(fcd)
    speed = np.hypot(recording.vx_mps, recording.vy_mps)
    dt_s = 1.0 / recording.frame_rate_hz
    brakes = 0
    for track in recording:  # per track: its own acceleration series (a few dozen tracks)
        brakes += hard_braking_onsets(np.diff(track.speed_mps) / dt_s).size
    hours = speed.size * dt_s / 3600.0
    return {
        "vehicles": len(recording),
        "mean_speed_mps": round(float(speed.mean()), 3),
        "standing_share": round(float((speed < STANDING_MPS).mean()), 4),
        "speed_std_mps": round(float(speed.std()), 3),
        "hard_braking_per_vehicle_hour": round(brakes / hours, 2),
        "vehicle_km": round(float(speed.sum() * dt_s / 1000.0), 2),
    }


def run(scenario: str, model: str, params: dict[str, Any], args: argparse.Namespace, tmp: Path) -> dict[str, Any]:
    """One run and its statistics."""
    config = {"scenario": scenario, "model": model, "vehicles": args.vehicles, "seconds": args.seconds}
    out = tmp / f"{scenario}-{model}-{len(params)}"
    done = simulate({**config, "seed": args.seed, "params": params}, out)
    summary = done.summary
    return {
        "scenario": scenario, "model": model, "params": params, **statistics(done.fcd_path),
        "colliding_vehicles": summary["colliding_vehicles"], "events": summary["events"],
        "sumo_wall_s": summary["wall_s"], "real_time_factor": summary["real_time_factor"],
    }  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=300.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=str(ROOT / "benchmarks/results/sumo_scenarios.json"))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in SCENARIOS:
            for model in MODELS:
                for params in ({}, *([EXTRA[scenario, model]] if (scenario, model) in EXTRA else [])):
                    rows.append(run(scenario, model, params, args, Path(tmp)))
                    print({k: v for k, v in rows[-1].items() if k not in ("events",)})
    result = {"vehicles": args.vehicles, "seconds": args.seconds, "seed": args.seed, "runs": rows}
    result["machine"] = {**machine_info(), "sumo": versions()}
    write_result(args.out, result)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
