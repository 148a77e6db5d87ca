"""Where SUMO is: the optional ``sumo`` extra (``eclipse-sumo`` binaries, ``libsumo`` in-process API).

Nothing here imports SUMO at module import: :func:`libsumo` and :func:`binary` find it on first use and
raise one clear :class:`SumoMissing` line naming the extra when it is not installed.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import shutil
from pathlib import Path
from types import ModuleType

from riskwarn_env.validation import ConfigError

__all__ = ["INSTALL_HINT", "SUMO_VERSION", "SumoMissing", "binary", "libsumo", "versions"]

SUMO_VERSION = "1.28"
"""The SUMO minor version the project is written and tested against (the ``sumo`` extra pins it)."""
INSTALL_HINT = 'pip install -e ".[sumo]"  (eclipse-sumo and libsumo 1.28)'


class SumoMissing(ConfigError):
    """SUMO (the ``sumo`` extra) is not installed."""


def _missing(what: str) -> SumoMissing:
    return SumoMissing(f"SUMO is not installed ({what} not found): {INSTALL_HINT}")


def libsumo() -> ModuleType:
    """The ``libsumo`` module (SUMO in this process), or :class:`SumoMissing`."""
    try:
        return importlib.import_module("libsumo")
    except ImportError:
        raise _missing("the libsumo module") from None


def binary(name: str) -> str:
    """The path of SUMO's program ``name`` (``sumo``, ``netconvert``): the ``eclipse-sumo`` wheel's, else on PATH."""
    try:
        home = Path(importlib.import_module("sumo").SUMO_HOME)
    except (ImportError, AttributeError):
        home = None
    if home is not None:
        for candidate in (home / "bin" / name, home / "bin" / f"{name}.exe"):
            if candidate.is_file():
                return str(candidate)
    found = shutil.which(name)
    if found is None:
        raise _missing(f"the {name} program")
    return found


def versions() -> dict[str, str]:
    """The installed versions of SUMO's Python packages (``"missing"`` for one that is not)."""
    return {package: _version(package) for package in ("eclipse-sumo", "libsumo")}


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "missing"
