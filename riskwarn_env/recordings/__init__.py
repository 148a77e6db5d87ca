"""Recorded traffic in and out: highD, INTERACTION, SUMO FCD and the project's own format as one :class:`Recording`.

Plain NumPy, the csv module and xml.etree (no Gymnasium, no pandas, no SUMO). Public API:

- :class:`Recording`: K tracks with per-frame arrays (``t_s``, ``x_m``, ``y_m``, ``vx_mps``, ``vy_mps``,
  ``heading_rad``) and per-track ``track_id``, ``length_m``, ``width_m``, ``agent_type``, in one right-handed
  metric frame; ``track(id)``, ``at(t_s)`` (every track present, vectorised), ``track_ids``, ``duration_s``.
- :class:`Track`: one track's arrays; :class:`States`: the tracks present at one time.
- :func:`load_recording`: read a file (format from its header or given); :func:`save_recording`: write the
  project's own format atomically (``load_recording(save_recording(rec, path))`` round-trips exactly).
- :data:`FORMATS`: ``highd``, ``interaction``, ``riskwarn``, ``sumo`` (Eclipse SUMO's ``--fcd-output``, read
  only: footprints from its vTypes, ``load_recording(path, vtypes=...)``; ``riskwarn_env.recordings.sumo_fcd``).
- the export (:mod:`riskwarn_env.recordings.export`, which drives the envs; imported on first access):
  :func:`record_drive`, :func:`export_drives`, :func:`parse_seeds`, :class:`LiveRun`, :func:`load_live_run`,
  :func:`live_path`.
- :func:`drive` (:class:`ReplayConfig`, :class:`ReplayStep`): the planner's scenes and the applied acceleration at
  every decision step of one track, the ego (``riskwarn_env.recordings.scenes``).
- Observable events to score warnings against (``riskwarn_env.recordings.events``): :func:`hard_braking_onsets`,
  :func:`ttc_conflicts`, :func:`post_encroachment_time`, :func:`pet_conflicts`, :func:`alert_scores`.

Formats, conversions and validation rules: ``docs/recordings.md``.
"""

import importlib

from riskwarn_env.recordings.events import (
    AlertScores,
    PostEncroachment,
    TTCConflicts,
    alert_scores,
    hard_braking_onsets,
    onsets,
    pet_conflicts,
    post_encroachment_time,
    ttc_conflicts,
)
from riskwarn_env.recordings.loading import FORMATS, detect_format, load_recording
from riskwarn_env.recordings.native import save_recording
from riskwarn_env.recordings.recording import Recording, States, Track
from riskwarn_env.recordings.scenes import ReplayConfig, ReplayStep, drive

__all__ = [
    "FORMATS",
    "AlertScores",
    "PostEncroachment",
    "Recording",
    "ReplayConfig",
    "ReplayStep",
    "States",
    "TTCConflicts",
    "Track",
    "alert_scores",
    "detect_format",
    "drive",
    "hard_braking_onsets",
    "load_recording",
    "onsets",
    "pet_conflicts",
    "post_encroachment_time",
    "save_recording",
    "ttc_conflicts",
]

_EXPORT = ("LiveRun", "export_drives", "live_path", "load_live_run", "parse_seeds", "record_drive")
__all__ += _EXPORT


def __getattr__(name: str) -> object:
    """The export's names, imported on first access (it drives the envs; the readers need no Gymnasium)."""
    if name in _EXPORT:
        return getattr(importlib.import_module("riskwarn_env.recordings.export"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
