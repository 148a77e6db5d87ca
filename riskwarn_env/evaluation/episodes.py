"""One episode of each phase of the protocol, as a pure function of its job (picklable for any backend)."""

from __future__ import annotations

import dataclasses
import math
import traceback
from typing import Any

import numpy as np

__all__ = ["Job", "record_episode", "run_job"]


@dataclasses.dataclass(frozen=True)
class Job:
    """One episode: ``phase`` is ``estimation``, ``continuous`` or ``warning``."""

    phase: str
    family: str
    driver_type: str
    risk_factor: float
    seed: int
    personalized_risk_factor: float | None = None
    """Phase 2 only: the type's α̂ from phase 1, fixed in the profile."""

    @property
    def key(self) -> str:
        """Unique, stable identifier (the resume key)."""
        return f"{self.phase}|{self.family}|{self.driver_type}|{self.risk_factor:.6g}|{self.seed}"


def env_config_for(family: str, phase: str, settings: dict[str, Any]) -> dict[str, Any] | None:
    """The env config of ``family`` in ``phase``: ``env_config``, plus ``warning_env_config`` in phase 2."""
    from riskwarn_env.envs import ENV_CONFIG_CLASSES

    base = settings["env_config"].get(family) or {}
    extra = settings.get("warning_env_config", {}).get(family) if phase == "warning" else None
    if not extra:
        return base or None
    return ENV_CONFIG_CLASSES[family].from_dict(base).updated(extra).to_dict()


def _make_env(job: Job, settings: dict[str, Any]):
    import gymnasium as gym

    import riskwarn_env  # noqa: F401  (registers the ids in worker processes)

    return gym.make(job.family, config=env_config_for(job.family, job.phase, settings))


def run_job(job: Job, settings: dict[str, Any]) -> dict[str, Any]:
    """Run ``job``; return its result row, or an error row (``"error"`` set) if the episode failed."""
    try:
        if job.phase == "warning":
            return _warning_episode(job, settings)
        return _estimation_episode(job, settings)
    except Exception as err:  # a failing episode is reported, the others go on
        return {
            "key": job.key,
            **dataclasses.asdict(job),
            "error": f"{type(err).__name__}: {err}",
            "traceback": traceback.format_exc(),
        }


def _drive(job: Job, settings: dict[str, Any], systems: dict[str, Any]) -> dict[str, Any]:
    from riskwarn_env.drivers import RiskMapsDriver

    env = _make_env(job, settings)
    u = env.unwrapped
    driver = RiskMapsDriver(job.risk_factor, config=settings["planner_config"] or None)
    _, info = env.reset(seed=job.seed)
    for system in systems.values():
        system.reset_episode()
        system.step(u.scene(), 0.0, None, job.risk_factor)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(driver.act(u.scene()))
        steps += 1
        scene = u.scene()
        for system in systems.values():
            system.step(scene, info["time_s"], info["acceleration_mps2"], job.risk_factor)
        if terminated or truncated:
            break
    env.close()
    return {"steps": steps, "crashed": bool(info["crashed"]), "duration_s": float(info["time_s"])}


def _estimation_episode(job: Job, settings: dict[str, Any]) -> dict[str, Any]:
    from riskwarn_env.warning import WarningSystem

    systems = {
        name: WarningSystem({**settings["warning_config"], "estimator": name}, settings["planner_config"] or None)
        for name in settings["estimators"]
    }
    out = {"key": job.key, **dataclasses.asdict(job), **_drive(job, settings, systems), "estimators": {}}
    for name, system in systems.items():
        summary = system.end_episode()
        profile = system.profile
        out["estimators"][name] = {
            "risk_factor_est": float(system.estimator.personalized(profile)) if profile.count() else math.nan,
            "risk_factor_est_all": profile.mean(determined_only=False),
            "determined_steps": int(summary["determined_steps"]),
            "profile": profile.to_dict(),  # pooled over a type's drives for phase 2
        }
    return out


def _warning_episode(job: Job, settings: dict[str, Any]) -> dict[str, Any]:
    from riskwarn_env.warning import DriverProfile, WarningSystem

    system = WarningSystem(
        settings["warning_config"] or None,
        settings["planner_config"] or None,
        DriverProfile(fixed_risk_factor=job.personalized_risk_factor),
    )
    out = {"key": job.key, **dataclasses.asdict(job), **_drive(job, settings, {"warning": system})}
    summary = system.end_episode()
    out["episode"] = summary
    out["steps_counts"] = system.episode.counters()
    return out


def record_episode(
    family: str,
    risk_factor: float,
    seed: int,
    settings: dict[str, Any],
    personalized_risk_factor: float | None = None,
    render: bool = False,
    phase: str = "estimation",
) -> dict[str, Any]:
    """One episode with its time series (for figures and ``riskwarn rollout``).

    Returns per step: time, speed, applied acceleration, the step estimate and its flag, the
    personalized and baseline signals and warnings, TTC, the wish; the scenes; rendered frames (if
    ``render``); the episode summary. The estimator is ``settings["warning_estimator"]``; the profile is
    fixed to ``personalized_risk_factor`` when given, else learns online. ``phase`` selects the env config
    (``"warning"`` adds ``warning_env_config``).
    """
    import gymnasium as gym

    import riskwarn_env  # noqa: F401
    from riskwarn_env.drivers import RiskMapsDriver
    from riskwarn_env.warning import DriverProfile, WarningSystem
    from riskwarn_env.wrappers.risk_warning import draw_warning_bars

    env = gym.make(family, config=env_config_for(family, phase, settings), render_mode="rgb_array" if render else None)
    u = env.unwrapped
    driver = RiskMapsDriver(risk_factor, config=settings["planner_config"] or None)
    system = WarningSystem(
        {**settings["warning_config"], "estimator": settings["warning_estimator"]},
        settings["planner_config"] or None,
        DriverProfile(personalized_risk_factor),
    )
    _, info = env.reset(seed=seed)
    system.reset_episode()
    rows, scenes, frames = [], [], []

    def record(step, info):
        rows.append(
            {
                "time_s": info["time_s"],
                "speed_mps": info["speed"],
                "acceleration_mps2": info["acceleration_mps2"],
                **{
                    k: getattr(step, k)
                    for k in (
                        "risk_factor_est",
                        "estimate_undetermined",
                        "warning_risk_factor",
                        "warning_signal",
                        "warning",
                        "baseline_signal",
                        "baseline_warning",
                        "ttc",
                        "ttc_warning",
                        "wanted_warning",
                        "wanted_signal",
                    )
                },
            }
        )
        scenes.append(u.scene())
        if render:
            frames.append(draw_warning_bars(env.render(), step, system.config))

    record(system.step(u.scene(), 0.0, None, risk_factor), info)
    while True:
        _, _, terminated, truncated, info = env.step(driver.act(u.scene()))
        record(system.step(u.scene(), info["time_s"], info["acceleration_mps2"], risk_factor), info)
        if terminated or truncated:
            break
    env.close()
    series = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return {
        "series": series,
        "scenes": scenes,
        "frames": frames,
        "summary": system.end_episode(),
        "crashed": bool(info["crashed"]),
        "scenario": dict(u.scenario),
    }
