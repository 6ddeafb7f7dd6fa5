"""Report a plan: the terminal summary, plan.json, tables and convergence plots.

The tables are shaped like the paper's Tables 2 and 3, the plots like its Figures 3 and 7. The
plan's problems are found by :mod:`~swarmplan.planner.report.problems`; this module only writes
them.

Lengths are written in the scene's unit, joint values in degrees (prismatic joints in the scene's
unit). The plan.json schema is documented in docs/plan-json.md.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.ik.tables import table2_csv, table3_csv
from swarmplan.io import strict_json
from swarmplan.io.files import OutputSet
from swarmplan.planner.report.trajectory_report import CSV_NAME as TRAJECTORY_CSV
from swarmplan.planner.report.trajectory_report import PLOT_NAME as TRAJECTORY_PLOT
from swarmplan.planner.report.trajectory_report import (
    motion_fields,
    plot_trajectory,
    trajectory_csv,
    trajectory_fields,
)
from swarmplan.planner.result import Plan
from swarmplan.scene import Scene

SCHEMA_VERSION = 1


LENGTH_DECIMALS = {"mm": 3, "cm": 4, "m": 6}
"""Decimals of lengths in messages and tables: 1 µm in every unit (a 0.01 m margin and a
0.0099 m clearance must not both print as 0.01)."""


def length_text(scene: Scene, value_m: float) -> str:
    """A length [m] in the scene's unit with 1 µm resolution, without the unit."""
    return f"{value_m / scene.scale:.{LENGTH_DECIMALS.get(scene.units, 6)}f}"


def plural(count: int, word: str) -> str:
    """``"1 target"``, ``"2 targets"``."""
    return f"{count} {word}" + ("" if count == 1 else "s")


def _finite(value: Any) -> float | None:
    """A float for JSON, ``None`` for nan or ±inf (JSON has no such numbers)."""
    if value is None:
        return None
    value = float(value)
    return value if np.isfinite(value) else None


def _degrees(value_rad: float | None) -> float | None:
    return None if value_rad is None else round(float(np.rad2deg(value_rad)), 6)


def _r(values: Any, digits: int = 9) -> Any:
    return np.round(np.asarray(values, dtype=float), digits).tolist()


def plan_dict(plan: Plan, out_dir: Path | None = None) -> dict:
    """The plan as a JSON-ready dict (see docs/plan-json.md for the schema).

    Args:
        plan: The plan.
        out_dir: Where plan.json goes: ``scene_file`` is written relative to it.
    """
    scene = plan.scene
    robot = scene.robot
    u = scene.to_unit
    scene_file = Path(scene.path).resolve()
    if out_dir is not None:
        with contextlib.suppress(ValueError):  # ValueError: another drive
            scene_file = Path(os.path.relpath(scene_file, Path(out_dir).resolve()))
    data = {
        "schema": SCHEMA_VERSION,
        "scene": scene.name,
        "scene_file": str(scene_file),
        "unit": scene.units,
        "robot": {"source": robot.source, "joints": robot.joint_names, "ee_frame": robot.ee_frame},
        "link_margin": float(u(scene.collision.link_margin)),
        "line_tolerance": float(u(scene.plan.line_tolerance)),
        "method": plan.method,
        "start_deg": _r(scene.joint_values_to_display(scene.start)),
        "tour": _tour_entry(plan),
        "targets": _target_entries(plan),
        "motions": _motion_entries(plan),
        "total_movement_deg": round(plan.sequence.total_movement_deg, 9),
        "configurations": {
            "set_sizes": {str(k): v for k, v in sorted(plan.set_sizes.items())},
            "movement_deg": _degrees(plan.movement),
            "greedy_movement_deg": _degrees(plan.greedy_movement),
            "free_on_line": plan.free_on_line,
            "greedy_free_on_line": plan.greedy_free_on_line,
        },
        "ok": plan.ok,
        "problems": list(plan.problems),
        "seed": plan.seed,
        "checks": dict(plan.checks),
        "timings_s": {k: round(v, 4) for k, v in plan.timings.items()},
    }
    if plan.trajectory is not None:
        data["cycle_time_s"] = round(plan.trajectory.cycle_time_s, 9)
        data["trajectory"] = trajectory_fields(plan)
        # wall times stay with the other wall times: everything else is the same for the same seed
        data["timings_s"]["trajectory_compute"] = round(plan.trajectory.compute_time_s, 4)
        data["timings_s"]["trajectory_check"] = round(plan.trajectory.check_time_s, 4)
    return data


def _optional_length(scene: Scene, value_m: float | None) -> float | None:
    return None if value_m is None else float(scene.to_unit(value_m))


def _tour_entry(plan: Plan) -> dict:
    """plan.json's ``tour``: the order, its lengths and optima, the judged edges."""
    scene = plan.scene
    u = scene.to_unit
    return {
        "order": list(plan.order),
        "length": float(u(plan.tour_length)),
        "ordering_length": _finite(u(plan.ordering_length)),
        "closed": scene.closed,
        "optimal_length": _optional_length(scene, plan.optimal_length),
        "segment_optimal_length": _optional_length(scene, plan.segment_optimal_length),
        "reference_length": _optional_length(scene, plan.reference_length),
        "reference_gap": reference_gap(plan),
        "arm_blocked": [list(e) for e in plan.arm_blocked],
        "edges": {
            kind: sorted([i, j] for (i, j), k in plan.edge_kinds.items() if k == kind)
            for kind in ("line", "free", "blocked")
        },
        "solver": plan.tour.solver,
        "reversed": plan.reversed,
        "history": _r(u(plan.tour.history), 6),
    }


def _target_entries(plan: Plan) -> list[dict]:
    """plan.json's ``targets``, in visiting order."""
    scene = plan.scene
    u, deg = scene.to_unit, scene.joint_values_to_display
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
    return targets


def _motion_entries(plan: Plan) -> list[dict]:
    """plan.json's ``motions``, in execution order (with their timing, when timed)."""
    scene = plan.scene
    u, deg = scene.to_unit, scene.joint_values_to_display
    factors = scene.robot.display_factors(scene.scale)
    motions = []
    for m in plan.motions:
        c = m.collision
        motions.append(
            {
                "from": "start" if m.start is None else m.start,
                "to": "start" if m.end is None else m.end,
                "kind": m.kind,
                "waypoints_deg": _r(deg(m.waypoints)),
                "clear": m.clear,
                "min_clearance": _finite(u(m.min_clearance)),
                "clearance_bound": _finite(u(m.clearance_bound)),
                "line_error": _finite(u(m.line_error)),
                "within_tolerance": m.within_tolerance,
                "ee_path_length": float(u(m.ee_path_length)),
                "joint_path_length": round(
                    float((np.abs(np.diff(m.waypoints, axis=0)) * factors).sum()), 9
                ),
                "first_collision": None
                if c is None
                else {
                    "segment": c.segment,
                    "t": c.t,
                    "link": c.link,
                    "obstacle": c.obstacle,
                    "self_collision": c.self_collision,
                    "proven": c.proven,
                },
            }
        )
    if plan.trajectory is not None:
        for entry, timing in zip(motions, plan.trajectory.motions, strict=True):
            entry.update(motion_fields(plan, timing))
    return motions


def _plot_order(plan: Plan, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    u = plan.scene.to_unit
    fig, ax = plt.subplots(figsize=(6, 4))
    history = np.asarray(u(plan.tour.history), dtype=float)
    # Iteration 0 is the first iteration's best (there is no tour before it), so a run whose
    # optimum comes at iteration 1 still shows a line and says so, rather than a bare flat line.
    iterations = np.arange(0, len(history) + 1)
    values = np.concatenate([history[:1], history]) if history.size else history
    if values.size:
        ax.step(iterations, values, where="post", label=f"{plan.tour.solver} best so far")
    best = plan.tour.best_iteration
    if history.size and best <= 1:
        ax.annotate(
            f"best tour found at iteration {max(best, 1)}",
            xy=(0.5, 0.9),
            xycoords="axes fraction",
            ha="center",
        )
    if plan.optimal_length is not None:
        ax.axhline(float(u(plan.optimal_length)), color="k", ls="--", lw=1, label="exact optimum")
    ax.set_xlabel("iteration")
    ax.set_ylabel(f"tour length [{plan.scene.units}]")
    ax.set_title(f"Target ordering: {plan.scene.name}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")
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
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)


def write_plan(plan: Plan, out_dir: str | Path) -> dict[str, Path]:
    """Write plan.json, joints.csv, positions.csv, the two convergence PNGs and the trajectory.

    The trajectory (when the plan has one) is ``trajectory.csv`` and ``trajectory.png``
    (:mod:`~swarmplan.planner.report.trajectory_report`). Every file is written to a temporary file
    in
    ``out_dir`` first; only when all of them are written are they renamed into place, plan.json
    last (:class:`~swarmplan.io.files.OutputSet`). A failure (disk full, a file-size limit, Ctrl-C)
    leaves the previous outputs as they were and names the file it was writing. plan.json is
    strict JSON (``null`` for the non-finite).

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
    text = strict_json.dumps(plan_dict(plan, out), indent=1) + "\n"  # before any file is staged
    with OutputSet() as outputs:
        outputs.add_text(paths["joints"], table2_csv(plan.sequence, scene.robot, scene.scale))
        outputs.add_text(paths["positions"], table3_csv(plan.sequence, scene.scale, scene.units))
        outputs.add(paths["order_convergence"], lambda tmp: _plot_order(plan, tmp))
        outputs.add(paths["ik_convergence"], lambda tmp: _plot_ik(plan, tmp))
        if plan.trajectory is not None:
            paths["trajectory"] = out / TRAJECTORY_CSV
            paths["trajectory_plot"] = out / TRAJECTORY_PLOT
            outputs.add_text(paths["trajectory"], trajectory_csv(plan))
            outputs.add(paths["trajectory_plot"], lambda tmp: plot_trajectory(plan, tmp))
        outputs.add_text(paths["plan"], text)  # last: its presence means a complete set
    return paths


def reference_gap(plan: Plan) -> float | None:
    """The ordering's length over LKH's on the same costs, minus one (``None``: no reference)."""
    if plan.reference_length is None or plan.ordering_length is None:
        return None
    if plan.reference_length <= 0:
        return 0.0
    gap = plan.ordering_length / plan.reference_length - 1.0
    return 0.0 if abs(gap) < 1e-12 else float(gap)
