"""Report a plan: its problems, the terminal summary, plan.json, tables and convergence plots.

The tables are shaped like the paper's Tables 2 and 3, the plots like its Figures 3 and 7.

Lengths are written in the scene's unit, joint values in degrees (prismatic joints in the scene's
unit). The plan.json schema is documented in the README ("plan.json").
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.collision import ArmChecker, ConfigsCheck
from swarmplan.ik import SequenceResult
from swarmplan.ik.tables import format_table, table2_csv, table3_csv
from swarmplan.planner.result import Motion, Plan
from swarmplan.scene import Scene

SCHEMA_VERSION = 1


def _unit(scene: Scene, value_m: float) -> str:
    return f"{value_m / scene.scale:.4g} {scene.units}"


def find_problems(
    scene: Scene,
    checker: ArmChecker,
    sequence: SequenceResult,
    target_check: ConfigsCheck,
    motions: tuple[Motion, ...],
) -> tuple[str, ...]:
    """Why a plan is not complete and clear, one line per problem.

    A line per unreachable target, per target that is not clear (naming the closest link and
    obstacle, or the self-collision) and per colliding motion.
    """
    out = []
    for step in sequence.steps:
        if step.unreachable:
            out.append(
                f"target {step.index} is unreachable (residual {_unit(scene, step.result.error)})"
            )
    for k, (clear, d) in enumerate(zip(target_check.clear, target_check.min_distance, strict=True)):
        if not clear and not sequence.steps[k].unreachable:
            margin = _unit(scene, checker.link_margin)
            check = checker.check(sequence.steps[k].result.q)
            pair = f"{check.link} vs {check.obstacle}"
            if check.self_collision or check.min_distance >= checker.link_margin:
                what = f"the arm collides with itself ({pair})"
            else:
                what = f"the clearest configuration found keeps {_unit(scene, d)} ({pair})"
            out.append(
                f"target {sequence.steps[k].index}: {what}, less than link_margin {margin}; "
                "lower [collision] link_margin (or --link-margin) or move the target"
            )
    for m in motions:
        if not m.clear:
            where = "start" if m.start is None else f"target {m.start}"
            c = m.collision
            what = f": {c.link} vs {c.obstacle}" if c is not None else ""
            out.append(f"motion {where} → target {m.end} collides{what}")
    return tuple(out)


def _r(values: Any, digits: int = 9) -> Any:
    return np.round(np.asarray(values, dtype=float), digits).tolist()


def plan_dict(plan: Plan, out_dir: Path | None = None) -> dict:
    """The plan as a JSON-ready dict (see the README for the schema)."""
    scene = plan.scene
    robot = scene.robot
    u = scene.to_unit
    deg = scene.joint_values_to_display
    scene_file = Path(scene.path).resolve()
    if out_dir is not None:
        with contextlib.suppress(ValueError):  # ValueError: another drive
            scene_file = Path(os.path.relpath(scene_file, Path(out_dir).resolve()))
    targets = []
    for step, d, clear in zip(
        plan.sequence.steps, plan.target_clearance, plan.target_clear, strict=True
    ):
        r = step.result
        targets.append(
            {
                "index": step.index,
                "position": _r(u(scene.targets[step.index])),
                "q_deg": _r(deg(r.q)),
                "reached": _r(u(r.position)),
                "error": float(u(r.error)),
                "error_before_refinement": float(u(r.error_before_refinement)),
                "movement_deg": round(step.movement_deg, 9),
                "unreachable": bool(step.unreachable),
                "clearance": float(u(d)),
                "clear": bool(clear),
            }
        )
    motions = []
    for m in plan.motions:
        c = m.collision
        motions.append(
            {
                "from": "start" if m.start is None else m.start,
                "to": m.end,
                "waypoints_deg": _r(deg(m.waypoints)),
                "clear": m.clear,
                "min_clearance": float(u(m.min_clearance)),
                "line_error": float(u(m.line_error)),
                "first_collision": None
                if c is None
                else {
                    "segment": c.segment,
                    "t": c.t,
                    "link": c.link,
                    "obstacle": c.obstacle,
                    "self_collision": c.self_collision,
                },
            }
        )
    return {
        "schema": SCHEMA_VERSION,
        "scene": scene.name,
        "scene_file": str(scene_file),
        "unit": scene.units,
        "robot": {"source": robot.source, "joints": robot.joint_names, "ee_frame": robot.ee_frame},
        "link_margin": float(u(scene.collision.link_margin)),
        "start_deg": _r(deg(scene.start)),
        "tour": {
            "order": list(plan.order),
            "length": float(u(plan.tour.length)),
            "closed": scene.closed,
            "optimal_length": None
            if plan.optimal_length is None
            else float(u(plan.optimal_length)),
            "segment_optimal_length": None
            if plan.segment_optimal_length is None
            else float(u(plan.segment_optimal_length)),
            "arm_blocked": [list(e) for e in plan.arm_blocked],
            "solver": plan.tour.solver,
            "reversed": plan.reversed,
            "history": _r(u(plan.tour.history), 6),
        },
        "targets": targets,
        "motions": motions,
        "total_movement_deg": round(plan.sequence.total_movement_deg, 9),
        "ok": plan.ok,
        "problems": list(plan.problems),
        "seed": plan.seed,
        "timings_s": {k: round(v, 4) for k, v in plan.timings.items()},
    }


def _plot_order(plan: Plan, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    u = plan.scene.to_unit
    fig, ax = plt.subplots(figsize=(6, 4))
    history = u(plan.tour.history)
    ax.plot(np.arange(1, len(history) + 1), history, label=f"{plan.tour.solver} best so far")
    if plan.optimal_length is not None:
        ax.axhline(float(u(plan.optimal_length)), color="k", ls="--", lw=1, label="exact optimum")
    ax.set_xlabel("iteration")
    ax.set_ylabel(f"tour length [{plan.scene.units}]")
    ax.set_title(f"Target ordering: {plan.scene.name}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_ik(plan: Plan, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, step in enumerate(plan.sequence.steps):
        h = np.asarray(step.result.history, dtype=float)
        if h.size:
            ax.semilogy(
                np.arange(1, h.size + 1),
                np.maximum(h, 1e-12),
                label=f"#{k + 1} (target {step.index})",
                lw=1,
            )
    ax.set_xlabel("QPSO iteration")
    ax.set_ylabel("best cost, Eq. 5")
    ax.set_title("IK convergence per target (Figure 7 form)")
    ax.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_plan(plan: Plan, out_dir: str | Path) -> dict[str, Path]:
    """Write plan.json, joints.csv, positions.csv and the two convergence PNGs.

    Returns:
        Output name → path.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scene = plan.scene
    paths = {
        "plan": out / "plan.json",
        "joints": out / "joints.csv",
        "positions": out / "positions.csv",
        "order_convergence": out / "order_convergence.png",
        "ik_convergence": out / "ik_convergence.png",
    }
    paths["plan"].write_text(json.dumps(plan_dict(plan, out), indent=1) + "\n", encoding="utf-8")
    paths["joints"].write_text(
        table2_csv(plan.sequence, scene.robot, scene.scale), encoding="utf-8"
    )
    paths["positions"].write_text(
        table3_csv(plan.sequence, scene.scale, scene.units), encoding="utf-8"
    )
    _plot_order(plan, paths["order_convergence"])
    _plot_ik(plan, paths["ik_convergence"])
    return paths


def summary(plan: Plan, paths: dict[str, Path]) -> str:
    """The terminal summary of a plan: tour, per-target table, per-motion table, timings."""
    scene = plan.scene
    u, unit = scene.to_unit, scene.units
    lines = [f"scene {scene.name!r}: {len(plan.order)} targets, robot {scene.robot.source}"]
    tour = f"tour ({plan.tour.solver}): {u(plan.tour.length):.4f} {unit}"
    if plan.optimal_length is not None:
        gap = (plan.tour.length / plan.optimal_length - 1) * 100
        tour += f", exact optimum {u(plan.optimal_length):.4f} {unit} (gap {gap:.3f} %)"
    lines.append(
        tour + f"; order {' '.join(map(str, plan.order))}" + (" (closed)" if scene.closed else "")
    )
    if plan.arm_blocked:
        edges = " ".join(f"{i}-{j}" for i, j in plan.arm_blocked)
        lines.append(
            f"{len(plan.arm_blocked)} edges blocked for the whole arm (its links cannot follow "
            f"their straight segment clear of the obstacles): {edges}"
        )
        if plan.segment_optimal_length is not None:
            lines.append(
                f"  (optimum with end-effector segments only, the paper's rule: "
                f"{u(plan.segment_optimal_length):.4f} {unit})"
            )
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
                f"{u(d):.2f}",
                "yes" if clear else "NO",
                "UNREACHABLE" if step.unreachable else "",
            ]
        )
    lines.append(
        format_table(
            [
                "#",
                "target",
                f"error [{unit}]",
                "movement [deg]",
                f"clearance [{unit}]",
                "clear",
                "",
            ],
            rows,
        )
    )
    lines.append(f"total movement {plan.sequence.total_movement_deg:.3f} deg")
    mrows = [
        [
            "start" if m.start is None else m.start,
            m.end,
            len(m.waypoints),
            f"{u(m.min_clearance):.2f}",
            f"{u(m.line_error):.1e}",
            "yes" if m.clear else "NO",
        ]
        for m in plan.motions
    ]
    lines.append(
        format_table(
            ["from", "to", "waypoints", f"min clearance [{unit}]", f"line error [{unit}]", "clear"],
            mrows,
        )
    )
    lines.append("timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in plan.timings.items()))
    lines.append(f"wrote {', '.join(str(p) for p in paths.values())}")
    return "\n".join(lines)
