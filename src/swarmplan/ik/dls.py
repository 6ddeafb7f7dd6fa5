"""Baseline: Pinocchio damped least squares on the position, with random restarts.

The classic Pinocchio IK loop restricted to the position: ``e = target − p(q)``,
``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with the world-aligned frame Jacobian from
``pin.computeFrameJacobian``, ``q ← clip(q + Δq)`` to respect the joint limits. The first start
is the previous configuration (so DLS is naturally a small-movement method); if it does not
converge, up to ``restarts`` uniformly random starts follow (a fair baseline: the swarm methods
also restart). No movement minimisation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from swarmplan.ik.problem import IKProblem
from swarmplan.ik.result import IKResult


@dataclass(frozen=True)
class DLSSettings:
    """Damped-least-squares parameters.

    Attributes:
        damping: λ [m] (the damping term is λ² I).
        max_steps: Steps per start.
        restarts: Random restarts after the start from the previous configuration.
        max_step: Largest step norm [rad].
    """

    damping: float = 1e-3
    max_steps: int = 100
    restarts: int = 40
    max_step: float = 0.5

    @classmethod
    def paper(cls) -> DLSSettings:
        """Default DLS (the paper has no DLS; the same settings for both presets)."""
        return cls()

    fast = paper


def _dls(problem: IKProblem, q0: np.ndarray, s: DLSSettings):
    lo, hi, t = problem.lower, problem.upper, problem.target
    goal = 1e-2 * problem.tolerance
    q = np.clip(q0, lo, hi)
    lam2 = s.damping**2 * np.eye(3)
    err = np.inf
    steps = 0
    for steps in range(1, s.max_steps + 1):  # noqa: B007 (steps is reported)
        p, J = problem.robot.fk_jacobian(q)
        e = t - p
        err = float(np.linalg.norm(e))
        if err <= goal:
            break
        dq = J.T @ np.linalg.solve(J @ J.T + lam2, e)
        norm = float(np.linalg.norm(dq))
        if norm > s.max_step:
            dq *= s.max_step / norm
        q = np.clip(q + dq, lo, hi)
    else:
        err = float(np.linalg.norm(t - problem.robot.fk_jacobian(q)[0]))
    return q, err, steps


def solve_dls(
    problem: IKProblem, settings: DLSSettings | None = None, rng: np.random.Generator | int = 0
) -> IKResult:
    """Solve one IK problem with damped least squares (and random restarts).

    Args:
        problem: The problem.
        settings: DLS settings.
        rng: A generator or a seed (random restarts).

    Returns:
        The frozen result (``history`` is empty; ``iterations`` counts DLS steps).
    """
    started = time.perf_counter()
    settings = settings or DLSSettings()
    rng = np.random.default_rng(rng)
    best_q, best_err, total, starts, first_err = None, np.inf, 0, 0, None
    q0 = problem.previous
    for k in range(settings.restarts + 1):
        if k > 0:
            q0 = problem.sample(rng, 1)[0]
        q, err, steps = _dls(problem, q0, settings)
        starts += 1
        total += steps
        if first_err is None:
            first_err = err
        if err < best_err:
            best_q, best_err = q, err
        if err <= problem.tolerance:
            break
    return IKResult.from_configuration(
        "dls", problem, best_q, float(first_err), total, 0, [], starts, started
    )
