"""The single-configuration method (``[plan] method = "single"``): the planner before sets.

One least-movement IK configuration per target, solved in tour order
(:mod:`~swarmplan.planner.configurations.chain`), the end effector tracked along each straight
segment
between them (:func:`~swarmplan.planner.motions.assemble.track`), every motion checked as a line. An
edge whose tracked line is not clear although both its configurations are is blocked and the
targets are ordered again (``[plan] repair_tour``, :func:`~swarmplan.planner.ordering.
screen_edges`). It judges an edge between one fixed pair of configurations, so it blocks edges
other configurations could take: the ``sets`` method is the default; this one is the baseline
``scripts/bench_plan.py`` measures against, and what a plan falls back to when some target has no
clear configuration at all (its report then names the target and how close it comes).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.planner.configurations.chain import RescueCache, solve_targets
from swarmplan.planner.motions.assemble import edge_motion_clear, plan_motions
from swarmplan.planner.ordering import edge_key, screen_edges, solve_order
from swarmplan.planner.report.problems import find_problems
from swarmplan.planner.result import Plan
from swarmplan.planner.world import PlanContext
from swarmplan.tour import solve_exact

SCREEN_SPACING = 5e-3
"""Smallest end-effector step when screening edges [m] (the check itself samples densely)."""


def plan_single(ctx: PlanContext, timed: Callable[..., Any], notes: tuple[str, ...] = ()) -> Plan:
    """Plan with one configuration per target (see the module docstring).

    Args:
        ctx: The plan's context.
        timed: ``timed(stage, fn, *args)`` runs a stage and records its wall time.
        notes: Problems found before (added to the plan's own).
    """
    scene, checker, settings = ctx.scene, ctx.checker, ctx.settings
    report = ctx.report
    segment_optimum = None
    arm_blocked: set[tuple[int, int]] = set()
    rescue_cache: RescueCache = {}
    repair_notes: list[str] = []
    previous_blocked: set[tuple[int, int]] = set()
    verified_edges: set[tuple[int, int]] = set()  # edges the arm followed clear in screening
    for repair in range(settings.max_repairs + 1):
        problem = ctx.tour_problem(arm_blocked)
        try:
            tour = timed("order", solve_order, ctx, problem)
        except InfeasibleError as exc:
            if repair == 0:
                raise
            # Blocking every edge the arm cannot follow leaves no tour: keep the last plan
            # (its colliding motions are reported) and say why it was not repaired.
            arm_blocked = previous_blocked
            repair_notes.append(f"no tour avoids every edge the arm cannot follow ({exc})")
            break
        report("order", {"event": "tour", "order": [int(i) for i in tour.order]})
        optimal = timed("exact_order", solve_exact, problem).length if ctx.exact_ok else None
        if repair == 0:
            segment_optimum = optimal
        order, sequence = timed("ik", solve_targets, ctx, tour, rescue_cache)
        target_check = checker.check_batch(np.array([s.result.q for s in sequence.steps]))
        motions = timed("motions", plan_motions, ctx, sequence)
        # An edge is arm-blocked when its motion collides although both end configurations are
        # clear: the sweep between the targets is what collides, so another order may avoid it.
        # (Next to a target that is itself not clear the plan cannot succeed: no repair.)
        clear_at = dict(zip(order, target_check.clear, strict=True))
        bad = {
            edge_key(m.start, m.end)
            for m in motions
            if not m.clear and m.start is not None and clear_at[m.start] and clear_at[m.end]
        }
        if not bad or not settings.repair_tour:
            break
        judge = edge_motion_clear(ctx, sequence, max(settings.spacing, SCREEN_SPACING))
        bad |= timed(
            "screen_edges",
            screen_edges,
            ctx,
            arm_blocked | bad,
            sequence,
            target_check.clear,
            verified_edges,
            judge,
        )
        previous_blocked = set(arm_blocked)
        arm_blocked |= bad
        report("repair", {"event": "blocked", "edges": sorted(bad)})
    problems = find_problems(ctx, sequence, target_check, motions)
    problems = tuple(notes) + problems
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
        seed=ctx.seed,
        problems=problems + (tuple(repair_notes) if problems else ()),
        method="single",
        ordering_length=tour.length,
    )
