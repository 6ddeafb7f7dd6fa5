"""`IKResult`: the frozen result every IK solver (QPSO, PSO, DLS) returns."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from swarmplan.ik.problem import IKProblem


@dataclass(frozen=True)
class IKResult:
    """One solved (or unreachable) position-IK problem.

    Attributes:
        solver: ``"qpso"``, ``"pso"`` or ``"dls"``.
        q: The configuration, inside the joint limits, shape (nq,) [rad or m].
        position: End-effector position at ``q``, shape (3,) [m].
        target: The target, shape (3,) [m].
        error: ``‖target − position‖`` [m].
        error_unit: The same error in the problem's length unit (mm for the paper).
        error_before_refinement: Error of the swarm's best configuration before the local
            refinement [m] (for DLS: the error of its first start).
        movement: Σ|Δθ| from the previous configuration [rad] (plain L1, unweighted).
        cost: Eq. 5 (with the problem's variant) at ``q``.
        reached: Whether ``error ≤ tolerance``; ``False`` means unreachable from every start
            tried, and ``error`` is then the residual distance.
        iterations: Swarm iterations run (DLS: total damped-least-squares steps).
        evaluations: Configurations evaluated by the swarm (FK calls, batched).
        history: Best cost after each swarm iteration, shape (iterations,).
        starts: Local-refinement starts used (1 = the swarm's best was enough).
        time: Wall time of the solve [s].
    """

    solver: str
    q: np.ndarray
    position: np.ndarray
    target: np.ndarray
    error: float
    error_unit: float
    error_before_refinement: float
    movement: float
    cost: float
    reached: bool
    iterations: int
    evaluations: int
    history: np.ndarray
    starts: int
    time: float

    @property
    def movement_deg(self) -> float:
        """Σ|Δθ| [deg] (revolute joints)."""
        return float(np.rad2deg(self.movement))

    @classmethod
    def from_configuration(
        cls,
        solver: str,
        problem: IKProblem,
        q: np.ndarray,
        error_before: float,
        iterations: int,
        evaluations: int,
        history: list[float],
        starts: int,
        started: float,
    ) -> IKResult:
        """Package a configuration as a result: error, movement and cost recomputed at ``q``.

        Args:
            solver: The solver's name.
            problem: The problem solved.
            q: The configuration (clipped to the problem's limits) [rad or m].
            error_before: Position error before the local refinement [m].
            iterations: Swarm iterations (DLS: steps).
            evaluations: Configurations evaluated by the swarm.
            history: Best cost after each iteration.
            starts: Local-refinement starts used.
            started: ``time.perf_counter()`` when the solve began [s].
        """
        q = np.clip(np.asarray(q, dtype=float), problem.lower, problem.upper)
        position = problem.robot.fk_batch(q[None])[0]
        error = float(np.linalg.norm(position - problem.target))
        return cls(
            solver=solver,
            q=q,
            position=position,
            target=problem.target.copy(),
            error=error,
            error_unit=error / problem.unit_scale,
            error_before_refinement=error_before,
            movement=float(np.abs(q - problem.previous).sum()),
            cost=float(problem.cost(q[None])[0]),
            reached=error <= problem.tolerance,
            iterations=iterations,
            evaluations=evaluations,
            history=np.asarray(history, dtype=float),
            starts=starts,
            time=time.perf_counter() - started,
        )
