"""The numpy colony: pheromone and heuristic on full (n, n) matrices, all ants vectorised.

MACO's path without candidate lists (``candidates = None``) or below ``candidates_min_n``
targets (the choice of path: :mod:`swarmplan.tour.colony.maco`). Each of the ``n − 1``
construction steps is one set of numpy operations on (ants, n) arrays; the local search is the
exact best-improvement 2-opt + Or-opt of :mod:`swarmplan.tour.search.local_search`.

Construction (Eq. 7–10): ant at node ``a`` moves to an unvisited ``k`` with probability
∝ τ(a, k)^ζ · η(a, k)^β, η = 1/d (Eq. 9), by roulette wheel (Eq. 8, 10); with probability ``q0``
it takes the arg-max instead (ACS's pseudo-random proportional rule; ``q0 = 0`` in the paper
preset, whose Eq. 7 is pure roulette). Blocked pairs have η = 0 and are never chosen. An ant
whose remaining targets are all blocked from its position is *stuck*: it completes its
permutation through blocked pairs, so its length is ``inf`` and it never deposits. If the
weights of all feasible moves underflow to zero, the ant picks uniformly among them.

The ACS local update τ ← (1 − ξ) τ + ξ τ0 is applied once per step to the edges the ants just
took (an edge taken by several ants in the same step is updated once); it acts on this
iteration's working copy of the pheromone, so it spreads the ants of one iteration while the
pool itself changes only through the global update
(:mod:`swarmplan.tour.colony.pheromone`).

The increments Δτ_Gd of Eq. 14 are full (g, n, n) matrices here.
"""

from __future__ import annotations

import numpy as np

from swarmplan.tour.colony.maco_settings import MacoSettings
from swarmplan.tour.colony.pheromone import _edges
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.search.local_search import search_matrix, two_opt_batch


class _DenseColony:
    """The numpy path: pheromone and heuristic on full (n, n) matrices, all ants vectorised."""

    def __init__(self, problem: TourProblem, s: MacoSettings) -> None:
        self.problem, self.s = problem, s
        finite = problem.finite
        self.finite = finite
        with np.errstate(divide="ignore"):
            self.log_eta = np.where(
                finite, -np.log(np.where(finite, problem.lengths, 1.0)), -np.inf
            )
        self.shape = (problem.n, problem.n)
        self.search = search_matrix(problem) if s.local_search else None

    def construct(self, rng, tau, group_index, zeta, beta, tau0) -> np.ndarray:
        """Every ant's tour (m, n) from ``first`` on the trail ``tau`` (rows, n, n), Eq. 7–10.

        ``group_index`` is each ant's row of ``tau``, ``zeta`` and ``beta`` the exponents ζ, β
        and ``tau0`` the trail the local update pulls towards; ``tau`` is locally updated.
        """
        p = self.problem
        return _construct(
            rng, tau, self.log_eta, self.finite, p.first, group_index, zeta, beta, self.s, tau0
        )

    def improve(self, orders, lengths, g: int, k: int, best) -> None:
        """2-opt + Or-opt on each of the ``g`` groups' ``k`` shortest tours, in place.

        ``lengths`` [m] are updated with the tours; ``best`` (the run's best tour) is unused.
        """
        _improve(self.problem, orders, lengths, None, g, k, self.search)

    def increments(self, dep_orders, dep_lengths, orders, lengths, group_of_ant) -> np.ndarray:
        """Δτ_Gd (Eq. 14), shape (g, n, n) [1/m], from the groups' depositing tours (g, n).

        ``dep_lengths`` [m] are their lengths; ``orders``, ``lengths`` and ``group_of_ant`` are
        the iteration's ants (for ``deposit = "ants"``).
        """
        return _increments(
            self.problem, dep_orders, dep_lengths, orders, lengths, group_of_ant, self.s
        )


def _construct(
    rng: np.random.Generator,
    tau: np.ndarray,
    log_eta: np.ndarray,
    finite: np.ndarray,
    first: int,
    group_index: np.ndarray,
    zeta: float,
    beta: float,
    s: MacoSettings,
    tau0: float,
) -> np.ndarray:
    """Build one tour per ant, all ants together; returns (m, n) orders starting at ``first``."""
    m = len(group_index)
    n = finite.shape[0]
    ants = np.arange(m)
    eta_beta = np.exp(beta * log_eta)  # blocked pairs: exp(-inf) = 0
    weights = None
    if s.xi == 0.0:
        weights = (tau if zeta == 1.0 else tau**zeta) * eta_beta[None]  # (groups, n, n)
    visited = np.zeros((m, n), dtype=bool)
    orders = np.empty((m, n), dtype=int)
    current = np.full(m, first)
    orders[:, 0] = first
    visited[:, first] = True
    draws = rng.random((n, m))
    greedy_draws = rng.random((n, m)) if s.q0 > 0 else None
    for step in range(1, n):
        allowed = finite[current] & ~visited
        if weights is not None:
            w = weights[group_index, current]
        else:
            rows = tau[group_index, current]
            w = (rows if zeta == 1.0 else rows**zeta) * eta_beta[current]
        w = np.where(allowed, w, 0.0)
        cumulative = np.cumsum(w, axis=1)
        total = cumulative[:, -1]
        movable = allowed.any(axis=1)
        flat = (total <= 0.0) & movable
        if flat.any():  # weights underflowed: uniform among the feasible moves
            cumulative[flat] = np.cumsum(allowed[flat], axis=1)
            total = cumulative[:, -1]
        u = draws[step] * total
        choice = np.argmax(cumulative > u[:, None], axis=1)
        if greedy_draws is not None:
            greedy = greedy_draws[step] < s.q0
            choice = np.where(greedy & ~flat, np.argmax(w, axis=1), choice)
        if not movable.all():
            stuck = ~movable  # every remaining target is blocked: finish through blocked pairs
            choice = np.where(stuck, np.argmax(~visited, axis=1), choice)
        if s.xi > 0.0:
            gi = group_index
            tau[gi, current, choice] = (1 - s.xi) * tau[gi, current, choice] + s.xi * tau0
            tau[gi, choice, current] = tau[gi, current, choice]
        orders[:, step] = choice
        visited[ants, choice] = True
        current = choice
    return orders


def _improve(
    problem: TourProblem,
    orders: np.ndarray,
    lengths: np.ndarray,
    group_of_ant: np.ndarray,
    g: int,
    k: int,
    search: tuple[np.ndarray, int] | None,
) -> None:
    """2-opt + Or-opt on each group's ``k`` shortest tours, in place."""
    per = len(lengths) // g
    ranked = np.argsort(lengths.reshape(g, per), axis=1, kind="stable")[:, :k]
    chosen = (ranked + np.arange(g)[:, None] * per).ravel()
    improved, _ = two_opt_batch(problem, orders[chosen], matrix=search)
    orders[chosen] = improved
    lengths[chosen] = problem.tour_lengths(improved)


def _increments(
    problem: TourProblem,
    dep_orders: np.ndarray,
    dep_lengths: np.ndarray,
    orders: np.ndarray,
    lengths: np.ndarray,
    group_of_ant: np.ndarray,
    s: MacoSettings,
) -> np.ndarray:
    """Δτ_Gd for every group d (Eq. 14), shape (g, n, n), symmetric."""
    g = len(dep_lengths)
    n = problem.n
    delta = np.zeros((g, n, n))
    on_best = np.zeros((g, n, n), dtype=bool)
    a, b = _edges(dep_orders, problem.closed)
    rows = np.repeat(np.arange(g)[:, None], a.shape[1], axis=1)
    on_best[rows, a, b] = True
    on_best[rows, b, a] = True
    on_best &= np.isfinite(dep_lengths)[:, None, None]
    if s.deposit == "best":
        delta = np.where(
            on_best,
            (1.0 / np.where(np.isfinite(dep_lengths), dep_lengths, 1.0))[:, None, None],
            0.0,
        )
    else:
        ok = np.isfinite(lengths)
        ea, eb = _edges(orders[ok], problem.closed)
        grp = np.repeat(group_of_ant[ok][:, None], ea.shape[1], axis=1)
        amount = np.repeat((1.0 / lengths[ok])[:, None], ea.shape[1], axis=1)
        np.add.at(delta, (grp, ea, eb), amount)
        np.add.at(delta, (grp, eb, ea), amount)
        delta = np.where(on_best, delta, 0.0)
    return delta
