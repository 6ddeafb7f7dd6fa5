"""The candidate-list colony: MACO's path for big problems, driving the compiled kernels.

Each ant chooses among the k nearest unblocked targets of its position
(:mod:`swarmplan.tour.search.neighbours`), pheromone lives on those (n, k) edge slots only, the
construction is compiled (:mod:`swarmplan.tour.colony.candidate_acs`) and the local search is
neighbour-list 2-opt + Or-opt with don't-look bits, optionally 3-opt and Lin–Kernighan chains
(:mod:`swarmplan.tour.search.neighbour_search`). The rules are the numpy colony's
(:mod:`swarmplan.tour.colony.dense_colony`); when this path is taken:
:mod:`swarmplan.tour.colony.maco`.
"""

from __future__ import annotations

import numpy as np

from swarmplan.tour.colony.maco_settings import MacoSettings
from swarmplan.tour.colony.pheromone import _edges
from swarmplan.tour.problem import TourProblem

REFERENCE_MIN_N = 200
"""From this many targets on, the candidate path's local search starts from the targets whose
tour neighbours differ from the best tour so far only (:mod:`swarmplan.tour.colony.maco`)."""


class _CandidateColony:
    """The compiled path: candidate lists, pheromone on (n, k) slots, neighbour-list search."""

    def __init__(self, problem: TourProblem, s: MacoSettings) -> None:
        from swarmplan.tour.search.neighbour_search import search_scale
        from swarmplan.tour.search.neighbours import candidate_lists

        self.problem, self.s = problem, s
        self.lists = candidate_lists(problem, s.candidates or 2)
        with np.errstate(divide="ignore"):
            self.log_eta = -np.log(self.lists.lengths)  # padding: -inf, so η^β = 0
        self.shape = self.lists.neighbours.shape
        self._scale = search_scale(problem)
        self._beta = None
        self._eta_beta = None

    def construct(self, rng, tau, group_index, zeta, beta, tau0) -> np.ndarray:
        """Every ant's tour (m, n) from ``first`` on the slot trail ``tau`` (rows, n, k).

        Draws the iteration's (n, m) roulette (and greedy) numbers from ``rng`` and builds with
        the compiled construction; η^β is recomputed only when ``beta`` changes. ``tau`` is
        locally updated (ξ towards ``tau0``).
        """
        from swarmplan.tour.colony.candidate_acs import construct

        n, m = self.problem.n, len(group_index)
        draws = rng.random((n, m))
        greedy = rng.random((n, m)) if self.s.q0 > 0 else draws
        if beta != self._beta:
            self._beta, self._eta_beta = beta, np.exp(beta * self.log_eta)
        return construct(
            self.problem.lengths, self.lists, tau, self._eta_beta, group_index,
            self.problem.first, zeta, self.s.q0, self.s.xi, tau0, draws, greedy,
        )  # fmt: skip

    def improve(self, orders, lengths, g: int, k: int, best) -> None:
        """Neighbour-list search of each of the ``g`` groups' ``k`` shortest tours, in place.

        ``lengths`` [m] are updated with the tours; from :data:`REFERENCE_MIN_N` targets on,
        ``best`` (the run's best tour so far, or ``None``) decides where each search starts.
        """
        from swarmplan.tour.search.neighbour_search import neighbour_two_opt

        per = len(lengths) // g
        ranked = np.argsort(lengths.reshape(g, per), axis=1, kind="stable")[:, :k]
        chosen = (ranked + np.arange(g)[:, None] * per).ravel()
        improved, _ = neighbour_two_opt(
            self.problem,
            orders[chosen],
            self.lists,
            three_opt=self.s.three_opt,
            depth=self.s.lk_depth,
            reference=best if self.problem.n >= REFERENCE_MIN_N else None,
            scale=self._scale,
        )
        orders[chosen] = improved
        lengths[chosen] = self.problem.tour_lengths(improved)

    def increments(self, dep_orders, dep_lengths, orders, lengths, group_of_ant) -> np.ndarray:
        """Δτ_Gd on the candidate slots (Eq. 14), shape (g, n, k); both slots of an edge."""
        from swarmplan.tour.colony.candidate_acs import edge_slots

        closed = self.problem.closed
        g = len(dep_lengths)
        on_best = np.zeros((g, *self.shape), dtype=bool)
        a, b = _edges(dep_orders, closed)
        rows = np.repeat(np.arange(g)[:, None], a.shape[1], axis=1)
        s_ab, s_ba = edge_slots(self.lists, a, b)
        for u, slot in ((a, s_ab), (b, s_ba)):
            ok = slot >= 0
            on_best[rows[ok], u[ok], slot[ok]] = True
        on_best &= np.isfinite(dep_lengths)[:, None, None]
        if self.s.deposit == "best":
            amount = 1.0 / np.where(np.isfinite(dep_lengths), dep_lengths, 1.0)
            return np.where(on_best, amount[:, None, None], 0.0)
        delta = np.zeros((g, *self.shape))
        ok = np.isfinite(lengths)
        ea, eb = _edges(orders[ok], closed)
        grp = np.repeat(group_of_ant[ok][:, None], ea.shape[1], axis=1)
        amount = np.repeat((1.0 / lengths[ok])[:, None], ea.shape[1], axis=1)
        s_ab, s_ba = edge_slots(self.lists, ea, eb)
        for u, slot in ((ea, s_ab), (eb, s_ba)):
            hit = slot >= 0
            np.add.at(delta, (grp[hit], u[hit], slot[hit]), amount[hit])
        return np.where(on_best, delta, 0.0)
