"""Tables shaped like the paper's Table 2 (joint angles and Δθ) and Table 3 (target, actual, error).

Table 2 interleaves configuration rows with Δθ rows, starting from an ``Initial`` row; unlike the
paper, the first Δθ row (from ``Initial`` to target 1) is printed too. Angles are degrees
(prismatic joints in the length unit). Table 3 lists target, actual position and error in the
length unit and says which targets are unreachable. Each table is available as rows, CSV text
and aligned text.
"""

from __future__ import annotations

import csv
import io

import numpy as np

from swarmplan.ik.sequence import SequenceResult
from swarmplan.robot import Robot


def _deg(v: float) -> str:
    """Three decimals, without a ``-0.000``."""
    return f"{round(float(v), 3) + 0.0:.3f}"


def table2_rows(seq: SequenceResult, robot: Robot, scale: float = 1e-3) -> list[list[str]]:
    """Paper-Table-2 rows: ``Initial``, then per target a ``Δθ`` row and its configuration row.

    Args:
        seq: A solved sequence.
        robot: Its robot (joint kinds decide degrees vs length unit).
        scale: Metres per length unit (prismatic joints).

    Returns:
        Rows ``[label, target index, value_1 … value_nq, Σ|Δθ| or "", status]`` as strings.
    """
    f = robot.display_factors(scale)
    rows = [["Initial", "", *[_deg(v) for v in seq.start * f], "", ""]]
    for k, step in enumerate(seq.steps, start=1):
        delta = (step.result.q - step.start) * f
        status = "unreachable" if step.unreachable else ""
        rows.append(["Δθ", "", *[_deg(v) for v in delta], f"{step.movement_deg:.3f}", status])
        rows.append([str(k), str(step.index), *[_deg(v) for v in step.result.q * f], "", status])
    rows.append(["Total", "", *[""] * robot.nq, f"{seq.total_movement_deg:.3f}", ""])
    return rows


def table2_headers(robot: Robot) -> list[str]:
    """Column names of :func:`table2_rows`."""
    units = ["deg" if k == "revolute" else "len" for k in robot.joint_kinds]
    joints = [f"θ{i + 1} ({u})" for i, u in enumerate(units)]
    return ["No.", "target", *joints, "Σ|Δθ| (deg)", "status"]


def table3_rows(seq: SequenceResult, scale: float = 1e-3) -> list[list[str]]:
    """Paper-Table-3 rows: ``[No., target index, target, actual, error, status]``.

    Positions and errors are in the length unit of ``scale`` (mm for 1e-3).
    """
    rows = []
    for k, step in enumerate(seq.steps, start=1):
        r = step.result
        target = ", ".join(f"{round(float(v), 4) + 0.0:.4f}" for v in r.target / scale)
        actual = ", ".join(f"{round(float(v), 4) + 0.0:.4f}" for v in r.position / scale)
        status = "unreachable" if step.unreachable else "reached"
        rows.append([str(k), str(step.index), target, actual, f"{r.error / scale:.3e}", status])
    return rows


def table3_headers(unit: str = "mm") -> list[str]:
    """Column names of :func:`table3_rows`."""
    return [
        "No.",
        "target",
        f"target position ({unit})",
        f"actual position ({unit})",
        f"error ({unit})",
        "status",
    ]


def to_csv(headers: list[str], rows: list[list[str]]) -> str:
    """Rows as CSV text (one header line)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(headers)
    writer.writerows(rows)
    return buffer.getvalue()


def table2_csv(seq: SequenceResult, robot: Robot, scale: float = 1e-3) -> str:
    """Table 2 as CSV text."""
    return to_csv(table2_headers(robot), table2_rows(seq, robot, scale))


def table3_csv(seq: SequenceResult, scale: float = 1e-3, unit: str = "mm") -> str:
    """Table 3 as CSV text."""
    return to_csv(table3_headers(unit), table3_rows(seq, scale))


def format_table(headers: list, rows: list[list]) -> str:
    """An aligned plain-text table (cells converted with ``str``; right-aligned columns)."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_table2(seq: SequenceResult, robot: Robot, scale: float = 1e-3) -> str:
    """Table 2 as aligned text."""
    return format_table(table2_headers(robot), table2_rows(seq, robot, scale))


def format_table3(seq: SequenceResult, scale: float = 1e-3, unit: str = "mm") -> str:
    """Table 3 as aligned text."""
    return format_table(table3_headers(unit), table3_rows(seq, scale))


def total_movement_deg(configurations_deg: np.ndarray) -> float:
    """Σ|Δθ| between consecutive rows of a configuration table [deg].

    Args:
        configurations_deg: Rows of joint angles, e.g. the paper's Table 2 with ``Initial``
            first, shape (n + 1, nq) [deg].
    """
    table = np.asarray(configurations_deg, dtype=float)
    return float(np.abs(np.diff(table, axis=0)).sum())
