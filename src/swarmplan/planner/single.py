"""The single-configuration method (``[plan] method = "single"``): the planner before sets.

One least-movement IK configuration per target, solved in tour order
(:mod:`~swarmplan.planner.configurations.chain`), the end effector tracked along each straight
segment between them (:func:`~swarmplan.planner.motions.assemble.track`), every motion checked
as a line. An edge whose tracked line is not clear although both its configurations are is
blocked and the targets are ordered again (``[plan] repair_tour``,
:func:`~swarmplan.planner.ordering.screen_edges`). It judges an edge between one fixed pair of
configurations, so it blocks edges other configurations could take: the ``sets`` method is the
default; this one is the baseline ``scripts/bench_plan.py`` measures against, and what a plan
falls back to when some target has no clear configuration at all (its report then names the
target and how close it comes). The fallback does not repair the tour (``repair=False``): the job
is already impossible, and screening every edge took over 600 s on 150 targets only to report
the same target.
"""

from __future__ import annotations

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.planner.configurations.chain import RescueCache, solve_targets
from swarmplan.planner.motions.assemble import edge_motion_clear, plan_motions
from swarmplan.planner.ordering import edge_key, screen_edges, solve_order
from swarmplan.planner.report.problems import find_problems
from swarmplan.planner.result import Motion, Plan
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.stages import Stages
from swarmplan.planner.world import World
from swarmplan.scene import Scene
from swarmplan.tour import TourProblem, solve_exact

SCREEN_SPACING = 5e-3
"""Smallest end-effector step when screening edges [m] (the check itself samples densely)."""


def plan_single(
    world: World,
    scene: Scene,
    seeds: Seeds,
    stages: Stages,
    notes: tuple[str, ...] = (),
    rescue_cache: dict[int, np.ndarray] | None = None,
    repair: bool = True,
) -> Plan:
    """Plan with one configuration per target (see the module docstring).

    Args:
        world: The cell.
        scene: The scene (its ``[plan]``, ``[ik]`` and ``[order]`` settings; the plan keeps it).
        seeds: The plan's seed tree.
        stages: Stage timings and progress.
        notes: Problems found before (added to the plan's own).
        rescue_cache: Candidate configurations by target, shape (M, nq) each, for the
            clearance rescue (:func:`~swarmplan.planner.configurations.chain.rescue`, which
            works on a copy): a target found here is not searched again. The sets method's
            fallback passes its sets, so the chain picks the clear candidate of least movement
            among them instead of running the rescue's QPSO.
        repair: Whether ``[plan] repair_tour`` may block edges and order again (see above).
    """
    settings, checker = scene.plan, world.checker
    segment_optimum = None
    arm_blocked: set[tuple[int, int]] = set()
    cache: RescueCache = {i: list(Q) for i, Q in (rescue_cache or {}).items()}
    repair_notes: list[str] = []
    previous_blocked: set[tuple[int, int]] = set()
    verified: set[tuple[int, int]] = set()  # edges the arm followed clear in screening
    for repair in range(settings.max_repairs + 1):
        problem = world.tour_problem(blocked=arm_blocked)
        try:
            with stages.stage("order"):
                tour = solve_order(scene.order, seeds, problem, stages)
        except InfeasibleError as exc:
            if repair == 0:
                raise
            # Blocking every edge the arm cannot follow leaves no tour: keep the last plan
            # (its colliding motions are reported) and say why it was not repaired.
            arm_blocked = previous_blocked
            repair_notes.append(f"no tour avoids every edge the arm cannot follow ({exc})")
            break
        stages.report("order", {"event": "tour", "order": [int(i) for i in tour.order]})
        optimal = _optimum(world, problem, stages)
        if repair == 0:
            segment_optimum = optimal
        with stages.stage("ik"):
            order, sequence = solve_targets(world, settings, scene.ik, seeds, tour, cache, stages)
        target_check = checker.check_batch(np.array([s.result.q for s in sequence.steps]))
        with stages.stage("motions"):
            motions = plan_motions(world, settings.line_tolerance, settings.spacing, sequence)
        bad = _arm_blocked(order, target_check.clear, motions)
        if not bad or not (repair and settings.repair_tour):
            break
        with stages.stage("screen_edges"):
            bad |= _screen(
                world, scene, seeds, arm_blocked | bad, sequence, target_check.clear, verified
            )
        previous_blocked = set(arm_blocked)
        arm_blocked |= bad
        stages.report("repair", {"event": "blocked", "edges": sorted(bad)})
    problems = tuple(notes) + find_problems(scene, world, sequence, target_check, motions)
    return Plan(
        scene=scene,
        tour=tour,
        order=tuple(order),
        optimal_length=optimal,
        segment_optimal_length=segment_optimum,
        arm_blocked=tuple(sorted(arm_blocked)),
        sequence=sequence,
        target_clearance=np.asarray(target_check.min_distance),
        target_clear=np.asarray(target_check.clear),
        motions=motions,
        seed=seeds.run,
        problems=problems + (tuple(repair_notes) if problems else ()),
        method="single",
        ordering_length=tour.length,
    )


def _screen(
    world: World,
    scene: Scene,
    seeds: Seeds,
    blocked: set[tuple[int, int]],
    sequence,
    target_clear: np.ndarray,
    verified: set[tuple[int, int]],
) -> set[tuple[int, int]]:
    """Edges a candidate tour would use whose tracked line the arm cannot follow clear.

    :func:`~swarmplan.planner.ordering.screen_edges` on a step of at least
    :data:`SCREEN_SPACING`; ``verified`` (edges already followed clear) is updated in place.
    """
    settings = scene.plan
    spacing = max(settings.spacing, SCREEN_SPACING)
    judge = edge_motion_clear(world, settings.line_tolerance, sequence, spacing)
    return screen_edges(world, scene.order, seeds, blocked, sequence, target_clear, verified, judge)


def _optimum(world: World, problem: TourProblem, stages: Stages) -> float | None:
    """The exact optimum of ``problem`` [m] when the exact solver can run, else ``None``."""
    if not world.exact_ok:
        return None
    with stages.stage("exact_order"):
        return solve_exact(problem).length


def _arm_blocked(
    order: list[int], target_clear: np.ndarray, motions: tuple[Motion, ...]
) -> set[tuple[int, int]]:
    """The edges whose motion collides although both end configurations are clear.

    The sweep between the targets is what collides, so another order may avoid it. (Next to a
    target that is itself not clear the plan cannot succeed: no repair.)
    """
    clear_at = dict(zip(order, target_clear, strict=True))
    return {
        edge_key(m.start, m.end)
        for m in motions
        if not m.clear and m.start is not None and clear_at[m.start] and clear_at[m.end]
    }
