"""Eclipse SUMO's floating car data (``sumo --fcd-output FILE``): every vehicle's state at every timestep.

SUMO's facts (SUMO 1.28: its FCD documentation and ``src/microsim/output/MSFCDExport.cpp``):

- ``<fcd-export>`` holds one ``<timestep time="...">`` per step (``--step-length``, or ``--device.fcd.period``)
  with a ``<vehicle>`` per vehicle on the road: ``id``; ``x``, ``y`` [m] the centre of its **front bumper** in
  the network's metric frame (x east, y north); ``angle`` [deg] clockwise from north (90: east); ``type`` (its
  vType); ``speed`` [m/s] along its lane; ``speedLat`` [m/s] to the left when written (sublane model, or
  ``--fcd-output.attributes``). ``<person>`` and ``<container>`` elements may sit beside the vehicles.
- Before the root SUMO writes an XML comment holding the run's ``<sumoConfiguration>`` (libsumo:
  ``<libsumoConfiguration>``; ``net-file``, ``route-files``, ``additional-files``, ``fcd-output.geo``, ...), the
  paths as given to SUMO.
- The angle already holds the lane-change offset ≈ atan2(speedLat, speed) (``MSVehicle::computeAngle`` adds
  ``MSAbstractLaneChangeModel::calcAngleOffset``): the body turns with the lateral motion.
- ``leaderGap`` is ``MSVehicle::getLeader``'s gap plus the follower's ``minGap``: the bumper-to-bumper distance
  from the follower's front to the leader's rear (not read; a test checks it on a real run).
- There is no footprint in FCD: ``length`` and ``width`` are the vType's (``<vType id length width vClass>``,
  also inside ``<vTypeDistribution>``); one without them takes its vClass's default,
  :data:`VCLASS_FOOTPRINTS_M`: SUMO's ``getDefaultVehicleLength`` and ``DEFAULT_VEH_WIDTH`` (1.8 m) in
  ``src/utils/common/SUMOVehicleClass.cpp`` and the widths of ``VClassDefaultValues`` in
  ``src/utils/vehicle/SUMOVTypeParameter.cpp``, as SUMO 1.28 reports them (libsumo ``vehicletype.getLength``
  and ``getWidth``; tested). SUMO's current source has changed two: wheelchair 0.5 × 0.8 m, container width
  2.5908 m. A vType without a vClass is ``passenger``; the built-in ``DEFAULT_VEHTYPE`` is a passenger car.

Conversion, with h the heading:

- ``heading_rad`` h = radians(90 − angle), in (−π, π];
- centre = front − length / 2 · (cos h, sin h);
- velocity = v · (cos h, sin h): v = speed, or ±hypot(speed, speedLat) where ``speedLat`` is given (the
  heading already turns by the lateral motion; in lane changes of SUMO 1.28 runs this matches the positions'
  steps within 0.002–0.06 m/s in the median, where adding speedLat · (−sin h, cos h) on top was off by
  0.7–1.1 m/s);
- ``t_s`` the timestep's time; the frame rate 1 / the timesteps' period (constant, checked);
- track ids: the SUMO ids if every one is a non-negative integer (``"0"``, ``"17"``), else 0 … K − 1 in order
  of first appearance; metadata ``sumo_ids`` and ``sumo_types`` map each (as a string) to the SUMO id and vType;
- ``agent_type``: ``car`` for vClass ``passenger``, else the vClass.

The vTypes are read from ``vtypes`` (files of ``<vType>`` elements) if given, else from the route and additional
files the configuration comment names, relative to the FCD file's directory. Not read: persons and containers
(counted in metadata ``not_read``), and every other attribute (``pos``, ``lane``, ``slope``, ``acceleration``,
``leader*``, ``z``, ...). Files written with ``--fcd-output.geo`` (longitude, latitude) are refused.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from riskwarn_env.recordings.csvfile import CHUNK_ROWS, file_error, shown
from riskwarn_env.recordings.recording import Recording, speed_ratio
from riskwarn_env.recordings.tracks import Rows, StepKey, build_recording
from riskwarn_env.risk.scene import MAX_COORDINATE_M
from riskwarn_env.validation import ConfigError

__all__ = [
    "BUILTIN_VTYPES",
    "FRAME",
    "PERIOD_TOLERANCE_S",
    "ROOT_TAG",
    "UTM_FRAME",
    "VCLASS_ALIASES",
    "VCLASS_FOOTPRINTS_M",
    "named_output",
    "read_sumo_fcd",
    "vtype_paths",
    "xml_root",
]

ROOT_TAG = "fcd-export"
"""The root element of an FCD file."""
FRAME = "SUMO's network frame: x east, y north [m]"
"""Metadata ``frame`` of a recording read from FCD."""
UTM_FRAME = "UTM (sumo --fcd-output.utm): x east, y north [m]"
"""Metadata ``frame`` of a recording read from FCD written with ``--fcd-output.utm``."""
PERIOD_TOLERANCE_S = 1e-6
"""Consecutive timesteps must lie one period apart within this [s]."""
NUMBERS = ("x", "y", "angle", "speed")
"""The numeric attributes read from every vehicle (``speedLat`` too where given)."""
VCLASS_FOOTPRINTS_M: dict[str, tuple[float, float]] = {
    **dict.fromkeys(
        ("ignoring", "private", "army", "authority", "vip", "passenger", "hov", "taxi", "evehicle"), (5.0, 1.8)
    ),
    **dict.fromkeys(("cable_car", "custom1", "custom2"), (5.0, 1.8)),
    **dict.fromkeys(("emergency", "delivery"), (6.5, 2.16)),
    "pedestrian": (0.215, 0.478),
    "wheelchair": (1.2, 0.72),
    "bicycle": (1.6, 0.65),
    "scooter": (1.2, 0.5),
    "moped": (2.1, 0.78),
    "motorcycle": (2.2, 0.9),
    "truck": (7.1, 2.4),
    "trailer": (16.5, 2.55),
    "bus": (12.0, 2.5),
    "coach": (14.0, 2.6),
    "tram": (22.0, 2.4),
    **dict.fromkeys(("rail_urban", "subway"), (109.5, 3.0)),
    "rail": (135.0, 2.84),
    **dict.fromkeys(("rail_electric", "rail_fast"), (200.0, 2.95)),
    "ship": (17.0, 4.0),
    "container": (6.096, 2.438),
    "drone": (0.5, 0.5),
    "aircraft": (72.7, 79.8),
}
"""SUMO 1.28's default (length, width) [m] of each vehicle class (module docstring)."""
VCLASS_ALIASES = {
    "public_emergency": "emergency",
    "public_authority": "authority",
    "public_army": "army",
    "public_transport": "bus",
    "transport": "truck",
    "lightrail": "tram",
    "cityrail": "rail_urban",
    "rail_slow": "rail",
}
"""SUMO's deprecated vClass names and the classes it reads them as."""
BUILTIN_VTYPES = {
    "DEFAULT_VEHTYPE": "passenger",
    "DEFAULT_PEDTYPE": "pedestrian",
    "DEFAULT_BIKETYPE": "bicycle",
    "DEFAULT_TAXITYPE": "taxi",
    "DEFAULT_RAILTYPE": "rail",
    "DEFAULT_CONTAINERTYPE": "container",
}
"""SUMO's built-in vTypes (no file defines them unless a file replaces them) and their vClasses."""
_LABELS = {
    "length_m": "length (its vType's)",
    "width_m": "width (its vType's)",
    "agent_type": "vClass",
    "x_m": "x",
    "y_m": "y",
    "vx_mps": "speed, speedLat",
}
_TRUE = {"true", "1", "yes", "on", "x"}
_INTEGER_ID = re.compile(r"0|[1-9][0-9]{0,17}")
_VERSION = re.compile(r"by Eclipse SUMO \S+ (\S+)")
_CONFIGURATION = re.compile(r"<([A-Za-z-]*Configuration)[\s>]")  # sumoConfiguration, libsumoConfiguration, ...


def xml_root(path: Path) -> str | None:
    """The root element's tag of the XML file ``path``; None if the file does not start like XML (with ``<``)."""
    try:
        with path.open("rb") as f:
            if not f.read(4096).lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
                return None
            f.seek(0)
            for _, element in ET.iterparse(f, events=("start",)):
                return element.tag
    except ET.ParseError as err:
        raise _xml_error(path, err) from None
    except OSError as err:
        raise file_error(path, f"cannot read the file: {err.strerror or err}") from None
    return None


def vtype_paths(vtypes: Any) -> tuple[Path, ...]:
    """``vtypes`` (a path or a list of paths to SUMO XML files of vTypes) as paths, each an existing file."""
    items = [vtypes] if isinstance(vtypes, (str, os.PathLike)) else vtypes
    if not isinstance(items, (list, tuple)) or not items or not all(isinstance(p, (str, os.PathLike)) for p in items):
        raise ConfigError(f"vtypes={vtypes!r} must be a path or a non-empty list of paths to SUMO files of vTypes")
    paths = tuple(Path(p) for p in items)
    for p in paths:
        if not p.is_file():
            raise ConfigError(f"vtypes file {str(p)!r} is not a file")
    return paths


def _xml_error(path: Path, err: ET.ParseError) -> ConfigError:
    ends_early = any(text in str(err) for text in ("no element found", "unclosed token"))
    cut = " (the file ends early: SUMO still writing it, or cut off?)" if ends_early else ""
    return file_error(path, f"not well-formed XML: {err}{cut}")


def _elements(path: Path, tag: str) -> Iterator[dict[str, str]]:
    """The attributes of every ``tag`` element of the XML file ``path``, streamed (the tree cleared as read)."""
    depth, root = 0, None
    try:
        with path.open("rb") as f:
            for event, element in ET.iterparse(f, events=("start", "end")):
                if event == "start":
                    depth, root = depth + 1, element if root is None else root
                    if element.tag == tag:
                        yield dict(element.attrib)
                else:
                    depth -= 1
                    if depth == 1 and root is not None:
                        root.clear()
    except ET.ParseError as err:
        raise _xml_error(path, err) from None
    except OSError as err:
        raise file_error(path, f"cannot read the file: {err.strerror or err}") from None


def _floats(texts: list[str | None], first_row: int, bad: dict[int, tuple[str, str | None]], name: str) -> np.ndarray:
    """``texts`` as float64; NaN and an entry of ``bad`` (row -> (attribute, raw text)) where no finite number."""
    try:
        values = np.array(texts, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        values = np.array([_number(text) for text in texts], dtype=np.float64)
    for i in np.flatnonzero(~np.isfinite(values)).tolist():
        bad.setdefault(first_row + i, (name, texts[i]))
    return values


def _number(text: str | None) -> float:
    try:
        return float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        return math.nan


class _Vehicles:
    """The ``<vehicle>`` elements of an FCD file as columns, the numbers converted in chunks of CHUNK_ROWS."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.codes: dict[str, int] = {}  # SUMO id -> its index by first appearance
        self.types: dict[str, int] = {}  # vType -> its index by first appearance
        self.pending: list[tuple[Any, ...]] = []
        self.chunks: list[dict[str, np.ndarray]] = []
        self.bad: dict[int, tuple[str, str | None]] = {}  # row -> (attribute, raw text) of its first bad value
        self.rows = 0

    def add(self, element: ET.Element, step: int, time_text: str) -> None:
        """Note one vehicle element of the timestep ``step``."""
        a = element.attrib
        sumo_id = a.get("id")
        if sumo_id is None:
            raise file_error(self.path, f"a vehicle in the timestep at time {time_text} s has no id")
        if "x" not in a and "lon" in a:
            raise _geo_error(self.path)
        kind = a.get("type")
        type_code = -1 if kind is None else self.types.setdefault(kind, len(self.types))
        code = self.codes.setdefault(sumo_id, len(self.codes))
        self.pending.append(
            (code, type_code, step, a.get("x"), a.get("y"), a.get("angle"), a.get("speed"), a.get("speedLat"))
        )
        if len(self.pending) == CHUNK_ROWS:
            self.flush()

    def flush(self) -> None:
        """Convert the pending rows."""
        if not self.pending:
            return
        columns = list(zip(*self.pending, strict=True))
        chunk = {name: np.array(columns[i], dtype=np.int64) for i, name in enumerate(("code", "type", "step"))}
        for missing in np.flatnonzero(chunk["type"] < 0).tolist():
            self.bad.setdefault(self.rows + missing, ("type", None))
        for i, name in enumerate(NUMBERS, start=3):
            chunk[name] = _floats(list(columns[i]), self.rows, self.bad, name)
        lateral = list(columns[7])
        given = np.flatnonzero([text is not None for text in lateral])  # speedLat is optional
        chunk["speedLat"] = np.full(len(lateral), np.nan)
        if given.size:
            bad: dict[int, tuple[str, str | None]] = {}
            chunk["speedLat"][given] = _floats([lateral[i] for i in given.tolist()], 0, bad, "speedLat")
            for i, problem in bad.items():
                self.bad.setdefault(self.rows + int(given[i]), problem)
        self.chunks.append(chunk)
        self.rows += len(self.pending)
        self.pending = []

    def columns(self) -> dict[str, np.ndarray]:
        """Every row's code, type, step and numbers (the pending rows converted)."""
        self.flush()
        if not self.chunks:
            raise file_error(self.path, "the file has timesteps but no vehicle; expected <vehicle> elements")
        return {name: np.concatenate([chunk[name] for chunk in self.chunks]) for name in self.chunks[0]}


def _geo_error(path: Path) -> ConfigError:
    return file_error(
        path,
        "written with --fcd-output.geo: x, y are longitude and latitude [°]; a recording needs metric positions: "
        "run SUMO without --fcd-output.geo (the network's x east, y north in metres)",
    )


@dataclasses.dataclass
class _Parsed:
    """What one pass over an FCD file found."""

    vehicles: _Vehicles
    time_texts: list[str]
    times_s: list[float]
    not_read: collections.Counter
    config: str | None = None


def _parse(path: Path) -> _Parsed:
    """One streamed pass over the FCD file (each timestep cleared once read)."""
    parsed = _Parsed(_Vehicles(path), [], [], collections.Counter())
    depth, root = 0, None
    try:
        with path.open("rb") as f:
            head = f.read(4096).lstrip(b"\xef\xbb\xbf \t\r\n")
            if not head.startswith(b"<"):
                found = "empty" if not head else "not XML (it does not start with '<')"
                raise file_error(path, f"the file is {found}; expected SUMO's FCD XML (<{ROOT_TAG}>)")
            f.seek(0)
            for event, element in ET.iterparse(f, events=("start", "end", "comment")):
                if event == "comment":
                    if root is None and parsed.config is None and _CONFIGURATION.search(element.text or ""):
                        parsed.config = element.text
                elif event == "start":
                    depth += 1
                    if root is None:
                        root = _check_root(path, element)
                else:
                    depth -= 1
                    if depth == 1:
                        _timestep(path, element, parsed)
                        root.clear()  # type: ignore[union-attr]
    except ET.ParseError as err:
        raise _xml_error(path, err) from None
    except OSError as err:
        raise file_error(path, f"cannot read the file: {err.strerror or err}") from None
    return parsed


def _check_root(path: Path, element: ET.Element) -> ET.Element:
    if element.tag != ROOT_TAG:
        raise file_error(
            path, f"the root element is <{element.tag}>; expected <{ROOT_TAG}> (a file SUMO wrote with --fcd-output)"
        )
    return element


def _timestep(path: Path, element: ET.Element, parsed: _Parsed) -> None:
    """Read one child of the root: a timestep's vehicles (other elements are counted as not read)."""
    if element.tag != "timestep":
        parsed.not_read[element.tag] += 1
        return
    text = element.get("time")
    time_s = _number(text)
    if not math.isfinite(time_s):
        where = f"timestep {len(parsed.times_s) + 1} (after time {parsed.time_texts[-1]} s)" if parsed.times_s else ""
        raise file_error(path, f"{where or 'the first timestep'}: time is {shown(str(text))}; expected a number [s]")
    step = len(parsed.times_s)
    parsed.time_texts.append(str(text))
    parsed.times_s.append(time_s)
    for child in element:
        if child.tag == "vehicle":
            parsed.vehicles.add(child, step, str(text))
        else:
            parsed.not_read[child.tag] += 1


def _options(config: str | None) -> dict[str, str]:
    """The option -> value pairs of the ``<sumoConfiguration>`` in SUMO's comment ({} without one)."""
    found = _CONFIGURATION.search(config or "")
    if config is None or found is None:
        return {}
    end_tag = f"</{found.group(1)}>"
    text = config[found.start() : config.rfind(end_tag) + len(end_tag)]
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return {}
    return {element.tag: value for element in root.iter() if (value := element.get("value")) is not None}


def _period_s(path: Path, parsed: _Parsed) -> float:
    """The timesteps' constant period [s] (their mean step); :class:`ConfigError` naming the first step that differs."""
    times = np.array(parsed.times_s)
    if times.size < 2:
        raise file_error(path, f"the file has {times.size} timestep(s); a recording needs at least two")
    steps = np.diff(times)
    period = float(steps[0])
    bad = np.flatnonzero(~(np.abs(steps - period) <= PERIOD_TOLERANCE_S) | ~(steps > 0.0))
    if bad.size:
        i = int(bad[0])
        a, b = parsed.time_texts[i], parsed.time_texts[i + 1]
        raise file_error(
            path,
            f"the timesteps at time {a} s and {b} s are {steps[i]:.6g} s apart, the first two "
            f"{period:.6g} s; expected one constant period (SUMO writes every step unless "
            "--fcd-output.skip-empty, --device.fcd.period or a changed step length leave some out)",
        )
    return round(float(times[-1] - times[0]) / (times.size - 1), 9)  # SUMO's clock counts milliseconds


def _base_dir(path: Path, options: dict[str, str]) -> Path:
    """Where the configuration's relative paths start: the FCD file's directory, or where its ``fcd-output`` starts.

    SUMO writes the paths relative to its working directory (or its config file): if the configuration's
    ``fcd-output`` is a relative path that the file's own path ends with (``out/fcd.xml``), they start above it.
    """
    parts = Path(options.get("fcd-output", "")).parts
    absolute = path.absolute()
    if parts and not Path(*parts).is_absolute() and ".." not in parts and absolute.parts[-len(parts) :] == parts:
        return absolute.parents[len(parts) - 1]
    return path.parent


def named_output(path: str | os.PathLike[str], option: str) -> Path | None:
    """The file the FCD's configuration comment names under ``option`` (e.g. ``device.ssm.file``), or None.

    Resolved as the vType files are (:func:`_base_dir`); only the file's head is read.
    """
    path, text = Path(path), None
    try:
        with path.open("rb") as f:
            for event, element in ET.iterparse(f, events=("comment", "start")):
                if event == "start":
                    break
                if _CONFIGURATION.search(element.text or ""):
                    text = element.text
                    break
    except (ET.ParseError, OSError):
        return None
    options = _options(text)
    name = options.get(option, "").strip()
    return _base_dir(path, options) / name if name else None


def _named_files(path: Path, options: dict[str, str]) -> list[Path]:
    """The route and additional files of the configuration comment (relative ones from :func:`_base_dir`)."""
    names = [name.strip() for key in ("route-files", "additional-files") for name in options.get(key, "").split(",")]
    return [_base_dir(path, options) / name for name in names if name]


def _footprints(path: Path, used: Sequence[str], files: Sequence[Path], given: bool) -> list[tuple[float, float, str]]:
    """(length, width, vClass) of each vType of ``used``, from ``files`` or SUMO's built-ins."""
    defined: dict[str, tuple[dict[str, str], Path]] = {}
    looked = []
    for file in files:
        if not file.is_file():
            looked.append(f"{str(file)!r} (missing)")
            continue
        looked.append(repr(str(file)))
        for attrs in _elements(file, "vType"):
            if "id" in attrs:
                defined.setdefault(attrs["id"], (attrs, file))
    unknown = [kind for kind in used if kind not in defined and kind not in BUILTIN_VTYPES]
    if unknown:
        where = (
            f"looked in {', '.join(looked)}"
            if looked
            else "no file to look in (SUMO's configuration comment names no route-files or additional-files)"
        )
        source = "the vtypes files" if given else "the route and additional files the FCD's configuration names"
        raise file_error(
            path,
            f"its vehicles' vType(s) {unknown[:5]} are defined nowhere: {where} ({source}); give the files that "
            "define them: load_recording(path, vtypes=[...]) or riskwarn replay --vtypes FILE [FILE ...]",
        )
    return [
        _vtype_footprint(kind, *defined[kind])
        if kind in defined
        else (*VCLASS_FOOTPRINTS_M[BUILTIN_VTYPES[kind]], BUILTIN_VTYPES[kind])
        for kind in used
    ]


def _vtype_footprint(kind: str, attrs: dict[str, str], file: Path) -> tuple[float, float, str]:
    """(length, width, vClass) of the vType ``kind`` as ``file`` defines it (vClass defaults where not given)."""
    raw_class = attrs.get("vClass", "passenger")
    vclass = VCLASS_ALIASES.get(raw_class, raw_class)
    if vclass not in VCLASS_FOOTPRINTS_M:
        raise file_error(
            file,
            f"vType {kind!r}: vClass {shown(raw_class)} is not one of SUMO's classes {sorted(VCLASS_FOOTPRINTS_M)}",
        )
    sizes = []
    for name, default in zip(("length", "width"), VCLASS_FOOTPRINTS_M[vclass], strict=True):
        value = _number(attrs[name]) if name in attrs else default
        if not (math.isfinite(value) and value > 0.0):
            raise file_error(file, f"vType {kind!r}: {name} is {shown(attrs[name])}; expected a size > 0 [m]")
        sizes.append(value)
    return sizes[0], sizes[1], vclass


def _speed_limit_mps(path: Path, options: dict[str, str]) -> float | None:
    """The highest lane speed [m/s] of the net file the configuration names, if it is there."""
    net = _base_dir(path, options) / options["net-file"] if options.get("net-file") else None
    if net is None or not net.is_file():
        return None
    speeds = [_number(attrs.get("speed")) for attrs in _elements(net, "lane")]
    speeds = [s for s in speeds if math.isfinite(s) and s > 0.0]
    return max(speeds) if speeds else None


def _track_ids(sumo_ids: Sequence[str]) -> np.ndarray:
    """The track id of each SUMO id (by first appearance): the id itself if all are integers, else 0 … K − 1."""
    if all(_INTEGER_ID.fullmatch(s) for s in sumo_ids):
        return np.array([int(s) for s in sumo_ids], dtype=np.int64)
    return np.arange(len(sumo_ids), dtype=np.int64)


def _wrapped(heading_rad: np.ndarray) -> np.ndarray:
    """``heading_rad`` in (−π, π] (values already inside are kept bit for bit)."""
    outside = (heading_rad > math.pi) | (heading_rad <= -math.pi)
    wrapped = np.where(outside, np.mod(heading_rad + math.pi, 2.0 * math.pi) - math.pi, heading_rad)
    return np.where(wrapped <= -math.pi, math.pi, wrapped) + 0.0  # + 0.0: no −0.0


def _states(v: dict[str, np.ndarray], length_m: np.ndarray) -> dict[str, np.ndarray]:
    """Centre, velocity and heading of every row from its front bumper, angle, speed and speedLat."""
    heading = _wrapped(np.radians(90.0 - v["angle"]))
    cos, sin = np.cos(heading), np.sin(heading)
    lateral = v["speedLat"]
    speed = np.where(np.isnan(lateral), v["speed"], np.copysign(np.hypot(v["speed"], lateral), v["speed"]))
    return {
        "x_m": v["x"] - 0.5 * length_m * cos,
        "y_m": v["y"] - 0.5 * length_m * sin,
        "vx_mps": speed * cos,
        "vy_mps": speed * sin,
        "heading_rad": heading,
    }


class _Names:
    """Says which vehicle and timestep a row is, for messages."""

    def __init__(self, parsed: _Parsed, v: dict[str, np.ndarray]) -> None:
        self.ids, self.types, self.v = list(parsed.vehicles.codes), list(parsed.vehicles.types), v
        self.times = parsed.time_texts

    def vehicle(self, row: int) -> str:
        return f"vehicle {self.ids[int(self.v['code'][row])]!r}"

    def time(self, row: int) -> str:
        return f"{self.times[int(self.v['step'][row])]} s"

    def type(self, row: int) -> str:
        return repr(self.types[int(self.v["type"][row])])

    def bad_value(self, row: int, problem: tuple[str, str | None]) -> str:
        name, raw = problem
        where = f"{self.vehicle(row)} at time {self.time(row)}"
        if raw is None:
            return (
                f"{where}: no attribute {name!r}; expected x, y, angle, speed and type (SUMO's default FCD attributes)"
            )
        expected = "a number" if math.isnan(_number(raw)) and raw.strip().lower() != "nan" else "a finite number"
        return f"{where}: attribute {name!r} is {shown(raw)}; expected {expected}"


def _track_problems(
    v: dict[str, np.ndarray], states: dict[str, np.ndarray], names: _Names, ids: np.ndarray
) -> dict[int, str]:
    """Track id -> its first problem in SUMO's terms: gaps, a timestep twice, one frame, a type change, far, units."""
    order = np.argsort(v["code"], kind="stable")  # rows in time order within each track
    code, step, kind = v["code"][order], v["step"][order], v["type"][order]
    new = np.r_[True, code[1:] != code[:-1]]
    start = np.append(np.flatnonzero(new), code.size)
    first = np.repeat(start[:-1], np.diff(start))
    problems: dict[int, str] = {}

    def note(rows: np.ndarray, say: Any) -> None:
        for j in rows.tolist():
            problems.setdefault(int(ids[code[j]]), say(j))

    jump = np.diff(step)
    inside = ~new[1:]
    note(
        np.flatnonzero(inside & (jump == 0)) + 1,
        lambda j: f"{names.vehicle(order[j])} is twice in the timestep at time {names.time(order[j])}",
    )
    note(
        np.flatnonzero(inside & (jump > 1)) + 1,
        lambda j: (
            f"{names.vehicle(order[j])} is missing from the timesteps after {names.time(order[j - 1])} until "
            f"{names.time(order[j])} (teleported, or it left and came back); a track's frames are consecutive timesteps"
        ),
    )
    note(
        start[:-1][np.diff(start) < 2],
        lambda j: (
            f"{names.vehicle(order[j])} is in one timestep only (at time {names.time(order[j])}); a track needs two"
        ),
    )
    note(
        np.flatnonzero((kind != kind[first]) & (kind >= 0) & (kind[first] >= 0)),
        lambda j: (
            f"{names.vehicle(order[j])} changes its vType from {names.type(order[first[j]])} to {names.type(order[j])} "
            f"at time {names.time(order[j])}; a track has one footprint"
        ),
    )
    far = (np.abs(states["x_m"][order]) > MAX_COORDINATE_M) | (np.abs(states["y_m"][order]) > MAX_COORDINATE_M)
    note(
        np.flatnonzero(far),
        lambda j: (
            f"{names.vehicle(order[j])} at time {names.time(order[j])}: the position is beyond ±{MAX_COORDINATE_M:g} m"
        ),
    )
    _units_problems(order, start, v, states, names, problems, ids)
    return problems


def _units_problems(
    order: np.ndarray,
    start: np.ndarray,
    v: dict[str, np.ndarray],
    states: dict[str, np.ndarray],
    names: _Names,
    problems: dict[int, str],
    ids: np.ndarray,
) -> None:
    """The units check (:func:`speed_ratio`) in SUMO's terms: positions and speeds agree in scale."""
    t = np.asarray(v["t_s"])[order]
    args = (states["x_m"][order], states["y_m"][order], states["vx_mps"][order], states["vy_mps"][order])
    ratio = speed_ratio(t, *args, start)
    for k in np.flatnonzero(ratio.bad).tolist():
        j = int(start[k])
        problems.setdefault(
            int(ids[v["code"][order[j]]]),
            f"{names.vehicle(order[j])} (from time {names.time(order[j])}): {ratio.describe(k, 'x, y', 'speed')}",
        )


def _metadata(
    path: Path, parsed: _Parsed, options: dict[str, str], period_s: float, ids: np.ndarray, v: dict[str, np.ndarray]
) -> dict[str, Any]:
    names = _Names(parsed, v)
    first_rows = np.unique(v["code"], return_index=True)[1]
    metadata: dict[str, Any] = {
        "file": path.name,
        "frame": FRAME if options.get("fcd-output.utm", "").lower() not in _TRUE else UTM_FRAME,
        "step_length_s": period_s,
        "sumo_ids": {str(int(ids[c])): sumo_id for c, sumo_id in enumerate(names.ids)},
        "sumo_types": {
            str(int(ids[v["code"][r]])): (names.types[v["type"][r]] if v["type"][r] >= 0 else None) for r in first_rows
        },
        "not_read": {"person": 0, "container": 0, **dict(parsed.not_read)},
    }
    speed_limit = _speed_limit_mps(path, options)
    if speed_limit is not None:
        metadata["speed_limit_mps"] = speed_limit
    if options.get("net-file"):
        metadata["net_file"] = options["net-file"]
    version = _VERSION.search(parsed.config or "")
    if version:
        metadata["sumo_version"] = version.group(1)
    return metadata


def read_sumo_fcd(path: str | os.PathLike[str], *, skip_bad_tracks: bool = False, vtypes: Any = None) -> Recording:
    """Read a SUMO FCD file (``sumo --fcd-output``; module docstring) as a :class:`Recording` (source ``sumo``).

    Args:
        path: the FCD XML file.
        skip_bad_tracks: leave a vehicle with a problem out (reported in ``Recording.skipped``) instead of raising.
        vtypes: a path or a list of paths to SUMO XML files holding the vehicles' ``<vType>`` elements; None: the
            route and additional files named in the FCD's configuration comment (relative to its directory).

    Raises:
        ConfigError: the file is no FCD (another root element, geo coordinates, not XML), its timesteps are not
            one period apart, a vehicle's vType is defined nowhere, or a vehicle breaks a rule (unless skipped);
            the message names the file, the vehicle and the timestep's time.
    """
    path = Path(path)
    files = None if vtypes is None else vtype_paths(vtypes)
    parsed = _parse(path)
    options = _options(parsed.config)
    if options.get("fcd-output.geo", "").lower() in _TRUE:
        raise _geo_error(path)
    period_s = _period_s(path, parsed)
    v = parsed.vehicles.columns()
    used = list(parsed.vehicles.types)
    footprints = _footprints(path, used, files if files is not None else _named_files(path, options), files is not None)
    size = np.array([f[:2] for f in footprints] + [(math.nan, math.nan)], dtype=np.float64)  # [-1]: no type
    kinds = np.array(["car" if f[2] == "passenger" else f[2] for f in footprints] + ["unknown"], dtype=object)
    ids = _track_ids(list(parsed.vehicles.codes))
    v["t_s"] = np.array(parsed.times_s)[v["step"]]
    length_m = size[v["type"], 0]
    states = _states(v, length_m)
    names = _Names(parsed, v)
    bad = parsed.vehicles.bad
    rows = Rows(
        path=path,
        line=np.arange(1, v["code"].size + 1),  # the vehicle element's ordinal: the messages name vehicle and time
        track_id=ids[v["code"]],
        steps=(StepKey("timestep", v["step"].astype(np.float64), 1.0),),
        t_s=v["t_s"],
        **states,
        length_m=length_m,
        width_m=size[v["type"], 1],
        agent_type=kinds[v["type"]],
        labels=_LABELS,
        problem_rows=np.array(sorted(bad), dtype=np.int64),
        describe_problem=lambda row: names.bad_value(row, bad[row]),
    )
    return build_recording(
        rows,
        frame_rate_hz=1.0 / period_s,
        source="sumo",
        metadata=_metadata(path, parsed, options, period_s, ids, v),
        skip_bad_tracks=skip_bad_tracks,
        track_problems=_track_problems(v, states, names, ids),
    )
