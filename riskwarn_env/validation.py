"""Validation helpers shared by every config of the package: clear errors that name the bad key.

Plain Python and NumPy; no Gymnasium.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any, ClassVar, TypeVar

import numpy as np

__all__ = [
    "Config",
    "ConfigError",
    "check_bool",
    "check_choice",
    "check_finite_sequence",
    "check_int",
    "check_range",
    "check_ranges",
    "config_from_mapping",
]

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration key is unknown or its value is outside the allowed range."""


def _interval(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def check_range(
    key: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``value`` as a float, or raise :class:`ConfigError` naming ``key`` and the allowed interval."""
    if isinstance(value, (bool, np.bool_)):
        raise ConfigError(f"{key}={value!r} is a bool; expected a number in {_interval(lo, hi, lo_open, hi_open)}")
    if not isinstance(value, (int, float, np.integer, np.floating)):  # numbers are numbers: no "15", no None
        raise ConfigError(
            f"{key}={value!r} is not a number; expected a number in {_interval(lo, hi, lo_open, hi_open)}"
        )
    try:
        x = float(value)
    except OverflowError:  # an int too large for a float
        raise ConfigError(f"{key}={value!r} is out of range; allowed: {_interval(lo, hi, lo_open, hi_open)}") from None
    bad = (
        not math.isfinite(x)
        or (lo is not None and (x < lo or (lo_open and x == lo)))
        or (hi is not None and (x > hi or (hi_open and x == hi)))
    )
    if bad:
        raise ConfigError(f"{key}={value!r} is out of range; allowed: {_interval(lo, hi, lo_open, hi_open)}")
    return x


def check_ranges(config: Any, ranges: Mapping[str, tuple[float, float, bool]]) -> None:
    """Check and set every ``key: (low, high, low excluded)`` of ``ranges`` on the frozen dataclass ``config``."""
    for key, (lo, hi, lo_open) in ranges.items():
        object.__setattr__(config, key, check_range(key, getattr(config, key), lo, hi, lo_open=lo_open))


def check_int(key: str, value: Any, minimum: int | None = None, maximum: int | None = None) -> int:
    """Return ``value`` as an int (Python or NumPy integer, not bool) in [minimum, maximum], or :class:`ConfigError`."""
    bad = (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, np.integer))
        or (minimum is not None and value < minimum)
        or (maximum is not None and value > maximum)
    )
    if bad:
        if minimum is not None and maximum is not None:
            bound = f" in [{minimum}, {maximum}]"
        elif minimum is not None:
            bound = f" >= {minimum}"
        else:
            bound = "" if maximum is None else f" <= {maximum}"
        raise ConfigError(f"{key}={value!r} must be an integer{bound}")
    return int(value)


def check_bool(key: str, value: Any) -> bool:
    """Return ``value`` if it is a bool, else raise :class:`ConfigError`."""
    if not isinstance(value, (bool, np.bool_)):
        raise ConfigError(f"{key}={value!r} must be a bool")
    return bool(value)


def check_choice(key: str, value: Any, choices: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``choices``, else raise :class:`ConfigError` listing them."""
    choices = tuple(choices)
    if value not in choices:
        raise ConfigError(f"{key}={value!r} is not allowed; choose one of {list(choices)}")
    return value


def check_finite_sequence(
    key: str, values: Any, *, min_length: int = 1, max_length: int | None = None, unique: bool = False
) -> tuple[float, ...]:
    """Return ``values`` as a tuple of finite floats with ``min_length`` to ``max_length`` entries.

    ``unique``: entries that agree to 6 significant digits (the precision of result keys) are an error.
    """
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Iterable):
        raise ConfigError(f"{key}={values!r} must be a sequence of numbers")
    out = tuple(check_range(f"{key}[{i}]", v) for i, v in enumerate(values))
    if len(out) < min_length:
        raise ConfigError(f"{key} has {len(out)} entries; at least {min_length} required")
    if max_length is not None and len(out) > max_length:
        raise ConfigError(f"{key} has {len(out)} entries; at most {max_length} allowed")
    if unique:
        seen: dict[str, float] = {}
        for v in out:
            if f"{v:.6g}" in seen:
                raise ConfigError(f"{key}={list(out)} repeats {seen[f'{v:.6g}']:g} (entries must differ in 6 digits)")
            seen[f"{v:.6g}"] = v
    return out


def config_from_mapping(cls: type[T], mapping: Mapping[str, Any] | None) -> T:
    """Build the dataclass ``cls`` from ``mapping``; unknown keys raise :class:`ConfigError` listing valid ones."""
    mapping = dict(mapping or {})
    names = [f.name for f in dataclasses.fields(cls) if f.init]  # type: ignore[arg-type]
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(f"unknown {cls.__name__} key(s) {unknown}; valid keys: {sorted(names)}")
    return cls(**mapping)


def _plain(value: Any) -> Any:
    """``value`` as plain JSON/YAML data: nested configs and mappings as dicts, tuples as lists."""
    if isinstance(value, Config):
        return value.to_dict()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


class Config:
    """The one config pattern: a frozen, validated dataclass built from and written to plain mappings.

    Subclasses are ``@dataclasses.dataclass(frozen=True)`` classes that validate in ``__post_init__``.
    ``MERGED_KEYS`` names mapping-valued keys that :meth:`replace` merges key by key instead of replacing.
    """

    MERGED_KEYS: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def from_dict(cls: type[T], mapping: Mapping[str, Any] | None = None) -> T:
        """Build from a mapping of (some of) the keys; unknown keys raise :class:`ConfigError` naming the valid ones."""
        if mapping is not None and not isinstance(mapping, Mapping):
            raise ConfigError(f"{cls.__name__} must be given a mapping of keys, got {type(mapping).__name__}")
        return config_from_mapping(cls, mapping)

    def to_dict(self) -> dict[str, Any]:
        """Every key as plain, JSON/YAML-serialisable data (``from_dict(to_dict())`` rebuilds the config)."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self) if f.init}  # type: ignore[arg-type]

    def replace(self: T, changes: Mapping[str, Any] | None = None, /, **kwargs: Any) -> T:
        """A validated copy with ``changes`` (a mapping and/or keywords) applied; ``MERGED_KEYS`` merge key by key."""
        if changes is not None and not isinstance(changes, Mapping):
            raise ConfigError(
                f"changes to {type(self).__name__} must be a mapping of keys, got {type(changes).__name__}"
            )
        changes = {**(changes or {}), **kwargs}
        current = self.to_dict()  # type: ignore[attr-defined]
        unknown = sorted(set(changes) - set(current))
        if unknown:
            raise ConfigError(f"unknown {type(self).__name__} key(s) {unknown}; valid keys: {sorted(current)}")
        for key in self.MERGED_KEYS:  # type: ignore[attr-defined]
            if key in changes:
                if not isinstance(changes[key], Mapping):
                    raise ConfigError(f"{key} must be a mapping, got {changes[key]!r}")
                changes[key] = {**current[key], **_plain(changes[key])}
        return type(self).from_dict({**current, **changes})  # type: ignore[attr-defined]
