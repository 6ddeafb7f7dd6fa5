"""Ant colony system (ACS, the paper's Eq. 6–11) and multigroup ant colony (MACO, Eq. 12–14).

All ants of an iteration build their tours together, one construction step at a time. Ants
start at the problem's first target. ``groups = 1`` is plain ACS.

**Two paths, one algorithm** (the choice of path):

* *numpy* (``candidates = None``, and every problem below ``candidates_min_n`` targets): each
  of the ``n − 1`` steps is one set of numpy operations on (ants, n) arrays; pheromone and
  heuristic are full (n, n) matrices; the local search is the exact best-improvement 2-opt +
  Or-opt of :mod:`swarmplan.tour.search.local_search`, O(n²) per applied move. The ``paper``
  preset always takes it (the study numbers of docs/ordering.md are unchanged, bit for bit).
* *candidate lists* (``candidates = k``): what ACS implementations do at scale. Each ant
  chooses among the k nearest unblocked targets of its position
  (:mod:`swarmplan.tour.search.neighbours`), pheromone is stored on those (n, k) edge slots only
  (O(n·k)), construction is compiled (:mod:`swarmplan.tour.colony.candidate_acs`) and the local
  search is neighbour-list 2-opt + Or-opt with don't-look bits, optionally sequential 3-opt and
  Lin–Kernighan chains of them (:mod:`swarmplan.tour.search.neighbour_search`), all with numba.
  From :data:`REFERENCE_MIN_N` (200) targets on, an ant's search starts only from the targets
  whose tour neighbours differ from the best tour so far: at 500–1000 targets that halves the
  time per iteration for the same quality (0.14–0.20 % above LKH-3 either way); below it costs
  reliability (the first version of scenes/pillars24.toml: 87 % instead of 100 % of runs at the
  best known tour, the current one: 100 % either way; 150 generated targets: 2 of 80 runs more
  than 0.2 % above LKH instead of 0 of 80, the worst 0.26 % instead of 0.11 %) for a saving
  that matters little there (1.7× per iteration).

The ``tuned`` preset takes the candidate path from 50 targets on (k = 12, 3-opt, chains of up
to 5): below that the numpy path is fast (0.2–0.6 s) and needs no compiler start-up (importing
numba and loading its cached kernels costs ≈ 0.4 s per process); above it the numpy local
search grows as n³ (150 targets: 18 s where the candidate path takes 0.4–1 s; 1000 targets:
4–9 s, 0.14–0.20 % above LKH-3's tour). Measured with
``scripts/bench_scale.py`` and ``scripts/bench_order.py --reliability [--candidates]``. Blocked
pairs stay exact on both paths: they are never candidates, have η = 0, and a tour that uses one
has length ``inf`` and is never returned (:class:`InfeasibleError` when no ant finds another).

Where it lives (the sub-package :mod:`swarmplan.tour.colony`): the settings and presets in
:mod:`~swarmplan.tour.colony.maco_settings`, the numpy colony (construction, local search, Eq. 14
increments) in :mod:`~swarmplan.tour.colony.dense_colony`, the candidate-list colony in
:mod:`~swarmplan.tour.colony.candidate_colony`, τ0 and the global update (Eq. 11, 13) in
:mod:`~swarmplan.tour.colony.pheromone`; here the solve loop, the groups' bests (Eq. 12) and
their random exchange.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from swarmplan.errors import InfeasibleError
from swarmplan.tour.colony.candidate_colony import REFERENCE_MIN_N, _CandidateColony
from swarmplan.tour.colony.dense_colony import _DenseColony
from swarmplan.tour.colony.maco_settings import PRESETS, MacoSettings
from swarmplan.tour.colony.pheromone import _Trails
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult

__all__ = ["PRESETS", "REFERENCE_MIN_N", "MacoSettings", "solve_maco"]


def solve_maco(
    problem: TourProblem,
    settings: MacoSettings | None = None,
    seed: int | None = 0,
    progress: object = None,
    on_improve: Callable[[int, np.ndarray, float], None] | None = None,
) -> TourResult:
    """Run ACS/MACO and return the best tour found.

    Args:
        problem: The tour problem.
        settings: Parameters (default: the ``paper`` preset with one group).
        seed: Seed of ``np.random.default_rng``; the run is reproducible from it.
        progress: Optional callable ``progress(iteration, best_length_m)`` called every iteration.
        on_improve: Optional ``on_improve(iteration, order, length_m)`` called whenever the best
            tour improves (for live viewers; it never feeds back).

    Returns:
        The best tour, its length [m], the best-so-far history per iteration [m] and the
        iteration at which the final best was found.

    Raises:
        InfeasibleError: When the problem is provably infeasible (a target without enough
            unblocked neighbours, disconnected targets) or no ant found a feasible tour.
    """
    s = settings or MacoSettings()
    start_time = time.perf_counter()
    problem.check_feasible()
    rng = np.random.default_rng(seed)
    if problem.n <= 2:
        return _trivial_result(problem, s, seed)
    colony = _colony(problem, s)
    trails = _Trails(problem, s, colony.shape)
    group_of_ant = np.arange(s.ants) // (s.ants // s.groups)
    group_index = trails.rows(group_of_ant)
    best_order = None
    best_length = np.inf
    best_iteration = 0
    history = np.empty(s.iterations)
    it = -1
    for it in range(s.iterations):
        orders, lengths = _ant_tours(problem, s, colony, trails, rng, group_index, best_order)
        elite_orders, elite_lengths = _group_bests(orders, lengths, group_of_ant, s.groups)
        if s.groups >= 2 and s.exchange != "none":
            _exchange(problem, rng, s.exchange, elite_orders, elite_lengths)
        k_best = _new_best(elite_lengths, best_length, best_order is None)
        if k_best is not None:
            best_length = float(elite_lengths[k_best])
            best_order = elite_orders[k_best].copy()
            if on_improve is not None and np.isfinite(best_length):
                on_improve(it + 1, problem.canonical(best_order), best_length)
            best_iteration = it + 1
        history[it] = best_length
        dep_orders, dep_lengths = _depositors(
            s, elite_orders, elite_lengths, best_order, best_length
        )
        trails.update(colony.increments(dep_orders, dep_lengths, orders, lengths, group_of_ant))
        if progress is not None:
            progress(it + 1, best_length)  # type: ignore[operator]
        stalled = it + 1 - best_iteration  # iterations since the best improved
        if s.patience is not None and best_order is not None and stalled >= s.patience:
            break
    if best_order is None:
        raise _no_tour(problem, it + 1)
    return TourResult(
        solver="maco",
        order=problem.canonical(best_order),
        length=best_length,
        history=history[: it + 1],
        best_iteration=best_iteration,
        time_s=time.perf_counter() - start_time,
        seed=seed,
        info=s.to_dict(),
    )


def _trivial_result(problem: TourProblem, s: MacoSettings, seed: int | None) -> TourResult:
    """The only tour of one or two targets, as if every iteration had found it."""
    first = problem.first
    order = np.array([first] + [k for k in range(problem.n) if k != first])
    length = problem.tour_length(order)
    return TourResult(
        "maco", order, length, np.full(s.iterations, length), 1, 0.0, seed, info=s.to_dict()
    )


def _ant_tours(
    problem: TourProblem,
    s: MacoSettings,
    colony: _DenseColony | _CandidateColony,
    trails: _Trails,
    rng: np.random.Generator,
    group_index: np.ndarray,
    best_order: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """One iteration's tours: draw ζ (and β), build every ant's tour, improve the best ones.

    Returns:
        ``(orders, lengths)``: (m, n) tours from ``problem.first`` and their lengths (m,) [m].
    """
    zeta = float(rng.random()) if s.zeta is None else s.zeta
    beta = (1.0 - zeta) if s.beta is None else s.beta
    tau_build = trails.for_construction()
    orders = colony.construct(rng, tau_build, group_index, zeta, beta, trails.tau0)
    lengths = problem.tour_lengths(orders)
    if s.local_search:
        colony.improve(orders, lengths, s.groups, s.local_search_ants, best_order)
    return orders, lengths


def _new_best(elite_lengths: np.ndarray, best_length: float, none_yet: bool) -> int | None:
    """The group whose best tour becomes the run's best, or ``None``.

    It must be shorter by more than a relative 1e-12, or be the first feasible tour when the
    run has none yet (``none_yet``); lengths in [m].
    """
    k_best = int(np.argmin(elite_lengths))
    if elite_lengths[k_best] < best_length - 1e-12 * max(best_length, 1e-300) or (
        none_yet and np.isfinite(elite_lengths[k_best])
    ):
        return k_best
    return None


def _depositors(
    s: MacoSettings,
    elite_orders: np.ndarray,
    elite_lengths: np.ndarray,
    best_order: np.ndarray | None,
    best_length: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The tour each group deposits on (``elite``): its iteration best, or the run's best."""
    if s.elite == "best_so_far" and best_order is not None:
        g = len(elite_lengths)
        return np.repeat(best_order[None], g, axis=0), np.full(g, best_length)
    return elite_orders, elite_lengths


def _no_tour(problem: TourProblem, iterations: int) -> InfeasibleError:
    """The error when no ant found a collision-free tour in ``iterations`` iterations."""
    return InfeasibleError(
        f"no ant found a collision-free tour in {iterations} iterations "
        f"({len(problem.blocked)} blocked pairs); try --solver exact to prove whether one "
        "exists"
    )


def _colony(problem: TourProblem, s: MacoSettings) -> _DenseColony | _CandidateColony:
    """The path for this problem size (module docstring: the choice of path)."""
    if s.candidates is not None and problem.n >= s.candidates_min_n:
        return _CandidateColony(problem, s)
    return _DenseColony(problem, s)


def _group_bests(
    orders: np.ndarray, lengths: np.ndarray, group_of_ant: np.ndarray, g: int
) -> tuple[np.ndarray, np.ndarray]:
    """Each group's iteration-best tour (Eq. 12): copies of its (g, n) orders and (g,) lengths [m].

    The ants of a group are consecutive (``group_of_ant``), |T_ant| / g of them.
    """
    per = len(lengths) // g
    grouped = lengths.reshape(g, per)
    idx = np.argmin(grouped, axis=1) + np.arange(g) * per
    return orders[idx].copy(), lengths[idx].copy()


def _exchange(
    problem: TourProblem,
    rng: np.random.Generator,
    mode: str,
    elite_orders: np.ndarray,
    elite_lengths: np.ndarray,
) -> None:
    """The random exchange between the groups' best tours (``exchange``), in place.

    Args:
        problem: The tour problem.
        rng: The run's generator.
        mode: ``"swap"``: in each group's tour two random targets other than the first trade
            places, kept when not longer; ``"adopt"``: each group takes a random other group's
            tour when that one is shorter.
        elite_orders: The groups' best tours (g, n); changed in place.
        elite_lengths: Their lengths (g,) [m]; changed in place.
    """
    g, n = elite_orders.shape
    if mode == "swap":
        if n < 3:
            return
        a = rng.integers(1, n, size=g)
        b = rng.integers(1, n - 1, size=g)
        b = b + (b >= a)  # two distinct positions, never the fixed first
        pos = np.stack([a, b], axis=1)
        trial = elite_orders.copy()
        rows = np.arange(g)
        trial[rows, pos[:, 0]], trial[rows, pos[:, 1]] = (
            elite_orders[rows, pos[:, 1]],
            elite_orders[rows, pos[:, 0]],
        )
        trial_lengths = problem.tour_lengths(trial)
        keep = trial_lengths <= elite_lengths
        elite_orders[keep] = trial[keep]
        elite_lengths[keep] = trial_lengths[keep]
    else:  # adopt
        partner = (np.arange(g) + rng.integers(1, g, size=g)) % g
        better = elite_lengths[partner] < elite_lengths
        new_orders = np.where(better[:, None], elite_orders[partner], elite_orders)
        new_lengths = np.where(better, elite_lengths[partner], elite_lengths)
        elite_orders[:] = new_orders
        elite_lengths[:] = new_lengths
