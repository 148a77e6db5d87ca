"""Compare drivers on the same seeds of both families: ``python -m agents.compare --drivers ...``.

Drivers: any persona spec of ``riskwarn_env.drivers.make_driver`` (``risk_maps:<α>``, ``risk_maps:defensive``,
``hdm:normal+lag``, ...), ``idm``, ``constant`` (keeps its speed), ``random``
(seeded uniform actions) or the path of a trained SB3 model (``model.zip``, with its ``config.json``
beside it). Every driver runs inside ``RiskWarningObservation`` without ground truth, so the table
reports what the warning systems do with it and which risk factor the estimator reads from its driving.

Writes ``<out>.csv`` and ``<out>.md``: per env and driver the crash rate, mean speed, distance made,
RMS jerk, warnings per episode (steps warned) of each system, and the estimated α̂ (determined steps).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from agents.envs import make_env
from riskwarn_env.drivers import Driver, IDMDriver
from riskwarn_env.drivers.personas import make_driver
from riskwarn_env.envs.config import PAPER_ENV_IDS
from riskwarn_env.episode import run_episode
from riskwarn_env.registration import ENV_IDS
from riskwarn_env.risk.scene import Scene
from riskwarn_env.validation import ConfigError, check_choice, check_int
from riskwarn_env.warning.metrics import SYSTEMS

COLUMNS = (
    "env",
    "driver",
    "episodes",
    "crash_rate",
    "mean_speed_mps",
    "distance_m",
    "rms_jerk_mps3",
    *(f"{s}_warnings" for s in SYSTEMS),
    "return",
    "risk_factor_est",
)


class ConstantSpeedDriver(Driver):
    """Keeps its speed (decides 0 m/s² every step)."""

    def decide(self, scene: Scene) -> float:
        return 0.0


class Policy:
    """A driver spec made runnable: a :class:`Driver`, or a policy on the (flat) observation."""

    def __init__(self, spec: str) -> None:
        self.spec = spec
        self.observe_warnings = True
        self.model = None
        self.driver: Driver | None = None
        if ":" in spec and not spec.endswith(".zip"):  # any persona spec, e.g. risk_maps:0.3, hdm:normal+lag
            self.driver = make_driver(spec)
        elif spec == "idm":
            self.driver = IDMDriver()
        elif spec == "constant":
            self.driver = ConstantSpeedDriver()
        elif spec == "random":
            pass
        elif spec.endswith(".zip"):
            from riskwarn_env.evaluation.saved_policy import load_policy

            self.model = load_policy(spec)  # applies the training's observation normalisation
            meta = self.model.config
            if not isinstance(meta.get("observe_warnings"), bool) or "algo" not in meta:
                raise ConfigError(f"model {spec}: no readable config.json with 'observe_warnings' beside it")
            self.observe_warnings = meta["observe_warnings"]
        else:
            raise ConfigError(
                f"unknown driver {spec!r}; use a persona spec (risk_maps:<alpha>, idm:normal, ...), idm, constant, "
                "random or a model.zip"
            )

    def runner(self, env) -> Any:
        """What :func:`run_episode` drives with: the driver, or a callable on observations."""
        if self.driver is not None:
            return self.driver
        if self.model is not None:
            return lambda obs: self.model.predict(obs, deterministic=True)[0]
        return lambda obs: env.action_space.sample()


def compare(
    drivers: list[str], env_ids: list[str], seeds: list[int], rows: list[dict[str, Any]] | None = None
) -> list[dict[str, Any]]:
    """The comparison rows (one per env × driver), appended to ``rows`` as each finishes.

    Every driver spec and env id is checked before anything runs; a failure later leaves the finished rows
    in ``rows``.
    """
    rows = [] if rows is None else rows
    for env_id in env_ids:
        check_choice("env id", env_id, ENV_IDS)
    policies = {spec: Policy(spec) for spec in drivers}
    for env_id in env_ids:
        for spec, policy in policies.items():
            env = make_env(env_id, observe_warnings=policy.observe_warnings)
            step_s = env.unwrapped.actuator.step_s
            per_ep = []
            for seed in seeds:
                episode = run_episode(env, policy.runner(env), seed=seed)
                first = next(episode)  # the reset (highway-env makes a new, unseeded action space there)
                env.action_space.seed(seed)
                steps = [first, *episode]
                infos = [s.info for s in steps[1:]]
                accs = np.array([i["acceleration_mps2"] for i in infos])
                jerk = np.diff(accs) / step_s if len(accs) > 1 else np.zeros(1)
                per_ep.append(
                    {
                        "crashed": infos[-1]["crashed"],
                        "speed": float(np.mean([i["speed"] for i in infos])),
                        "distance": float(steps[0].info["distance_to_goal_m"] - infos[-1]["distance_to_goal_m"]),
                        "jerk": float(np.sqrt(np.mean(jerk**2))),
                        "return": float(sum(s.reward for s in steps)),
                        **{system: sum(int(i[f"{system}_warning"]) for i in infos) for system in SYSTEMS},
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
                    **{f"{system}_warnings": float(np.mean([e[system] for e in per_ep])) for system in SYSTEMS},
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
    parser.add_argument("--envs", nargs="+", default=list(PAPER_ENV_IDS), help=f"env ids; any of {list(ENV_IDS)}")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--out", default="out/compare")
    args = parser.parse_args(argv)
    rows: list[dict[str, Any]] = []
    try:
        check_int("--seeds", args.seeds, 1)
        check_int("--first-seed", args.first_seed, 0)
        compare(args.drivers, args.envs, list(range(args.first_seed, args.first_seed + args.seeds)), rows)
    except BaseException as err:  # a bad spec, a crash or Ctrl-C: keep what finished
        if rows:
            write_tables(rows, args.out)
            print(f"agents.compare: wrote the {len(rows)} finished rows to {args.out}.csv/.md", file=sys.stderr)
        if isinstance(err, ConfigError):
            print(f"agents.compare: error: {err}", file=sys.stderr)
            return 2
        raise
    write_tables(rows, args.out)
    print(Path(args.out).with_suffix(".md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
