"""Configuration sets: per target, distinct whole-arm-clear IK solutions covering the branches.

One configuration per target hides feasible edges: an edge is blocked only when no pair of the
targets' configurations can be joined. So each target gets a set of configurations, found as
follows (decisions; the sizes are ``[plan]`` settings):

1. **QPSO with the paper's cost** (Eq. 5, the scene's ``[ik]`` cost, the ``fast`` swarm) from
   several anchors: the scene's start configuration and ``set_anchors`` configurations drawn
   uniformly inside the limits. Each anchor's least-movement solution lies in the branch nearest
   the anchor, so random anchors reach the arm's other branches (base turned to the target's
   azimuth or its opposite, elbow up or down, the wrist's two solutions).
2. **Self-motion sampling**: each QPSO solution perturbed at random (σ = 0.4 rad per joint) and
   projected back onto the target (batched Levenberg–Marquardt,
   :func:`~swarmplan.ik.refine.project_batch`), plus ``set_samples`` uniform random
   configurations projected the same way: points spread over the whole solution manifold.
3. Every candidate that reaches the target within the ``[ik]`` tolerance is checked with the
   whole arm (``link_margin``; self-collision); the clear ones are **de-duplicated and spread**
   by farthest-point sampling in joint space (largest joint difference, at least
   :data:`DISTINCT_RAD` apart), starting from the one that moves least from the start
   configuration, up to ``set_size`` configurations.
   Before that, every candidate is moved to its **turn nearest the start configuration**: a
   revolute joint whose limits span more than a full turn (the UR5's ±360°) reaches the same
   pose at ``q ± 2π``; the turn within the limits nearest the start's value is kept
   (:func:`nearest_turns`), so no set holds a configuration a full turn away from an
   equivalent one, and no motion makes a full turn it does not need.
4. A target with no clear candidate gets the clearance rescue of the single-configuration
   planner (self-motion ascent of the clearance, then paper-preset QPSO with the clearance
   penalty); if that fails too, its set holds the clearest configuration found and is marked not
   clear (the plan then names the target and the closest link and obstacle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.ik import IKProblem, QPSOSettings, solve_qpso
from swarmplan.ik.refine import project_batch
from swarmplan.planner.motions.line_tracking import improve_clearance
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.world import World
from swarmplan.scene.plan_section import PlanSettings
from swarmplan.scene.solver_sections import IKSettings

DISTINCT_RAD = 0.05
"""Two configurations of a set differ by at least this in some joint [rad] (≈ 2.9°)."""

PERTURBATION_RAD = 0.4
"""Standard deviation of the self-motion perturbations of a QPSO solution [rad]."""

PERTURBATIONS = 16
"""Perturbations projected per QPSO solution."""


@dataclass(frozen=True)
class ConfigurationSet:
    """The configurations of one target.

    Attributes:
        target: The target's index.
        configurations: Distinct configurations reaching the target, shape (K, nq) [rad or m];
            whole-arm clear when :attr:`clear`, else the single clearest one found.
        clearances: Their link–obstacle clearances, shape (K,) [m].
        clear: Whether the configurations keep ``link_margin`` (and the arm is free of itself).
        reached: Whether any configuration reaches the target within the IK tolerance.
        error: Position error of the best configuration [m] (the residual when unreachable).
        candidates: Configurations examined (that reached the target).
    """

    target: int
    configurations: np.ndarray
    clearances: np.ndarray
    clear: bool
    reached: bool
    error: float
    candidates: int

    def __len__(self) -> int:
        return len(self.configurations)


def spread(Q: np.ndarray, first: int, size: int, distinct: float = DISTINCT_RAD) -> np.ndarray:
    """Indices of up to ``size`` rows of ``Q`` spread by farthest-point sampling.

    Starts at row ``first`` and keeps adding the row farthest (largest joint difference) from
    those chosen, while it is at least ``distinct`` away.
    """
    chosen = [int(first)]
    gap = np.max(np.abs(Q - Q[first]), axis=1)
    while len(chosen) < size:
        k = int(np.argmax(gap))
        if gap[k] < distinct:
            break
        chosen.append(k)
        gap = np.minimum(gap, np.max(np.abs(Q - Q[k]), axis=1))
    return np.asarray(chosen, dtype=int)


def nearest_turns(
    Q: np.ndarray, reference: np.ndarray, lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray
) -> np.ndarray:
    """Each revolute joint of ``Q`` moved by whole turns to the value nearest ``reference``.

    Only turns that stay within ``[lower, upper]`` are taken; other joints are unchanged. The
    poses (and every link's placement) are the same.

    Args:
        Q: Configurations, shape (N, nq) [rad or m].
        reference: The configuration to be near, shape (nq,).
        lower: Lower joint limits, shape (nq,).
        upper: Upper joint limits, shape (nq,).
        revolute: Which joints are revolute, shape (nq,) bool.
    """
    turn = 2.0 * np.pi
    Q = np.array(Q, dtype=float, copy=True)
    shifted = Q - turn * np.round((Q - reference) / turn)
    inside = (shifted >= lower) & (shifted <= upper) & revolute
    Q[inside] = shifted[inside]
    return Q


def least_movement_solutions(
    world: World, ik: IKSettings, seeds: Seeds, index: int, anchors: np.ndarray, stream: str
) -> list[np.ndarray]:
    """Least-movement QPSO solutions of target ``index`` from each anchor (reached ones).

    QPSO with the paper's cost (the scene's ``[ik]`` cost, the ``fast`` swarm), one solve per
    anchor, each on its own stream ``(stream, index, k)`` of the plan's seed tree.
    """
    cost = ik.cost()
    weights = None if cost.joint_weights is None else np.asarray(cost.joint_weights)
    solver = QPSOSettings.fast()
    found = []
    for k, anchor in enumerate(anchors):
        problem = IKProblem.build(
            world.robot,
            world.targets[index],
            anchor,
            unit_scale=world.scale,
            movement_weight=cost.movement_weight,
            movement_norm=cost.movement_norm,
            joint_weights=weights,
            tolerance=cost.tolerance,
        )
        result = solve_qpso(problem, solver, seeds.seed(stream, index, k))
        if result.reached:
            found.append(result.q)
    return found


def configuration_set(
    world: World, settings: PlanSettings, ik: IKSettings, seeds: Seeds, index: int
) -> ConfigurationSet:
    """The configuration set of target ``index`` (see the module docstring).

    Args:
        world: The cell.
        settings: ``[plan]``: ``set_size``, ``set_anchors``, ``set_samples``, ``rescue_seeds``.
        ik: ``[ik]``: the cost and the position tolerance.
        seeds: The plan's seed tree (streams ``("set", index, ...)``).
        index: The target's index in the scene.
    """
    robot, checker = world.robot, world.checker
    target = world.targets[index]
    lower, upper = robot.lower, robot.upper
    tolerance = ik.tolerance
    rng = seeds.rng("set samples", index)
    anchors = np.vstack([world.start, rng.uniform(lower, upper, (settings.set_anchors, robot.nq))])
    solutions = least_movement_solutions(world, ik, seeds, index, anchors, "set")
    starts = [rng.uniform(lower, upper, (settings.set_samples, robot.nq))]
    for q in solutions:
        starts.append(q + rng.normal(0.0, PERTURBATION_RAD, (PERTURBATIONS, robot.nq)))
    projected, error = project_batch(robot, target, np.vstack(starts), lower, upper)
    candidates = (
        np.vstack([*solutions, projected[error <= tolerance]])
        if solutions
        else (projected[error <= tolerance])
    )
    revolute = np.array([kind == "revolute" for kind in robot.joint_kinds])
    candidates = nearest_turns(candidates, world.start, lower, upper, revolute)
    if not len(candidates):  # unreachable: keep the closest configuration found
        best = int(np.argmin(error))
        q = projected[best][None]
        d = checker.check_batch(q).min_distance
        return ConfigurationSet(index, q, d, False, False, float(error[best]), 0)
    check = checker.check_batch(candidates)
    clear = np.flatnonzero(check.clear)
    if not clear.size:
        rescued = _rescue(
            world, settings.rescue_seeds, seeds, index, candidates, check.min_distance
        )
        if rescued is not None:
            candidates, check = rescued, checker.check_batch(rescued)
            clear = np.flatnonzero(check.clear)
    if not clear.size:
        best = int(np.argmax(check.min_distance))
        return ConfigurationSet(
            index,
            candidates[best][None],
            check.min_distance[best][None],
            False,
            True,
            float(np.linalg.norm(robot.fk(candidates[best]) - target)),
            len(candidates),
        )
    Q = candidates[clear]
    first = int(np.argmin(np.abs(Q - world.start).sum(axis=1)))
    keep = spread(Q, first, settings.set_size)
    errors = np.linalg.norm(robot.fk_batch(Q[keep]) - target, axis=1)
    return ConfigurationSet(
        index,
        Q[keep],
        check.min_distance[clear][keep],
        True,
        True,
        float(errors.max()),
        len(candidates),
    )


def _rescue(
    world: World,
    rescue_seeds: int,
    seeds: Seeds,
    index: int,
    candidates: np.ndarray,
    clearances: np.ndarray,
) -> np.ndarray | None:
    """Clear configurations for a target whose candidates all collide, or ``None``.

    The self-motion ascent of the clearance from the five clearest candidates, then
    ``[plan] rescue_seeds`` paper-preset QPSO solves with the whole-arm clearance penalty.
    """
    robot, margin, clearance = world.robot, world.link_margin, world.clearance
    found = [
        improve_clearance(robot, candidates[k], clearance, margin)
        for k in np.argsort(-clearances)[:5]
    ]
    if world.checker.check_batch(np.array(found), False).clear.any():
        return np.array(found)
    problem = IKProblem.build(
        robot,
        world.targets[index],
        world.start,
        unit_scale=world.scale,
        clearance=clearance,
        link_margin=margin,
        keeps_margin=world.keeps_margin,
    )
    for s in range(rescue_seeds):
        result = solve_qpso(problem, QPSOSettings.paper(), seeds.seed("set rescue", index, s))
        if result.reached:
            found.append(improve_clearance(robot, result.q, clearance, margin))
    return np.array(found)
