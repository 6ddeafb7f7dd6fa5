"""ACS tour construction on candidate lists, compiled with numba (MACO's path for big problems).

The same rules as :func:`swarmplan.tour.colony.dense_colony._construct` (Eq. 7–10, ``q0``, the
local update), restricted the way ACS implementations restrict them (Dorigo & Gambardella 1997):

* An ant at ``a`` chooses among the unvisited members of ``a``'s candidate list (its k nearest
  unblocked targets) with probability ∝ τ^ζ η^β, or takes the arg-max with probability ``q0``.
* Pheromone lives only on candidate edges: ``tau[·, a, s]`` is the trail of the edge from ``a``
  to its s-th candidate, shape (…, n, k), O(n·k) memory; an edge that is a candidate of both
  its ends is stored twice and always updated on both slots. Non-candidate edges keep τ0.
* When every candidate of ``a`` is visited the ant goes to the nearest unvisited unblocked
  target (the arg-max of τ0^ζ η^β over the rest, since their trail is τ0). When every
  unvisited target is blocked from ``a`` the ant is stuck: it finishes its permutation through
  a blocked pair, so its tour is infeasible (length ``inf``), exactly as in the numpy path.
* All ants advance one step at a time; the local update of a step is computed from the trail
  before that step and applied after all ants moved (an edge taken twice is updated once).

Random numbers come from the caller's numpy generator (one (n, m) array of roulette draws and
one of greedy draws per iteration, as in the numpy path), so runs are reproducible from the
seed on any machine.

The kernel (:func:`_construct_kernel`) steps the ants; its parts (an ant's candidate weights,
the roulette wheel, the uniform and the nearest-target fallbacks, the local update) are
compiled helpers inlined into it (``inline="always"``, as fast as one function).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from swarmplan.tour.search.neighbours import CandidateLists


@njit(cache=True, inline="always")
def _candidate_weights(w, nbr, cnt, visited, tau, eta_beta, ant, a, g, zeta):
    """τ^ζ η^β of each candidate slot of ``a`` into ``w`` (0 where visited), for one ant.

    Returns:
        ``(total, free, best_s)``: the weights' sum, how many candidates are unvisited and the
        slot of the largest weight (−1 when none is).
    """
    total = 0.0
    best_w = -1.0
    best_s = -1
    free = 0
    for s in range(cnt[a]):
        c = nbr[a, s]
        if visited[ant, c]:
            w[s] = 0.0
            continue
        t = tau[g, a, s]
        v = (t if zeta == 1.0 else t**zeta) * eta_beta[a, s]
        w[s] = v
        total += v
        free += 1
        if v > best_w:
            best_w = v
            best_s = s
    return total, free, best_s


@njit(cache=True, inline="always")
def _roulette(w, count, u):
    """The roulette wheel: the first slot whose cumulative weight in ``w[:count]`` exceeds ``u``.

    (The last slot with a positive weight if rounding leaves ``u`` above the sum; −1 if none.)
    """
    pick = -1
    acc = 0.0
    for s in range(count):
        if w[s] > 0.0:
            acc += w[s]
            pick = s
            if acc > u:
                break
    return pick


@njit(cache=True, inline="always")
def _nth_free(nbr, cnt, visited, ant, a, r):
    """The slot of the ``r``-th (from 0) candidate of ``a`` that the ant has not visited."""
    pick = -1
    for s in range(cnt[a]):
        if not visited[ant, nbr[a, s]]:
            if r == 0:
                pick = s
                break
            r -= 1
    return pick


@njit(cache=True, inline="always")
def _nearest_unvisited(d, visited, ant, a, n):
    """Where an ant at ``a`` goes when all of ``a``'s candidates are visited.

    The nearest unvisited unblocked target, or, when every unvisited target is blocked from
    ``a`` (the ant is stuck), the first unvisited one.
    """
    nearest = -1
    best_d = np.inf
    for j in range(n):
        if not visited[ant, j] and d[a, j] < best_d:
            best_d = d[a, j]
            nearest = j
    if nearest < 0:  # stuck: every remaining target is blocked from a
        for j in range(n):
            if not visited[ant, j]:
                nearest = j
                break
    return nearest


@njit(cache=True, inline="always")
def _local_update(tau, nbr, rev, group_index, current, slot, xi, tau0, new):
    """ACS's local update τ ← (1 − ξ) τ + ξ τ0 on the candidate slots the ants just took.

    All new values come from the trail before the step (``new`` is scratch space, one per ant),
    and both slots of an edge that is a candidate of both its ends are set.
    """
    m = len(slot)
    for ant in range(m):
        if slot[ant] >= 0:
            new[ant] = (1.0 - xi) * tau[group_index[ant], current[ant], slot[ant]] + xi * tau0
    for ant in range(m):
        s = slot[ant]
        if s >= 0:
            g = group_index[ant]
            a = current[ant]
            tau[g, a, s] = new[ant]
            r = rev[a, s]
            if r >= 0:
                tau[g, nbr[a, s], r] = new[ant]


@njit(cache=True)
def _construct_kernel(
    d, nbr, cnt, rev, tau, group_index, first, zeta, eta_beta, q0, xi, tau0, draws, greedy, orders
):
    """All ants' tours into ``orders`` (m, n), one step at a time (arguments: :func:`construct`)."""
    m, n = orders.shape
    k = nbr.shape[1]
    visited = np.zeros((m, n), dtype=np.bool_)
    current = np.empty(m, dtype=np.int64)
    for ant in range(m):
        orders[ant, 0] = first
        visited[ant, first] = True
        current[ant] = first
    w = np.empty(k)
    choice = np.empty(m, dtype=np.int64)
    slot = np.empty(m, dtype=np.int64)
    new = np.empty(m)
    for step in range(1, n):
        for ant in range(m):
            a = current[ant]
            total, free, best_s = _candidate_weights(
                w, nbr, cnt, visited, tau, eta_beta, ant, a, group_index[ant], zeta
            )
            if free > 0:
                if total > 0.0:
                    if q0 > 0.0 and greedy[step, ant] < q0:
                        pick = best_s
                    else:
                        pick = _roulette(w, cnt[a], draws[step, ant] * total)
                else:  # weights underflowed: uniform among the free candidates
                    r = min(int(draws[step, ant] * free), free - 1)
                    pick = _nth_free(nbr, cnt, visited, ant, a, r)
                choice[ant] = nbr[a, pick]
                slot[ant] = pick
            else:
                choice[ant] = _nearest_unvisited(d, visited, ant, a, n)
                slot[ant] = -1
        if xi > 0.0:
            _local_update(tau, nbr, rev, group_index, current, slot, xi, tau0, new)
        for ant in range(m):
            c = choice[ant]
            orders[ant, step] = c
            visited[ant, c] = True
            current[ant] = c


def construct(
    d: np.ndarray,
    lists: CandidateLists,
    tau: np.ndarray,
    eta_beta: np.ndarray,
    group_index: np.ndarray,
    first: int,
    zeta: float,
    q0: float,
    xi: float,
    tau0: float,
    draws: np.ndarray,
    greedy: np.ndarray,
) -> np.ndarray:
    """Build one tour per ant on the candidate lists; returns (m, n) orders from ``first``.

    Args:
        d: The problem's lengths, (n, n) [m], ``inf`` when blocked.
        lists: The candidate lists.
        tau: Trails on the candidate slots, (n_tau, n, k); local updates change it in place.
        eta_beta: η^β on the slots, (n, k).
        group_index: Row of ``tau`` each ant builds on, (m,).
        first: The first target.
        zeta: Pheromone exponent ζ.
        q0: Probability of the greedy move.
        xi: Local-update rate ξ (0: none).
        tau0: Initial trail τ0.
        draws: Roulette draws in [0, 1), (n, m).
        greedy: Greedy draws in [0, 1), (n, m) (unused when ``q0 = 0``).
    """
    m = len(group_index)
    orders = np.empty((m, d.shape[0]), dtype=np.int64)
    _construct_kernel(
        d,
        lists.neighbours,
        lists.count,
        lists.reverse,
        tau,
        np.asarray(group_index, dtype=np.int64),
        int(first),
        float(zeta),
        eta_beta,
        float(q0),
        float(xi),
        float(tau0),
        draws,
        greedy,
        orders,
    )
    return orders


def edge_slots(
    lists: CandidateLists, a: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Slots of edges (a, b) in both lists: ``s_ab`` (b in a's list) and ``s_ba``, −1 if absent."""
    nb = lists.neighbours
    hit_ab = nb[a] == b[..., None]
    hit_ba = nb[b] == a[..., None]
    s_ab = np.where(hit_ab.any(axis=-1), hit_ab.argmax(axis=-1), -1)
    s_ba = np.where(hit_ba.any(axis=-1), hit_ba.argmax(axis=-1), -1)
    return s_ab, s_ba
