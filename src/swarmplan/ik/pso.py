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
from swarmplan.ik.refine import RefineSettings
from swarmplan.ik.result import IKResult
from swarmplan.ik.swarm import Swarm, initial_swarm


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
    swarm = Swarm(problem, X, settings.resolution, settings.patience)
    for _ in range(max(int(settings.iterations), 0)):
        r1, r2 = rng.random((n, nq)), rng.random((n, nq))
        pbest, gbest = swarm.pbest, swarm.gbest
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
        if swarm.update(X):
            break
    return swarm.finish("pso", settings.refine, rng, started)
