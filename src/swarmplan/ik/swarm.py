"""What the swarm solvers (QPSO, PSO) share: the initial swarm, the bests, the stop, the finish.

Both solvers keep one personal best per particle and a global best, start one particle at the
previous configuration, stop once the global best has moved less than the encoder resolution for
``patience`` iterations, and end the same way: the swarm's personal bests in cost order go to the
local refinement (:func:`swarmplan.ik.refine.refine`), and the answer is packaged as an
:class:`~swarmplan.ik.result.IKResult`. :class:`Swarm` holds that shared state.
"""

from __future__ import annotations

import numpy as np

from swarmplan.ik.problem import IKProblem
from swarmplan.ik.refine import RefineSettings, refine
from swarmplan.ik.result import IKResult


def initial_swarm(problem: IKProblem, n: int, rng: np.random.Generator, include_previous: bool):
    """``n`` particles uniform inside the limits, the first at the previous configuration."""
    X = problem.sample(rng, n)
    if include_previous and n > 0:
        X[0] = problem.previous
    return X


class Swarm:
    """Personal and global bests of a swarm, its cost history and its stopping rule.

    Args:
        problem: The problem whose Eq. 5 cost the particles minimise.
        X: The initial particles, shape (N, nq) [rad or m] (evaluated here).
        resolution: Stop threshold on the global best's per-iteration change [rad or m].
        patience: Consecutive iterations below ``resolution`` before stopping.

    Attributes:
        pbest: Personal bests, shape (N, nq).
        pbest_cost: Their costs, shape (N,).
        gbest: The global best, shape (nq,).
        history: The global best's cost after each update.
        evaluations: Configurations evaluated so far.
    """

    def __init__(self, problem: IKProblem, X: np.ndarray, resolution: float, patience: int):
        cost, _ = problem.evaluate(X)
        self.problem = problem
        self.pbest, self.pbest_cost = X.copy(), cost.copy()
        self.gbest = self.pbest[int(np.argmin(self.pbest_cost))].copy()
        self.history: list[float] = []
        self.evaluations = len(X)
        self.resolution = resolution
        self.patience = patience
        self._stall = 0

    def update(self, X: np.ndarray) -> bool:
        """Evaluate new positions and fold them into the bests; ``True`` when the swarm stops."""
        cost, _ = self.problem.evaluate(X)
        self.evaluations += len(X)
        better = cost < self.pbest_cost
        self.pbest[better] = X[better]
        self.pbest_cost[better] = cost[better]
        g = int(np.argmin(self.pbest_cost))
        moved = float(np.max(np.abs(self.pbest[g] - self.gbest)))
        self.gbest = self.pbest[g].copy()
        self.history.append(float(self.pbest_cost[g]))
        self._stall = self._stall + 1 if moved < self.resolution else 0
        return self._stall >= self.patience

    def finish(
        self,
        solver: str,
        refine_settings: RefineSettings,
        rng: np.random.Generator,
        started: float,
    ) -> IKResult:
        """Refine the swarm's answer (from its personal bests, best first) and package it.

        Args:
            solver: The solver's name.
            refine_settings: The local refinement's settings.
            rng: The solver's generator (random restarts of the refinement).
            started: ``time.perf_counter()`` when the solve began [s].
        """
        problem, gbest = self.problem, self.gbest
        error_before = float(problem.errors(gbest[None])[0])
        if refine_settings.enabled:
            candidates = self.pbest[np.argsort(self.pbest_cost, kind="stable")]
            refined = refine(problem, candidates, rng, refine_settings)
            q, starts = refined.q, refined.starts
        else:
            q, starts = gbest, 0
        history = self.history
        return IKResult.from_configuration(
            solver,
            problem,
            q,
            error_before,
            len(history),
            self.evaluations,
            history,
            starts,
            started,
        )
