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
  previous solution (:func:`swarmplan.ik.solve_sequence`), with the whole-arm clearance penalty
  (links kept ``link_margin`` from obstacles; self-collision penalised). A target whose solution is
  still not clear is solved again with the paper's larger swarm and new seeds; the clear solution
  with the least movement wins, otherwise the clearest one is kept and reported.
* **Motions.** start → first target → … → last (→ first when closed). Between two targets the end
  effector follows the straight segment that the ordering checked (:func:`track_line`, steps of at
  most ``[plan] spacing``); from the start configuration it follows the straight line from where
  the end effector starts. Every motion is checked as joint-space lines between its waypoints with
  :meth:`~swarmplan.collision.ArmChecker.motion_clear`; a motion that collides is reported, never
  written as clear.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from swarmplan.collision import ArmChecker, distance_matrix
from swarmplan.collision.motion import MotionCollision
from swarmplan.errors import InfeasibleError
from swarmplan.ik import IKSettings, SequenceResult, solve_sequence
from swarmplan.line_tracking import improve_clearance, track_line
from swarmplan.plan_settings import PlanSettings
from swarmplan.scene import Scene
from swarmplan.tour import MAX_EXACT_NODES, TourProblem, TourResult, solve_exact

Progress = Callable[[str, dict], None]
"""``progress(stage, info)``: called as stages start and finish (and per target in IK)."""


@dataclass(frozen=True)
class Motion:
    """One motion of the plan.

    Attributes:
        start: Target index the motion leaves, or ``None`` for the start configuration.
        end: Target index it reaches.
        waypoints: Joint configurations, shape (M, nq) [rad or m]; the robot moves in straight
            joint-space lines between consecutive waypoints.
        clear: Whether the whole arm stays ``link_margin`` clear of obstacles and itself.
        min_clearance: Smallest link–obstacle clearance along the motion [m].
        collision: The first sample that is not clear, or ``None``.
        line_error: Largest distance of the end effector from its straight line [m].
        joint_space_tail: Waypoints closed by a plain joint-space line (see :mod:`line_tracking`).
    """

    start: int | None
    end: int
    waypoints: np.ndarray
    clear: bool
    min_clearance: float
    collision: MotionCollision | None
    line_error: float
    joint_space_tail: int


@dataclass(frozen=True)
class Plan:
    """A complete plan and everything measured on the way.

    Attributes:
        scene: The scene planned.
        tour: The ordering solver's tour (order starts at the scene's first target).
        order: The visiting order actually used (the tour, possibly reversed).
        optimal_length: Proven optimum [m] of the final tour problem (with the arm-blocked
            edges) when the exact solver ran, else ``None``.
        segment_optimal_length: Proven optimum [m] under the paper's rule alone (segments
            only), when the exact solver ran.
        arm_blocked: Edges (i, j) blocked because the whole arm cannot follow their straight
            segment clear of the obstacles (found by planning, see ``[plan] repair_tour``).
        sequence: IK results in visiting order.
        target_clearance: Whole-arm clearance of each target configuration, in visiting order [m].
        target_clear: Whether each target configuration is clear, in visiting order.
        motions: The motions, in execution order.
        seed: Seed of the stochastic stages.
        timings: Wall time of each stage [s].
        problems: Why the plan is not complete and clear (empty when it is).
    """

    scene: Scene
    tour: TourResult
    order: tuple[int, ...]
    optimal_length: float | None
    segment_optimal_length: float | None
    arm_blocked: tuple[tuple[int, int], ...]
    sequence: SequenceResult
    target_clearance: np.ndarray
    target_clear: np.ndarray
    motions: tuple[Motion, ...]
    seed: int
    timings: dict[str, float] = field(default_factory=dict)
    problems: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """Whether every target is reached and every motion is clear."""
        return not self.problems

    @property
    def reversed(self) -> bool:
        """Whether the tour runs opposite to the solver's order."""
        return list(self.order) != [int(i) for i in self.tour.order]


def solve_order(
    problem: TourProblem, scene: Scene, seed: int, report: Progress | None = None
) -> TourResult:
    """Order the targets with the scene's ``[order]`` solver (tuned MACO by default)."""
    from swarmplan.tour.settings import run_order, scene_order_settings

    settings = scene_order_settings(scene)
    on_improve = None
    if report is not None:

        def on_improve(iteration: int, order: np.ndarray, length: float) -> None:
            report("order", {"iteration": iteration, "order": [int(i) for i in order]})

    return run_order(problem, replace(settings, seed=settings.seed + seed), on_improve)


def clearance_function(checker: ArmChecker) -> Callable[[np.ndarray], np.ndarray]:
    """Whole-arm clearance for the IK penalty: link–obstacle distance, −margin if self-colliding."""
    margin = checker.link_margin

    def clearance(Q: np.ndarray) -> np.ndarray:
        check = checker.configs_clear(Q)
        d = np.array(check.min_distance, dtype=float)
        self_hit = ~check.clear & (d >= margin)
        d[self_hit] = -max(margin, 1e-3)
        return d

    return clearance


def _ik(scene: Scene, order: list[int], seed: int, report: Progress) -> SequenceResult:
    """Least-movement IK in ``order`` (no clearance term: :func:`_rescue` handles that)."""
    settings = scene.settings.get("ik")
    settings = settings if isinstance(settings, IKSettings) else IKSettings()
    settings = replace(settings, seed=settings.seed + seed)
    return solve_sequence(
        scene.robot,
        scene.targets[order],
        scene.start,
        settings,
        indices=order,
        unit_scale=scene.scale,
        swarm_progress=lambda k, X: report("ik", {"target": order[k], "configurations": X}),
    )


def _rescue(
    scene: Scene,
    sequence: SequenceResult,
    checker: ArmChecker,
    clearance,
    seeds: int,
    seed: int,
    cache: dict[int, list[np.ndarray]],
) -> SequenceResult:
    """Re-solve targets whose configuration is not clear.

    First a local self-motion ascent of the clearance (:func:`improve_clearance`); if that is
    not enough, ``seeds`` QPSO solves (paper preset) with the clearance penalty, each polished
    by the same ascent. The clear solution with least movement wins; if none is clear, the
    clearest one. Global candidates are kept in ``cache`` (target index → configurations) so
    later re-orderings reuse them instead of searching again.
    """
    from swarmplan.ik import IKProblem, QPSOSettings, solve_qpso

    robot, margin = scene.robot, checker.link_margin
    steps = list(sequence.steps)
    changed = False
    already_clear = checker.configs_clear(np.array([s.result.q for s in steps]), False).clear
    for k, step in enumerate(steps):
        if step.unreachable or already_clear[k]:
            continue
        previous = steps[k - 1].result.q if k > 0 else scene.start
        candidates = [improve_clearance(robot, step.result.q, clearance, margin)]
        if not checker.config_clear(candidates[0]).clear and step.index not in cache:
            problem = IKProblem.build(
                robot,
                scene.targets[step.index],
                previous,
                unit_scale=scene.scale,
                clearance=clearance,
                clearance_margin=margin,
            )
            found = []
            for s in range(seeds):
                result = solve_qpso(
                    problem, QPSOSettings.paper(), 10_000 * (seed + 1) + 97 * step.index + s
                )
                if result.reached:
                    found.append(improve_clearance(robot, result.q, clearance, margin))
            cache[step.index] = found
        candidates += cache.get(step.index, [])

        def key(q: np.ndarray, previous: np.ndarray = previous) -> tuple:
            c = checker.config_clear(q)
            return (not c.clear, -c.min_distance if not c.clear else np.abs(q - previous).sum())

        best = min(candidates, key=key)
        if key(best) >= key(step.result.q):
            continue
        position = robot.fk(best)
        error = float(np.linalg.norm(position - scene.targets[step.index]))
        result = replace(
            step.result,
            q=best,
            position=position,
            error=error,
            error_unit=error / scene.scale,
            movement=float(np.abs(best - previous).sum()),
        )
        steps[k] = replace(
            step,
            start=previous,
            result=result,
            movement_deg=float(np.rad2deg(np.abs(best - previous).sum())),
        )
        if k + 1 < len(steps):  # the next step's movement is measured from this one
            after = steps[k + 1]
            steps[k + 1] = replace(
                after,
                start=best,
                movement_deg=float(np.rad2deg(np.abs(after.result.q - best).sum())),
            )
        changed = True
    if not changed:
        return sequence
    total = float(sum(s.movement_deg for s in steps if not s.unreachable))
    return replace(sequence, steps=tuple(steps), total_movement_deg=total)


def _track(scene, checker, clearance, spacing, start, end, q_a, q_b) -> Motion:
    """Track one leg; if it collides, again with the clearance push, then a wider buffer."""
    robot = scene.robot
    best = None
    for buffer in (None, 0.02, 0.06):
        tracked = track_line(
            robot,
            q_a,
            q_b,
            robot.fk(q_a),
            robot.fk(q_b),
            spacing,
            clearance=None if buffer is None else clearance,
            clearance_margin=checker.link_margin,
            clearance_buffer=buffer or 0.0,
        )
        check = checker.motion_clear(tracked.waypoints)
        motion = Motion(
            start,
            end,
            tracked.waypoints,
            bool(check.clear),
            float(check.min_clearance),
            check.first_collision,
            tracked.max_line_error,
            tracked.joint_space_tail,
        )
        if best is None or (motion.clear, motion.min_clearance) > (best.clear, best.min_clearance):
            best = motion
        if motion.clear:
            break
    return best


def _motions(
    scene: Scene, sequence: SequenceResult, checker: ArmChecker, clearance, spacing: float
) -> tuple[Motion, ...]:
    configs = [s.result.q for s in sequence.steps]
    ends = [s.index for s in sequence.steps]
    legs: list[tuple[int | None, int, np.ndarray, np.ndarray]] = [
        (None, ends[0], scene.start, configs[0])
    ]
    legs += [(ends[k], ends[k + 1], configs[k], configs[k + 1]) for k in range(len(ends) - 1)]
    if scene.closed and len(ends) > 1:
        legs.append((ends[-1], ends[0], configs[-1], configs[0]))
    return tuple(_track(scene, checker, clearance, spacing, *leg) for leg in legs)


def _screen_edges(
    scene,
    matrix_lengths,
    blocked,
    sequence,
    target_check,
    checker,
    clearance,
    spacing,
    verified,
    exact_ok,
):
    """Block, with one set of configurations, the edges that candidate tours would use.

    Lazily: order the targets (the exact solver when it can run, it is fastest), track every edge
    of that tour not yet judged between the configurations of ``sequence`` (coarser steps: the
    check itself samples densely), block the ones the arm cannot follow, and order again until a
    tour uses only edges judged clear. Only edges whose two end configurations are clear can be
    judged; the others are left to the final check. Returns the new blocked edges.
    """
    q_at = {s.index: s.result.q for s in sequence.steps}
    clear_at = {s.index: bool(c) for s, c in zip(sequence.steps, target_check.clear, strict=True)}
    new: set[tuple[int, int]] = set()
    for _ in range(10 * len(q_at)):
        problem = TourProblem(
            _blocked(matrix_lengths, blocked | new), closed=scene.closed, first=scene.first
        )
        try:
            tour = solve_exact(problem) if exact_ok else solve_order(problem, scene, 0)
        except InfeasibleError:
            break
        order = [int(i) for i in tour.order]
        legs = list(itertools.pairwise(order))
        if scene.closed:
            legs.append((order[-1], order[0]))
        todo = [
            (min(a, b), max(a, b))
            for a, b in legs
            if (min(a, b), max(a, b)) not in verified and clear_at[a] and clear_at[b]
        ]
        if not todo:
            break
        for i, j in todo:
            motion = _track(scene, checker, clearance, max(spacing, 5e-3), i, j, q_at[i], q_at[j])
            (verified.add if motion.clear else new.add)((i, j))
    return new


def _unit(scene: Scene, value_m: float) -> str:
    return f"{value_m / scene.scale:.4g} {scene.units}"


def _problems(scene: Scene, plan_parts: dict, checker: ArmChecker) -> tuple[str, ...]:
    sequence: SequenceResult = plan_parts["sequence"]
    out = []
    for step in sequence.steps:
        if step.unreachable:
            out.append(
                f"target {step.index} is unreachable (residual {_unit(scene, step.result.error)})"
            )
    for k, (clear, d) in enumerate(
        zip(plan_parts["target_clear"], plan_parts["target_clearance"], strict=True)
    ):
        if not clear and not sequence.steps[k].unreachable:
            margin = _unit(scene, checker.link_margin)
            check = checker.config_clear(sequence.steps[k].result.q)
            pair = f"{check.link} vs {check.obstacle}"
            if check.self_collision or check.min_distance >= checker.link_margin:
                what = f"the arm collides with itself ({pair})"
            else:
                what = f"the clearest configuration found keeps {_unit(scene, d)} ({pair})"
            out.append(
                f"target {sequence.steps[k].index}: {what}, less than link_margin {margin}; "
                "lower [collision] link_margin (or --link-margin) or move the target"
            )
    for m in plan_parts["motions"]:
        if not m.clear:
            where = "start" if m.start is None else f"target {m.start}"
            c = m.collision
            what = f": {c.link} vs {c.obstacle}" if c is not None else ""
            out.append(f"motion {where} → target {m.end} collides{what}")
    return tuple(out)


def _blocked(lengths: np.ndarray, edges: set[tuple[int, int]]) -> np.ndarray:
    out = np.array(lengths, dtype=float)
    for i, j in edges:
        out[i, j] = out[j, i] = np.inf
    return out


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
    settings = scene.settings.get("plan")
    settings = settings if isinstance(settings, PlanSettings) else PlanSettings()
    timings: dict[str, float] = {}

    def timed(stage: str, fn, *args):
        report(stage, {"event": "start"})
        t0 = time.perf_counter()
        value = fn(*args)
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - t0
        report(stage, {"event": "done", "seconds": timings[stage]})
        return value

    matrix = timed("distance_matrix", distance_matrix, scene)
    checker = timed("collision_model", ArmChecker.from_scene, scene)
    clearance = clearance_function(checker)
    exact_ok = len(scene.targets) <= MAX_EXACT_NODES
    segment_optimum = None
    arm_blocked: set[tuple[int, int]] = set()
    rescue_cache: dict[int, list[np.ndarray]] = {}
    notes: list[str] = []
    previous_blocked: set[tuple[int, int]] = set()
    verified_edges: set[tuple[int, int]] = set()  # edges the arm followed clear in screening
    for repair in range(settings.max_repairs + 1):
        problem = TourProblem(
            _blocked(matrix.lengths, arm_blocked),
            closed=scene.closed,
            first=scene.first,
            points=scene.targets,
        )
        try:
            tour = timed("order", solve_order, problem, scene, seed, report)
        except InfeasibleError as exc:
            if repair == 0:
                raise
            # Blocking every edge the arm cannot follow leaves no tour: keep the last plan
            # (its colliding motions are reported) and say why it was not repaired.
            arm_blocked = previous_blocked
            notes.append(f"no tour avoids every edge the arm cannot follow ({exc})")
            break
        report("order", {"event": "tour", "order": [int(i) for i in tour.order]})
        optimal = timed("exact_order", solve_exact, problem).length if exact_ok else None
        if repair == 0:
            segment_optimum = optimal
        order, sequence = timed(
            "ik",
            _solve_targets,
            scene,
            tour,
            checker,
            clearance,
            settings,
            seed,
            rescue_cache,
            report,
        )
        Q = np.array([s.result.q for s in sequence.steps])
        target_check = checker.configs_clear(Q)
        motions = timed("motions", _motions, scene, sequence, checker, clearance, settings.spacing)
        # An edge is arm-blocked when its motion collides although both end configurations are
        # clear: the sweep between the targets is what collides, so another order may avoid it.
        # (Next to a target that is itself not clear the plan cannot succeed: no repair.)
        clear_at = dict(zip(order, target_check.clear, strict=True))
        bad = {
            (min(m.start, m.end), max(m.start, m.end))
            for m in motions
            if not m.clear and m.start is not None and clear_at[m.start] and clear_at[m.end]
        }
        if not bad or not settings.repair_tour:
            break
        bad |= timed(
            "screen_edges",
            _screen_edges,
            scene,
            matrix.lengths,
            arm_blocked | bad,
            sequence,
            target_check,
            checker,
            clearance,
            settings.spacing,
            verified_edges,
            exact_ok,
        )
        previous_blocked = set(arm_blocked)
        arm_blocked |= bad
        report("repair", {"event": "blocked", "edges": sorted(bad)})
    parts = {
        "sequence": sequence,
        "target_clear": target_check.clear,
        "target_clearance": target_check.min_distance,
        "motions": motions,
    }
    problems = _problems(scene, parts, checker)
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


def _solve_targets(
    scene, tour, checker, clearance, settings: PlanSettings, seed: int, cache, report: Progress
):
    """IK for every target in tour order, in the direction with less movement; then rescue."""
    forward = [int(i) for i in tour.order]
    candidates = {"forward": forward}
    if scene.closed and len(forward) > 2:
        candidates["reversed"] = [forward[0], *forward[:0:-1]]
    wanted = settings.direction if settings.direction in candidates else None
    results = {
        name: _ik(scene, order, seed, report)
        for name, order in candidates.items()
        if wanted in (None, name)
    }
    name = min(results, key=lambda k: (len(results[k].unreachable), results[k].total_movement_deg))
    sequence = _rescue(scene, results[name], checker, clearance, settings.rescue_seeds, seed, cache)
    return candidates[name], sequence
