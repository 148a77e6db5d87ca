"""Reading a CSV file of recorded traffic once, with errors that name the file, the line and the column.

Plain Python (the csv module) and NumPy. Numeric columns are converted in chunks of :data:`CHUNK_ROWS` rows
(so a large file never holds all its fields as Python strings); a value that is not a number or not finite is
not an error here but a *problem* of its row, which the readers attribute to the row's track (so that
``skip_bad_tracks`` can leave that track out). Everything else that is wrong with the file raises
:class:`ConfigError`: it cannot be read, it is binary, not UTF-8, empty, has no data rows, lacks a column,
repeats one, or a row has the wrong number of fields.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import math
import re
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from riskwarn_env.validation import ConfigError

__all__ = ["CHUNK_ROWS", "Table", "check_text_file", "file_error", "read_header", "read_lines", "read_table"]

CHUNK_ROWS = 4096
"""Rows converted to numbers at once."""
SNIFF_BYTES = 8192
"""Leading bytes inspected for binary content (a NUL byte) and UTF-8."""
MAX_SHOWN_CHARS = 40
"""Longest raw value quoted in an error message."""
_NOT_UTF8 = re.compile("[\udc80-\udcff]")
"""A byte that is no UTF-8, decoded with ``surrogateescape``."""


def file_error(path: Path, message: str, line: int | None = None) -> ConfigError:
    """A :class:`ConfigError` naming ``path`` (and the 1-based ``line``, as an editor shows it)."""
    where = f"{str(path)!r}" if line is None else f"{str(path)!r}, line {line}"
    return ConfigError(f"{where}: {message}")


def shown(value: str) -> str:
    """``value`` quoted for a message, shortened to :data:`MAX_SHOWN_CHARS`."""
    return repr(value if len(value) <= MAX_SHOWN_CHARS else value[:MAX_SHOWN_CHARS] + "…")


def check_text_file(path: Path) -> bytes:
    """The leading bytes of ``path``; :class:`ConfigError` if it cannot be read, is empty or is binary."""
    try:
        with path.open("rb") as f:
            head = f.read(SNIFF_BYTES)
    except OSError as err:
        raise file_error(path, f"cannot read the file: {err.strerror or err}") from None
    xml = path.suffix.lower() == ".xml" or ".xml." in path.name.lower()
    if not head.strip():
        want = "SUMO's FCD XML (<fcd-export>)" if xml else "a CSV file with a header line and data rows"
        raise file_error(path, f"the file is empty; expected {want}")
    if head.startswith(b"\x1f\x8b"):
        raise file_error(path, "the file is gzip-compressed; gunzip it first (the readers take plain text)")
    if b"\x00" in head:
        raise file_error(path, f"the file is binary (a NUL byte at byte {head.index(0)}); expected a CSV text file")
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as err:
        if err.start < len(head) - 4:  # not just a character cut at the end of the sniffed bytes
            line = head.count(b"\n", 0, err.start) + 1
            raise file_error(path, "the file is not UTF-8 text; expected a CSV text file", line) from None
    return head


@dataclasses.dataclass(frozen=True, eq=False)
class Table:
    """The rows of one CSV file: the wanted columns, each row's line, and the values that are no numbers.

    Attributes:
        path: the file.
        preamble: the raw lines before the header (without line ends).
        header: the header's column names, stripped.
        header_line: the header's line number (1-based).
        line: (N,) int64, the line each row ends on (1-based).
        numbers: numeric column name -> (N,) float64; NaN where the text is not a number.
        texts: text column name -> (N,) object array of str.
        unparsed: numeric column name -> {row: raw text} of the values that are not numbers.
    """

    path: Path
    preamble: tuple[str, ...]
    header: tuple[str, ...]
    header_line: int
    line: np.ndarray
    numbers: dict[str, np.ndarray]
    texts: dict[str, np.ndarray]
    unparsed: dict[str, dict[int, str]]

    def __len__(self) -> int:
        return int(self.line.size)

    def problems(self, columns: Sequence[str], integral: Sequence[str] = ()) -> tuple[np.ndarray, Callable[[int], str]]:
        """The rows (ascending) with a problem, and a function saying what is wrong with such a row.

        A row has a problem where a column of ``columns`` is not a finite number or one of ``integral`` is not an
        integer; the function names the first such column and the row's line.
        """
        bad = np.zeros(len(self), dtype=bool)
        for name in columns:
            bad |= ~np.isfinite(self.numbers[name])
        with np.errstate(invalid="ignore"):
            for name in integral:
                bad |= self.numbers[name] != np.round(self.numbers[name])
        return np.flatnonzero(bad), lambda row: self.problem(row, columns, integral)

    def problem(self, row: int, columns: Sequence[str], integral: Sequence[str] = ()) -> str:
        """What is wrong with ``row`` (see :meth:`problems`), with its line."""
        for name in columns:
            if row in self.unparsed[name]:
                value = self.unparsed[name][row]
                return f"line {self.line[row]}: column {name!r} is {shown(value)}; expected a number"
            number = float(self.numbers[name][row])
            if not math.isfinite(number):
                return f"line {self.line[row]}: column {name!r} is {number}; expected a finite number"
            if name in integral and number != round(number):
                return f"line {self.line[row]}: column {name!r} is {number:g}; expected an integer"
        raise ValueError(f"row {row} has no problem in {list(columns)}")  # a caller's bug, not the file's

    def integers(self, name: str) -> np.ndarray:
        """Column ``name`` as int64; :class:`ConfigError` at the first value that is not an integer."""
        values = self.numbers[name]
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(values) | (values != np.round(values)) | (np.abs(values) > 2.0**53)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            text = self.unparsed[name].get(row, f"{values[row]:g}")
            raise file_error(self.path, f"column {name!r} is {shown(text)}; expected an integer", int(self.line[row]))
        return values.astype(np.int64)


def _number(text: str) -> float | None:
    """``text`` as a float, None if it is not a number."""
    try:
        return float(text)
    except (ValueError, OverflowError):
        return None


def _to_numbers(texts: list[str], first_row: int, unparsed: dict[int, str]) -> np.ndarray:
    """``texts`` as float64 (NaN where not a number, recorded in ``unparsed`` by row)."""
    try:
        return np.array(texts, dtype=np.float64)
    except (ValueError, OverflowError):
        values = [_number(text) for text in texts]  # only a chunk with a bad value, one by one
        unparsed.update({first_row + i: texts[i] for i, value in enumerate(values) if value is None})
        return np.array([np.nan if value is None else value for value in values], dtype=np.float64)


def _header(path: Path, reader: Iterator[list[str]]) -> tuple[str, ...]:
    for row in reader:
        if row:
            names = tuple(name.strip() for name in row)
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                raise file_error(path, f"the header repeats the column(s) {twice}", getattr(reader, "line_num", None))
            return names
    raise file_error(path, "the file has no header line; expected a CSV header and data rows")


def _columns(
    path: Path, header: Sequence[str], wanted: Sequence[str], optional: Sequence[str], expected: Sequence[str]
) -> dict[str, int]:
    missing = [name for name in expected if name in wanted and name not in header]
    missing += [name for name in wanted if name not in header and name not in missing]
    if missing:
        raise file_error(
            path, f"missing column(s) {missing}; expected the columns {list(expected)}, found {list(header)}"
        )
    return {name: header.index(name) for name in (*wanted, *optional) if name in header}


class _Lines:
    """The lines of a text file, counted; a byte that is no UTF-8 raises :class:`ConfigError` with its line.

    The file is decoded with ``surrogateescape``, so such a byte arrives as a lone surrogate in its own line
    (a decoder error would be raised a buffer ahead of the line it is on).
    """

    def __init__(self, path: Path, file: IO[str]) -> None:
        self.path, self.file, self.number = path, file, 0

    def __iter__(self) -> _Lines:
        return self

    def __next__(self) -> str:
        line = next(self.file)
        self.number += 1
        if not line.isascii() and _NOT_UTF8.search(line):
            raise file_error(self.path, "the file is not UTF-8 text; expected a CSV text file", self.number)
        return line

    def raw(self, count: int) -> tuple[str, ...]:
        """The next ``count`` lines without line ends ("" past the end of the file)."""
        return tuple(next(self, "").rstrip("\r\n") for _ in range(count))


@contextlib.contextmanager
def _open_lines(path: Path) -> Iterator[_Lines]:
    check_text_file(path)
    try:
        file = path.open("r", encoding="utf-8-sig", errors="surrogateescape", newline="")
    except OSError as err:
        raise file_error(path, f"cannot read the file: {err.strerror or err}") from None
    with file:
        yield _Lines(path, file)


def read_lines(path: Path, count: int) -> tuple[str, ...]:
    """The first ``count`` raw lines of the text file ``path`` (without line ends; "" past the end)."""
    with _open_lines(path) as lines:
        return lines.raw(count)


def read_header(path: Path) -> tuple[str, ...]:
    """The header's column names of the CSV file ``path``."""
    with _open_lines(path) as lines:
        try:
            return _header(path, csv.reader(lines))
        except csv.Error as err:
            raise file_error(path, f"the header cannot be read as CSV text: {err}", lines.number) from None


def read_table(
    path: Path,
    numeric: Sequence[str],
    text: Sequence[str] = (),
    *,
    optional: Sequence[str] = (),
    optional_text: Sequence[str] = (),
    preamble: int = 0,
    expected: Sequence[str] = (),
) -> Table:
    """Read the CSV file ``path``: the ``numeric`` and ``text`` columns (required) and any ``optional`` ones.

    Args:
        path: the file.
        numeric: columns converted to float64 (NaN and an ``unparsed`` entry where not a number).
        text: columns kept as strings (stripped).
        optional: numeric columns read when the header has them.
        optional_text: text columns read when the header has them.
        preamble: raw lines before the header (e.g. a format marker), returned in :attr:`Table.preamble`.
        expected: the format's columns in their order, named when some are missing (default: the wanted ones).

    Raises:
        ConfigError: the file cannot be read, is binary, empty or not UTF-8, lacks a column, repeats one,
            has a row with another number of fields than the header, or has no data rows.
    """
    with _open_lines(path) as lines:
        try:
            before = lines.raw(preamble)
            reader = csv.reader(lines)
            header = _header(path, reader)
            header_line = reader.line_num + preamble
            wanted = [*numeric, *text]
            index = _columns(path, header, wanted, [*optional, *optional_text], expected or wanted)
            texts = [name for name in (*text, *optional_text) if name in index]
            return _read_rows(path, reader, before, header, header_line, index, texts)
        except csv.Error as err:
            raise file_error(path, f"not readable as CSV: {err}", lines.number) from None


def _read_rows(
    path: Path,
    reader: Any,
    preamble: tuple[str, ...],
    header: tuple[str, ...],
    header_line: int,
    index: dict[str, int],
    text: Sequence[str],
) -> Table:
    numeric = [name for name in index if name not in text]
    chunks: dict[str, list[np.ndarray]] = {name: [] for name in index}
    unparsed: dict[str, dict[int, str]] = {name: {} for name in numeric}
    interned: dict[str, str] = {}
    pending: list[list[str]] = []
    line: list[int] = []
    width, offset, done = len(header), len(preamble), 0

    def convert() -> None:  # the pending rows, column by column (zip transposes in C)
        columns = list(zip(*pending, strict=True))
        for name in numeric:
            chunks[name].append(_to_numbers(list(columns[index[name]]), done, unparsed[name]))
        for name in text:
            values = [interned.setdefault(v, v) for v in (value.strip() for value in columns[index[name]])]
            chunks[name].append(np.array(values, dtype=object))

    for row in reader:
        if not row or (len(row) == 1 and not row[0].strip()):  # a blank line carries no data
            continue
        if len(row) != width:
            raise file_error(path, f"the row has {len(row)} fields; the header has {width}", reader.line_num + offset)
        line.append(reader.line_num + offset)
        pending.append(row)
        if len(pending) == CHUNK_ROWS:
            convert()
            done, pending = done + len(pending), []
    if not line:
        raise file_error(path, "the file has a header but no data rows")
    if pending:
        convert()
    return Table(
        path=path,
        preamble=preamble,
        header=header,
        header_line=header_line,
        line=np.asarray(line, dtype=np.int64),
        numbers={name: np.concatenate(chunks[name]) for name in numeric},
        texts={name: np.concatenate(chunks[name]) for name in text},
        unparsed=unparsed,
    )
