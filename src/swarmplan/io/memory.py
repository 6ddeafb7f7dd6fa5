"""The process's memory budget: what size estimates are checked against before allocating.

A stage that allocates from scene values (a solver's population, a motion's samples,
``trajectory.csv``, a viewer animation) estimates the bytes first and refuses, with one line
naming the field, what would not fit in :func:`budget_bytes` (2 GiB unless the command line's
``--max-memory`` sets another with :func:`set_budget`).
"""

from __future__ import annotations

from swarmplan.errors import InputError

DEFAULT_GIB = 2.0
"""The budget when none is given [GiB]."""

MAX_GIB = 1024.0
"""Largest budget accepted [GiB]."""

_budget = int(DEFAULT_GIB * 2**30)


def budget_bytes() -> int:
    """The memory budget [bytes]."""
    return _budget


def set_budget(gib: float) -> None:
    """Set the memory budget to ``gib`` GiB (the commands' ``--max-memory``).

    Raises:
        InputError: Not a number in (0, :data:`MAX_GIB`] (exit 2).
    """
    global _budget
    if not 0 < gib <= MAX_GIB:  # NaN fails too
        raise InputError(
            f"expected a memory budget in GiB above 0 and at most {MAX_GIB:g}, got {gib}",
            field="--max-memory",
        )
    _budget = int(gib * 2**30)


def format_bytes(n: float) -> str:
    """``n`` bytes for a message: ``"2.15 GB"``, ``"400 kB"``."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"
