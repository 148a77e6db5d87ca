"""SUMO's SSM device output (``ssm.xml``) as arrays, and its conflicts under literature thresholds.

:func:`read_ssm` reads every ``<conflict>`` of an ``SSMLog`` (SUMO's surrogate safety measures device,
``MSDevice_SSM``): the ego and foe (SUMO ids), begin and end, with ``device.ssm.trajectories`` the per-step
spans (times, encounter types, TTC, DRAC, positions, velocities, conflict points; ``NA`` as NaN) and the
summaries ``minTTC``, ``maxDRAC``, ``PET``. ``<globalMeasures>`` (BR, SGAP, TGAP) are not read.

:func:`ssm_conflicts` turns a log into the events an independent observer would count: per ego, runs of TTC
below 1.5 s, DRAC above 3.4 m/s² and PETs below 1.5 s (sources at the constants). It is the reference the
project's own observable events (:mod:`riskwarn_env.recordings.events`) are checked against.

What SUMO computes (``src/microsim/devices/MSDevice_SSM.cpp``, ``determineTTCandDRAC``, ``classifyEncounter``):
for a lead/follow pair on one lane the gap is the leader's back bumper minus the follower's front bumper
along the lane (``getBackPositionOnLane() - getPositionOnLane()``, no ``minGap``), TTC = gap / (v_follower −
v_leader) at constant speeds (NA unless closing; 0 once the gap is ≤ 0), DRAC = (Δv)² / (2 gap). Positions
are the front bumper's (``getPosition()``). Plain NumPy and :mod:`xml.etree`; no SUMO needed.
"""

from __future__ import annotations

import dataclasses
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from riskwarn_env.validation import ConfigError, check_range

__all__ = [
    "DRAC_CONFLICT_MPS2",
    "EGO_FOLLOWS",
    "ENCOUNTER_TYPES",
    "FOLLOWING_FOLLOWER",
    "FOLLOWING_LEADER",
    "PET_CONFLICT_S",
    "TTC_CONFLICT_S",
    "SsmConflict",
    "SsmEvent",
    "SsmExtreme",
    "SsmLog",
    "read_ssm",
    "ssm_conflicts",
]

ENCOUNTER_TYPES = {
    0: "NOCONFLICT_AHEAD", 1: "FOLLOWING", 2: "FOLLOWING_FOLLOWER", 3: "FOLLOWING_LEADER", 4: "ON_ADJACENT_LANES",
    5: "MERGING", 6: "MERGING_LEADER", 7: "MERGING_FOLLOWER", 8: "MERGING_ADJACENT", 9: "CROSSING",
    10: "CROSSING_LEADER", 11: "CROSSING_FOLLOWER", 12: "EGO_ENTERED_CONFLICT_AREA", 13: "FOE_ENTERED_CONFLICT_AREA",
    14: "EGO_LEFT_CONFLICT_AREA", 15: "FOE_LEFT_CONFLICT_AREA", 16: "BOTH_ENTERED_CONFLICT_AREA",
    17: "BOTH_LEFT_CONFLICT_AREA", 18: "FOLLOWING_PASSED", 19: "MERGING_PASSED", 20: "ONCOMING", 111: "COLLISION",
}  # fmt: skip
"""SUMO's encounter type codes (``MSDevice_SSM.h``, ``enum EncounterType``; the SSM device's documentation)."""
FOLLOWING_FOLLOWER, FOLLOWING_LEADER = 2, 3
"""The ego follows the foe (TTC: the ego's approach); the foe follows the ego (TTC: the foe's approach)."""
EGO_FOLLOWS = frozenset({2, 7, 11, 13, 20})
"""The types whose TTC and DRAC are the ego's own approach (SUMO computes them from the ego's distance and
speed): FOLLOWING_FOLLOWER, MERGING_FOLLOWER, CROSSING_FOLLOWER, FOE_ENTERED_CONFLICT_AREA, ONCOMING."""
TTC_CONFLICT_S = 1.5
"""A TTC conflict: below this [s]: SSAM's default maximum TTC (FHWA's Surrogate Safety Assessment Model,
Gettman et al., FHWA-HRT-08-051, 2008), the project's own ``riskwarn_env.recordings.events.TTC_CONFLICT_S``.
SUMO's own default threshold (3.0 s) only decides which encounters its log keeps."""
DRAC_CONFLICT_MPS2 = 3.4
"""A DRAC conflict: above this [m/s²]: the deceleration most drivers exceed when braking for an unexpected
object (AASHTO, *A Policy on Geometric Design of Highways and Streets*, the stopping-sight-distance rate of
3.4 m/s²); Archer (2005, KTH thesis) used 3.35 m/s², SUMO's MDRAC default is 3.4 m/s²."""
PET_CONFLICT_S = 1.5
"""A PET conflict: below this [s]: the critical PET of Peesapati, Hunter & Rodgers (J. Safety Research 66,
2018), the project's ``PET_CONFLICT_S``; SSAM's default maximum PET (5 s) only filters what it records."""
_EXTREMES = {"minTTC": "min_ttc", "maxDRAC": "max_drac", "PET": "pet"}
_FLOAT_SPANS = {"TTCSpan": "ttc_s", "DRACSpan": "drac_mps2"}
_VECTOR_SPANS = {
    "egoPosition": "ego_position_m", "egoVelocity": "ego_velocity_mps", "foePosition": "foe_position_m",
    "foeVelocity": "foe_velocity_mps", "conflictPoint": "conflict_point_m",
}  # fmt: skip
_TEXT_SPANS = ("egoLane", "foeLane")


@dataclasses.dataclass(frozen=True, eq=False)
class SsmExtreme:
    """A conflict's ``minTTC``, ``maxDRAC`` or ``PET``: when, what, where (NaN / -1 for SUMO's ``NA``)."""

    time_s: float
    value: float
    encounter_type: int
    position_m: tuple[float, float]
    speed_mps: float = math.nan


@dataclasses.dataclass(frozen=True, eq=False)
class SsmConflict:
    """One ``<conflict>``: an encounter of ``ego`` (the device's vehicle) with ``foe`` past a threshold.

    The per-step arrays (T,) are empty / None without ``device.ssm.trajectories``.

    Attributes:
        ego, foe: SUMO vehicle ids.
        begin_s, end_s: the encounter's logged span [s].
        time_s: (T,) the steps [s]; ``encounter_type`` (T,) SUMO's codes (:data:`ENCOUNTER_TYPES`).
        ttc_s, drac_mps2: (T,) NaN where SUMO wrote NA (not defined; a DRAC of 0 is written NA too); None
            without the span (the measure not recorded, or no trajectories: then see ``min_ttc``, ``max_drac``).
        ego_position_m, foe_position_m: (T, 2) front bumpers [m]; ``*_velocity_mps`` (T, 2); ``conflict_point_m``
            (T, 2) (for following: the leader's back), NaN where NA; None when not in the file.
        min_ttc, max_drac, pet: the summaries (None if the measure was not recorded).
        spans: other per-step spans by element name (e.g. ``egoLanePosition``, ``PPETSpan``; lanes as strings).
        index: the conflict's position in the file (0-based).
    """

    ego: str
    foe: str
    begin_s: float
    end_s: float
    time_s: np.ndarray
    encounter_type: np.ndarray
    ttc_s: np.ndarray | None = None
    drac_mps2: np.ndarray | None = None
    ego_position_m: np.ndarray | None = None
    ego_velocity_mps: np.ndarray | None = None
    foe_position_m: np.ndarray | None = None
    foe_velocity_mps: np.ndarray | None = None
    conflict_point_m: np.ndarray | None = None
    min_ttc: SsmExtreme | None = None
    max_drac: SsmExtreme | None = None
    pet: SsmExtreme | None = None
    spans: Mapping[str, np.ndarray] = dataclasses.field(default_factory=dict)
    index: int = 0


@dataclasses.dataclass(frozen=True, eq=False)
class SsmLog:
    """Every conflict of one ``ssm.xml``, in file order."""

    conflicts: tuple[SsmConflict, ...]
    path: Path | None = None

    def __len__(self) -> int:
        return len(self.conflicts)

    def __iter__(self) -> Iterator[SsmConflict]:
        return iter(self.conflicts)

    @property
    def egos(self) -> tuple[str, ...]:
        """The egos with at least one conflict, sorted."""
        return tuple(sorted({c.ego for c in self.conflicts}))

    def of(self, ego: str) -> tuple[SsmConflict, ...]:
        """The conflicts whose ego is ``ego``."""
        return tuple(c for c in self.conflicts if c.ego == ego)


class _Bad(Exception):
    """A problem of one conflict, completed with the file and the conflict by :func:`read_ssm`."""


def _number(text: str | None, what: str, *, na: bool = True) -> float:
    if text is None:
        raise _Bad(f"has no {what}")
    if na and text == "NA":
        return math.nan
    try:
        value = float(text)
    except ValueError:
        raise _Bad(f"{what}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise _Bad(f"{what}={text!r} is not finite")
    return value


def _floats(text: str, what: str) -> np.ndarray:
    """Space-separated numbers with NA as NaN (one conversion per span, no loop over steps)."""
    tokens = np.array(text.split(), dtype=str)
    out = np.full(tokens.size, np.nan)
    given = tokens != "NA"
    try:
        out[given] = tokens[given].astype(float)
    except ValueError:
        raise _Bad(f"{what} holds a value that is neither a number nor NA") from None
    if not np.all(np.isfinite(out[given])):
        raise _Bad(f"{what} holds a value that is not finite")
    return out


def _vectors(text: str, what: str) -> np.ndarray:
    """Space-separated ``x,y`` (or ``x,y,z``) coordinates with NA as NaN: (T, 2)."""
    tokens = np.array(text.split(), dtype=str)
    out = np.full((tokens.size, 2), np.nan)
    given = tokens != "NA"
    commas = np.char.count(tokens[given], ",")
    if commas.size and (commas.min() != commas.max() or commas[0] not in (1, 2)):
        raise _Bad(f"{what} must hold x,y coordinates (or NA)")
    if commas.size:
        parts = _floats(" ".join(tokens[given]).replace(",", " "), what).reshape(commas.size, int(commas[0]) + 1)
        if np.isnan(parts).any():
            raise _Bad(f"{what} holds an NA inside a coordinate")
        out[given] = parts[:, :2]
    return out


def _extreme(element: ET.Element, tag: str) -> SsmExtreme:
    a = element.attrib
    position = a.get("position", "NA")
    xy = (math.nan, math.nan) if position == "NA" else tuple(_vectors(position, f"{tag} position")[0])
    kind = _number(a.get("type", "NA"), f"{tag} type")
    if not math.isnan(kind) and kind != int(kind):
        raise _Bad(f"{tag} type={a['type']!r} is not an integer")
    return SsmExtreme(
        time_s=_number(a.get("time"), f"{tag} time"),
        value=_number(a.get("value"), f"{tag} value"),
        encounter_type=-1 if math.isnan(kind) else int(kind),
        position_m=(float(xy[0]), float(xy[1])),
        speed_mps=_number(a.get("speed", "NA"), f"{tag} speed"),
    )


def _types(text: str) -> np.ndarray:
    values = _floats(text, "typeSpan")
    if np.isnan(values).any() or np.any(values != np.round(values)) or np.any(values < 0):
        raise _Bad("typeSpan must hold non-negative integer type codes")
    return values.astype(np.int64)


def _span(child: ET.Element, tag: str) -> np.ndarray:
    text = child.get("values")
    if text is None:
        raise _Bad(f"<{tag}> has no values attribute")
    if tag in _VECTOR_SPANS:
        return _vectors(text, tag)
    if tag in _TEXT_SPANS:
        return np.array(text.split(), dtype=str)
    return _types(text) if tag == "typeSpan" else _floats(text, tag)


def _children(element: ET.Element) -> tuple[dict[str, np.ndarray], dict[str, SsmExtreme]]:
    spans: dict[str, np.ndarray] = {}
    extremes: dict[str, SsmExtreme] = {}
    for child in element:
        tag = child.tag
        if tag in spans or tag in extremes:
            raise _Bad(f"has <{tag}> twice")
        if tag in _EXTREMES:
            extremes[tag] = _extreme(child, tag)
        elif "values" in child.attrib or tag.endswith("Span") or tag in _VECTOR_SPANS:
            spans[tag] = _span(child, tag)
    return spans, extremes


def _check_spans(spans: dict[str, np.ndarray]) -> np.ndarray:
    """The times; every span as long as them, the times ascending."""
    if not spans:
        return np.zeros(0)
    if "timeSpan" not in spans:
        raise _Bad(f"has per-step spans {sorted(spans)} but no <timeSpan>")
    time_s = spans["timeSpan"]
    if np.isnan(time_s).any() or np.any(np.diff(time_s) <= 0.0):
        raise _Bad("timeSpan must hold ascending times without NA")
    for tag, values in spans.items():
        if len(values) != len(time_s):
            raise _Bad(f"<{tag}> has {len(values)} values for {len(time_s)} times")
    if "typeSpan" not in spans:
        raise _Bad("has a <timeSpan> but no <typeSpan>")
    return time_s


def _conflict(element: ET.Element, index: int) -> SsmConflict:
    a = element.attrib
    ego, foe = a.get("ego"), a.get("foe")
    if not ego or not foe:
        raise _Bad("needs non-empty ego and foe attributes")
    begin_s = _number(a.get("begin"), "begin", na=False)
    end_s = _number(a.get("end"), "end", na=False)
    if end_s < begin_s:
        raise _Bad(f"ends (end={end_s:g}) before it begins (begin={begin_s:g})")
    spans, extremes = _children(element)
    time_s = _check_spans(spans)
    known = {"timeSpan", "typeSpan", *_FLOAT_SPANS, *_VECTOR_SPANS}
    fields = {
        _FLOAT_SPANS.get(t) or _VECTOR_SPANS[t]: v for t, v in spans.items() if t in known - {"timeSpan", "typeSpan"}
    }
    fields |= {_EXTREMES[t]: v for t, v in extremes.items()}
    for array in spans.values():
        array.setflags(write=False)
    return SsmConflict(
        ego=ego,
        foe=foe,
        begin_s=begin_s,
        end_s=end_s,
        time_s=time_s,
        encounter_type=spans.get("typeSpan", np.zeros(0, dtype=np.int64)),
        spans={t: v for t, v in spans.items() if t not in known},
        index=index,
        **fields,
    )


def _describe(element: ET.Element, index: int) -> str:
    a = element.attrib
    return f"conflict {index} (ego={a.get('ego')!r}, foe={a.get('foe')!r}, begin={a.get('begin')!r})"


def read_ssm(path: str | os.PathLike[str]) -> SsmLog:
    """The conflicts of SUMO's SSM output ``path`` (``<SSMLog>``), in file order.

    Raises:
        ConfigError: the file cannot be read, is not well-formed XML (its line and column), its root is not
            ``SSMLog``, or a conflict is wrong (which one, and what: missing ego/foe/begin/end, a value that is
            neither a number nor NA, spans of different lengths, times not ascending, a type code no integer).
    """
    path = Path(path)
    if path.is_file() and path.stat().st_size == 0:
        raise ConfigError(f"{path}: is empty; expected SUMO's SSM output (<SSMLog>)")
    conflicts: list[SsmConflict] = []
    root: ET.Element | None = None
    try:
        for event, element in ET.iterparse(path, events=("start", "end")):
            if event == "start":
                if root is None:
                    root = element
                    if element.tag != "SSMLog":
                        raise ConfigError(f"{path}: the root element is <{element.tag}>, not SUMO's <SSMLog>")
                continue
            if element.tag == "conflict":
                try:
                    conflicts.append(_conflict(element, len(conflicts)))
                except _Bad as bad:
                    raise ConfigError(f"{path}: {_describe(element, len(conflicts))} {bad}") from None
                root.clear()  # type: ignore[union-attr]  # keep memory flat on long runs
            elif element.tag == "globalMeasures":
                root.clear()  # type: ignore[union-attr]
    except ET.ParseError as error:
        line, column = error.position
        raise ConfigError(f"{path}: not well-formed XML at line {line}, column {column + 1} ({error.msg})") from None
    except OSError as error:
        raise ConfigError(f"{path}: cannot be read ({error.strerror or error})") from None
    if root is None:
        raise ConfigError(f"{path}: is empty; expected SUMO's SSM output (<SSMLog>)")
    return SsmLog(tuple(conflicts), path)


@dataclasses.dataclass(frozen=True)
class SsmEvent:
    """A conflict of ``ego`` with ``foe`` under a threshold: ``measure`` ``TTC``, ``DRAC`` or ``PET``.

    ``time_s`` is the onset (the first step of a run past the threshold; for PET and logs without
    trajectories the summary's time), ``value`` the run's extreme (smallest TTC, largest DRAC, the PET).
    """

    ego: str
    foe: str
    measure: str
    time_s: float
    value: float
    encounter_type: int
    conflict: int


def _runs(flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and ends (exclusive) of the runs of True."""
    edges = np.diff(np.concatenate(([0], flags.astype(np.int8), [0])))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def _span_events(c: SsmConflict, measure: str, values: np.ndarray, passed: np.ndarray) -> list[SsmEvent]:
    """One event per run of ``passed``: its first step, and the run's extreme value."""
    starts, ends = _runs(passed)
    if not starts.size:
        return []
    best = np.fmin.reduceat if measure == "TTC" else np.fmax.reduceat
    padded = np.append(np.where(passed, values, np.nan), np.nan)  # an end may be the span's length
    extreme = best(padded, np.column_stack([starts, ends]).ravel())[::2]
    return [
        SsmEvent(c.ego, c.foe, measure, float(c.time_s[s]), float(v), int(c.encounter_type[s]), c.index)
        for s, v in zip(starts.tolist(), extreme.tolist(), strict=True)
    ]


def _summary_event(c: SsmConflict, measure: str, extreme: SsmExtreme | None, passes) -> list[SsmEvent]:
    if extreme is None or math.isnan(extreme.value) or not passes(extreme.value):
        return []
    return [SsmEvent(c.ego, c.foe, measure, extreme.time_s, extreme.value, extreme.encounter_type, c.index)]


def _events(
    c: SsmConflict, ttc_s: float, drac_mps2: float, pet_s: float, roles: frozenset[int] | None
) -> list[SsmEvent]:
    events = _summary_event(c, "PET", c.pet, lambda v: v < pet_s)
    if c.time_s.size:
        role = np.isin(c.encounter_type, list(roles)) if roles is not None else np.ones(c.time_s.size, dtype=bool)
        with np.errstate(invalid="ignore"):
            if c.ttc_s is not None:
                events += _span_events(c, "TTC", c.ttc_s, (c.ttc_s < ttc_s) & role)
            if c.drac_mps2 is not None:
                events += _span_events(c, "DRAC", c.drac_mps2, (c.drac_mps2 > drac_mps2) & role)
        return events
    for measure, extreme, passes in (
        ("TTC", c.min_ttc, lambda v: v < ttc_s),
        ("DRAC", c.max_drac, lambda v: v > drac_mps2),
    ):
        if extreme is not None and (roles is None or extreme.encounter_type in roles):
            events += _summary_event(c, measure, extreme, passes)
    return events


def ssm_conflicts(
    log: SsmLog,
    ttc_s: float = TTC_CONFLICT_S,
    drac_mps2: float = DRAC_CONFLICT_MPS2,
    pet_s: float = PET_CONFLICT_S,
    *,
    ego_follows: bool = True,
) -> dict[str, tuple[SsmEvent, ...]]:
    """Per ego of ``log`` (every ego it names, sorted) its conflicts under the thresholds, by time.

    TTC below ``ttc_s``, DRAC above ``drac_mps2``: one event per run of steps past the threshold (with
    trajectories; else the summary ``minTTC`` / ``maxDRAC``); PET below ``pet_s``: the conflict's ``PET``.
    With ``ego_follows`` (default) TTC and DRAC count only on steps whose type makes them the ego's own
    approach (:data:`EGO_FOLLOWS`): SUMO logs a following pair twice (the follower's and the leader's device),
    and the project's TTC events belong to the follower. PET (symmetric) counts for both.
    """
    ttc_s = check_range("ttc_s", ttc_s, 0.0, None, lo_open=True)
    drac_mps2 = check_range("drac_mps2", drac_mps2, 0.0, None, lo_open=True)
    pet_s = check_range("pet_s", pet_s, 0.0, None, lo_open=True)
    roles = EGO_FOLLOWS if ego_follows else None
    out: dict[str, list[SsmEvent]] = {ego: [] for ego in log.egos}
    for conflict in log:
        out[conflict.ego] += _events(conflict, ttc_s, drac_mps2, pet_s, roles)
    return {ego: tuple(sorted(events, key=lambda e: (e.time_s, e.foe, e.measure))) for ego, events in out.items()}
