"""Episode results on disk: one JSON line per episode, appended and synced as each one finishes.

An interrupted run keeps every finished episode; running again skips their keys. A torn last line
(the process died while writing) is ignored and its episode recomputed. Failed episodes go to
``errors.jsonl`` and are retried on the next run.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["ResultStore"]


def _encode(obj: Any) -> Any:
    if hasattr(obj, "tolist"):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


class ResultStore:
    """Append-only JSONL store of episode results in ``directory``, keyed by ``row["key"]``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.results_path = self.directory / "episodes.jsonl"
        self.errors_path = self.directory / "errors.jsonl"
        self.rows: dict[str, dict[str, Any]] = {}
        for row in self._read(self.results_path):
            self.rows.setdefault(row["key"], row)

    @staticmethod
    def _read(path: Path) -> Iterable[dict[str, Any]]:
        if not path.exists():
            return []
        rows = []
        for line in path.read_text().splitlines():
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:  # noqa: PERF203  (each line parses on its own)
                continue  # a torn line from an interrupted write
        return rows

    def __contains__(self, key: str) -> bool:
        return key in self.rows

    def _append(self, path: Path, row: dict[str, Any]) -> None:
        line = json.dumps(row, default=_encode, allow_nan=True) + "\n"
        with path.open("a") as f:
            # a torn previous line would swallow this one: start on a fresh line
            if f.tell() and not path.read_bytes().endswith(b"\n"):
                f.write("\n")
            f.write(line)
            f.flush()
            os.fsync(f.fileno())

    def add(self, row: dict[str, Any]) -> None:
        """Record a finished episode (or, if ``row`` has ``"error"``, a failure)."""
        if "error" in row:
            self._append(self.errors_path, row)
            return
        if row["key"] in self.rows:
            return
        self._append(self.results_path, row)
        self.rows[row["key"]] = row

    def errors(self) -> list[dict[str, Any]]:
        """Failures recorded by runs so far whose episode has not succeeded since."""
        return [r for r in self._read(self.errors_path) if r["key"] not in self.rows]
