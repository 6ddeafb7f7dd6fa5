"""Configurations stage: IK for every target in tour order, then a clearance rescue.

Decisions (the paper leaves them open; switchable in ``[plan]``):

* IK per target in tour order from the start configuration, each from the previous solution
  (:func:`swarmplan.ik.solve_sequence`), with the scene's ``[ik]`` solver and cost.
* A closed tour runs in the direction with less total joint movement (``[plan] direction``):
  both directions are solved and compared.
* A target whose least-movement configuration is not clear is moved along its self-motion to a
  clear one (:func:`~swarmplan.planner.motions.line_tracking.improve_clearance`), or solved again
  with
  the paper's larger swarm and the whole-arm clearance penalty (``[plan] rescue_seeds``); the
  clear solution with the least movement wins, otherwise the clearest one is kept and reported.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from swarmplan.ik import IKProblem, QPSOSettings, SequenceResult, solve_qpso, solve_sequence
from swarmplan.planner.motions.line_tracking import improve_clearance
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.stages import Stages
from swarmplan.planner.world import World
from swarmplan.scene.plan_section import PlanSettings
from swarmplan.scene.solver_sections import IKSettings
from swarmplan.tour import TourResult

RescueCache = dict[int, list[np.ndarray]]
"""Target index → configurations found by the rescue's global solves (reused on re-ordering)."""


def solve_in_order(
    world: World, ik: IKSettings, seeds: Seeds, order: list[int], stages: Stages | None = None
) -> SequenceResult:
    """Least-movement IK in ``order`` (no clearance term: :func:`rescue` handles that).

    Args:
        world: The cell.
        ik: ``[ik]``: the solver, its cost and parameters.
        seeds: The plan's seed tree (stream ``"chain"``).
        order: Target indices in visiting order.
        stages: Where the swarm's progress is reported (stage ``ik``), if anywhere.
    """
    report = stages.report if stages is not None else None
    return solve_sequence(
        world.robot,
        world.targets[order],
        world.start,
        ik.solver_settings(),
        ik.cost(),
        seeds.seed("chain"),
        indices=order,
        unit_scale=world.scale,
        swarm_progress=None
        if report is None
        else lambda k, X: report("ik", {"target": order[k], "configurations": X}),
    )


def rescue(
    world: World, rescue_seeds: int, seeds: Seeds, sequence: SequenceResult, cache: RescueCache
) -> SequenceResult:
    """Re-solve targets whose configuration is not clear.

    First a local self-motion ascent of the clearance (:func:`improve_clearance`); if that is
    not enough, ``[plan] rescue_seeds`` QPSO solves (paper preset) with the clearance penalty,
    each polished by the same ascent. The clear solution with least movement wins; if none is
    clear, the clearest one. Global candidates are kept in ``cache`` (target index →
    configurations) so later re-orderings reuse them instead of searching again.

    Args:
        world: The cell.
        rescue_seeds: Global solves per target (``[plan] rescue_seeds``; 0: the ascent alone).
        seeds: The plan's seed tree (stream ``("rescue", target, try)``).
        sequence: The chain's configurations.
        cache: Global candidates found so far, by target; updated in place.
    """
    checker, clearance = world.checker, world.clearance
    robot, margin = world.robot, world.link_margin
    steps = list(sequence.steps)
    changed = False
    already_clear = checker.check_batch(np.array([s.result.q for s in steps]), False).clear
    for k, step in enumerate(steps):
        if step.unreachable or already_clear[k]:
            continue
        previous = steps[k - 1].result.q if k > 0 else world.start
        candidates = [improve_clearance(robot, step.result.q, clearance, margin)]
        if rescue_seeds and step.index not in cache and not checker.check(candidates[0]).clear:
            problem = IKProblem.build(
                robot,
                world.targets[step.index],
                previous,
                unit_scale=world.scale,
                clearance=clearance,
                link_margin=margin,
                keeps_margin=world.keeps_margin,
            )
            found = []
            for s in range(rescue_seeds):
                seed = seeds.seed("rescue", step.index, s)
                result = solve_qpso(problem, QPSOSettings.paper(), seed)
                if result.reached:
                    found.append(improve_clearance(robot, result.q, clearance, margin))
            cache[step.index] = found
        candidates += cache.get(step.index, [])

        def key(q: np.ndarray, previous: np.ndarray = previous) -> tuple:
            c = checker.check(q)
            return (not c.clear, -c.min_distance if not c.clear else np.abs(q - previous).sum())

        best = min(candidates, key=key)
        if key(best) >= key(step.result.q):
            continue
        steps[k], after = _replace_configuration(world, steps, k, best, previous)
        if after is not None:
            steps[k + 1] = after
        changed = True
    if not changed:
        return sequence
    total = float(sum(s.movement_deg for s in steps if not s.unreachable))
    return replace(sequence, steps=tuple(steps), total_movement_deg=total)


def _replace_configuration(world: World, steps: list, k: int, q: np.ndarray, previous):
    """Step ``k`` moved to configuration ``q``; and the next step, whose movement starts there."""
    step = steps[k]
    position = world.robot.fk(q)
    error = float(np.linalg.norm(position - world.targets[step.index]))
    result = replace(
        step.result,
        q=q,
        position=position,
        error=error,
        error_unit=error / world.scale,
        movement=float(np.abs(q - previous).sum()),
    )
    moved = replace(
        step,
        start=previous,
        result=result,
        movement_deg=float(np.rad2deg(np.abs(q - previous).sum())),
    )
    after = None
    if k + 1 < len(steps):  # the next step's movement is measured from this one
        nxt = steps[k + 1]
        after = replace(
            nxt, start=q, movement_deg=float(np.rad2deg(np.abs(nxt.result.q - q).sum()))
        )
    return moved, after


def solve_targets(
    world: World,
    settings: PlanSettings,
    ik: IKSettings,
    seeds: Seeds,
    tour: TourResult,
    cache: RescueCache,
    stages: Stages | None = None,
) -> tuple[list[int], SequenceResult]:
    """IK for every target in tour order, in the direction with less movement; then rescue.

    Args:
        world: The cell.
        settings: ``[plan]``: ``direction`` and ``rescue_seeds``.
        ik: ``[ik]``.
        seeds: The plan's seed tree.
        tour: The tour.
        cache: The rescue's global candidates (:func:`rescue`).
        stages: Where progress is reported.

    Returns:
        The visiting order used (the tour, possibly reversed) and its configurations.
    """
    forward = [int(i) for i in tour.order]
    candidates = {"forward": forward}
    if world.closed and len(forward) > 2:
        candidates["reversed"] = [forward[0], *forward[:0:-1]]
    direction = settings.direction
    wanted = direction if direction in candidates else None
    results = {
        name: solve_in_order(world, ik, seeds, order, stages)
        for name, order in candidates.items()
        if wanted in (None, name)
    }
    name = min(results, key=lambda k: (len(results[k].unreachable), results[k].total_movement_deg))
    return candidates[name], rescue(world, settings.rescue_seeds, seeds, results[name], cache)
