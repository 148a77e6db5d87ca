"""The replay protocol's jobs: one recorded driver (a track as the ego) through the warning systems.

A job is a pure function of its ego and the config (picklable; the recording is read once per process). The
personalized system starts from a fresh profile, as a recorded driver is met once: its α̂ is α_norm's (the
estimator's cold start) until the drive ends; the estimate the drive yields, with its interval, is the row's
``alpha_hat``. The row keeps every step's signals and warnings and the drive's observable events.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from riskwarn_env.evaluation.protocol import error_row, job_fields, require_keys
from riskwarn_env.evaluation.replay.config import FLOAT_RANGES, RecordingReplayConfig
from riskwarn_env.recordings.events import hard_braking_onsets, onsets, pet_conflicts
from riskwarn_env.recordings.loading import load_recording
from riskwarn_env.recordings.recording import Recording
from riskwarn_env.recordings.scenes import drive
from riskwarn_env.warning.metrics import SYSTEMS
from riskwarn_env.warning.system import WarningSystem

__all__ = ["SERIES_KEYS", "ReplayJob", "alert_times_s", "check_row", "events_of", "read_recording", "run_job"]

SERIES_KEYS = (
    "time_s",
    "applied_acceleration_mps2",
    "speed_mps",
    "ttc_s",
    "risk_factor_est",
    "personalized_signal",
    "baseline_signal",
    *(f"{system}_warning" for system in SYSTEMS),
)
"""The per-step series of a row (one entry per decision step)."""
ROW_KEYS = ("ego", "steps", "duration_s", "series", "alpha_hat", "alpha_interval", "pet")


@dataclasses.dataclass(frozen=True)
class ReplayJob:
    """One recorded driver: the track ``ego`` of the config's recording drives, the warnings watch."""

    ego: int

    @property
    def key(self) -> str:
        """Unique, stable identifier (the resume key)."""
        return f"replay|{self.ego}"


@functools.lru_cache(maxsize=2)
def read_recording(
    path: str, file_format: str | None, skip_bad_tracks: bool, vtypes: tuple[str, ...] | None = None
) -> Recording:
    """The recording of ``path`` (read once per process: every job of a run replays the same file)."""
    return load_recording(path, format=file_format, skip_bad_tracks=skip_bad_tracks, vtypes=vtypes)


def recording_of(config: RecordingReplayConfig) -> Recording:
    """The config's recording."""
    return read_recording(config.recording, config.format, config.skip_bad_tracks, config.vtypes)


def run_job(job: ReplayJob, config: RecordingReplayConfig) -> dict[str, Any]:
    """Replay ``job``'s driver; its result row, or an error row (``"error"`` set) if it failed."""
    try:
        return {**job_fields(job), **_replay(job.ego, config)}
    except Exception as err:  # a failing drive is reported, the others go on
        return error_row(job, err)


def _replay(ego: int, config: RecordingReplayConfig) -> dict[str, Any]:
    recording = recording_of(config)
    system = WarningSystem(config.warning_config.replace(estimator=config.warning_estimator), config.planner_config)
    series: dict[str, list] = {key: [] for key in SERIES_KEYS}
    applied_before: float | None = None  # what the driver did on the previous scene: the estimator reads it
    for step in drive(recording, ego, config.replay):
        warning = system.step(step.scene, step.time_s, applied_before)
        applied_before = step.applied_acceleration_mps2
        for key, value in (
            ("time_s", step.time_s),
            ("applied_acceleration_mps2", step.applied_acceleration_mps2),
            ("speed_mps", step.ego_speed_mps),
            ("ttc_s", warning.ttc_s),
            ("risk_factor_est", warning.risk_factor_est),
            ("personalized_signal", warning.personalized_signal),
            ("baseline_signal", warning.baseline_signal),
            *((f"{s}_warning", bool(getattr(warning, f"{s}_warning"))) for s in SYSTEMS),
        ):
            series[key].append(value)
    system.end_episode()
    low, high = system.estimator.interval(system.profile)
    pets = pet_conflicts(recording, ego, FLOAT_RANGES["pet_conflict_s"][1])  # the summary applies its threshold
    steps = len(series["time_s"])
    return {
        "steps": steps,
        "duration_s": steps * config.replay.step_s,
        "series": series,
        "alpha_hat": float(system.estimator.estimate(system.profile)) if system.profile.count() else math.nan,
        "alpha_interval": [float(low), float(high)],
        "determined_steps": system.profile.count(),
        "pet": [{"other": int(p.other_id), "time_s": float(p.time_s), "pet_s": float(p.pet_s)} for p in pets],
    }


def check_row(row: dict[str, Any], config: RecordingReplayConfig) -> None:
    """Raise ``KeyError``/``ValueError``/``TypeError`` unless ``row`` has what the summary reads."""
    require_keys(row, ROW_KEYS)
    require_keys(row["series"], SERIES_KEYS, "series")
    lengths = {k: len(v) if isinstance(v, list) else type(v).__name__ for k, v in row["series"].items()}
    wrong = {k: n for k, n in lengths.items() if k in SERIES_KEYS and n != row["steps"]}
    if wrong:
        raise ValueError(f"series of the wrong length (expected {row['steps']}): {wrong}")


def events_of(row: dict[str, Any], config: RecordingReplayConfig) -> dict[str, np.ndarray]:
    """A row's observable events with the config's thresholds: onset times [s] of hard braking and conflicts.

    Conflicts: the ego's TTC falling below ``ttc_conflict_s`` (its onsets) and every PET below ``pet_conflict_s``.
    """
    series = row["series"]
    time_s = np.asarray(series["time_s"], dtype=float)
    brakes = time_s[hard_braking_onsets(series["applied_acceleration_mps2"], config.hard_braking_mps2)]
    ttc = np.asarray(series["ttc_s"], dtype=float)
    ttc_onsets = time_s[onsets(ttc < config.ttc_conflict_s)]
    pets = [p["time_s"] for p in row["pet"] if p["pet_s"] < config.pet_conflict_s]
    return {"hard_braking": brakes, "conflicts": np.sort(np.concatenate([ttc_onsets, pets]))}


def alert_times_s(row: dict[str, Any], system: str) -> np.ndarray:
    """The times ``system``'s alerts start in a row (warning onsets)."""
    time_s = np.asarray(row["series"]["time_s"], dtype=float)
    return time_s[onsets(row["series"][f"{system}_warning"])]
