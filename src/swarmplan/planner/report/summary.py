"""The terminal summary of a plan: its tour, a table per target and per motion, the timings."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from swarmplan.ik.tables import format_table
from swarmplan.planner.report.plan_json import length_text, plural, reference_gap
from swarmplan.planner.report.trajectory_report import summary_lines
from swarmplan.planner.result import Plan
from swarmplan.tour.lkh import REFERENCE_MISSING


def summary(plan: Plan, paths: dict[str, Path]) -> str:
    """The terminal summary of a plan: tour, per-target table, per-motion table, timings.

    Args:
        plan: The plan.
        paths: The files written, by name (listed on the last line).
    """
    lines = _tour_lines(plan)
    lines.append(_target_table(plan))
    unit = plan.scene.units
    movement = f"total movement {plan.sequence.total_movement_deg:.3f} deg between targets"
    if plan.movement is not None:
        movement += f"; chosen configurations {np.rad2deg(plan.movement):.1f} deg"
        movement += f" with {plan.free_on_line} free motions on line edges"
        if plan.greedy_movement is not None:
            movement += f" (greedy choice {np.rad2deg(plan.greedy_movement):.1f} deg"
            movement += f" with {plan.greedy_free_on_line})"
    lines.append(movement)
    lines.append(_motion_table(plan, unit))
    if plan.trajectory is not None:
        lines += summary_lines(plan.trajectory, len(plan.order))
    lines.append("timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in plan.timings.items()))
    if plan.checks:
        lines.append(
            f"checks: {plan.checks['configurations']} arm configurations tested, "
            f"{plan.checks['distance_queries']} exact distance queries"
        )
    lines.append(f"wrote {', '.join(str(p) for p in paths.values())}")
    return "\n".join(lines)


def _tour_lines(plan: Plan) -> list[str]:
    """The scene line, the tour, what the ordering priced and the edges it judged."""
    scene = plan.scene
    u, unit = scene.to_unit, scene.units
    lines = [
        f"scene {scene.name!r}: {plural(len(plan.order), 'target')}, robot {scene.robot.source}, "
        f"method {plan.method}"
    ]
    length = plan.tour_length
    tour = f"tour ({plan.tour.solver}): {u(length):.4f} {unit} of end-effector path"
    lines.append(
        tour + f"; order {' '.join(map(str, plan.order))}" + (" (closed)" if scene.closed else "")
    )
    ordering = plan.tour.length
    priced = "  ordering's cost (line edges: segment length; free: a free motion's path) "
    priced += f"{u(ordering):.4f} {unit}"
    if plan.optimal_length is not None:
        optimum = plan.optimal_length
        gap = (ordering / optimum - 1) * 100 if optimum > 0 else 0.0
        lines.append(priced + f", exact optimum {u(optimum):.4f} {unit} (gap {gap:.3f} %)")
    elif plan.reference_length is not None:
        gap = 100 * (reference_gap(plan) or 0.0)
        lines.append(
            priced + f", LKH-3 reference {u(plan.reference_length):.4f} {unit} (gap {gap:.3f} %)"
        )
    elif plan.method == "sets":
        lines.append(priced + f"; no reference length: {REFERENCE_MISSING}")
    if plan.edge_kinds:
        count = {k: sum(v == k for v in plan.edge_kinds.values()) for k in ("line", "free")}
        lines.append(
            f"edges judged: {count['line']} line, {count['free']} free (no line motion of the "
            f"whole arm); blocked {len(plan.edge_kinds) - count['line'] - count['free']}"
        )
    if plan.arm_blocked and plan.method == "single":
        edges = " ".join(f"{i}-{j}" for i, j in plan.arm_blocked)
        lines.append(
            f"{plural(len(plan.arm_blocked), 'edge')} blocked for the whole arm (its links "
            f"cannot follow their straight segment clear of the obstacles): {edges}"
        )
    if plan.segment_optimal_length is not None:
        lines.append(
            f"  (optimum with end-effector segments only, the paper's rule: "
            f"{u(plan.segment_optimal_length):.4f} {unit})"
        )
    return lines


def _target_table(plan: Plan) -> str:
    """One row per target, in visiting order."""
    scene = plan.scene
    u, unit = scene.to_unit, scene.units
    rows = []
    for k, (step, d, clear) in enumerate(
        zip(plan.sequence.steps, plan.target_clearance, plan.target_clear, strict=True)
    ):
        r = step.result
        rows.append(
            [
                k + 1,
                step.index,
                f"{u(r.error):.2e}",
                f"{step.movement_deg:.3f}",
                length_text(scene, d) if np.isfinite(d) else "-",
                "yes" if clear else "NO",
                "UNREACHABLE" if step.unreachable else "",
            ]
        )
    headers = ["#", "target", f"error [{unit}]", "movement [deg]", f"clearance [{unit}]"]
    return format_table([*headers, "clear", ""], rows)


def _motion_table(plan: Plan, unit: str) -> str:
    """One row per motion, in execution order (with its time, when timed)."""
    scene, u = plan.scene, plan.scene.to_unit
    rows = [
        [
            "start" if m.start is None else m.start,
            "start" if m.end is None else m.end,
            m.kind,
            len(m.waypoints),
            length_text(scene, m.ee_path_length),
            length_text(scene, m.clearance_bound) if np.isfinite(m.clearance_bound) else "-",
            "-" if m.kind == "free" else f"{u(m.line_error):.1e}",
            "yes" if m.clear else "NO",
        ]
        for m in plan.motions
    ]
    headers = ["from", "to", "kind", "waypoints", f"EE path [{unit}]", f"clearance [{unit}]"]
    headers += [f"line error [{unit}]", "clear"]
    if plan.trajectory is not None:
        headers += ["time [s]", "timing"]
        for row, timing in zip(rows, plan.trajectory.motions, strict=True):
            row += [f"{timing.duration_s:.3f}", timing.method]
    return format_table(headers, rows)
