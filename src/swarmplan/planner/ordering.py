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
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.stages import Stages
from swarmplan.planner.world import World
from swarmplan.scene.plan_section import MotionRule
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
    settings: OrderSettings,
    seeds: Seeds,
    problem: TourProblem,
    stages: Stages | None = None,
    stream: str = "order",
) -> TourResult:
    """Order with the scene's ``[order]`` solver (tuned MACO by default), seeded by the plan.

    Args:
        settings: ``[order]``: the solver and its parameters (its seed is replaced by the
            plan's stream ``stream``).
        seeds: The plan's seed tree.
        problem: The tour problem to solve.
        stages: Where MACO's improving tours are reported (stage ``order``), if anywhere.
        stream: The name of the seed stream.
    """
    on_improve = None
    if stages is not None:
        report = stages.report

        def on_improve(iteration: int, order: np.ndarray, length: float) -> None:
            report("order", {"iteration": iteration, "order": [int(i) for i in order]})

    return run_order(problem, replace(settings, seed=seeds.seed(stream)), on_improve)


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
    world: World,
    settings: OrderSettings,
    seeds: Seeds,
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
        world: The cell.
        settings: ``[order]``, for tours beyond the exact solver's size.
        seeds: The plan's seed tree (stream ``"screen"``).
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
        problem = world.tour_problem(blocked=blocked | new)
        try:
            exact = world.exact_ok
            tour = (
                solve_exact(problem)
                if exact
                else solve_order(settings, seeds, problem, None, "screen")
            )
        except InfeasibleError:
            break
        order = [int(i) for i in tour.order]
        todo = [
            edge_key(a, b)
            for a, b in tour_edges(order, world.closed)
            if edge_key(a, b) not in verified and clear_at[a] and clear_at[b]
        ]
        if not todo:
            break
        for i, j in todo:
            (verified.add if edge_clear(i, j) else new.add)((i, j))
    return new


MAX_ORDER_ROUNDS = 60
"""Most re-orderings while edges are being judged (each judges the new edges a tour uses)."""


def order_on_motions(
    world: World,
    motions: MotionRule,
    settings: OrderSettings,
    seeds: Seeds,
    judge: Callable[[int, int], float],
    stages: Stages | None = None,
) -> TourResult:
    """Order the targets on what the arm's motions cost, judging only the edges tours use.

    Every edge starts at its segment's length, a lower bound of any end-effector path between
    the two targets (the paper's blocked pairs too, unless ``[plan] motions = "line"``). A round
    solves the tour problem, judges the edges of that tour not judged yet (``judge(i, j)``: the
    edge's cost, inf when no motion can join the targets) and solves again, until a tour uses
    only judged edges. When the exact solver can run, its rounds come first (they are fast and
    judge the edges that good tours use; its final tour is optimal for the judged costs, since
    every edge it does not use costs at least its lower bound); then the scene's ``[order]``
    solver (MACO by default) orders on the judged costs, with rounds of its own.

    Args:
        world: The cell.
        motions: ``[plan] motions``: with ``line``, the paper's blocked pairs stay blocked.
        settings: ``[order]``.
        seeds: The plan's seed tree.
        judge: ``judge(i, j)``: the cost of edge (i, j) [m] (inf: no motion joins them).
        stages: Where progress is reported (stage ``order``).

    Raises:
        InfeasibleError: When no tour can be made of edges the arm can take (the message says
            which target lacks neighbours).
    """
    lengths = lower_bounds(world, motions)
    judged: set[tuple[int, int]] = set()

    def settle(solve: Callable[[TourProblem, int], TourResult]) -> TourResult:
        for round_ in range(MAX_ORDER_ROUNDS):
            tour = solve(world.tour_problem(lengths), round_)
            todo = [
                edge_key(a, b)
                for a, b in tour_edges([int(i) for i in tour.order], world.closed)
                if edge_key(a, b) not in judged
            ]
            if not todo:
                break
            for i, j in todo:
                judged.add((i, j))
                lengths[i, j] = lengths[j, i] = judge(i, j)
                if stages is not None:
                    stages.step("order", len(judged), None)
        return tour

    if world.exact_ok:
        settle(lambda problem, _: solve_exact(problem))
    return settle(
        lambda problem, round_: solve_order(
            settings, seeds, problem, stages if round_ == 0 else None
        )
    )


def lower_bounds(world: World, motions: MotionRule) -> np.ndarray:
    """Every edge's lower bound: its segment's length [m] (with ``line``, inf where blocked)."""
    targets = world.targets
    lengths = np.linalg.norm(targets[:, None, :] - targets[None, :, :], axis=2)
    if motions == "line":
        lengths = np.where(np.isfinite(world.matrix.lengths), lengths, np.inf)
    return lengths
