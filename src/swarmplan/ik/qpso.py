"""Quantum-behaved PSO (the paper's Eq. 17–20) on the Eq. 5 cost, then local refinement.

Per iteration, for every particle m and joint j (independent uniform ``φ, u, k`` in [0, 1])::

    p      = φ · pbest_m + (1 − φ) · gbest                       (Eq. 17)
    mbest  = (1/N) Σ_m pbest_m                                   (Eq. 18; the printed extra /N
                                                                  is a typo, see NOTES.md)
    X      = p ± α · |mbest − X| · ln(1/u),   + if k ≥ 0.5 else −   (Eq. 19–20)

(``u`` and ``k`` come from one uniform draw ``w``: ``k ≥ 0.5 ⇔ 2w − 1 ≥ 0`` and
``u = 1 − |2w − 1|``, which is uniform and independent of the sign.)

Decisions, all switchable in :class:`QPSOSettings`:

* Particles are joint vectors kept inside the limits by *reflection* at the violated limit
  (then clipping any overshoot larger than the range); ``bounds="clip"`` clips instead.
* The first particle starts at the previous configuration (``include_previous``), the others
  uniformly inside the limits.
* ``α`` is fixed (paper: 0.5) or decreases linearly from ``alpha`` to ``alpha_end``.
* Stop at ``iterations`` or when the best configuration has moved less than ``resolution``
  (0.001°, the encoder resolution) in every joint for ``patience`` consecutive iterations.
* The whole swarm is evaluated with one ``robot.fk_batch`` call per iteration.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from swarmplan.ik.problem import IKProblem
from swarmplan.ik.refine import RefineSettings, refine
from swarmplan.ik.result import IKResult

_BELOW_ONE = 1.0 - 2.0**-53  # keeps u = 1 − |2w − 1| > 0 when w = 0


@dataclass(frozen=True)
class QPSOSettings:
    """QPSO parameters.

    Attributes:
        particles: Swarm size N.
        iterations: Iteration cap.
        alpha: Contraction–expansion coefficient α (start value when decreasing).
        alpha_end: Final α of a linear decrease; ``None`` keeps α fixed.
        resolution: Stop threshold on the best configuration's per-iteration change [rad].
        patience: Consecutive iterations below ``resolution`` before stopping.
        bounds: ``"reflect"`` or ``"clip"`` at the joint limits.
        include_previous: Start one particle at the previous configuration.
        refine: Local refinement settings.
    """

    particles: int = 100
    iterations: int = 1000
    alpha: float = 0.5
    alpha_end: float | None = None
    resolution: float = float(np.deg2rad(0.001))
    patience: int = 30
    bounds: str = "reflect"
    include_previous: bool = True
    refine: RefineSettings = field(default_factory=RefineSettings)

    @classmethod
    def paper(cls) -> QPSOSettings:
        """The paper's Section 7.2: 100 particles, 1000 iterations, α = 0.5 (plus refinement)."""
        return cls(particles=100, iterations=1000, alpha=0.5, patience=30)

    @classmethod
    def fast(cls) -> QPSOSettings:
        """Efficient preset: a small swarm for a few iterations finds the basin, then refine."""
        return cls(particles=20, iterations=20, alpha=1.0, alpha_end=0.5, patience=5)

    def with_refine(self, **changes: object) -> QPSOSettings:
        """A copy with some refinement settings changed."""
        return replace(self, refine=replace(self.refine, **changes))


def swarm_best_first(pbest: np.ndarray, pbest_cost: np.ndarray) -> np.ndarray:
    """Personal bests sorted by cost (best first), as refinement candidates."""
    return pbest[np.argsort(pbest_cost, kind="stable")]


def update_bests(
    X: np.ndarray, cost: np.ndarray, pbest: np.ndarray, pbest_cost: np.ndarray, gbest: np.ndarray
) -> tuple[np.ndarray, float, float]:
    """Fold a swarm's new positions into the personal bests (in place).

    Returns:
        The new global best configuration, its cost, and how far it moved from ``gbest``
        (largest joint change [rad or m]: the stop test compares it with the encoder resolution).
    """
    better = cost < pbest_cost
    pbest[better] = X[better]
    pbest_cost[better] = cost[better]
    g = int(np.argmin(pbest_cost))
    moved = float(np.max(np.abs(pbest[g] - gbest)))
    return pbest[g].copy(), float(pbest_cost[g]), moved


def initial_swarm(problem: IKProblem, n: int, rng: np.random.Generator, include_previous: bool):
    """``n`` particles uniform inside the limits, the first at the previous configuration."""
    X = problem.sample(rng, n)
    if include_previous and n > 0:
        X[0] = problem.previous
    return X


def finish(
    solver: str,
    problem: IKProblem,
    gbest: np.ndarray,
    candidates: np.ndarray,
    history: list[float],
    evaluations: int,
    refine_settings: RefineSettings,
    rng: np.random.Generator,
    started: float,
) -> IKResult:
    """Refine a swarm's answer and package the frozen result (shared by QPSO and PSO)."""
    error_before = float(problem.errors(gbest[None])[0])
    if refine_settings.enabled:
        refined = refine(problem, candidates, rng, refine_settings)
        q, starts = refined.q, refined.starts
    else:
        q, starts = gbest, 0
    return make_result(
        solver, problem, q, error_before, len(history), evaluations, history, starts, started
    )


def make_result(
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
    """Package a configuration as an :class:`IKResult` (error, movement and cost recomputed)."""
    q = np.clip(np.asarray(q, dtype=float), problem.lower, problem.upper)
    position = problem.robot.fk_batch(q[None])[0]
    error = float(np.linalg.norm(position - problem.target))
    return IKResult(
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


def solve_qpso(
    problem: IKProblem,
    settings: QPSOSettings | None = None,
    rng: np.random.Generator | int = 0,
    swarm_progress: Callable[[int, np.ndarray], None] | None = None,
) -> IKResult:
    """Solve one IK problem with QPSO and refine the answer.

    Args:
        problem: The problem.
        settings: QPSO settings (default: :meth:`QPSOSettings.paper`).
        rng: A generator or a seed.
        swarm_progress: Optional ``swarm_progress(iteration, X)`` with the swarm's
            configurations ``X`` (N, nq) after each iteration (for live viewers; never feeds back).

    Returns:
        The frozen result; ``history`` holds the best Eq. 5 cost after each iteration.
    """
    started = time.perf_counter()
    settings = settings or QPSOSettings.paper()
    rng = np.random.default_rng(rng)
    n, nq = max(int(settings.particles), 1), problem.nq
    X = initial_swarm(problem, n, rng, settings.include_previous)
    cost, _ = problem.evaluate(X)
    pbest, pbest_cost = X.copy(), cost.copy()
    g = int(np.argmin(pbest_cost))
    gbest = pbest[g].copy()
    history: list[float] = []
    evaluations = n
    stall = 0
    total = max(int(settings.iterations), 0)
    for it in range(total):
        if settings.alpha_end is None or total <= 1:
            alpha = settings.alpha
        else:
            alpha = settings.alpha + (settings.alpha_end - settings.alpha) * it / (total - 1)
        phi, w = rng.random((2, n, nq))
        p = pbest + (1.0 - phi) * (gbest - pbest)  # φ·pbest + (1 − φ)·gbest
        mbest = pbest.mean(axis=0)
        # One uniform w gives both the sign (k ≥ 0.5 of Eq. 19–20) and an independent
        # u = 1 − |2w − 1| uniform in (0, 1], so ln(1/u) = −ln u stays finite.
        v = 2.0 * w - 1.0
        step = alpha * np.abs(mbest - X) * -np.log1p(-np.minimum(np.abs(v), _BELOW_ONE))
        X = p + np.copysign(step, v)
        X = problem.keep_inside(X, settings.bounds)
        cost, _ = problem.evaluate(X)
        evaluations += n
        gbest, best_cost, moved = update_bests(X, cost, pbest, pbest_cost, gbest)
        history.append(best_cost)
        if swarm_progress is not None:
            swarm_progress(it, X)
        stall = stall + 1 if moved < settings.resolution else 0
        if stall >= settings.patience:
            break
    return finish(
        "qpso",
        problem,
        gbest,
        swarm_best_first(pbest, pbest_cost),
        history,
        evaluations,
        settings.refine,
        rng,
        started,
    )
