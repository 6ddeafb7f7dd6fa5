"""Upper bounds of every size setting (ants, groups, particles, iterations, …) and their memory.

A size setting that is absurd (``ants = 100000000``) would fail only later, as a multi-GB
allocation or an endless run. Each setting has a hard maximum and, where memory grows with it,
an estimate of the bytes each unit costs; :func:`check_size` refuses a value above either bound
with one line that names the memory it would take. The scene sections (through
:func:`read_size`) and the command-line overrides (``--ants``, ``--runs``, …) both go through it,
so the bounds are the same everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmplan.errors import InputError
from swarmplan.io.memory import budget_bytes, format_bytes

if TYPE_CHECKING:
    from swarmplan.io.fields import Fields


@dataclass(frozen=True)
class SizeLimit:
    """The bound of one size setting.

    Attributes:
        maximum: Largest value accepted whatever the memory.
        bytes_each: Memory one unit costs [bytes] (0: time, not memory, grows with it).
        each: What one unit is, for the message (e.g. ``"per ant and target"``).
    """

    maximum: int
    bytes_each: float = 0.0
    each: str = ""

    def bound(self) -> int:
        """The largest value accepted: the hard maximum or what fits in the memory budget."""
        if self.bytes_each <= 0:
            return self.maximum
        return max(1, min(self.maximum, int(budget_bytes() // self.bytes_each)))


def check_size(value: int, limit: SizeLimit, *, field: str, file: str | None = None) -> int:
    """Return ``value`` when it is within ``limit``; otherwise raise one line naming the memory.

    Args:
        value: The setting's value.
        limit: Its bound.
        field: The field or option it came from (``order.ants``, ``--ants``).
        file: The file it came from, if any.

    Raises:
        InputError: Above the bound (exit 2).
    """
    bound = limit.bound()
    if value <= bound:
        return value
    if limit.bytes_each > 0:
        need = format_bytes(value * limit.bytes_each)
        fit = format_bytes(budget_bytes())
        raise InputError(
            f"{value} would take about {need} of memory ({format_bytes(limit.bytes_each)} "
            f"{limit.each}); at most {bound} (about {fit})",
            file=file,
            field=field,
        )
    raise InputError(f"expected at most {bound}, got {value}", file=file, field=field)


def read_size(fields: Fields, key: str, default: object, minimum: int, limit: SizeLimit) -> int:
    """A scene table's integer size setting, at least ``minimum``, within its :class:`SizeLimit`."""
    value = fields.integer(key, default, minimum=minimum)
    try:
        return check_size(value, limit, field=fields.field(key), file=fields.file)
    except InputError as exc:
        raise fields.fail(key, exc.message) from None


def order_limits(n_targets: int) -> dict[str, SizeLimit]:
    """Bounds of ``[order]``'s sizes for ``n_targets`` targets.

    Memory per ant: its tour, visited flags and choice weights, (n,) each (≈ 32 bytes per
    target); per group: its increment and best-edge arrays, (n, n) each (≈ 17 bytes per pair).
    """
    n = max(int(n_targets), 2)
    return {
        "ants": SizeLimit(1_000_000, 32.0 * n, f"per ant for {n} targets"),
        "groups": SizeLimit(1_000_000, 17.0 * n * n, f"per group for {n} targets"),
        "iterations": SizeLimit(10_000_000),
    }


def ik_limits(n_joints: int) -> dict[str, SizeLimit]:
    """Bounds of ``[ik]``'s sizes for an arm of ``n_joints`` moving joints.

    Memory per particle: positions, velocities, bests and batched forward kinematics of every
    joint frame (≈ 200 bytes per joint).
    """
    nq = max(int(n_joints), 1)
    return {
        "particles": SizeLimit(1_000_000, 200.0 * nq, f"per particle for {nq} joints"),
        "iterations": SizeLimit(10_000_000),
        "patience": SizeLimit(10_000_000),
        "restarts": SizeLimit(100_000),
    }


PLAN_LIMITS: dict[str, SizeLimit] = {
    "set_size": SizeLimit(10_000),
    "set_anchors": SizeLimit(10_000),
    "set_samples": SizeLimit(1_000_000, 2_500.0, "per self-motion sample"),
    "free_iterations": SizeLimit(10_000_000, 400.0, "per tree node of a free-motion search"),
    "rescue_seeds": SizeLimit(1_000),
    "max_repairs": SizeLimit(10_000),
}
"""Bounds of ``[plan]``'s sizes. A self-motion sample of a target's set took 1.8 kB at 1 000 000
samples on the 5-joint arm (1.83 GB RSS, 2026-12-21); 2.5 kB leaves room for 7 joints."""

STUDY_RUNS = SizeLimit(1_000_000)
"""Most runs per group count of ``swarmplan study``."""
STUDY_WORKERS = SizeLimit(256)
"""Most local worker processes of ``swarmplan study``."""
VIEW_FRAMES = SizeLimit(1_000_000, 2_000.0, "per keyframe")
"""Most animation keyframes of ``swarmplan view``."""


TRAJECTORY_BYTES_PER_VALUE = 40.0
"""Memory one value of a ``trajectory.csv`` row takes while the file is made [bytes] (the samples,
their display copies and the text; measured 630 bytes a row of 17 values for the 5-joint arm at
10.8 million rows, 2026-12-21)."""


def check_trajectory_rows(
    rows: int, nq: int, cycle_s: float, rate_hz: float, *, file: str | None = None
) -> None:
    """Refuse a ``trajectory.csv`` whose rows would not fit in the memory budget.

    The budget is :func:`~swarmplan.io.memory.budget_bytes` (``--max-memory``).

    Args:
        rows: Rows the file would hold.
        nq: Moving joints (a row holds time, motion and ``3 nq`` joint values).
        cycle_s: The timed cycle, dwells included [s].
        rate_hz: The sampling rate [Hz].
        file: The scene file, for the message.

    Raises:
        InputError: Over the budget (exit 2), naming ``[plan] rate_hz`` and what else to change.
    """
    per_row = TRAJECTORY_BYTES_PER_VALUE * (2 + 3 * nq)
    bound = int(budget_bytes() // per_row)
    if rows <= bound:
        return
    raise InputError(
        f"trajectory.csv would hold {rows} rows (a {cycle_s:.6g} s cycle at {rate_hz:g} Hz), "
        f"about {format_bytes(rows * per_row)} of memory; at most {bound} rows (about "
        f"{format_bytes(budget_bytes())}): lower rate_hz or [plan] dwell, or raise [robot] "
        "max_velocity / max_acceleration",
        file=file,
        field="plan.rate_hz",
    )
