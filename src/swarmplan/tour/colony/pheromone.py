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

from swarmplan.tour.problem import TourProblem
from swarmplan.tour.search.local_search import nearest_neighbour


def _nn_length(problem: TourProblem) -> float:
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
    if evaporate == "all":
        new = (1.0 - rho) * tau + rho * delta
    else:
        new = np.where(delta > 0, (1.0 - rho) * tau + rho * delta, tau)
    return np.maximum(new, floor)
