"""Run one SUMO scenario in this process (libsumo) and write its recording: FCD, SSM, collisions, summary.

:func:`simulate` validates everything, then builds the network and routes in a staging directory inside
``out``, runs SUMO step by step (applying the scenario's scripted events and an optional per-step hook, the
co-simulation's seam), and moves the finished files into ``out`` with ``summary.json`` last. An interrupted or
failed run leaves ``out`` as it was; an ``out`` holding a run of another config is refused, one holding this
config's finished run is returned as it is.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.metadata
import json
import os
import platform
import shutil
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from riskwarn_env.outputs import check_writable_directory, write_csv, write_json, write_text
from riskwarn_env.sumo import installation
from riskwarn_env.sumo.config import SumoConfig
from riskwarn_env.sumo.network import build_network
from riskwarn_env.sumo.population import Driver, draw_population
from riskwarn_env.sumo.scenarios import Departure, Event, Plan, plan_scenario
from riskwarn_env.validation import ConfigError

__all__ = ["FILES", "SSM_OPTIONS", "StepHook", "SumoRun", "simulate", "sumo_options"]

FILES = ("net.net.xml", "routes.rou.xml", "run.sumocfg", "population.csv", "events.json", "fcd.xml")
"""What every run writes (``ssm.xml`` with ``ssm``, ``collisions.xml``, ``sumo.log``; ``summary.json`` last)."""
SSM_OPTIONS = {
    "device.ssm.measures": "TTC DRAC PET",
    "device.ssm.thresholds": "10.0 0.5 5.0",
    "device.ssm.range": "50.0",
    "device.ssm.trajectories": "true",
}
"""The SSM device's settings: wide thresholds so that the cross-check sees every following pair's TTC series."""
SPEED_MODE_DEFAULT, SPEED_MODE_HARD_BRAKE = 31, 27
"""SUMO speed modes: all checks (default); all but the maximum-deceleration cap (a scripted hard brake)."""
LANE_CHANGE_MODE_DEFAULT, LANE_CHANGE_MODE_FORCED = 1621, 0
"""SUMO lane-change modes: the default; a TraCI change that ignores the gap (a scripted cut-in)."""
CUT_IN_GAP_M = (2.0, 20.0)
"""A cut-in goes in front of a follower in the target lane this far behind [m]."""
LANE_CHANGE_DURATION_S = 3.0
"""``--lanechange.duration``: lane changes take this long (continuous, not a jump between lanes) [s]."""
BRAKE_MIN_SPEED_MPS = 2.0
"""A scripted hard brake picks among the vehicles faster than this [m/s]."""

_IN_PROCESS = threading.Lock()
"""libsumo is one simulation per process (and the run changes the working directory and fds 1/2 while it starts)."""

StepHook = Callable[[ModuleType, float], None]
"""Called with (libsumo, time_s) before every step: the co-simulation's seam. A hook with a ``finish(directory)``
method is called once after the run: it writes its files into ``directory`` (moved into ``out`` with SUMO's) and
returns keys merged into ``summary.json`` (its ``fingerprint`` replaces the config's: a run a hook changed is not
the config's plain run)."""


@dataclasses.dataclass(frozen=True)
class SumoRun:
    """A finished run: its directory, config and ``summary.json``; ``fcd_path`` is the recording."""

    out: Path
    config: SumoConfig
    summary: dict[str, Any]
    reused: bool = False
    """Whether ``out`` held this config's finished run already (nothing was rerun)."""

    @property
    def fcd_path(self) -> Path:
        """The FCD recording (``riskwarn replay`` reads it)."""
        return self.out / "fcd.xml"

    @property
    def ssm_path(self) -> Path:
        """SUMO's SSM output (with ``ssm``)."""
        return self.out / "ssm.xml"


def sumo_options(config: SumoConfig) -> dict[str, str]:
    """SUMO's options of a run (written to ``run.sumocfg``; paths relative to it)."""
    options = {
        "net-file": "net.net.xml", "route-files": "routes.rou.xml",
        "begin": "0", "end": f"{config.seconds:g}", "step-length": f"{config.step_s:g}", "seed": str(config.seed),
        "fcd-output": "fcd.xml", "fcd-output.acceleration": "true", "fcd-output.max-leader-distance": "200",
        "collision-output": "collisions.xml", "collision.action": "remove", "collision.check-junctions": "true",
        "collision.mingap-factor": "0",
        "time-to-teleport": "-1", "lanechange.duration": f"{LANE_CHANGE_DURATION_S:g}",
        "no-step-log": "true", "aggregate-warnings": "5", "threads": "1", "xml-validation": "never",
    }  # fmt: skip
    if config.ssm:
        options |= {"device.ssm.probability": "1", "device.ssm.file": "ssm.xml", **SSM_OPTIONS}
    if config.driverstate:
        options["device.driverstate.probability"] = "1"
    return options


def _sumocfg(options: dict[str, str]) -> str:
    lines = "\n".join(f'    <{key} value="{value}"/>' for key, value in options.items())
    return f"<configuration>\n{lines}\n</configuration>\n"


def _insertion_order(departure: Departure) -> tuple[float, float]:
    """The order of the vehicles in the routes file: by time, then front to back.

    SUMO inserts in file order, and a vehicle put down ahead of one already on the road may find no safe gap,
    which holds back every vehicle after it (``departPos`` ``base`` counts as 0).
    """
    try:
        position_m = float(departure.position)
    except ValueError:
        position_m = 0.0
    return departure.depart_s, -position_m


def _routes_xml(plan: Plan, drivers: list[Driver]) -> str:
    vtypes = "\n".join(f"    {d.xml()}" for d in drivers)
    vehicles = "\n".join(f"    {d.xml()}" for d in sorted(plan.departures, key=_insertion_order))
    return f"<routes>\n{vtypes}\n{plan.routes_xml()}\n{vehicles}\n</routes>\n"


def _write_inputs(config: SumoConfig, staging: Path) -> tuple[Plan, list[Driver]]:
    rng = np.random.default_rng(config.seed)
    drivers = draw_population(
        config.model,
        config.vehicles,
        rng,
        driverstate=config.driverstate,
        overrides=config.params,
        action_step_s=config.step_s,
    )
    plan = plan_scenario(config.scenario, rng, config.vehicles, config.seconds, [d.vtype_id for d in drivers])
    build_network(plan.network, staging / "net.net.xml")
    write_text(staging / "routes.rou.xml", _routes_xml(plan, drivers))
    write_text(staging / "run.sumocfg", _sumocfg(sumo_options(config)))
    rows = [{"vehicle": dep.vehicle_id, **drv.row()} for dep, drv in zip(plan.departures, drivers, strict=True)]
    write_csv(staging / "population.csv", list(rows[0]), rows)
    return plan, drivers


class _Events:
    """Applies a plan's scripted events at their times and undoes their mode changes when they end."""

    def __init__(self, events: tuple[Event, ...]) -> None:
        self.pending = list(events)
        self.restores: list[tuple[float, str, str]] = []
        self.log: list[dict[str, Any]] = []

    def apply(self, ts: ModuleType, time_s: float) -> None:
        for t_end, vehicle, what in [r for r in self.restores if r[0] <= time_s + 1e-9]:
            self.restores.remove((t_end, vehicle, what))
            if vehicle in ts.vehicle.getIDList():
                (ts.vehicle.setSpeedMode if what == "speed" else ts.vehicle.setLaneChangeMode)(
                    vehicle, SPEED_MODE_DEFAULT if what == "speed" else LANE_CHANGE_MODE_DEFAULT
                )
        while self.pending and self.pending[0].time_s <= time_s + 1e-9:
            event = self.pending.pop(0)
            applied = (_brake if event.kind == "brake" else _cut_in)(ts, event)
            vehicle, duration_s = applied if applied is not None else (None, event.duration_s)
            if vehicle is not None:
                what = "speed" if event.kind == "brake" else "lane"
                self.restores.append((time_s + duration_s + 2.0, vehicle, what))
            detail = _detail(dataclasses.replace(event, duration_s=duration_s))
            self.log.append({"time_s": round(time_s, 6), "kind": event.kind, "vehicle": vehicle, **detail})


def _detail(event: Event) -> dict[str, float]:
    if event.kind == "brake":
        return {"acceleration_mps2": event.value, "duration_s": event.duration_s}
    return {"duration_s": event.duration_s}


def _brake(ts: ModuleType, event: Event) -> tuple[str, float] | None:
    candidates = sorted(v for v in ts.vehicle.getIDList() if ts.vehicle.getSpeed(v) > BRAKE_MIN_SPEED_MPS)
    if not candidates:
        return None
    vehicle = candidates[int(event.pick * len(candidates))]
    # SUMO ramps the speed to max(0, v + a·d) over d: a drop larger than the speed would brake more gently
    duration_s = min(event.duration_s, ts.vehicle.getSpeed(vehicle) / -event.value)
    ts.vehicle.setSpeedMode(vehicle, SPEED_MODE_HARD_BRAKE)
    ts.vehicle.setAcceleration(vehicle, event.value, duration_s)
    return vehicle, duration_s


def _cut_in(ts: ModuleType, event: Event) -> tuple[str, float] | None:
    lo, hi = CUT_IN_GAP_M
    candidates = []
    for vehicle in sorted(ts.vehicle.getIDList()):
        lane = ts.vehicle.getLaneIndex(vehicle)
        for direction, followers in ((-1, ts.vehicle.getRightFollowers), (1, ts.vehicle.getLeftFollowers)):
            if any(lo <= gap <= hi for _, gap in followers(vehicle)):
                candidates.append((vehicle, lane + direction))
    candidates = [(v, lane) for v, lane in candidates if 0 <= lane < 2]
    if not candidates:
        return None
    vehicle, lane = candidates[int(event.pick * len(candidates))]
    ts.vehicle.setLaneChangeMode(vehicle, LANE_CHANGE_MODE_FORCED)
    ts.vehicle.changeLane(vehicle, lane, event.duration_s)
    return vehicle, event.duration_s


@contextlib.contextmanager
def _console_to(path: Path) -> Any:
    """SUMO's console output (warnings on stderr, messages on stdout) into ``path``: libsumo prints from C++."""
    sys.stdout.flush(), sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with path.open("ab") as log:
        os.dup2(log.fileno(), 1), os.dup2(log.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved[0], 1), os.dup2(saved[1], 2)
            os.close(saved[0]), os.close(saved[1])


def _run_sumo(config: SumoConfig, staging: Path, plan: Plan, hook: StepHook | None) -> dict[str, Any]:
    """Step SUMO through the run in this process; the events' log and the run's counts."""
    ts = installation.libsumo()
    events = _Events(plan.events)
    started = time.perf_counter()
    with _console_to(staging / "sumo.log"):
        return _steps(ts, config, staging, plan, hook, events, started)


def _steps(
    ts: ModuleType,
    config: SumoConfig,
    staging: Path,
    plan: Plan,
    hook: StepHook | None,
    events: _Events,
    started: float,
) -> dict[str, Any]:
    steps = round(config.seconds / config.step_s)
    cwd = os.getcwd()
    os.chdir(staging)  # SUMO writes the paths it is given into every output's header: keep them relative
    try:
        ts.start([installation.binary("sumo"), "-c", "run.sumocfg"])
    finally:
        os.chdir(cwd)
    try:
        departed = arrived = collisions = 0
        for _ in range(steps):
            time_s = ts.simulation.getTime()
            events.apply(ts, time_s)
            if hook is not None:
                hook(ts, time_s)
            ts.simulationStep()
            departed += ts.simulation.getDepartedNumber()
            arrived += ts.simulation.getArrivedNumber()
            collisions += ts.simulation.getCollidingVehiclesNumber()
    finally:
        ts.close()
    wall_s = time.perf_counter() - started
    write_json(staging / "events.json", events.log)
    return {
        "steps": steps, "vehicles_departed": departed, "vehicles_arrived": arrived,
        "colliding_vehicles": collisions, "events": _event_counts(events.log),
        "wall_s": round(wall_s, 3), "real_time_factor": round(config.seconds / max(wall_s, 1e-9), 1),
    }  # fmt: skip


def _event_counts(log: list[dict[str, Any]]) -> dict[str, int]:
    kinds = sorted({e["kind"] for e in log})
    return {
        **{f"{k}_applied": sum(1 for e in log if e["kind"] == k and e["vehicle"]) for k in kinds},
        **{f"{k}_no_candidate": sum(1 for e in log if e["kind"] == k and not e["vehicle"]) for k in kinds},
    }


def _existing(out: Path, config: SumoConfig) -> SumoRun | None:
    """This config's finished run in ``out``; :class:`ConfigError` if ``out`` holds anything else."""
    summary_path = out / "summary.json"
    if summary_path.is_file():
        try:
            summary = json.loads(summary_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = {}
        if summary.get("fingerprint") == config.fingerprint:
            return _reusable(out, config, summary)
        raise ConfigError(
            f"--out {str(out)!r} holds a SUMO run of another config ({_differences(summary, config)}); "
            "choose another --out (nothing there was changed)"
        )
    foreign = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    if foreign:
        raise ConfigError(
            f"--out {str(out)!r} is not empty and holds no SUMO run ({foreign[:3]}); choose another --out"
        )
    return None


def _differences(summary: dict[str, Any], config: SumoConfig) -> str:
    """Which keys of ``config`` differ from the run in a ``summary.json`` (or why it cannot be read)."""
    theirs = summary.get("config")
    if not isinstance(theirs, dict):
        return "its summary.json cannot be read"
    ours = config.to_dict()
    parts = [f"{k}: {theirs.get(k)!r} there, {ours.get(k)!r} here" for k in sorted(ours) if ours[k] != theirs.get(k)]
    if "cosim" in summary:
        parts.append("it is a co-simulation")
    return "; ".join(parts) or "the same keys, another fingerprint"


def _reusable(out: Path, config: SumoConfig, summary: dict[str, Any]) -> SumoRun:
    """This config's finished run, if its files are all there and it was made by this SUMO."""
    missing = [name for name in FILES if not (out / name).is_file()]
    if config.ssm and not (out / "ssm.xml").is_file():
        missing.append("ssm.xml")
    if missing:
        raise ConfigError(
            f"--out {str(out)!r} holds this config's run with files missing ({missing}); choose another --out"
        )
    made_by, here = summary.get("versions", {}).get("libsumo"), installation.versions()["libsumo"]
    if made_by != here:
        raise ConfigError(
            f"--out {str(out)!r} holds this config's run made by SUMO {made_by}, not {here}; choose another --out"
        )
    return SumoRun(out, config, summary, reused=True)


def _versions() -> dict[str, str]:
    return {
        "riskwarn_env": importlib.metadata.version("riskwarn-env"),
        **installation.versions(),
        "python": platform.python_version(),
    }


def simulate(
    config: SumoConfig | dict[str, Any], out: str | os.PathLike[str], *, hook: StepHook | None = None
) -> SumoRun:
    """Run ``config`` in SUMO and write the recording into ``out`` (see the module docstring).

    Args:
        config: a :class:`SumoConfig` or a mapping of its keys.
        out: the output directory (created if missing; refused if it holds anything but this config's run).
        hook: called with (libsumo, time_s) before every step (the co-simulation of warnings).

    Raises:
        ConfigError: a bad key, an ``out`` that cannot be written or holds another run; SumoMissing: no SUMO.
    """
    config = config if isinstance(config, SumoConfig) else SumoConfig.from_dict(config)
    installation.binary("sumo")  # before touching out
    ts = installation.libsumo()
    if not _IN_PROCESS.acquire(blocking=False):
        raise ConfigError(_BUSY)
    try:
        if ts.simulation.isLoaded():
            raise ConfigError(_BUSY)
        out = check_writable_directory(out)
        _check_not_inside_a_run(out)
        _existing(out, config)  # refuse a foreign or another config's directory before the lock file goes in
        from riskwarn_env.evaluation.lock import DirectoryLock  # the evaluation package: not at riskwarn's start-up

        lock = DirectoryLock(out, "riskwarn sumo")  # one run per directory: two at once would mix their files
        try:
            return _simulate(config, out, hook)
        finally:
            lock.release()
    finally:
        _IN_PROCESS.release()


_BUSY = (
    "a SUMO simulation is already running in this process (libsumo runs one at a time): wait for it, "
    "close it (libsumo.close()), or run in another process"
)


def _check_not_inside_a_run(out: Path) -> None:
    """Refuse an ``out`` inside another SUMO run's directory (its files would be mixed with a second run's)."""
    for parent in out.resolve().parents:
        if (parent / "summary.json").is_file() and (parent / "run.sumocfg").is_file():
            raise ConfigError(f"--out {str(out)!r} is inside the SUMO run {str(parent)!r}; choose another --out")


def _simulate(config: SumoConfig, out: Path, hook: StepHook | None) -> SumoRun:
    done = _existing(out, config)
    if done is not None and hook is None:
        return done
    if done is not None:
        raise ConfigError(f"--out {str(out)!r} holds this config's run already; a co-simulation needs an empty --out")
    for stale in out.glob(".staging-*"):  # a killed run's (the lock says no other run is writing here)
        shutil.rmtree(stale, ignore_errors=True)
    staging = out / f".staging-{os.getpid()}"
    staging.mkdir()
    try:
        plan, _ = _write_inputs(config, staging)
        counts = _run_sumo(config, staging, plan, hook)
        finish = getattr(hook, "finish", None)
        extra = finish(staging) if callable(finish) else {}
        moved = _publish(staging, out)
        summary = {
            "config": config.to_dict(), "fingerprint": config.fingerprint, "scenario": plan.scenario,
            "speed_limit_mps": plan.network.speed_limit_mps, **counts,
            "versions": _versions(), "machine": {"platform": platform.platform(), "cpus": os.cpu_count()}, **extra,
        }  # fmt: skip
        try:
            write_json(out / "summary.json", summary)  # last: it marks the run finished
        except BaseException:
            _unpublish(out, moved)
            raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return SumoRun(out, config, summary)


def _publish(staging: Path, out: Path) -> list[str]:
    """Move the run's files into ``out`` (which held none of ours: :func:`_existing`); all or none."""
    moved: list[str] = []
    try:
        for path in sorted(staging.iterdir()):
            os.replace(path, out / path.name)
            moved.append(path.name)
    except BaseException:
        _unpublish(out, moved)
        raise
    return moved


def _unpublish(out: Path, names: list[str]) -> None:
    """Take back the files a failed or interrupted run had moved into ``out``."""
    for name in names:
        (out / name).unlink(missing_ok=True)
