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
from swarmplan.ik.refine import RefineSettings
from swarmplan.ik.result import IKResult
from swarmplan.ik.swarm import Swarm, initial_swarm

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
    swarm = Swarm(problem, X, settings.resolution, settings.patience)
    total = max(int(settings.iterations), 0)
    for it in range(total):
        if settings.alpha_end is None or total <= 1:
            alpha = settings.alpha
        else:
            alpha = settings.alpha + (settings.alpha_end - settings.alpha) * it / (total - 1)
        phi, w = rng.random((2, n, nq))
        pbest, gbest = swarm.pbest, swarm.gbest
        p = pbest + (1.0 - phi) * (gbest - pbest)  # φ·pbest + (1 − φ)·gbest
        mbest = pbest.mean(axis=0)
        # One uniform w gives both the sign (k ≥ 0.5 of Eq. 19–20) and an independent
        # u = 1 − |2w − 1| uniform in (0, 1], so ln(1/u) = −ln u stays finite.
        v = 2.0 * w - 1.0
        step = alpha * np.abs(mbest - X) * -np.log1p(-np.minimum(np.abs(v), _BELOW_ONE))
        X = p + np.copysign(step, v)
        X = problem.keep_inside(X, settings.bounds)
        stop = swarm.update(X)
        if swarm_progress is not None:
            swarm_progress(it, X)
        if stop:
            break
    return swarm.finish("qpso", settings.refine, rng, started)
