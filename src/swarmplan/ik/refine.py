"""Local refinement: reach the target to ≤ 1e-6 mm, then move as little as possible.

Decision (see :mod:`swarmplan.ik.problem`): the swarm minimises Eq. 5 and so picks the basin of
least movement; the refinement then solves the *constrained* problem

    minimise  Σ w_i |q_i − q_prev,i|   (or ‖W Δq‖₂)   subject to  p(q) = target,  lower ≤ q ≤ upper

in two stages:

1. :func:`project` — Levenberg–Marquardt on the position only (minimum-norm damped steps
   ``Δq = Jᵀ (J Jᵀ + μ I)⁻¹ e``, adaptive ``μ``, a step is kept only if the error falls).
   Joints at a limit whose step points outward are frozen for that step and every iterate is
   clipped to the limits, so the result never leaves them. Quadratic convergence takes the error
   to ~1e-12 m in a few steps.
2. :func:`polish` — SLSQP (scipy) on the constrained problem above, started from the projected
   configuration; L1 movement is made smooth with slack variables ``s ≥ ±Δq``. Its answer is
   projected once more and kept only if it still reaches the target and moves less.

If the swarm's best does not converge, the next personal bests (in cost order) are tried, then
uniformly random restarts. When nothing reaches the tolerance the target is unreachable and the
smallest error seen is the residual distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.ik.problem import IKProblem

CLEARANCE_SLACK = 1e-8
"""Clearance shortfall [m] still counted as clear (SLSQP meets inequalities to ~1e-10)."""


@dataclass(frozen=True)
class RefineSettings:
    """Settings of the local refinement.

    Attributes:
        enabled: Run the refinement at all (off: the swarm's answer is returned as is).
        max_steps: Levenberg–Marquardt steps per start.
        max_starts: Swarm candidates (personal bests in cost order) tried before random restarts.
        restarts: Uniformly random restarts after the swarm candidates.
        minimize_movement: Run the SLSQP minimum-movement stage.
        polish_iterations: SLSQP iteration cap.
        goal_factor: Projection stops once ``error ≤ goal_factor · tolerance``.
        from_previous: Also project from the previous configuration and keep whichever of
            the two polished solutions moves less (a cheap guard for small swarms whose best
            has not yet settled in the least-movement basin).
        polish_starts: Distinct converged swarm candidates polished (the least-moving one wins).
    """

    enabled: bool = True
    max_steps: int = 60
    max_starts: int = 6
    restarts: int = 40
    minimize_movement: bool = True
    polish_iterations: int = 100
    goal_factor: float = 1e-2
    from_previous: bool = True
    polish_starts: int = 1


@dataclass(frozen=True)
class Refined:
    """Outcome of :func:`refine`.

    Attributes:
        q: Configuration inside the limits, shape (nq,).
        error: Position error at ``q`` [m].
        reached: ``error ≤ tolerance``.
        starts: Starts used (swarm candidates and random restarts).
        steps: Levenberg–Marquardt steps taken in total.
    """

    q: np.ndarray
    error: float
    reached: bool
    starts: int
    steps: int


def _damped_step(J: np.ndarray, e: np.ndarray, mu: float) -> np.ndarray:
    return J.T @ np.linalg.solve(J @ J.T + mu * np.eye(3), e)


def project(
    problem: IKProblem, q0: np.ndarray, max_steps: int = 60, goal: float = 0.0
) -> tuple[np.ndarray, float, int]:
    """Levenberg–Marquardt on the position error, inside the joint limits.

    Args:
        problem: The problem (robot, target, limits).
        q0: Start configuration (clipped to the limits).
        max_steps: Step cap.
        goal: Stop once the error is at most this [m].

    Returns:
        ``(q, error [m], steps)``.
    """
    lo, hi, t = problem.lower, problem.upper, problem.target
    q = np.clip(np.asarray(q0, dtype=float), lo, hi)
    p, J = problem.robot.fk_jacobian(q)
    e = t - p
    err = float(np.linalg.norm(e))
    mu = 1e-6
    steps = 0
    while steps < max_steps and err > goal:
        steps += 1
        dq = _damped_step(J, e, mu)
        blocked = ((q <= lo) & (dq < 0)) | ((q >= hi) & (dq > 0))
        if blocked.any():
            Jf = J.copy()
            Jf[:, blocked] = 0.0
            dq = _damped_step(Jf, e, mu)
            dq[blocked] = 0.0
        norm = float(np.linalg.norm(dq))
        if norm > 1.0:
            dq *= 1.0 / norm
        qn = np.clip(q + dq, lo, hi)
        pn, Jn = problem.robot.fk_jacobian(qn)
        en = t - pn
        errn = float(np.linalg.norm(en))
        if errn < err:
            q, J, e, err = qn, Jn, en, errn
            mu = max(mu * 0.1, 1e-12)
        else:
            mu *= 10.0
            if mu > 1e2:
                break
    return q, err, steps


def project_batch(
    robot,
    targets: np.ndarray,
    Q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    goal: float = 1e-11,
    max_steps: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg–Marquardt on the position error of many configurations at once.

    The batched counterpart of :func:`project` (:meth:`~swarmplan.robot.Robot.jacobian_batch`
    gives every Jacobian in one call): minimum-norm damped steps, a step kept per row only
    when its error falls, the damping adapted per row, every iterate clipped to the limits.

    Args:
        robot: The arm.
        targets: Target position(s), shape (3,) or (N, 3) [m].
        Q0: Start configurations, shape (N, nq) [rad or m].
        lower: Lower joint limits, shape (nq,).
        upper: Upper joint limits, shape (nq,).
        goal: Rows stop once their error is at most this [m].
        max_steps: Step cap.

    Returns:
        ``(Q, error)``: the configurations (N, nq) and their position errors (N,) [m].
    """
    Q = np.clip(np.array(Q0, dtype=float), lower, upper)
    T = np.broadcast_to(np.asarray(targets, dtype=float), (len(Q), 3))
    P, J = robot.jacobian_batch(Q)
    E = T - P
    err = np.linalg.norm(E, axis=1)
    mu = np.full(len(Q), 1e-6)
    eye = np.eye(3)
    for _ in range(max_steps):
        active = np.flatnonzero((err > goal) & (mu <= 1e2))
        if not active.size:
            break
        Ja, Ea = J[active], E[active]
        A = Ja @ Ja.transpose(0, 2, 1) + mu[active, None, None] * eye
        dq = (Ja.transpose(0, 2, 1) @ np.linalg.solve(A, Ea[:, :, None]))[:, :, 0]
        norm = np.linalg.norm(dq, axis=1, keepdims=True)
        dq *= np.minimum(1.0, 1.0 / np.maximum(norm, 1e-300))
        Qn = np.clip(Q[active] + dq, lower, upper)
        Pn, Jn = robot.jacobian_batch(Qn)
        En = T[active] - Pn
        errn = np.linalg.norm(En, axis=1)
        better = errn < err[active]
        keep = active[better]
        Q[keep], J[keep], E[keep], err[keep] = Qn[better], Jn[better], En[better], errn[better]
        mu[keep] = np.maximum(mu[keep] * 0.1, 1e-12)
        mu[active[~better]] *= 10.0
    return Q, err


def polish(problem: IKProblem, q0: np.ndarray, max_iterations: int) -> np.ndarray:
    """Minimum movement on the target's solution manifold near ``q0`` (SLSQP).

    Args:
        problem: The problem (target, previous configuration, weights, norm, limits).
        q0: A configuration that already reaches the target.
        max_iterations: SLSQP iteration cap.

    Returns:
        The SLSQP answer (inside the limits; the caller re-projects and checks it).
    """
    from scipy.optimize import minimize

    n = problem.nq
    prev, w, s = problem.previous, problem.joint_weights, problem.unit_scale
    t = problem.target
    eye = np.eye(n)

    def position(x: np.ndarray) -> np.ndarray:
        return (problem.robot.fk_jacobian(x[:n])[0] - t) / s

    def position_jac(x: np.ndarray) -> np.ndarray:
        J = problem.robot.fk_jacobian(x[:n])[1] / s
        return np.hstack([J, np.zeros((3, x.size - n))])

    constraints: list[dict] = [{"type": "eq", "fun": position, "jac": position_jac}]
    if problem.clearance is not None:
        clear = problem.clearance
        margin = problem.link_margin
        if float(np.asarray(clear(q0[None]))[0]) >= margin:
            constraints.append(
                {"type": "ineq", "fun": lambda x: float(np.asarray(clear(x[None, :n]))[0]) - margin}
            )
    if problem.movement_norm == "l1":
        x0 = np.concatenate([q0, np.abs(q0 - prev)])
        bounds = list(zip(problem.lower, problem.upper, strict=True)) + [(0.0, None)] * n
        grad = np.concatenate([np.zeros(n), w])
        slack_jac_plus = np.hstack([-eye, eye])
        slack_jac_minus = np.hstack([eye, eye])
        constraints.append(
            {
                "type": "ineq",
                "fun": lambda x: x[n:] - (x[:n] - prev),
                "jac": lambda x: slack_jac_plus,
            }
        )
        constraints.append(
            {
                "type": "ineq",
                "fun": lambda x: x[n:] + (x[:n] - prev),
                "jac": lambda x: slack_jac_minus,
            }
        )

        def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
            return float(w @ x[n:]), grad
    else:
        x0 = q0.copy()
        bounds = list(zip(problem.lower, problem.upper, strict=True))
        w2 = w * w

        def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
            d = x - prev
            return float(w2 @ (d * d)), 2.0 * w2 * d

    res = minimize(
        objective,
        x0,
        jac=True,
        method="SLSQP",
        bounds=bounds,
        constraints=constraints,
        options={"maxiter": max_iterations, "ftol": 1e-12},
    )
    return np.clip(res.x[:n], problem.lower, problem.upper)


def _movement_cost(problem: IKProblem, q: np.ndarray) -> float:
    return float(problem.movement(q[None])[0])


def _clear_enough(problem: IKProblem, q: np.ndarray) -> bool:
    if problem.clearance is None:
        return True
    clearance = float(np.asarray(problem.clearance(q[None]))[0])
    return clearance >= problem.link_margin - CLEARANCE_SLACK


def refine(
    problem: IKProblem,
    candidates: np.ndarray,
    rng: np.random.Generator,
    settings: RefineSettings = RefineSettings(),
) -> Refined:
    """Reach the target from the best candidate that converges, then minimise movement.

    Args:
        problem: The problem.
        candidates: Start configurations in preference order, shape (K, nq) (e.g. the swarm's
            personal bests sorted by cost); at most ``settings.max_starts`` are used.
        rng: Generator for the random restarts.
        settings: Refinement settings.

    Returns:
        The refined configuration; ``reached`` is ``False`` when no start converged.
    """
    goal = settings.goal_factor * problem.tolerance
    starts = list(np.atleast_2d(candidates)[: settings.max_starts])
    if not starts and settings.restarts <= 0:
        starts = [problem.previous]
    from_swarm = len(starts)
    wanted = max(int(settings.polish_starts), 1)
    solutions: list[np.ndarray] = []
    best_q, best_err, total_steps, used = None, np.inf, 0, 0
    n_random = settings.restarts
    tried_previous = False
    while len(solutions) < wanted:
        if starts:
            q0 = starts.pop(0)
        elif n_random > 0 and not solutions:
            n_random -= 1
            q0 = problem.sample(rng, 1)[0]
        else:
            break
        used += 1
        tried_previous |= bool(np.array_equal(q0, problem.previous))
        q, err, steps = project(problem, q0, settings.max_steps, goal)
        total_steps += steps
        if err < best_err:
            best_q, best_err = q, err
        if err <= problem.tolerance and not any(
            np.max(np.abs(q - other)) < 1e-3 for other in solutions
        ):
            solutions.append(q)
        if used >= from_swarm and solutions:
            break  # random restarts only until the first success
    if not solutions:
        return Refined(best_q, float(best_err), False, used, total_steps)
    if settings.from_previous and not tried_previous:
        q, err, steps = project(problem, problem.previous, settings.max_steps, goal)
        total_steps += steps
        used += 1
        if err <= problem.tolerance and _clear_enough(problem, q):
            solutions.append(q)
    best_q, best_err, best_move = None, np.inf, np.inf
    for q in solutions:
        err = float(np.linalg.norm(problem.target - problem.robot.fk_jacobian(q)[0]))
        if settings.minimize_movement:
            q_pol = polish(problem, q, settings.polish_iterations)
            q_pol, err_pol, steps = project(problem, q_pol, settings.max_steps, goal)
            total_steps += steps
            if (
                err_pol <= problem.tolerance
                and _movement_cost(problem, q_pol) < _movement_cost(problem, q)
                and _clear_enough(problem, q_pol)
            ):
                q, err = q_pol, err_pol
        move = _movement_cost(problem, q)
        if move < best_move:
            best_q, best_err, best_move = q, err, move
    return Refined(best_q, float(best_err), True, used, total_steps)
