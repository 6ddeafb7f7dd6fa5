"""The pheromone pool: its initial trail τ0 and the global update (Eq. 11, 13).

Fixed choices: Q = 1 with lengths in metres (Q only scales τ, which a common exponent
cancels), τ0 = Q / L_nn for the paper rule and 1 / (n · L_nn) for ACS with local update, where
L_nn is the nearest-neighbour tour length (or n · mean feasible pair length when that tour is
blocked); τ never drops below τ0 · 1e-100 (guards against underflow when ρ → 1).

Eq. 13's merge of the groups' increments (``merge``) and the evaporation rule (``evaporate``)
are choices of :class:`swarmplan.tour.colony.maco_settings.MacoSettings`.
"""

from __future__ import annotations

import numpy as np

from swarmplan.tour.colony.maco_settings import MacoSettings
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.search.local_search import nearest_neighbour


def _nn_length(problem: TourProblem) -> float:
    """L_nn of τ0 [m]: the nearest-neighbour tour's length, or n · the mean unblocked pair."""
    length = problem.tour_length(nearest_neighbour(problem))
    if np.isfinite(length):
        return length
    finite = problem.finite
    return problem.n * float(problem.lengths[finite].mean()) if finite.any() else 1.0


def _edges(orders: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Edge end points of tours (m, n) → two (m, e) index arrays."""
    if closed:
        return orders, np.roll(orders, -1, axis=1)
    return orders[:, :-1], orders[:, 1:]


def _merge(increments: np.ndarray, mode: str) -> np.ndarray:
    """Eq. 13's merge of the groups' increments Δτ_Gd (g, …) [1/m] into one (…).

    Args:
        increments: One increment per group, stacked on the first axis.
        mode: ``"geometric"`` (Π_d Δτ_Gd^(1/g), 0 wherever any group's is 0) or
            ``"arithmetic"`` (the mean).
    """
    if len(increments) == 1:
        return increments[0]
    if mode == "arithmetic":
        return increments.mean(axis=0)
    # Π_d Δτ_d^(1/g) as exp(mean(log Δτ_d)): the product itself overflows past a few hundred
    # groups (3000 groups made every τ inf and every tour "0 0 0 0"); 0 wherever any is 0.
    positive = np.all(increments > 0, axis=0)
    with np.errstate(divide="ignore"):
        logs = np.log(np.where(increments > 0, increments, 1.0))
    return np.where(positive, np.exp(logs.mean(axis=0)), 0.0)


def _update(
    tau: np.ndarray, delta: np.ndarray, rho: float, evaporate: str, floor: float
) -> np.ndarray:
    """The global update τ ← (1 − ρ) τ + ρ Δτ (Eq. 11, 13), never below ``floor``.

    Args:
        tau: The trail.
        delta: The increment Δτ [1/m], same shape.
        rho: Evaporation rate ρ in (0, 1].
        evaporate: ``"all"`` edges, or only the ``"deposited"`` ones (Δτ > 0).
        floor: The smallest trail (τ0 · 1e-100).

    Returns:
        The new trail (a new array).
    """
    if evaporate == "all":
        new = (1.0 - rho) * tau + rho * delta
    else:
        new = np.where(delta > 0, (1.0 - rho) * tau + rho * delta, tau)
    return np.maximum(new, floor)


class _Trails:
    """The pheromone of one run: τ0, the shared pool and, with ``per_group``, each group's own.

    Attributes:
        tau0: The initial trail τ0 (module docstring).
        floor: The smallest trail, τ0 · 1e-100.
        shared: The pool every group deposits into (Eq. 13), shape ``shape``.
        group: Each group's own trail (Eq. 11), shape (g, *shape), with ``per_group``; else
            one unused row.
    """

    def __init__(self, problem: TourProblem, s: MacoSettings, shape: tuple[int, ...]) -> None:
        n = problem.n
        l_nn = _nn_length(problem)
        self.s = s
        self.tau0 = (1.0 / (n * l_nn)) if s.xi > 0 else 1.0 / l_nn
        self.floor = self.tau0 * 1e-100
        self.per_group = s.pheromone == "per_group"
        n_tau = s.groups if self.per_group else 1
        self.shared = np.full(shape, self.tau0)
        self.group = np.full((n_tau, *shape), self.tau0)

    def rows(self, group_of_ant: np.ndarray) -> np.ndarray:
        """The row of :meth:`for_construction` each ant builds on, (m,)."""
        return group_of_ant if len(self.group) > 1 else np.zeros(len(group_of_ant), dtype=int)

    def for_construction(self) -> np.ndarray:
        """A working copy the ants build on (and locally update): (rows, *shape).

        Per group the geometric mean √(τ_d · τ) of its own trail and the pool, else the pool.
        """
        if self.per_group:
            return np.sqrt(self.group * self.shared[None])
        return self.shared[None].copy()  # local updates must not touch the pool

    def update(self, increments: np.ndarray) -> None:
        """The global update: the pool by the merged increments, each group's own by its own.

        Eq. 13 for the pool, Eq. 11 for a group's own trail (``per_group``); no trail drops
        below :attr:`floor`.

        Args:
            increments: Δτ_Gd per group d, shape (g, *shape) [1/m].
        """
        s = self.s
        merged = _merge(increments, s.merge)
        self.shared = _update(self.shared, merged, s.rho, s.evaporate, self.floor)
        if self.per_group:
            for k in range(s.groups):
                self.group[k] = _update(
                    self.group[k], increments[k], s.rho, s.evaporate, self.floor
                )
