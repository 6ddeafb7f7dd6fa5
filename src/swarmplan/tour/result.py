"""The shared, frozen result of every tour solver."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class TourResult:
    """A tour found by a solver.

    Attributes:
        solver: Which solver produced it (``maco``, ``exact``, ``two-opt``).
        order: Target indices (0-based) in visiting order, starting with the tour's first target;
            a closed tour returns from the last entry to the first.
        length: Tour length [m] (``inf`` never appears: solvers raise instead).
        history: Best-so-far length after each iteration [m] (one entry for one-shot solvers).
        best_iteration: Iteration (1-based) at which the final best was first found (0 when the
            solver has no iterations).
        time_s: Wall-clock solve time [s].
        seed: The seed the run was started from (``None`` for deterministic solvers).
        optimal: Whether the tour is proven optimal (exact solver).
        info: Solver-specific extras (settings used, numbers of moves, ...).
    """

    solver: str
    order: np.ndarray
    length: float
    history: np.ndarray
    best_iteration: int
    time_s: float
    seed: int | None = None
    optimal: bool = False
    info: dict = field(default_factory=dict)

    @property
    def iterations(self) -> int:
        """Number of iterations run (length of :attr:`history`)."""
        return len(self.history)
