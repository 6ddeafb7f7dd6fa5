"""The planner: configuration sets → arm-aware tour → one configuration each → checked motions.

``plan(scene, seed)`` runs every stage as a plain function call on typed values and returns a
frozen :class:`Plan`; it never prints or draws (``progress`` is the only way out while it runs).

Decisions the paper leaves open (each switchable in the scene's ``[plan]`` / ``[order]``):

* **Configurations.** Every target gets a set of distinct whole-arm-clear IK solutions covering
  the arm's branches (QPSO with the paper's cost from several anchors, plus self-motion
  sampling; :mod:`~swarmplan.planner.configurations.sets`).
* **Edges and order.** An edge is a *line* edge when some pair of the two sets is joined by a
  checked line motion (a ladder search along the segment, :mod:`~swarmplan.planner.motions.ladder`),
  else a *free* edge joined by an OMPL joint-space motion (or blocked, with
  ``[plan] motions = "line"``, the paper's strict rule). The tour is ordered on the end
  effector's path length — the segment's length for a line edge, the free motion's end-effector
  path for a free one — judging lazily only the edges candidate tours use
  (:func:`~swarmplan.planner.ordering.order_on_motions`): the scene's ``[order]`` solver (MACO)
  orders, and the exact optimum of the final problem is reported when it can be computed.
* **Where a closed tour starts and which way it runs.** It starts at ``tour.first``; both
  directions have the same length, and the one whose chosen configurations move the joints less
  is kept (``[plan] direction``).
* **One configuration per target**: the shortest path over the sets in tour order, least total
  joint movement over the feasible motions (:mod:`~swarmplan.planner.selection`), reported next
  to the greedy choice.
* **Motions.** A free motion from the start configuration to the first target (and back with
  ``[plan] return_to_start``); line, free and reconfigure motions between targets; every motion
  checked as executed by its kind (:func:`~swarmplan.planner.motions.assemble.checked_motion`).
* A target with no clear configuration (or none at all) makes a complete plan impossible; the
  plan is then made by the single-configuration method (:mod:`~swarmplan.planner.single`) in one
  pass, without repairing the tour (the job is impossible whatever the order), and its report
  names the target and how close it comes.

Stages::

    setup         scene → obstacles, arm checker, distance matrix   planner/world.py
    sets          each target → clear configurations                planner/configurations/sets.py
    ordering      edges judged lazily → tour                        planner/ordering.py, edges.py
    selection     tour → one configuration per target               planner/selection.py
    motions       selection → checked motions                       planner/motions/assemble.py
    trajectory    motions → TOPP-RA timing, re-checked; cycle time  planner/timing/trajectory.py
    report        problems, summary, plan.json, CSV, plots          planner/report/plan_json.py
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from swarmplan.collision import queries
from swarmplan.errors import InfeasibleError
from swarmplan.ik import IKProblem, IKResult, SequenceResult, SequenceStep
from swarmplan.planner.configurations.chain import rescue, solve_in_order
from swarmplan.planner.configurations.parallel import configuration_sets
from swarmplan.planner.configurations.sets import ConfigurationSet, least_movement_solutions
from swarmplan.planner.motions.assemble import assemble
from swarmplan.planner.motions.edges import EdgeBook
from swarmplan.planner.ordering import lower_bounds, order_on_motions
from swarmplan.planner.report.problems import find_problems
from swarmplan.planner.result import Plan
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.selection import Selection, greedy, select
from swarmplan.planner.single import plan_single
from swarmplan.planner.stages import Progress, Stages, silent
from swarmplan.planner.timing.timed_plan import time_plan
from swarmplan.planner.world import World
from swarmplan.scene import Scene
from swarmplan.tour import TourProblem, TourResult, reference_length, solve_exact

IMPROVE_ROUNDS = 1
"""Rounds of local improvement of the chosen configurations (see :func:`_improve`)."""

CHAIN_RESCUE_SEEDS = 0
"""Global (QPSO) rescue solves for a chain configuration that is not clear, in the sets method.

Decision: the least-movement chain only *adds* candidates to sets that already hold clear
configurations of every target, so a colliding chain configuration gets the local self-motion
ascent alone (:func:`~swarmplan.planner.configurations.chain.rescue`) and is dropped if that
does not clear it. The paper-preset QPSO rescue (``[plan] rescue_seeds``, 2 solves) cost 2.3 s
a target and was 40 % of a random scene's selection stage; on the 8 random scenes of
tests/integration and the paper (1 mm), ur5_cell and panda_shelf scenes, the chosen
configurations, movement and cycle time were identical with and without it (2026-12-21).
``[plan] rescue_seeds`` still governs the sets' own rescue and the single method's.
"""


def plan(scene: Scene, seed: int = 0, progress: Progress | None = None, workers: int = 1) -> Plan:
    """Plan the scene end to end.

    Args:
        scene: A loaded scene.
        seed: Seed of the stochastic stages (tour solver, IK, free motions); with the scene's
            ``[order]`` and ``[ik]`` seeds, the root of the plan's seed tree
            (:class:`~swarmplan.planner.seeds.Seeds`).
        progress: Optional callback ``progress(stage, info)``.
        workers: Processes for the per-target work (configuration sets,
            :mod:`~swarmplan.planner.configurations.parallel`); the plan is the same for any
            number.

    Returns:
        The plan; :attr:`Plan.problems` says why it is not complete and clear, if it is not.

    Raises:
        InputError: A target inside or too close to an obstacle (from the distance matrix).
        InfeasibleError: No feasible tour exists (no motion of the arm joins some target to
            enough others).
    """
    stages = Stages(progress or silent)
    before = queries.COUNT.copy()
    seeds = Seeds(order=scene.order.seed, ik=scene.ik.seed, run=seed)
    world = World.from_scene(scene, timed=stages.stage)
    if scene.plan.method == "single":
        result = plan_single(world, scene, seeds, stages)
    else:
        result = _plan_sets(world, scene, seeds, stages, workers)
    with stages.stage("trajectory"):
        trajectory = time_plan(world, scene.plan, result.motions, stages)
    made = queries.since(before)
    checks = {"configurations": made.configurations, "distance_queries": made.distances}
    return replace(result, trajectory=trajectory, timings=stages.timings, checks=checks)


def _plan_sets(world: World, scene: Scene, seeds: Seeds, stages: Stages, workers: int) -> Plan:
    n = len(world.targets)
    with stages.stage("configurations"):
        sets: dict[int, ConfigurationSet] = configuration_sets(
            world, scene, seeds, range(n), workers, lambda d, t: stages.step("configurations", d, t)
        )
    if any(not (sets[i].reached and sets[i].clear) for i in range(n)):
        # The single method's rescue starts from what the sets found (no second QPSO search);
        # the job is impossible, so the tour is not repaired (see plan_single's ``repair``).
        found = {i: s.configurations for i, s in sets.items() if s.reached}
        return plan_single(world, scene, seeds, stages, rescue_cache=found, repair=False)
    book = EdgeBook(world, scene.plan, seeds, sets)
    segment_optimum = None
    if world.exact_ok:
        with stages.stage("exact_order"):
            segment_optimum = _segment_optimum(world)
    with stages.stage("order"):
        tour = order_on_motions(
            world,
            scene.plan.motions,
            scene.order,
            seeds,
            lambda i, j: book.judge(i, j).cost,
            stages,
        )
    stages.report("order", {"event": "tour", "order": [int(i) for i in tour.order]})
    optimal = reference = None
    if world.exact_ok:
        with stages.stage("exact_order"):
            optimal = solve_exact(_judged_problem(world, scene, book)).length
    else:
        with stages.stage("lkh_reference"):
            problem = _judged_problem(world, scene, book)
            reference = reference_length(problem, seed=seeds.seed("lkh"))
    with stages.stage("selection"):
        chosen, baseline, histories = _select(world, scene, seeds, stages, book, tour)
    if chosen is None:
        order = [int(i) for i in tour.order]
        raise InfeasibleError(
            f"no choice of configurations joins the tour {order}: some edge's motions do not "
            "connect (raise [plan] set_size or free_iterations)"
        )
    with stages.stage("motions"):
        motions = assemble(world, scene.plan.line_tolerance, chosen, stages)
    plan = _sets_plan(world, scene, seeds, book, tour, chosen, baseline, histories, motions)
    return replace(
        plan,
        optimal_length=optimal,
        segment_optimal_length=segment_optimum,
        reference_length=reference,
    )


def _sets_plan(
    world: World,
    scene: Scene,
    seeds: Seeds,
    book: EdgeBook,
    tour: TourResult,
    chosen: Selection,
    baseline: Selection | None,
    histories: dict[int, np.ndarray],
    motions: tuple,
) -> Plan:
    """The plan of the chosen configurations and their checked motions (optima not set)."""
    sets = book.sets
    arrive = [sets[t].configurations[c] for t, c in zip(chosen.order, chosen.configs, strict=True)]
    depart = [
        sets[t].configurations[c] for t, c in zip(chosen.order, chosen.departures, strict=True)
    ]
    Q = np.array(depart)  # what each target is left in: the configuration written for it
    target_check = world.checker.check_batch(Q)
    sequence = _sequence(world, scene, list(chosen.order), np.array(arrive), Q, histories)
    edge_kinds = {key: edge.kind for key, edge in book.edges.items() if edge.kind is not None}
    arm_blocked = tuple(
        sorted(
            k
            for k, kind in edge_kinds.items()
            if kind != "line" and np.isfinite(world.matrix.lengths[k])
        )
    )
    return Plan(
        scene=scene,
        tour=tour,
        order=chosen.order,
        optimal_length=None,
        segment_optimal_length=None,
        arm_blocked=arm_blocked,
        sequence=sequence,
        target_clearance=np.asarray(target_check.min_distance),
        target_clear=np.asarray(target_check.clear),
        motions=motions,
        seed=seeds.run,
        problems=find_problems(scene, world, sequence, target_check, motions),
        method="sets",
        edge_kinds=edge_kinds,
        set_sizes={i: len(s) for i, s in sets.items()},
        movement=chosen.movement,
        greedy_movement=None if baseline is None else baseline.movement,
        free_on_line=chosen.free_on_line,
        greedy_free_on_line=None if baseline is None else baseline.free_on_line,
        ordering_length=tour.length,
    )


def _segment_optimum(world: World) -> float | None:
    """The exact optimum under the paper's rule alone (segments only) [m], or ``None``."""
    try:
        return solve_exact(world.tour_problem()).length
    except InfeasibleError:
        return None


def _judged_problem(world: World, scene: Scene, book: EdgeBook) -> TourProblem:
    """The tour problem on the edge costs as judged (unjudged edges at their lower bound)."""
    lengths = lower_bounds(world, scene.plan.motions)
    for (i, j), edge in book.edges.items():
        if edge.kind is not None:
            lengths[i, j] = lengths[j, i] = edge.cost
    return world.tour_problem(lengths)


def _select(
    world: World, scene: Scene, seeds: Seeds, stages: Stages, book: EdgeBook, tour: TourResult
) -> tuple[Selection | None, Selection | None, dict[int, np.ndarray]]:
    """The chosen configurations, the greedy ones, and each target's QPSO history.

    Both directions of a closed tour are tried; the histories are those of the least-movement
    chain's QPSO solves in the chosen direction.
    """
    settings = scene.plan
    forward = [int(i) for i in tour.order]
    orders = {"forward": forward}
    if world.closed and len(forward) > 2:
        orders["reversed"] = [forward[0], *forward[:0:-1]]
    if settings.direction in orders:
        orders = {settings.direction: orders[settings.direction]}
    closed, back = world.closed, settings.return_to_start
    chains: dict[int, list[np.ndarray]] = {}
    history: dict[tuple[int, ...], dict[int, np.ndarray]] = {}
    rescued: dict[int, list[np.ndarray]] = {}  # both directions share the clearance searches
    for order in orders.values():  # the paper's least-movement chain joins the sets
        chain = solve_in_order(world, scene.ik, seeds, order, stages)
        history[tuple(order)] = {step.index: step.result.history for step in chain.steps}
        for step in rescue(world, CHAIN_RESCUE_SEEDS, seeds, chain, rescued).steps:
            if step.result.reached:
                chains.setdefault(step.index, []).append(step.result.q)
    book.add_configurations({t: np.array(Q) for t, Q in chains.items()})
    count = settings.selection

    def on_round(rounds: int) -> None:
        stages.step("selection", rounds, None)

    found = [
        s for s in (select(book, o, closed, back, count, on_round) for o in orders.values()) if s
    ]
    if not found:
        return None, None, {}
    chosen = min(found, key=lambda s: s.objective)
    for _ in range(IMPROVE_ROUNDS):
        better = _improve(world, scene, seeds, book, chosen)
        if better is None or better.objective >= chosen.objective - 1e-9:
            break
        chosen = better
    baseline = greedy(book, list(chosen.order), closed, back, count)
    return chosen, baseline, history[chosen.order]


def _improve(
    world: World, scene: Scene, seeds: Seeds, book: EdgeBook, chosen: Selection
) -> Selection | None:
    """Select again with every target's least-movement solutions from its neighbours added.

    The neighbours are the targets (or the start) before and after it in the chosen plan, at
    their chosen configurations: a local move the first search could not see.
    """
    order = list(chosen.order)
    Q = [book.sets[t].configurations[c] for t, c in zip(order, chosen.configs, strict=True)]
    before = [world.start, *Q[:-1]]
    after = [*Q[1:], Q[0] if world.closed else Q[-1]]
    new = {
        t: least_movement_solutions(world, scene.ik, seeds, t, np.array([a, b]), "improve")
        for t, a, b in zip(order, before, after, strict=True)
    }
    book.add_configurations({t: np.array(v) for t, v in new.items() if v})
    settings = scene.plan
    return select(book, order, world.closed, settings.return_to_start, settings.selection)


def _sequence(
    world: World,
    scene: Scene,
    order: list[int],
    arrive: np.ndarray,
    depart: np.ndarray,
    histories: dict[int, np.ndarray],
) -> SequenceResult:
    """The chosen configurations as an IK sequence, one step per target.

    A step's configuration is the one the arm leaves the target in; its movement is the joint
    movement from the previous target's to the arrival here, plus a reconfiguration's here
    (revolute joints, the paper's Σ|Δθ|) [deg]. Its history is the target's QPSO solve in the
    least-movement chain (Figure 7's convergence), which the chosen configuration may differ
    from.
    """
    robot = world.robot
    revolute = np.array([k == "revolute" for k in robot.joint_kinds])
    steps, previous, total = [], world.start, 0.0
    for index, a, q in zip(order, arrive, depart, strict=True):
        problem = IKProblem.build(
            robot,
            world.targets[index],
            previous,
            unit_scale=world.scale,
            tolerance=scene.ik.tolerance,
        )
        error = float(np.linalg.norm(robot.fk(q) - world.targets[index]))
        started = time.perf_counter()
        history = list(histories.get(index, []))
        result = IKResult.from_configuration(
            "qpso", problem, q, error, len(history), 0, history, 0, started
        )
        movement = float(np.rad2deg((np.abs(a - previous) + np.abs(q - a))[revolute].sum()))
        steps.append(SequenceStep(index, previous.copy(), result, movement, not result.reached))
        total += movement
        previous = q
    return SequenceResult("qpso", world.start, tuple(steps), total, (), 0.0)
