"""SUMO as the recording source: its speed next to highway-env's, reading its FCD, and replaying it.

Measured side by side in one run (``--repeat`` interleaved rounds, median):

- **SUMO**: ``riskwarn_env.sumo.simulate`` of the ``following`` scenario (EIDM, ``--vehicles`` vehicles,
  ``--seconds`` simulated, seed 0, step 0.1 s) into a fresh directory, without and with the SSM device.
  Real-time factor = simulated s / wall s of SUMO's stepping loop (``summary.json``; what the issue's
  target is about) and of the whole ``simulate()`` call (network, routes, netconvert, moving the files);
  vehicle-steps/s = the FCD's rows / the loop's wall time.
- **highway-env**: stock ``highway-v0`` with as many vehicles on 2 lanes at SUMO's 10 Hz (simulation =
  policy frequency, IDLE action, no rendering; its IDM/MOBIL vehicles: the comparable scenario), and
  ``riskwarn/Following-v1`` driven by its built-in ``idm:normal`` driver (its own scenario: 3 vehicles,
  20 Hz frames). Vehicle-steps/s = Σ over frames of the vehicles on the road / wall s; resets not timed.
- **reading the FCD**: ``load_recording`` of the SUMO run's ``fcd.xml`` (rows = vehicle frames).
- **replay**: ``riskwarn replay``'s protocol on the first ``--egos`` tracks of that recording (robust
  estimator, decision step 0.2 s, process backend) with 1 and 2 workers, once each (each worker reads the
  recording once: included). Vehicle-seconds per wall second = decision steps/s × 0.2, SUMO's = its
  vehicle-steps/s × 0.1: the same unit, so the bottleneck is read off directly.

Usage: ``python benchmarks/bench_sumo.py [--vehicles 40] [--seconds 300] [--repeat 3] [--egos 6]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import highway_env  # noqa: F401  (registers highway-v0)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_info, write_result

import riskwarn_env  # noqa: F401  (registers the riskwarn ids)
from riskwarn_env.evaluation import evaluate
from riskwarn_env.evaluation.replay import RecordingReplayConfig
from riskwarn_env.recordings import load_recording
from riskwarn_env.sumo import simulate
from riskwarn_env.sumo.installation import versions

ROOT = Path(__file__).resolve().parents[1]
SUMO_STEP_S = 0.1
REPLAY_STEP_S = 0.2
"""The replay's decision step (``ReplayConfig``'s default)."""
TARGET_REAL_TIME_FACTOR = 50.0
"""The issue's target: SUMO makes the recordings at least this many times faster than real time."""


def sumo_run(vehicles: int, seconds: float, ssm: bool, out: Path) -> dict[str, Any]:
    """One fresh SUMO following run; its loop's and its whole call's speed."""
    config = {"scenario": "following", "model": "eidm", "vehicles": vehicles, "seconds": seconds, "seed": 0}
    start = time.perf_counter()
    run = simulate({**config, "ssm": ssm}, out)
    total_s = time.perf_counter() - start
    return {"loop_s": run.summary["wall_s"], "total_s": total_s, "fcd": run.fcd_path}


def highway_env_run(env_id: str, seconds: float, **make: Any) -> dict[str, float]:
    """Step ``env_id`` (IDLE / ignored action) for about ``seconds`` of wall time; vehicle-steps/s, frames/s."""
    env = gym.make(env_id, **make)
    env.reset(seed=0)
    frames_per_step = int(env.unwrapped.config["simulation_frequency"] // env.unwrapped.config["policy_frequency"])
    frame_s = 1.0 / env.unwrapped.config["simulation_frequency"]
    elapsed, frames, vehicle_frames, seed, vehicles = 0.0, 0, 0, 0, []
    action = 1 if env_id == "highway-v0" else env.action_space.sample()  # IDLE; the riskwarn env ignores it
    while elapsed < seconds:
        count = len(env.unwrapped.road.vehicles)
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - start
        frames += frames_per_step
        vehicle_frames += frames_per_step * count
        vehicles.append(count)
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
    env.close()
    return {
        "vehicle_steps_per_s": vehicle_frames / elapsed,
        "real_time_factor": frames * frame_s / elapsed,
        "vehicles_mean": sum(vehicles) / len(vehicles),
        "frame_s": frame_s,
    }


def highway_v0_config(vehicles: int) -> dict[str, Any]:
    """Stock highway-v0 as close to SUMO's following run as it goes: 2 lanes, the vehicles, 10 Hz, long episodes."""
    return {
        "lanes_count": 2,
        "vehicles_count": vehicles - 1,  # plus the ego
        "simulation_frequency": 10,
        "policy_frequency": 10,
        "duration": 10_000,
    }


def replay_run(fcd: Path, egos: int, workers: int, out: Path) -> dict[str, float]:
    """Replay the first ``egos`` tracks with ``workers`` workers from scratch; decision steps/s."""
    config = RecordingReplayConfig.from_dict(
        {"recording": str(fcd), "egos": {"first": egos}, "workers": workers, "backend": "process", "figures": False}
    )
    start = time.perf_counter()
    summary = evaluate(config, out, show_progress=False)
    wall_s = time.perf_counter() - start
    return {
        "wall_s": round(wall_s, 1),
        "decision_steps": summary.decision_steps,
        "decision_steps_per_s": round(summary.decision_steps / wall_s, 1),
        "vehicle_seconds_per_s": round(summary.decision_steps * REPLAY_STEP_S / wall_s, 1),
    }


def rounds(args: argparse.Namespace, tmp: Path) -> tuple[dict[str, list[float]], Path]:
    """The interleaved rounds of SUMO, highway-env and the reader; every sample, and the FCD to replay."""
    samples: dict[str, list[float]] = {}

    def add(key: str, value: float) -> None:
        samples.setdefault(key, []).append(value)

    for k in range(args.repeat):
        for ssm in (False, True):
            run = sumo_run(args.vehicles, args.seconds, ssm, tmp / f"sumo-{k}-{int(ssm)}")
            label = "sumo_ssm" if ssm else "sumo"
            add(f"{label}.real_time_factor", args.seconds / run["loop_s"])
            add(f"{label}.real_time_factor_whole_call", args.seconds / run["total_s"])
            if not ssm:
                fcd = run["fcd"]
        for label, (env_id, make) in {
            "highway_v0": ("highway-v0", {"config": highway_v0_config(args.vehicles)}),
            "following_v1": ("riskwarn/Following-v1", {"driver": "idm:normal"}),
        }.items():
            for key, value in highway_env_run(env_id, args.env_seconds, **make).items():
                add(f"{label}.{key}", value)
        start = time.perf_counter()
        recording = load_recording(fcd)
        add("load.wall_s", time.perf_counter() - start)
        rows = len(recording.t_s)
        add("load.rows", rows)
        for label in ("sumo", "sumo_ssm"):
            loop_s = args.seconds / samples[f"{label}.real_time_factor"][-1]
            add(f"{label}.vehicle_steps_per_s", rows / loop_s)
        print(f"round {k + 1}/{args.repeat}", {key: round(v[-1], 1) for key, v in samples.items()}, flush=True)
    return samples, fcd


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=300.0, help="simulated seconds of the SUMO run")
    parser.add_argument("--repeat", type=int, default=3, help="interleaved rounds (median)")
    parser.add_argument("--env-seconds", type=float, default=5.0, help="wall seconds per highway-env sample")
    parser.add_argument("--egos", type=int, default=6, help="tracks replayed (the first ones)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "sumo.json"))
    args = parser.parse_args()
    result: dict[str, Any] = {
        "benchmark": "sumo",
        "scenario": {"name": "following", "model": "eidm", "vehicles": args.vehicles, "seconds": args.seconds},
        "repeat": args.repeat,
    }
    with tempfile.TemporaryDirectory() as tmp:
        samples, fcd = rounds(args, Path(tmp))
        medians = {key: statistics.median(values) for key, values in samples.items()}
        result["fcd_megabytes"] = round(fcd.stat().st_size / 1e6, 1)
        result["replay"] = {"egos": args.egos, "step_s": REPLAY_STEP_S, "workers": {}}
        for workers in args.workers:
            timing = replay_run(fcd, args.egos, workers, Path(tmp) / f"replay-{workers}")
            result["replay"]["workers"][str(workers)] = timing
            print("replay", workers, timing, flush=True)
    for label in ("sumo", "sumo_ssm"):
        result[label] = {
            key: round(medians[f"{label}.{key}"], 1)
            for key in ("real_time_factor", "real_time_factor_whole_call", "vehicle_steps_per_s")
        }
        result[label]["vehicle_seconds_per_s"] = round(medians[f"{label}.vehicle_steps_per_s"] * SUMO_STEP_S, 1)
        result[label]["meets_target"] = medians[f"{label}.real_time_factor"] >= TARGET_REAL_TIME_FACTOR
    for label in ("highway_v0", "following_v1"):
        result[label] = {
            key: round(medians[f"{label}.{key}"], 3 if key == "frame_s" else 1)
            for key in ("vehicle_steps_per_s", "real_time_factor", "vehicles_mean", "frame_s")
        }
    result["load"] = {
        "rows": int(medians["load.rows"]),
        "wall_s": round(medians["load.wall_s"], 2),
        "rows_per_s": round(medians["load.rows"] / medians["load.wall_s"]),
    }
    best = max(t["vehicle_seconds_per_s"] for t in result["replay"]["workers"].values())
    result["replay_is_bottleneck"] = best < result["sumo_ssm"]["vehicle_seconds_per_s"]
    result["target_real_time_factor"] = TARGET_REAL_TIME_FACTOR
    result["sumo_versions"] = versions()
    result["machine"] = machine_info()
    print(f"wrote {write_result(args.out, result)}")


if __name__ == "__main__":
    main()
