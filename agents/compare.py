"""Compare drivers on the same seeds of both families: ``python -m agents.compare --drivers ...``.

Drivers: ``risk_maps:<α>`` (a Risk Maps driver), ``idm``, ``constant`` (keeps its speed), ``random``
(seeded uniform actions) or the path of a trained SB3 model (``model.zip``, with its ``config.json``
beside it). Every driver runs inside ``RiskWarningObservation`` without ground truth, so the table
reports what the warning systems do with it and which risk factor the estimator reads from its driving.

Writes ``<out>.csv`` and ``<out>.md``: per env and driver the crash rate, mean speed, distance made,
RMS jerk, warnings per episode (steps warned) of each system, and the estimated α̂ (determined steps).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from agents.envs import make_env
from riskwarn_env.action_mapping import acceleration_to_action
from riskwarn_env.drivers import IDMDriver, RiskMapsDriver
from riskwarn_env.registration import ENV_IDS
from riskwarn_env.validation import ConfigError

COLUMNS = (
    "env",
    "driver",
    "episodes",
    "crash_rate",
    "mean_speed_mps",
    "distance_m",
    "rms_jerk_mps3",
    "personalized_warnings",
    "baseline_warnings",
    "ttc_warnings",
    "return",
    "risk_factor_est",
)


class Policy:
    """A driver as ``act(env, obs) -> action``."""

    def __init__(self, spec: str) -> None:
        self.spec = spec
        self.observe_warnings = True
        self.model = None
        if spec.startswith("risk_maps:"):
            self.driver = RiskMapsDriver(float(spec.split(":", 1)[1]))
        elif spec == "idm":
            self.driver = IDMDriver()
        elif spec in ("constant", "random"):
            self.driver = None
        elif spec.endswith(".zip"):
            import stable_baselines3 as sb3

            path = Path(spec)
            if not path.exists():
                raise ConfigError(f"model {spec} does not exist")
            meta = json.loads((path.parent / "config.json").read_text())
            self.observe_warnings = meta["observe_warnings"]
            self.model = {"ppo": sb3.PPO, "sac": sb3.SAC}[meta["algo"]].load(path, device="cpu")
        else:
            raise ConfigError(f"unknown driver {spec!r}; use risk_maps:<alpha>, idm, constant, random or a model.zip")

    def act(self, env, obs: np.ndarray) -> np.ndarray:
        if self.model is not None:
            return self.model.predict(obs, deterministic=True)[0]
        if self.spec == "constant":
            return acceleration_to_action(0.0)
        if self.spec == "random":
            return env.action_space.sample()
        return self.driver.act(env.unwrapped.scene())


def compare(drivers: list[str], env_ids: list[str], seeds: list[int]) -> list[dict[str, Any]]:
    """The comparison rows (one per env × driver)."""
    rows = []
    for env_id in env_ids:
        for spec in drivers:
            policy = Policy(spec)
            env = make_env(env_id, observe_warnings=policy.observe_warnings)
            per_ep = []
            for seed in seeds:
                obs, info = env.reset(seed=seed)
                env.action_space.seed(seed)
                start_dist, speeds, accs, ret = info["distance_to_goal_m"], [], [], 0.0
                warned = {"warning": 0, "baseline_warning": 0, "ttc_warning": 0}
                while True:
                    obs, reward, terminated, truncated, info = env.step(policy.act(env, obs))
                    ret += reward
                    speeds.append(info["speed"])
                    accs.append(info["acceleration_mps2"])
                    for k in warned:
                        warned[k] += int(info[k])
                    if terminated or truncated:
                        break
                jerk = np.diff(accs) / 0.1 if len(accs) > 1 else np.zeros(1)
                per_ep.append(
                    {
                        "crashed": info["crashed"],
                        "speed": float(np.mean(speeds)),
                        "distance": float(start_dist - info["distance_to_goal_m"]),
                        "jerk": float(np.sqrt(np.mean(jerk**2))),
                        "return": ret,
                        **warned,
                    }
                )
            profile = env.get_wrapper_attr("profile")
            rows.append(
                {
                    "env": env_id,
                    "driver": spec,
                    "episodes": len(per_ep),
                    "crash_rate": float(np.mean([e["crashed"] for e in per_ep])),
                    "mean_speed_mps": float(np.mean([e["speed"] for e in per_ep])),
                    "distance_m": float(np.mean([e["distance"] for e in per_ep])),
                    "rms_jerk_mps3": float(np.mean([e["jerk"] for e in per_ep])),
                    "personalized_warnings": float(np.mean([e["warning"] for e in per_ep])),
                    "baseline_warnings": float(np.mean([e["baseline_warning"] for e in per_ep])),
                    "ttc_warnings": float(np.mean([e["ttc_warning"] for e in per_ep])),
                    "return": float(np.mean([e["return"] for e in per_ep])),
                    "risk_factor_est": profile.mean() if profile.count() else math.nan,
                }
            )
    return rows


def write_tables(rows: list[dict[str, Any]], out: str | Path) -> None:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.with_suffix(".csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)

    def cell(x: Any) -> str:
        return f"{x:.3g}" if isinstance(x, float) else str(x)

    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(cell(r[c]) for c in COLUMNS) + " |" for r in rows]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--drivers",
        nargs="+",
        default=["risk_maps:1.0", "risk_maps:0.5", "risk_maps:0.04", "idm", "constant", "random"],
    )
    parser.add_argument("--envs", nargs="+", default=list(ENV_IDS))
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--out", default="out/compare")
    args = parser.parse_args(argv)
    try:
        rows = compare(args.drivers, args.envs, list(range(args.first_seed, args.first_seed + args.seeds)))
    except ConfigError as err:
        print(f"agents.compare: error: {err}")
        return 2
    write_tables(rows, args.out)
    print(Path(args.out).with_suffix(".md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
