"""The planner: scene → ordered tour → IK per target → tracked motions checked with the whole arm.

``plan(scene, seed)`` runs every stage as a plain function call on typed values and returns a
frozen :class:`Plan`; it never prints or draws (``progress`` is the only way out while it runs).

Decisions the paper leaves open (each switchable in the scene's ``[plan]`` / ``[order]``):

* **Order.** The tour comes from the scene's ``[order]`` solver (MACO, tuned preset, by default);
  when the exact solver can run (n ≤ :data:`~swarmplan.tour.MAX_EXACT_NODES`) its optimum is
  reported next to it as ``optimal_length`` (the gap is then known, never guessed).
* **Where a closed tour starts and which way it runs.** It starts at the scene's ``tour.first``;
  its direction (same length both ways) is the one with less total joint movement
  (``[plan] direction``).
* **Configurations.** IK per target in tour order from the start configuration, each from the
  previous solution (:mod:`swarmplan.planner.configurations`). A target whose solution is not
  clear is moved along its self-motion or solved again with the paper's larger swarm and the
  whole-arm clearance penalty; the clear solution with the least movement wins, otherwise the
  clearest one is kept and reported.
* **Motions.** start → first target → … → last (→ first when closed). Between two targets the end
  effector follows the straight segment that the ordering checked (:mod:`swarmplan.planner.
  motions`); every motion is checked with the whole arm; a motion that collides is reported,
  never written as clear.
* **Arm-aware tour.** An edge whose motion collides although both end configurations are clear
  is blocked and the targets are ordered again (``[plan] repair_tour``,
  :func:`~swarmplan.planner.ordering.screen_edges`).

Stages, each a plain function on typed values (the one frozen :class:`PlanContext` carries the
scene, the checker and the settings)::

    setup         scene → obstacles, arm checker, distance matrix         planner/setup.py
    ordering      tour problem → tour (and the exact optimum)             planner/ordering.py
    configurations  tour → one IK configuration per target                planner/configurations.py
    motions       configurations → tracked, checked motions               planner/motions.py
    report        problems, summary, plan.json, CSV, plots                planner/report.py
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.planner.configurations import RescueCache, solve_targets
from swarmplan.planner.motions import edge_motion_clear, plan_motions
from swarmplan.planner.ordering import edge_key, screen_edges, solve_order
from swarmplan.planner.report import find_problems
from swarmplan.planner.result import Plan, Progress
from swarmplan.planner.setup import (
    PlanContext,
    arm_checker,
    clearance_function,
    scene_distance_matrix,
)
from swarmplan.scene import Scene
from swarmplan.tour import solve_exact

SCREEN_SPACING = 5e-3
"""Smallest end-effector step when screening edges [m] (the check itself samples densely)."""


def plan(scene: Scene, seed: int = 0, progress: Progress | None = None) -> Plan:
    """Plan the scene end to end.

    Args:
        scene: A loaded scene.
        seed: Seed of the stochastic stages (tour solver, IK).
        progress: Optional callback ``progress(stage, info)``.

    Returns:
        The plan; :attr:`Plan.problems` says why it is not complete and clear, if it is not.

    Raises:
        InputError: A target inside or too close to an obstacle (from the distance matrix).
        InfeasibleError: No feasible tour exists (with the arm-blocked edges, if any).
    """
    report = progress or (lambda stage, info: None)
    settings = scene.plan
    timings: dict[str, float] = {}

    def timed(stage: str, fn: Callable[..., Any], *args: Any) -> Any:
        report(stage, {"event": "start"})
        t0 = time.perf_counter()
        value = fn(*args)
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - t0
        report(stage, {"event": "done", "seconds": timings[stage]})
        return value

    matrix = timed("distance_matrix", scene_distance_matrix, scene)
    checker = timed("collision_model", arm_checker, scene)
    ctx = PlanContext(scene, checker, clearance_function(checker), matrix, seed, report)
    segment_optimum = None
    arm_blocked: set[tuple[int, int]] = set()
    rescue_cache: RescueCache = {}
    notes: list[str] = []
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
            notes.append(f"no tour avoids every edge the arm cannot follow ({exc})")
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
    problems = find_problems(scene, checker, sequence, target_check, motions)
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
        seed=seed,
        timings=timings,
        problems=problems + (tuple(notes) if problems else ()),
    )
