"""A study folder read back: the finished runs of ``runs.jsonl`` and the saved ``study.json``.

Resuming a study trusts nothing in the folder: every record is checked against the scene it is
resumed on (:func:`read_runs`), and a broken ``study.json`` is one line (:func:`read_config`).
"""

from __future__ import annotations

import json
import stat
from pathlib import Path

from swarmplan.errors import InputError
from swarmplan.io import files, memory, strict_json
from swarmplan.study import RunRecord
from swarmplan.tour import TourProblem

RECORD_LENGTH_RTOL = 1e-9
"""A record's length must equal its order's length on the scene to this relative tolerance."""


def read_runs(path: Path, scale: float, problem: TourProblem) -> tuple[list[RunRecord], int]:
    """Records already in ``runs.jsonl``, and how many lines were dropped.

    A line that is not UTF-8, not JSON, or not a valid run of this study (a torn last line,
    an empty history, an order that is not a tour of the scene's targets, a length that is not
    its order's length on this scene within :data:`RECORD_LENGTH_RTOL`) is dropped, and its
    run is done again; the file is then rewritten without it (atomically), so that appending
    keeps it valid JSON lines. A run recorded twice keeps its first record. The file is read
    only up to a quarter of the memory budget (:func:`~swarmplan.io.memory.budget_bytes`).
    """
    if not path.exists():
        return [], 0
    if not stat.S_ISREG(path.stat().st_mode):
        raise InputError("is not a regular file; use another --out", file=str(path))
    records: dict[tuple[int, int], RunRecord] = {}
    bad = 0
    data = files.read_file_bytes(path, InputError, memory.budget_bytes() // 4, "runs.jsonl")
    for raw in data.split(b"\n"):
        if not raw.strip():
            continue
        try:
            record = RunRecord.from_json(
                json.loads(raw.decode("utf-8")), scale, problem.n, problem.first
            )
        except (ValueError, KeyError, TypeError, RecursionError):  # UnicodeDecodeError too
            bad += 1
            continue
        actual = problem.tour_length(record.order)
        if not abs(actual - record.length) <= RECORD_LENGTH_RTOL * max(actual, record.length):
            bad += 1  # a length its own order does not have (a forged or foreign record)
            continue
        records.setdefault(record.key, record)
    if bad:
        files.write_text(
            path, "".join(strict_json.dumps(r.to_json(scale)) + "\n" for r in records.values())
        )
    return list(records.values()), bad


def read_config(path: Path) -> dict | None:
    """The saved ``study.json``, ``None`` when absent; a broken one is one line (exit 2)."""
    if not path.exists():
        return None
    fix = "delete the folder or use another --out"
    try:
        config = json.loads(files.read_file_bytes(path, InputError, 2**20, "study.json").decode())
    except (ValueError, RecursionError):
        raise InputError(
            f"not a study's settings (unreadable JSON); {fix}", file=str(path)
        ) from None
    if not isinstance(config, dict):
        raise InputError(f"not a study's settings (not a JSON object); {fix}", file=str(path))
    return config
