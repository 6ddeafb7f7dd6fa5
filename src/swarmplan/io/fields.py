"""Read and validate a parsed TOML table with messages that name the file and field.

A :class:`Fields` wraps one table (a ``dict``) together with the file it came from and its
dotted path inside that file. Every accessor either returns a clean Python/numpy value or raises
:class:`~swarmplan.errors.SceneError` with one line such as
``scenes/paper.toml: targets.points[3]: expected 3 numbers, got 2``.

Call :meth:`Fields.finish` after reading a table: keys that were never read are reported as
unknown, with the closest valid spelling.

Sanity bounds, so that absurd values are refused with a message instead of overflowing later:
a file is at most :data:`MAX_FILE_BYTES` and a regular file; an integer fits in 64 bits; a
length (:meth:`Fields.length` and friends) is at most :data:`MAX_LENGTH_M` in size.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.errors import SceneError
from swarmplan.io.files import MAX_FILE_BYTES, read_file_bytes

_MISSING = object()

MAX_INTEGER = 2**63 - 1
"""Largest integer magnitude accepted anywhere (numpy's int64)."""
MAX_LENGTH_M = 1000.0
"""Largest length or coordinate magnitude in a scene [m]: 1 km, far beyond any arm's reach, far
below where squared distances lose their precision."""


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, int) and abs(value) > MAX_INTEGER:
        return f"an integer of {_digits(value)} digits"
    if isinstance(value, (int, float)):
        return f"{value!r}"
    if isinstance(value, str):
        return f"a string ({value!r})"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def _digits(value: int) -> str:
    """How many decimal digits an integer has (``str`` refuses over 4300: Python's limit)."""
    bits = abs(value).bit_length()
    if bits < 14000:  # under 4300 digits
        return str(len(str(abs(value))))
    return f"about {int(bits * math.log10(2)) + 1}"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _unit_name(scale: float) -> str:
    from swarmplan.io.units import METRES_PER_UNIT

    names = [name for name, size in METRES_PER_UNIT.items() if size == scale]
    return names[0] if names else "file units"


def read_toml(path: Path, error: type[SceneError] = SceneError) -> dict[str, Any]:
    """Parse a TOML file, turning I/O and syntax problems into one-line errors.

    Args:
        path: The file to read (a regular file of at most :data:`MAX_FILE_BYTES`).
        error: The error class to raise.

    Returns:
        The parsed top-level table.
    """
    where = str(path)
    data = read_file_bytes(path, error, MAX_FILE_BYTES, "a TOML file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"is not UTF-8 text (byte {exc.start}); save it as UTF-8", file=where) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"TOML syntax error: {exc}", file=where) from None
    except RecursionError:
        raise error("TOML syntax error: values nested too deeply", file=where) from None
    except ValueError as exc:  # Python's limit on integer digits (sys.get_int_max_str_digits)
        raise error(
            f"TOML value error: {exc}; write the number with fewer digits", file=where
        ) from None


class Fields:
    """A validated view on one TOML table.

    Args:
        table: The parsed table.
        file: The file it came from (for messages).
        path: The dotted path of this table inside the file ("" for the top level).
        error: The error class raised on bad values.
    """

    def __init__(
        self,
        table: dict[str, Any],
        file: str,
        path: str = "",
        error: type[SceneError] = SceneError,
    ) -> None:
        self.table = table
        self.file = file
        self.path = path
        self.error = error
        self._read: set[str] = set()

    # -- plumbing ---------------------------------------------------------------------------
    def field(self, key: str) -> str:
        """Return the dotted path of ``key`` inside the file."""
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str | None, message: str, choices: Any = None) -> SceneError:
        """Build (not raise) an error about ``key`` of this table."""
        field = self.field(key) if key is not None else (self.path or None)
        return self.error(message, file=self.file, field=field, choices=choices)

    def has(self, key: str) -> bool:
        """Whether the table has ``key``."""
        return key in self.table

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        """Return the raw value of ``key`` (marking it read); raise if missing and no default."""
        self._read.add(key)
        if key in self.table:
            return self.table[key]
        if default is _MISSING:
            close = difflib.get_close_matches(key, [k for k in self.table if isinstance(k, str)], 1)
            hint = f" (is {close[0]!r} a misspelling of it?)" if close else ""
            raise self.fail(key, f"missing required key{hint}")
        return default

    def finish(self) -> None:
        """Raise on any key of the table that was never read (a misspelling, usually)."""
        unknown = [k for k in self.table if k not in self._read]
        if unknown:
            key = unknown[0]
            close = difflib.get_close_matches(key, sorted(self._read), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise self.fail(key, f"unknown key{hint}", choices=sorted(self._read))

    # -- typed accessors --------------------------------------------------------------------
    def sub(self, key: str, default: Any = _MISSING, hint: str = "") -> Fields:
        """Return the sub-table ``key`` as a :class:`Fields`.

        Args:
            key: The table's key.
            default: ``None`` makes the table required (``hint`` says what it holds); by
                default a missing table is empty.
            hint: What a required table holds, for the message when it is missing.
        """
        value = self.raw(key, {} if default is _MISSING else default)
        if value is None and key not in self.table:
            where = f"[{self.field(key)}]"
            raise self.fail(
                None, f"missing required table {where}" + (f" ({hint})" if hint else "")
            )
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a table, got {_describe(value)}")
        return Fields(value, self.file, self.field(key), self.error)

    def subs(self, key: str) -> list[Fields]:
        """Return the array of tables ``key`` (``[[key]]``) as a list, empty when absent."""
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.fail(key, f"expected an array of tables [[{key}]], got {_describe(value)}")
        return [
            Fields(v, self.file, f"{self.field(key)}[{i}]", self.error) for i, v in enumerate(value)
        ]

    def string(self, key: str, default: Any = _MISSING, choices: Any = None) -> str:
        """Return a string, optionally one of ``choices``."""
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {_describe(value)}", choices)
        control = next((k for k, c in enumerate(value) if ord(c) < 32 or ord(c) == 127), None)
        if control is not None:  # names become URDF/XML names, file names and page text
            code = f"U+{ord(value[control]):04X}"
            raise self.fail(key, f"contains a control character ({code} at {control}); remove it")
        if choices is not None and value not in choices:
            raise self.fail(key, f"unknown value {value!r}", choices)
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        """Return a boolean."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {_describe(value)}")
        return value

    def number(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
        integer: bool = False,
    ) -> float:
        """Return a finite number, checked against the given bounds."""
        value = self.raw(key, default)
        return self.check_number(
            value, key, minimum=minimum, maximum=maximum, positive=positive, integer=integer
        )

    def check_number(
        self,
        value: Any,
        key: str,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
        integer: bool = False,
    ) -> float:
        """Validate one number (``key`` may carry an index, e.g. ``start[2]``)."""
        if integer and not (isinstance(value, int) and not isinstance(value, bool)):
            raise self.fail(key, f"expected an integer, got {_describe(value)}")
        if not _is_number(value):
            raise self.fail(key, f"expected a number, got {_describe(value)}")
        if isinstance(value, int) and abs(value) > MAX_INTEGER:  # float(value) would overflow
            raise self.fail(
                key, f"expected a number of at most 19 digits, got one of {_digits(value)}"
            )
        if not math.isfinite(value):
            raise self.fail(key, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(key, f"expected a positive number, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.fail(key, f"expected a number >= {minimum:g}, got {value!r}")
        if maximum is not None and value > maximum:
            raise self.fail(key, f"expected a number <= {maximum:g}, got {value!r}")
        return int(value) if integer else float(value)

    def integer(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: int | None = None,
        maximum: int | None = None,
    ) -> int:
        """Return an integer, optionally at least ``minimum`` and at most ``maximum``."""
        return int(self.number(key, default, minimum=minimum, maximum=maximum, integer=True))

    # -- lengths (returned in metres, bounded by MAX_LENGTH_M) -------------------------------
    def check_length(self, value_file: float, key: str, scale: float) -> float:
        """Refuse a length whose size is beyond :data:`MAX_LENGTH_M`; return it in metres.

        Args:
            value_file: The length in the file's unit.
            key: Its key (may carry an index) for the message.
            scale: Metres per file unit.
        """
        if abs(value_file) * scale > MAX_LENGTH_M:
            unit = _unit_name(scale)
            raise self.fail(
                key,
                f"{value_file:g} {unit} is beyond the {MAX_LENGTH_M:g} m a scene may span "
                f"(at most {MAX_LENGTH_M / scale:g} {unit}); check the value and the units",
            )
        return float(value_file) * scale

    def length(
        self,
        key: str,
        scale: float,
        default: Any = _MISSING,
        *,
        minimum: float | None = None,
        positive: bool = False,
    ) -> float:
        """Return a length given in the file's unit, in metres (``minimum`` in file units)."""
        value = self.number(key, default, minimum=minimum, positive=positive)
        return self.check_length(value, key, scale)

    def length_vector(
        self, key: str, scale: float, length: int | None = None, default: Any = _MISSING
    ) -> np.ndarray:
        """Return a list of lengths (coordinates) given in the file's unit, in metres."""
        values = self.vector(key, length, default)
        for i, v in enumerate(values):
            self.check_length(float(v), f"{key}[{i}]", scale)
        return values * scale

    def length_matrix(self, key: str, scale: float, columns: int, min_rows: int = 1) -> np.ndarray:
        """Return rows of ``columns`` lengths (points) in the file's unit, in metres."""
        rows = self.matrix(key, columns, min_rows)
        for (i, j), v in np.ndenumerate(rows):
            self.check_length(float(v), f"{key}[{i}][{j}]", scale)
        return rows * scale

    def vector(self, key: str, length: int | None = None, default: Any = _MISSING) -> np.ndarray:
        """Return a list of finite numbers (of ``length`` when given) as a float array."""
        value = self.raw(key, default)
        return self.check_vector(value, key, length)

    def check_vector(self, value: Any, key: str, length: int | None = None) -> np.ndarray:
        """Validate a list of finite numbers (``key`` may carry an index)."""
        if not isinstance(value, list):
            want = f"{length} numbers" if length is not None else "a list of numbers"
            raise self.fail(key, f"expected {want}, got {_describe(value)}")
        if length is not None and len(value) != length:
            raise self.fail(key, f"expected {length} numbers, got {len(value)}")
        for i, item in enumerate(value):
            self.check_number(item, f"{key}[{i}]")
        return np.asarray(value, dtype=float)

    def matrix(self, key: str, columns: int, min_rows: int = 1) -> np.ndarray:
        """Return a list of ``columns``-number lists as an ``(n, columns)`` float array."""
        value = self.raw(key)
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list of [{columns} numbers], got {_describe(value)}")
        if len(value) < min_rows:
            raise self.fail(key, f"expected at least {min_rows} entries, got {len(value)}")
        rows = [self.check_vector(row, f"{key}[{i}]", columns) for i, row in enumerate(value)]
        return np.asarray(rows, dtype=float).reshape(len(rows), columns)

    def path_value(self, key: str, base: Path, default: Any = _MISSING) -> Path:
        """Return a file path, relative paths being taken relative to ``base``."""
        value = self.string(key, default)
        path = Path(value)
        return path if path.is_absolute() else base / path
