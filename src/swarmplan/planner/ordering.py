"""Ordering stage: the scene's ``[order]`` solver on the tour problem, and arm-aware edge screening.

:func:`run_order` is the one solver dispatch (``swarmplan order``, ``ik --order tour`` and the
planner use it). :func:`screen_edges` makes the tour arm-aware: the paper checks only the end
effector's straight segments; an edge whose straight-line motion the whole arm cannot follow
clear of the obstacles is blocked, and the targets are ordered again.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.ik import SequenceResult
from swarmplan.planner.world import PlanContext
from swarmplan.scene.solver_sections import OrderSettings
from swarmplan.tour import (
    TourProblem,
    TourResult,
    solve_exact,
    solve_lkh,
    solve_maco,
    solve_two_opt,
)

OnImprove = Callable[[int, np.ndarray, float], None]
"""``on_improve(iteration, order, length_m)``: MACO's best tour improved (live viewers)."""


def run_order(
    problem: TourProblem,
    settings: OrderSettings,
    on_improve: OnImprove | None = None,
    on_iteration: Callable[[int, float], None] | None = None,
) -> TourResult:
    """Solve ``problem`` with the solver ``settings`` selects (MACO with its seed by default).

    Args:
        problem: The tour problem.
        settings: The ``[order]`` section (solver, preset, parameters, seed).
        on_improve: Passed to MACO (live viewers).
        on_iteration: ``on_iteration(iteration, best_length_m)`` after each MACO iteration
            (progress bars).
    """
    if settings.solver == "exact":
        result = solve_exact(problem)
    elif settings.solver == "two-opt":
        result = solve_two_opt(problem)
    elif settings.solver == "lkh":
        result = solve_lkh(problem, seed=settings.seed)
    else:
        result = solve_maco(
            problem,
            settings.maco(),
            seed=settings.seed,
            progress=on_iteration,
            on_improve=on_improve,
        )
    problem.check_tour(result.order, result.solver)  # never use a tour that skips targets
    return result


def solve_order(
    ctx: PlanContext, problem: TourProblem, live: bool = True, seed: int | None = None
) -> TourResult:
    """Order with the scene's ``[order]`` solver (tuned MACO by default), seeded by the plan.

    Args:
        ctx: The plan's context.
        problem: The tour problem to solve.
        live: Report MACO's improving tours through ``ctx.report``.
        seed: Added to the section's seed (default: the plan's seed).
    """
    settings = ctx.scene.order
    seed = ctx.seed if seed is None else seed
    on_improve = None
    if live:

        def on_improve(iteration: int, order: np.ndarray, length: float) -> None:
            ctx.report("order", {"iteration": iteration, "order": [int(i) for i in order]})

    return run_order(problem, replace(settings, seed=settings.seed + seed), on_improve)


def tour_edges(order: list[int], closed: bool) -> list[tuple[int, int]]:
    """The edges (a, b) of a tour in visiting order (the return edge when closed)."""
    edges = list(itertools.pairwise(order))
    if closed and len(order) > 1:
        edges.append((order[-1], order[0]))
    return edges


def edge_key(a: int, b: int) -> tuple[int, int]:
    """An undirected edge as ``(min, max)``."""
    return (min(a, b), max(a, b))


def screen_edges(
    ctx: PlanContext,
    blocked: set[tuple[int, int]],
    sequence: SequenceResult,
    target_clear: np.ndarray,
    verified: set[tuple[int, int]],
    edge_clear: Callable[[int, int], bool],
) -> set[tuple[int, int]]:
    """Block, with one set of configurations, the edges that candidate tours would use.

    Lazily: order the targets (the exact solver when it can run, it is fastest), judge every
    edge of that tour not yet judged between the configurations of ``sequence`` with
    ``edge_clear(i, j)``, block the ones the arm cannot follow, and order again until a tour
    uses only edges judged clear. Only edges whose two end configurations are clear can be
    judged; the others are left to the final check.

    Args:
        ctx: The plan's context.
        blocked: Edges already blocked (segment rule excluded: the matrix holds those).
        sequence: The target configurations the edges are judged between.
        target_clear: Whether each configuration of ``sequence`` is clear (same order).
        verified: Edges already judged clear; updated in place.
        edge_clear: Whether the arm follows edge (i, j) clear.

    Returns:
        The newly blocked edges.
    """
    clear_at = {s.index: bool(c) for s, c in zip(sequence.steps, target_clear, strict=True)}
    new: set[tuple[int, int]] = set()
    for _ in range(10 * len(clear_at)):
        problem = ctx.tour_problem(blocked | new)
        try:
            exact = ctx.exact_ok
            tour = solve_exact(problem) if exact else solve_order(ctx, problem, False, seed=0)
        except InfeasibleError:
            break
        order = [int(i) for i in tour.order]
        todo = [
            edge_key(a, b)
            for a, b in tour_edges(order, ctx.scene.tour.closed)
            if edge_key(a, b) not in verified and clear_at[a] and clear_at[b]
        ]
        if not todo:
            break
        for i, j in todo:
            (verified.add if edge_clear(i, j) else new.add)((i, j))
    return new


MAX_ORDER_ROUNDS = 60
"""Most re-orderings while edges are being judged (each judges the new edges a tour uses)."""


def order_on_motions(ctx: PlanContext, judge: Callable[[int, int], float]) -> TourResult:
    """Order the targets on what the arm's motions cost, judging only the edges tours use.

    Every edge starts at its segment's length, a lower bound of any end-effector path between
    the two targets (the paper's blocked pairs too, unless ``[plan] motions = "line"``). A round
    solves the tour problem, judges the edges of that tour not judged yet (``judge(i, j)``: the
    edge's cost, inf when no motion can join the targets) and solves again, until a tour uses
    only judged edges. When the exact solver can run, its rounds come first (they are fast and
    judge the edges that good tours use; its final tour is optimal for the judged costs, since
    every edge it does not use costs at least its lower bound); then the scene's ``[order]``
    solver (MACO by default) orders on the judged costs, with rounds of its own.

    Raises:
        InfeasibleError: When no tour can be made of edges the arm can take (the message says
            which target lacks neighbours).
    """
    scene = ctx.scene
    lengths = np.linalg.norm(scene.targets[:, None, :] - scene.targets[None, :, :], axis=2)
    if ctx.settings.motions == "line":
        lengths = np.where(np.isfinite(ctx.matrix.lengths), lengths, np.inf)
    judged: set[tuple[int, int]] = set()

    def settle(solve: Callable[[TourProblem, int], TourResult]) -> TourResult:
        for round_ in range(MAX_ORDER_ROUNDS):
            tour = solve(tour_problem_from(ctx, lengths), round_)
            todo = [
                edge_key(a, b)
                for a, b in tour_edges([int(i) for i in tour.order], scene.tour.closed)
                if edge_key(a, b) not in judged
            ]
            if not todo:
                break
            for i, j in todo:
                judged.add((i, j))
                lengths[i, j] = lengths[j, i] = judge(i, j)
                ctx.report("order", {"event": "step", "done": len(judged), "total": None})
        return tour

    if ctx.exact_ok:
        settle(lambda problem, _: solve_exact(problem))
    return settle(lambda problem, round_: solve_order(ctx, problem, live=round_ == 0))


def tour_problem_from(ctx: PlanContext, lengths: np.ndarray) -> TourProblem:
    """The scene's tour problem on other edge costs [m] (inf: blocked)."""
    from swarmplan.planner.world import tour_problem

    return tour_problem(ctx.scene, lengths)
