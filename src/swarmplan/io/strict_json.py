"""Strict JSON for every file and ``--json`` output: no ``NaN`` or ``Infinity``, ever.

JSON has no such numbers (Python writes them, other languages refuse to read them). Every
non-finite float becomes ``null``, whose meaning is documented with each field
(``docs/plan-json.md``): an unbounded value (a clearance with no obstacle in reach, a blocked
length) or one that does not apply (a free motion's line error). numpy arrays and scalars and
paths are converted as well; :func:`dumps` then writes with ``allow_nan=False`` so a miss is an
error, not an invalid file.

Reading: :func:`read_plan_json` is the one reader of a ``plan.json`` (the viewer's
``swarmplan view`` goes through it): a bounded regular file, UTF-8, one JSON object, or one line
naming the file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.errors import InputError
from swarmplan.io.files import read_file_bytes

MAX_PLAN_BYTES = 500 * 2**20
"""Largest plan.json read [bytes] (500 MiB)."""


def clean(obj: Any) -> Any:
    """``obj`` with non-finite floats as ``None`` and numpy values as plain Python ones."""
    if isinstance(obj, dict):
        return {str(k) if not isinstance(k, str) else k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, np.generic):
        return clean(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def dumps(obj: Any, indent: int | None = None) -> str:
    """Strict JSON text of ``obj`` (see the module docstring)."""
    return json.dumps(clean(obj), indent=indent, allow_nan=False)


def read_plan_json(path: str | Path) -> dict[str, Any]:
    """Read a ``plan.json`` into its top-level object (the keys as :func:`dumps` wrote them).

    Args:
        path: The file.

    Raises:
        InputError: If the file is missing, not a regular file, larger than
            :data:`MAX_PLAN_BYTES`, not UTF-8, not JSON or not a JSON object (one line naming
            the file).
    """
    path = Path(path)
    try:
        data = read_file_bytes(path, InputError, MAX_PLAN_BYTES, "a plan.json")
    except InputError as exc:
        if exc.message == "file not found":
            raise InputError("plan file not found", file=str(path)) from None
        raise
    try:
        table = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", file=str(path)) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc}", file=str(path)) from None
    except RecursionError:
        raise InputError("not a plan: JSON nested too deeply", file=str(path)) from None
    if not isinstance(table, dict):
        raise InputError("expected a JSON object", file=str(path))
    return table
