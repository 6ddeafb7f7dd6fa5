"""Standard PSO (the paper's Eq. 15–16) on the Eq. 5 cost, then the same local refinement.

``V ← ω V + c1 r1 (pbest − X) + c2 r2 (gbest − X)``, ``X ← X + V`` (Eq. 15–16), with the
constriction values ω = 0.7298, c1 = c2 = 1.49618 (Clerc & Kennedy; the paper gives none).
Decisions: velocities are limited to ``vmax_fraction`` of each joint's range; a particle that
leaves the limits is clipped back and the outward component of its velocity is zeroed. The
first particle starts at the previous configuration. One ``fk_batch`` call per iteration; the
stopping rule is QPSO's (best configuration moving < 0.001° for ``patience`` iterations).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from swarmplan.ik.problem import IKProblem
from swarmplan.ik.qpso import finish, initial_swarm, swarm_best_first, update_bests
from swarmplan.ik.refine import RefineSettings
from swarmplan.ik.result import IKResult


@dataclass(frozen=True)
class PSOSettings:
    """PSO parameters.

    Attributes:
        particles: Swarm size.
        iterations: Iteration cap.
        inertia: ω.
        cognitive: c1.
        social: c2.
        vmax_fraction: Velocity limit as a fraction of each joint's range.
        resolution: Stop threshold on the best configuration's change per iteration [rad].
        patience: Consecutive iterations below ``resolution`` before stopping.
        include_previous: Start one particle at the previous configuration.
        refine: Local refinement settings.
    """

    particles: int = 100
    iterations: int = 1000
    inertia: float = 0.7298
    cognitive: float = 1.49618
    social: float = 1.49618
    vmax_fraction: float = 0.2
    resolution: float = float(np.deg2rad(0.001))
    patience: int = 30
    include_previous: bool = True
    refine: RefineSettings = field(default_factory=RefineSettings)

    @classmethod
    def paper(cls) -> PSOSettings:
        """The paper's swarm size and iteration cap (100 particles, 1000 iterations)."""
        return cls()

    @classmethod
    def fast(cls) -> PSOSettings:
        """The same budget as :meth:`QPSOSettings.fast`: 20 particles, 20 iterations."""
        return cls(particles=20, iterations=20, patience=5)


def solve_pso(
    problem: IKProblem, settings: PSOSettings | None = None, rng: np.random.Generator | int = 0
) -> IKResult:
    """Solve one IK problem with standard PSO and refine the answer.

    Args:
        problem: The problem.
        settings: PSO settings (default: :meth:`PSOSettings.paper`).
        rng: A generator or a seed.

    Returns:
        The frozen result.
    """
    started = time.perf_counter()
    settings = settings or PSOSettings.paper()
    rng = np.random.default_rng(rng)
    n, nq = max(int(settings.particles), 1), problem.nq
    lo, hi = problem.lower, problem.upper
    vmax = settings.vmax_fraction * (hi - lo)
    X = initial_swarm(problem, n, rng, settings.include_previous)
    V = rng.uniform(-vmax, vmax, size=(n, nq))
    cost, _ = problem.evaluate(X)
    pbest, pbest_cost = X.copy(), cost.copy()
    g = int(np.argmin(pbest_cost))
    gbest = pbest[g].copy()
    history: list[float] = []
    evaluations = n
    stall = 0
    for _ in range(max(int(settings.iterations), 0)):
        r1, r2 = rng.random((n, nq)), rng.random((n, nq))
        V = (
            settings.inertia * V
            + settings.cognitive * r1 * (pbest - X)
            + settings.social * r2 * (gbest - X)
        )
        V = np.clip(V, -vmax, vmax)
        X = X + V
        out = np.less(X, lo) | np.greater(X, hi)
        X = np.clip(X, lo, hi)
        V[out] = 0.0
        cost, _ = problem.evaluate(X)
        evaluations += n
        gbest, best_cost, moved = update_bests(X, cost, pbest, pbest_cost, gbest)
        history.append(best_cost)
        stall = stall + 1 if moved < settings.resolution else 0
        if stall >= settings.patience:
            break
    return finish(
        "pso",
        problem,
        gbest,
        swarm_best_first(pbest, pbest_cost),
        history,
        evaluations,
        settings.refine,
        rng,
        started,
    )
