"""``swarmplan order SCENE``: order the scene's targets into the shortest collision-free tour."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

from swarmplan.commands.common import (
    check_order_sizes,
    print_json,
    require_positive_counts,
    seed_arg,
)
from swarmplan.commands.progress import StageProgress, add_progress_option
from swarmplan.errors import InputError
from swarmplan.ik.tables import format_table
from swarmplan.planner.ordering import run_order
from swarmplan.planner.world import tour_problem
from swarmplan.scene import Scene, load_scene
from swarmplan.scene.solver_sections import ORDER_SOLVERS, OrderSettings
from swarmplan.tour import (
    MAX_EXACT_NODES,
    TourProblem,
    TourResult,
    reference_length,
    solve_exact,
)
from swarmplan.tour.colony.maco import PRESETS
from swarmplan.tour.lkh import REFERENCE_MISSING

COUNT_OPTIONS = ("groups", "ants", "iterations")
"""The size options of ``order``, checked in this order."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``order`` sub-command."""
    p = sub.add_parser(
        "order",
        help="order the targets into the shortest collision-free tour",
        description="Order the scene's targets into the shortest tour whose straight segments "
        "avoid the obstacles (blocked pairs are never used). Options override the scene's "
        f"[order] section. Up to {MAX_EXACT_NODES} targets the exact optimum is computed too, "
        "and the gap reported; beyond, LKH-3's tour is the reference (with the lkh extra).",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument(
        "--solver",
        choices=ORDER_SOLVERS,
        help="maco (default), exact, two-opt or lkh (pip install 'swarmplan[lkh]')",
    )
    p.add_argument("--preset", choices=PRESETS, help="MACO parameters: paper or tuned (default)")
    p.add_argument("--groups", type=int, metavar="G", help="MACO groups (1 = plain ACS)")
    p.add_argument("--ants", type=int, metavar="N", help="MACO ants per iteration")
    p.add_argument("--iterations", type=int, metavar="N", help="MACO iterations")
    p.add_argument("--seed", type=seed_arg, metavar="S", help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    add_progress_option(p)
    p.set_defaults(func=run)


@dataclass(frozen=True)
class _Solved:
    """A solved tour and what it is measured against.

    Attributes:
        problem: The tour problem (distances in metres).
        result: The solver's tour.
        optimal: The exact optimum [m] when known (the solver's own, or the exact solver's up to
            :data:`MAX_EXACT_NODES` targets), else ``None``.
        reference: LKH-3's length [m] beyond the exact solver; ``None`` when it was not asked
            for (an exact optimum, or LKH as the solver) or is missing (elkai not installed, or
            LKH found no tour).
    """

    problem: TourProblem
    result: TourResult
    optimal: float | None
    reference: float | None


def run(args: argparse.Namespace) -> int:
    """Solve and print the tour (a table, or JSON with ``--json``)."""
    require_positive_counts(args, COUNT_OPTIONS)
    scene = load_scene(args.scene)
    n = len(scene.targets)
    check_order_sizes(args, COUNT_OPTIONS, n)
    if args.solver == "exact" and n > MAX_EXACT_NODES:  # refuse before the distance matrix
        raise InputError(
            f"the exact solver handles at most {MAX_EXACT_NODES} targets, {scene.path} has {n}; "
            "use --solver maco",
            field="--solver",
        )
    settings = scene.order.with_overrides(
        solver=args.solver,
        preset=args.preset,
        groups=args.groups,
        ants=args.ants,
        iterations=args.iterations,
        seed=args.seed,
    )
    solved = _solve(scene, settings, args.progress)
    if args.json:
        print_json(_order_json(scene, solved))
    else:
        _print_order(scene, solved)
    return 0


def _solve(scene: Scene, settings: OrderSettings, lines: bool) -> _Solved:
    """Build the distance matrix, run the solver, then find the optimum or LKH's reference.

    Progress goes to stderr (bars on a terminal; plain lines there only with ``lines``).
    """
    with StageProgress("swarmplan order", lines=lines) as progress:
        progress.start("distance_matrix")
        problem = tour_problem(scene)
        progress.done("distance_matrix")
        iterations = settings.maco().iterations if settings.solver == "maco" else None
        progress.start(settings.solver, iterations)
        result = run_order(
            problem,
            settings,
            on_iteration=lambda it, _: progress.step(settings.solver, it, iterations),
        )
        progress.done(settings.solver)
        optimal = result.length if result.optimal else None
        if optimal is None and problem.n <= MAX_EXACT_NODES:
            optimal = solve_exact(problem).length
        reference = None
        if optimal is None and result.solver != "lkh":
            progress.start("lkh_reference")
            reference = reference_length(problem, seed=settings.seed)
            progress.done("lkh_reference")
    return _Solved(problem, result, optimal, reference)


def _order_json(scene: Scene, solved: _Solved) -> dict:
    """The ``--json`` document: the tour, its length and its gap (lengths in the scene unit)."""
    problem, result = solved.problem, solved.result
    optimal, reference = solved.optimal, solved.reference
    to_unit = scene.to_unit
    out = {
        "order": [int(k) for k in result.order],
        "length": float(to_unit(result.length)),
        "unit": scene.units,
        "closed": problem.closed,
        "solver": result.solver,
        "first": problem.first,
        "blocked_pairs": len(problem.blocked),
        "iterations": result.iterations,
        "best_iteration": result.best_iteration,
        "time_s": result.time_s,
        "seed": result.seed,
    }
    if optimal is not None:
        out["optimal_length"] = float(to_unit(optimal))
        out["gap"] = _gap(result.length, optimal)
    elif result.solver != "lkh":  # null: elkai not installed, or LKH found no tour
        out["reference_solver"] = "lkh"
        out["reference_length"] = None if reference is None else float(to_unit(reference))
        out["reference_gap"] = None if reference is None else _gap(result.length, reference)
    out["history"] = [float(v) if np.isfinite(v) else None for v in to_unit(result.history)]
    if result.solver == "maco":
        out["settings"] = result.info
    return out


def _print_order(scene: Scene, solved: _Solved) -> None:
    """Print the tour as a table of steps, then its length and how far from the optimum."""
    problem, result = solved.problem, solved.result
    to_unit, unit = scene.to_unit, scene.units
    print(
        f"{scene.name}: {problem.n} targets, {len(problem.blocked)} of "
        f"{problem.n * (problem.n - 1) // 2} pairs blocked, "
        f"{'closed' if problem.closed else 'open'} tour from target {problem.first}"
    )
    rows = [
        [step, int(k), *np.round(to_unit(scene.targets[k]), 3).tolist()]
        for step, k in enumerate(result.order, start=1)
    ]
    print(format_table(["step", "target", f"x ({unit})", f"y ({unit})", f"z ({unit})"], rows))
    line = f"{result.solver}: length {float(to_unit(result.length)):.4f} {unit}"
    if result.solver == "maco":
        line += (
            f", best found at iteration {result.best_iteration} of {result.iterations}"
            f" (seed {result.seed})"
        )
    print(line + f", {result.time_s:.3f} s")
    optimal, reference = solved.optimal, solved.reference
    if optimal is not None:
        gap = 100.0 * _gap(result.length, optimal)
        print(f"optimum: {float(to_unit(optimal)):.4f} {unit} (gap {gap:.3f} %)")
    elif reference is not None:
        gap = 100.0 * _gap(result.length, reference)
        print(
            f"LKH-3 reference (beyond the exact solver's {MAX_EXACT_NODES} targets): "
            f"{float(to_unit(reference)):.4f} {unit} (gap {gap:.3f} %)"
        )
    elif result.solver != "lkh":
        print(f"no reference length: {REFERENCE_MISSING}")


def _gap(length: float, optimal: float) -> float:
    """Relative optimality gap, with rounding noise below 1e-12 reported as 0."""
    if optimal <= 0:
        return 0.0
    gap = length / optimal - 1.0
    return 0.0 if abs(gap) < 1e-12 else float(gap)
