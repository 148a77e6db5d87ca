"""``load_recording``: read recorded traffic from a file of any supported format into one :class:`Recording`."""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Sequence
from pathlib import Path

from riskwarn_env.recordings import highd, interaction, native, sumo_fcd
from riskwarn_env.recordings.csvfile import check_text_file, file_error
from riskwarn_env.recordings.recording import Recording
from riskwarn_env.validation import ConfigError, check_bool, check_choice

__all__ = ["FORMATS", "detect_format", "load_recording"]

READERS: dict[str, Callable[..., Recording]] = {
    "highd": highd.read_highd,
    "interaction": interaction.read_interaction,
    "riskwarn": native.read_native,
    "sumo": sumo_fcd.read_sumo_fcd,
}
FORMATS = tuple(READERS)
"""The formats :func:`load_recording` reads."""
_META_SUFFIXES = ("_tracksMeta.csv", "_recordingMeta.csv")


def _columns(line: bytes) -> set[str]:
    text = line.decode("utf-8", errors="replace").lstrip("\ufeff").rstrip("\r")
    try:
        return {name.strip() for name in next(csv.reader([text]), [])}
    except csv.Error:
        return set()


def detect_format(path: str | os.PathLike[str]) -> str:
    """The format of the file ``path``, from its first lines and its name; :class:`ConfigError` if none fits.

    ``riskwarn``: the first line starts with the format's marker; ``interaction``: the name starts with
    ``vehicle_tracks_`` or ``pedestrian_tracks_``; ``highd``: the name ends with ``_tracks.csv``; ``sumo``: an
    XML file whose root element (after the ``<?xml`` line and comments) is ``<fcd-export>`` (another XML root
    is refused). Otherwise the format with the largest share (at least half) of its columns in the header (the
    own format's: line 3), so that a file with a column missing gets its reader's error naming that column.
    """
    path = Path(path)
    lines = check_text_file(path).split(b"\n", 3)
    first = lines[0].decode("utf-8", errors="replace").lstrip("\ufeff").rstrip("\r")
    if first.startswith(native.MARKER_PREFIX):
        return "riskwarn"
    root = sumo_fcd.xml_root(path)
    if root == sumo_fcd.ROOT_TAG:
        return "sumo"
    if root is not None:
        raise file_error(
            path,
            f"an XML file whose root element is <{root}>; the XML recordings read are SUMO's FCD output "
            f"(<{sumo_fcd.ROOT_TAG}>, written by sumo --fcd-output)",
        )
    if path.name.startswith(("vehicle_tracks_", "pedestrian_tracks_")):
        return "interaction"
    if path.name.endswith(highd.TRACKS_SUFFIX):
        return "highd"
    if path.name.endswith(_META_SUFFIXES):
        raise file_error(path, "this is a highD meta file; load the recording's XX_tracks.csv (it reads them too)")
    header, third = _columns(lines[0]), _columns(lines[2]) if len(lines) > 2 else set()
    shares = {
        "interaction": len(header & set(interaction.COLUMNS)) / len(interaction.COLUMNS),
        "highd": len(header & set(highd.TRACKS_COLUMNS)) / len(highd.TRACKS_COLUMNS),
        "riskwarn": len(third & set(native.COLUMNS)) / len(native.COLUMNS),
    }
    if interaction.is_pedestrian_header(tuple(header)):
        return "interaction"
    best = max(shares, key=shares.__getitem__)
    if shares[best] >= 0.5:
        return best
    raise file_error(
        path,
        f"cannot tell the format from the first line {first[:80]!r}; expected the riskwarn marker "
        f"{native.MARKER!r}, the INTERACTION columns {list(interaction.COLUMNS)} or the highD columns "
        f"{list(highd.TRACKS_COLUMNS)}, or SUMO's FCD XML (or pass format= one of {list(FORMATS)})",
    )


def load_recording(
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    skip_bad_tracks: bool = False,
    vtypes: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
) -> Recording:
    """Read the recording in ``path``: highD, INTERACTION, SUMO FCD or the own format (``docs/recordings.md``).

    Args:
        path: the file: a highD ``XX_tracks.csv`` (its ``XX_tracksMeta.csv`` and ``XX_recordingMeta.csv``
            beside it), an INTERACTION ``vehicle_tracks_*.csv``, a SUMO ``--fcd-output`` file, or a file
            :func:`save_recording` wrote.
        format: one of :data:`FORMATS`; None: read from the file (:func:`detect_format`).
        skip_bad_tracks: leave a track with a problem out and report it in ``Recording.skipped`` (track id ->
            reason) instead of raising; problems of the file itself always raise.
        vtypes: SUMO FCD only: the file(s) defining its vehicles' ``<vType>`` elements (default: the route and
            additional files its configuration comment names).

    Raises:
        ConfigError: the file is missing, unreadable, binary, empty or of no known format, or it or a track
            breaks a rule; the message names the file, the line or column and what was expected.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path={path!r} must be a file path (str or os.PathLike)")
    skip_bad_tracks = check_bool("skip_bad_tracks", skip_bad_tracks)
    path = Path(path)
    fmt = detect_format(path) if format is None else check_choice("format", format, FORMATS)
    if vtypes is None:
        return READERS[fmt](path, skip_bad_tracks=skip_bad_tracks)
    if fmt != "sumo":
        raise ConfigError(f"vtypes= is for SUMO FCD files (format 'sumo') only; {str(path)!r} is read as {fmt!r}")
    return READERS[fmt](path, skip_bad_tracks=skip_bad_tracks, vtypes=vtypes)
