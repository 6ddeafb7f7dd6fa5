"""Strict JSON for every file and ``--json`` output: no ``NaN`` or ``Infinity``, ever.

JSON has no such numbers (Python writes them, other languages refuse to read them). Every
non-finite float becomes ``null``, whose meaning is documented with each field
(``docs/plan-json.md``): an unbounded value (a clearance with no obstacle in reach, a blocked
length) or one that does not apply (a free motion's line error). numpy arrays and scalars and
paths are converted as well; :func:`dumps` then writes with ``allow_nan=False`` so a miss is an
error, not an invalid file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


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
