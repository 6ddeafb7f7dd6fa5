"""`IKResult`: the frozen result every IK solver (QPSO, PSO, DLS) returns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
