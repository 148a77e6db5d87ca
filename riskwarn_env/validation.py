"""Validation helpers shared by every config of the package: clear errors that name the bad key.

Plain Python and NumPy; no Gymnasium.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

__all__ = ["ConfigError", "check_choice", "check_finite_sequence", "check_range", "config_from_mapping"]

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
    allowed = _interval(lo, hi, lo_open, hi_open)
    if isinstance(value, bool):
        raise ConfigError(f"{key}={value!r} is a bool; expected a number in {allowed}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{key}={value!r} is not a number; expected a number in {allowed}") from None
    bad = (
        not math.isfinite(x)
        or (lo is not None and (x < lo or (lo_open and x == lo)))
        or (hi is not None and (x > hi or (hi_open and x == hi)))
    )
    if bad:
        raise ConfigError(f"{key}={value!r} is out of range; allowed: {allowed}")
    return x


def check_choice(key: str, value: Any, choices: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``choices``, else raise :class:`ConfigError` listing them."""
    choices = tuple(choices)
    if value not in choices:
        raise ConfigError(f"{key}={value!r} is not allowed; choose one of {list(choices)}")
    return value


def check_finite_sequence(key: str, values: Any, *, min_length: int = 1) -> tuple[float, ...]:
    """Return ``values`` as a tuple of finite floats with at least ``min_length`` entries."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ConfigError(f"{key}={values!r} must be a sequence of numbers")
    out = tuple(check_range(f"{key}[{i}]", v) for i, v in enumerate(values))
    if len(out) < min_length:
        raise ConfigError(f"{key} has {len(out)} entries; at least {min_length} required")
    return out


def config_from_mapping(cls: type[T], mapping: Mapping[str, Any] | None) -> T:
    """Build the dataclass ``cls`` from ``mapping``; unknown keys raise :class:`ConfigError` listing valid ones."""
    mapping = dict(mapping or {})
    names = [f.name for f in dataclasses.fields(cls) if f.init]  # type: ignore[arg-type]
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(f"unknown {cls.__name__} key(s) {unknown}; valid keys: {sorted(names)}")
    return cls(**mapping)
