"""`solve_sequence`: chain IK solves through targets in order, each from the previous solution.

Decisions: target ``k`` of the sequence is solved from the configuration reached at target
``k − 1`` (the start for the first) with seed ``seed + k``. A target that no start
reaches to the tolerance (outside the workspace, or reachable only outside the joint limits) is
reported *unreachable* with its residual distance; the arm is taken not to move for it, so the
next target is solved from the last reached configuration and the unreachable step's movement is
left out of :attr:`SequenceResult.total_movement_deg`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np

from swarmplan.errors import InputError
from swarmplan.ik.dls import DLSSettings, solve_dls
from swarmplan.ik.problem import ClearanceFn, IKCost, IKProblem
from swarmplan.ik.pso import PSOSettings, solve_pso
from swarmplan.ik.qpso import QPSOSettings, solve_qpso
from swarmplan.ik.result import IKResult
from swarmplan.robot import Robot

SolverSettings = QPSOSettings | PSOSettings | DLSSettings
"""Any IK solver's settings; the type selects the solver."""


_SOLVER_NAMES = {QPSOSettings: "qpso", PSOSettings: "pso", DLSSettings: "dls"}


@dataclass(frozen=True)
class SequenceStep:
    """One target of a sequence.

    Attributes:
        index: The target's index in the caller's target list (e.g. the scene listing).
        start: Configuration the solve started from, shape (nq,) [rad or m].
        result: The solver's result.
        movement_deg: Σ|Δθ| over revolute joints from ``start`` [deg].
        unreachable: No start reached the target; ``result.error`` is the residual distance.
    """

    index: int
    start: np.ndarray
    result: IKResult
    movement_deg: float
    unreachable: bool


@dataclass(frozen=True)
class SequenceResult:
    """A chain of IK solves.

    Attributes:
        solver: Solver name.
        start: Start configuration, shape (nq,).
        steps: One step per target, in the solved order.
        total_movement_deg: Σ|Δθ| over the reached steps [deg] (revolute joints).
        unreachable: Indices of the unreachable targets.
        time: Wall time [s].
    """

    solver: str
    start: np.ndarray
    steps: tuple[SequenceStep, ...]
    total_movement_deg: float
    unreachable: tuple[int, ...]
    time: float

    @property
    def all_reached(self) -> bool:
        """Whether every target was reached."""
        return not self.unreachable

    @property
    def order(self) -> tuple[int, ...]:
        """Target indices in the solved order."""
        return tuple(s.index for s in self.steps)

    @property
    def max_error(self) -> float:
        """Largest position error over the steps [m]."""
        return max((s.result.error for s in self.steps), default=0.0)


def solve(
    problem: IKProblem,
    settings: SolverSettings,
    rng: np.random.Generator | int = 0,
    swarm_progress: Callable[[int, np.ndarray], None] | None = None,
) -> IKResult:
    """Solve one problem with the solver that ``settings`` selects.

    ``swarm_progress(iteration, X)`` receives QPSO's swarm after each iteration (viewers only).
    """
    if isinstance(settings, QPSOSettings):
        return solve_qpso(problem, settings, rng, swarm_progress)
    if isinstance(settings, PSOSettings):
        return solve_pso(problem, settings, rng)
    return solve_dls(problem, settings, rng)


def solve_sequence(
    robot: Robot,
    targets_in_order: np.ndarray,
    start: np.ndarray,
    solver: SolverSettings | None = None,
    cost: IKCost | None = None,
    seed: int = 0,
    *,
    indices: list[int] | None = None,
    unit_scale: float = 1e-3,
    clearance: ClearanceFn | None = None,
    link_margin: float = 0.0,
    progress: Callable[[int, IKResult], None] | None = None,
    swarm_progress: Callable[[int, np.ndarray], None] | None = None,
) -> SequenceResult:
    """Solve every target in order, each from the previous solution.

    Args:
        robot: The arm.
        targets_in_order: Targets in visiting order, shape (n, 3) [m].
        start: Start configuration, shape (nq,) [rad or m]; must lie inside the limits.
        solver: The solver's settings (default: QPSO, :meth:`QPSOSettings.paper`).
        cost: The cost of Eq. 5 and the tolerance (default: the paper's).
        seed: Base seed; target ``k`` uses ``seed + k``.
        indices: Each target's index for reporting (default ``0 … n−1``).
        unit_scale: Metres per length unit of the error term (1e-3: mm).
        clearance: Optional whole-arm clearance callable ``Q (N, nq) -> (N,)`` [m].
        link_margin: Clearance the arm should keep [m].
        progress: Called after each target with its position in the sequence and result.
        swarm_progress: Called with ``(k, X)``: target ``k``'s QPSO swarm (N, nq) after each
            iteration, for live viewers.

    Returns:
        The sequence result; unreachable targets are listed, never counted as reached.

    Raises:
        InputError: If the start is outside the joint limits or the targets are malformed.
    """
    started = time.perf_counter()
    solver = solver or QPSOSettings.paper()
    cost = cost or IKCost()
    targets, idx = _checked_targets(targets_in_order, indices)
    q0 = _checked_start(robot, start)
    problem_at = partial(  # problem_at(target, previous) -> IKProblem
        IKProblem.build,
        robot,
        unit_scale=unit_scale,
        movement_weight=cost.movement_weight,
        movement_norm=cost.movement_norm,
        joint_weights=_checked_weights(robot, cost),
        tolerance=cost.tolerance,
        clearance=clearance,
        link_margin=link_margin,
    )
    revolute = np.array([k == "revolute" for k in robot.joint_kinds])
    steps = _solve_in_turn(
        problem_at, idx, targets, q0, revolute, solver, seed, progress, swarm_progress
    )
    return SequenceResult(
        solver=_SOLVER_NAMES[type(solver)],
        start=q0,
        steps=tuple(steps),
        total_movement_deg=sum((s.movement_deg for s in steps if not s.unreachable), 0.0),
        unreachable=tuple(s.index for s in steps if s.unreachable),
        time=time.perf_counter() - started,
    )


def _checked_targets(
    targets_in_order: np.ndarray, indices: list[int] | None
) -> tuple[np.ndarray, list[int]]:
    """The targets as an (n, 3) float array [m] and each one's index for reporting.

    Raises:
        InputError: Targets that are not finite (n, 3) points, or not one index per target.
    """
    targets = np.asarray(targets_in_order, dtype=float)
    if targets.ndim != 2 or targets.shape[1] != 3 or not np.all(np.isfinite(targets)):
        raise InputError(f"targets must be finite (n, 3) points, got shape {targets.shape}")
    idx = list(range(len(targets))) if indices is None else [int(i) for i in indices]
    if len(idx) != len(targets):
        raise InputError(f"{len(idx)} indices given for {len(targets)} targets")
    return targets, idx


def _checked_start(robot: Robot, start: np.ndarray) -> np.ndarray:
    """The start configuration, shape (nq,) [rad or m].

    Raises:
        InputError: A wrong shape or a start outside the joint limits (naming the joint).
    """
    q0 = np.asarray(start, dtype=float).reshape(-1)
    if q0.shape != (robot.nq,) or not robot.within_limits(q0):
        # IKProblem.build names the joint and its limits.
        IKProblem.build(robot, np.zeros(3), q0)
        raise InputError("start configuration is outside the joint limits", field="start")
    return q0


def _checked_weights(robot: Robot, cost: IKCost) -> np.ndarray | None:
    """The cost's per-joint weights as an array (``None``: all 1).

    Raises:
        InputError: Not one weight per moving joint (named as ``ik.joint_weights``).
    """
    weights = None if cost.joint_weights is None else np.asarray(cost.joint_weights)
    if weights is not None and weights.shape != (robot.nq,):
        raise InputError(
            f"joint_weights has {weights.size} values, the robot has {robot.nq} joints",
            field="ik.joint_weights",
        )
    return weights


def _solve_in_turn(
    problem_at: Callable[[np.ndarray, np.ndarray], IKProblem],
    indices: list[int],
    targets: np.ndarray,
    start: np.ndarray,
    revolute: np.ndarray,
    solver: SolverSettings,
    seed: int,
    progress: Callable[[int, IKResult], None] | None,
    swarm_progress: Callable[[int, np.ndarray], None] | None,
) -> list[SequenceStep]:
    """Solve the targets in turn, each from the last configuration reached.

    Args:
        problem_at: ``problem_at(target, previous)``: the problem of one target [m] from a
            configuration [rad or m].
        indices: Each target's index for reporting.
        targets: Targets in visiting order, shape (n, 3) [m].
        start: Start configuration, shape (nq,) [rad or m].
        revolute: Which joints are revolute, shape (nq,) bool (their movement is counted).
        solver: The solver's settings.
        seed: Base seed; target ``k`` uses ``seed + k``.
        progress: See :func:`solve_sequence`.
        swarm_progress: See :func:`solve_sequence`.

    Returns:
        One step per target; an unreachable one leaves the arm where it was.
    """
    steps: list[SequenceStep] = []
    current = start.copy()
    for k, (i, target) in enumerate(zip(indices, targets, strict=True)):
        on_swarm = None if swarm_progress is None else (lambda _, X, k=k: swarm_progress(k, X))
        result = solve(problem_at(target, current), solver, seed + k, on_swarm)
        movement = float(np.rad2deg(np.abs(result.q - current)[revolute].sum()))
        steps.append(SequenceStep(i, current.copy(), result, movement, not result.reached))
        if result.reached:
            current = result.q.copy()
        if progress is not None:
            progress(k, result)
    return steps
