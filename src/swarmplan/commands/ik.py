"""``swarmplan ik SCENE [--order …] [--solver …] [--preset …] [--seed S] [--json] [--csv DIR]``.

Solves the scene's targets in the given order from the scene's start configuration, each from
the previous solution, and prints tables shaped like the paper's Tables 2 and 3 (or JSON).
Exit 0 when every target is reached, 1 when one is unreachable (the output still lists every
target), 2 on bad input (including a bad ``--order``).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from swarmplan.commands.common import print_json, seed_arg
from swarmplan.commands.progress import StageProgress, add_progress_option
from swarmplan.errors import InfeasibleError, InputError
from swarmplan.io import files
from swarmplan.scene import Scene, load_scene
from swarmplan.scene.solver_sections import IK_PRESETS, IK_SOLVERS, IKSettings


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``ik`` sub-command."""
    p = sub.add_parser(
        "ik",
        help="solve least-movement IK for the scene's targets (QPSO, PSO or DLS)",
        description="Solve each target's inverse kinematics in order, from the scene's start, "
        "moving the joints as little as possible (the paper's Eq. 5), to 1e-6 mm by default. "
        "Defaults come from the scene's [ik] section; options here override them.",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument(
        "--order",
        default="file",
        help="'file' (the scene's listing order), 'tour' (run the ordering first) or a "
        "comma-separated list of target indices such as 0,2,1",
    )
    p.add_argument("--solver", choices=IK_SOLVERS, help="IK solver (default: the scene's, qpso)")
    p.add_argument(
        "--preset", choices=IK_PRESETS, help="swarm preset (default: the scene's, paper)"
    )
    p.add_argument(
        "--seed",
        type=seed_arg,
        help="base seed, target k uses seed + k (default: the scene's [ik] seed, 0 if unset)",
    )
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.add_argument("--csv", metavar="DIR", help="also write table2.csv and table3.csv to DIR")
    add_progress_option(p)
    p.set_defaults(func=run)


def parse_order(text: str, scene: Scene) -> list[int]:
    """Resolve ``--order`` into target indices (``file``, ``tour`` or ``i,j,k,…``).

    Raises:
        InputError: On an unknown index, a duplicate or an empty list (exit 2).
    """
    n = len(scene.targets)
    text = text.strip()
    if text == "file":
        return list(range(n))
    if text == "tour":
        return tour_order(scene)
    parts = [part.strip() for part in text.split(",") if part.strip()]
    if not parts:
        raise InputError("expected 'file', 'tour' or target indices like 0,2,1", field="--order")
    order = []
    for part in parts:
        try:
            index = int(part)
        except ValueError:
            raise InputError(
                f"{part!r} is not a target index; expected 'file', 'tour' or indices like 0,2,1",
                field="--order",
            ) from None
        if not 0 <= index < n:
            raise InputError(
                f"target index {index} out of range: the scene has {n} targets (0 … {n - 1})",
                field="--order",
            )
        if index in order:
            raise InputError(f"target index {index} appears twice", field="--order")
        order.append(index)
    return order


def tour_order(scene: Scene) -> list[int]:
    """The scene's tour: the ``[order]`` section's solver run first (tuned MACO by default).

    The tour starts at the scene's ``first`` target and, when closed, runs in the tour solver's
    reported direction; each target is visited once (the return to the first is not re-solved).
    """
    from swarmplan.planner.ordering import run_order
    from swarmplan.planner.world import tour_problem

    result = run_order(tour_problem(scene), scene.order)
    order = [int(i) for i in result.order]
    if len(order) > 1 and order[0] == order[-1]:
        order = order[:-1]
    return order


def _settings(scene: Scene, args: argparse.Namespace) -> IKSettings:
    changes = {}
    if args.solver:
        changes["solver"] = args.solver
    if args.preset:
        changes["preset"] = args.preset
    if args.seed is not None:
        changes["seed"] = args.seed
    return replace(scene.ik, **changes)


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    from swarmplan.ik.sequence import solve_sequence
    from swarmplan.ik.tables import format_table2, format_table3, table2_csv, table3_csv

    scene = load_scene(Path(args.scene))
    order = parse_order(args.order, scene)
    settings = _settings(scene, args)
    with StageProgress("swarmplan ik", lines=args.progress) as progress:
        progress.start("ik", len(order))
        seq = solve_sequence(
            scene.robot,
            scene.targets[order],
            scene.start,
            settings.solver_settings(),
            settings.cost(),
            settings.seed,
            indices=order,
            unit_scale=scene.scale,
            progress=lambda k, _: progress.step("ik", k + 1, len(order)),
        )
        progress.done("ik")
    unit = scene.units
    if args.csv:
        out = Path(args.csv)
        out.mkdir(parents=True, exist_ok=True)
        files.write_text(out / "table2.csv", table2_csv(seq, scene.robot, scene.scale))
        files.write_text(out / "table3.csv", table3_csv(seq, scene.scale, unit))
    if args.json:
        print_json(sequence_json(seq, scene, settings))
    else:
        print(
            f"{scene.name}: {len(order)} targets, solver {settings.solver} "
            f"({settings.preset} preset), seed {settings.seed}"
        )
        print(format_table2(seq, scene.robot, scene.scale))
        print()
        print(format_table3(seq, scene.scale, unit))
        print(
            f"total movement {seq.total_movement_deg:.3f} deg, max error "
            f"{seq.max_error / scene.scale:.3e} {unit}, time {seq.time:.2f} s"
        )
    bad = [step for step in seq.steps if step.unreachable]
    if bad:  # exit 1 with one line: the first unreachable target, and how many more
        step = bad[0]
        target = np.round(step.result.target / scene.scale, 4).tolist()
        more = f" (+{len(bad) - 1} more unreachable)" if len(bad) > 1 else ""
        raise InfeasibleError(
            f"target {step.index} at {target} {unit} is unreachable: closest "
            f"{step.result.error / scene.scale:.4g} {unit} (outside the workspace or the joint "
            f"limits){more}"
        )
    return 0


def sequence_json(seq, scene: Scene, settings: IKSettings) -> dict:
    """The ``--json`` document of a solved sequence (lengths in the scene unit)."""
    s = scene.scale
    return {
        "scene": scene.name,
        "unit": scene.units,
        "solver": settings.solver,
        "preset": settings.preset,
        "seed": settings.seed,
        "order": list(seq.order),
        "targets": [
            {
                "index": step.index,
                "position": (step.result.target / s).tolist(),
                "q_deg": scene.joint_values_to_display(step.result.q).tolist(),
                "reached": (step.result.position / s).tolist(),
                "error": step.result.error / s,
                "error_before_refinement": step.result.error_before_refinement / s,
                "movement_deg": step.movement_deg,
                "unreachable": step.unreachable,
            }
            for step in seq.steps
        ],
        "total_movement_deg": seq.total_movement_deg,
        "max_error": seq.max_error / s,
        "all_reached": seq.all_reached,
    }
