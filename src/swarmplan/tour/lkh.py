"""LKH-3 (Helsgaun's Lin–Kernighan heuristic, through ``elkai``): a reference tour at scale.

The exact solver stops at 18 targets; beyond that, LKH-3 is the standard yardstick (it finds
optimal tours of instances with thousands of nodes in seconds to minutes). :func:`solve_lkh`
wraps it with care, because elkai passes a matrix to a C library that is easy to misuse:

* **Integer weights.** LKH works on integers: lengths are rounded to micrometres (``1e-6 m``
  per unit), or to a coarser unit when the longest unblocked pair would exceed
  :data:`MAX_FINITE_WEIGHT` (scenes larger than 1 m). The returned length is recomputed from
  the problem's own lengths [m], so rounding only matters when two tours differ by less than
  ``n`` units.
* **A weight ceiling.** LKH multiplies every weight by its ``PRECISION`` (100) in 32-bit
  integers, and elkai parses weights as 32-bit floats: a weight above 21 474 836 aborts the
  whole process (measured: ``Assertion `Gain % Precision == 0' failed``, at 2.2e7 but not
  at 2e7), and integers above 2^24 are rounded. Every weight here stays at or below
  :data:`BLOCKED_WEIGHT` = 1e7.
* **Blocked pairs are refused, not priced.** There is no "forbidden edge" in the TSPLIB
  format (and elkai's in-memory reader cannot read a ``FIXED_EDGES_SECTION``), so a blocked
  pair gets :data:`BLOCKED_WEIGHT`, ten times the longest unblocked pair, more than any tour
  of up to ten targets and far more than LKH's moves ever trade; the returned tour is then
  checked against the true lengths. A tour that still uses a blocked pair is never
  returned: LKH is run once more with another seed, then :class:`InfeasibleError` is raised.
* **Open tours** (``closed = False``, fixed ``first``) become closed ones with a dummy node:
  0 to ``first``, :data:`BLOCKED_WEIGHT` to every other target, so the dummy sits between
  ``first`` and the last target; the tour is cut there (a tour whose dummy is not next to
  ``first`` is treated like one that uses a blocked pair).
* **Seeds.** LKH's ``SEED = 0`` means "from the clock"; ``seed`` is mapped to ``seed + 1``
  (mod 2^32 − 1), so every run is reproducible.
* elkai's public ``DistanceMatrix.solve_tsp`` takes only ``runs`` and checks the matrix in
  Python (seconds at 1000 targets); this module writes the TSPLIB text itself and calls the
  same entry point, ``elkai._elkai.solve_problem``, with ``SEED`` and ``MAX_TRIALS``.

Measured (2 shared cores): on the generated arm scenes of ``scripts/bench_scale.py``, 150
targets take 0.25–1.3 s with 10 runs and 1000 targets 5.5–7 s with 1 run; on 1000 uniform
random points 15 s with 1 run and 61 s with 10 (the first run's subgradient ascent dominates,
and further runs rarely improve at that size).

elkai ships LKH, which its author releases for non-commercial use only (see elkai's LICENSE);
it is an optional extra: ``pip install 'swarmplan[lkh]'``.
"""

from __future__ import annotations

import time
from types import ModuleType

import numpy as np

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult

BLOCKED_WEIGHT = 10_000_000
"""LKH weight of a blocked pair (and of the open tour's dummy edges but one) [weight units]."""

MAX_FINITE_WEIGHT = 1_000_000
"""Largest weight of an unblocked pair [weight units]: a tenth of :data:`BLOCKED_WEIGHT`."""

LKH_WEIGHT_LIMIT = 2**24
"""No weight may exceed this: exact in elkai's 32-bit float parsing, and 100× it fits LKH's
32-bit costs (21 474 836 would abort the process)."""

MICROMETRE = 1e-6
"""Default weight unit [m]."""

MAX_LKH_NODES = 20_000
"""elkai's LKH refuses larger explicit matrices (``MaxMatrixDimension``)."""

INSTALL_HINT = "pip install 'swarmplan[lkh]'"


def _elkai() -> ModuleType:
    """The compiled module of elkai, or an :class:`InputError` saying how to install it."""
    try:
        from elkai import _elkai
    except ImportError:
        raise InputError(
            f"the lkh solver needs elkai, which is not installed: {INSTALL_HINT}"
        ) from None
    if not hasattr(_elkai, "solve_problem"):
        raise InputError(f"the lkh solver needs elkai >= 2.0.1: {INSTALL_HINT}")
    return _elkai


def lkh_available() -> bool:
    """Whether elkai (LKH-3) can be imported."""
    try:
        _elkai()
    except InputError:
        return False
    return True


def lkh_weights(problem: TourProblem) -> tuple[np.ndarray, float]:
    """The integer weight matrix LKH solves, and the length of one weight unit [m].

    Returns:
        ``(weights, unit)``: int64 matrix (n, n) for a closed tour, (n + 1, n + 1) with the
        dummy node last for an open one; blocked pairs and the dummy's edges to targets other
        than ``first`` are :data:`BLOCKED_WEIGHT`.
    """
    d = problem.lengths
    n = problem.n
    finite = problem.finite
    longest = float(d[finite].max()) if finite.any() else 0.0
    unit = max(MICROMETRE, longest / MAX_FINITE_WEIGHT)
    w = np.full((n, n), BLOCKED_WEIGHT, dtype=np.int64)
    w[finite] = np.minimum(np.rint(d[finite] / unit), MAX_FINITE_WEIGHT).astype(np.int64)
    np.fill_diagonal(w, 0)
    if not problem.closed:
        w = np.pad(w, ((0, 1), (0, 1)), constant_values=BLOCKED_WEIGHT)
        w[n, n] = 0
        w[n, problem.first] = w[problem.first, n] = 0
    assert int(w.max()) <= LKH_WEIGHT_LIMIT
    return w, unit


def _tsplib(weights: np.ndarray) -> str:
    """The TSPLIB text of a full integer matrix [weight units], as LKH reads it from stdin."""
    rows = "\n".join(" ".join(map(str, row)) for row in weights.tolist())
    return (
        f"TYPE : TSP\nDIMENSION : {len(weights)}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        f"EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n{rows}\nEOF\n"
    )


def _parameters(runs: int, seed: int, max_trials: int | None, time_limit_s: float | None) -> str:
    """LKH's parameter text: ``RUNS``, ``SEED`` (``seed + 1``, never 0) and the optional limits.

    Args:
        runs: LKH ``RUNS``.
        seed: Seed >= 0 (mapped to ``seed mod (2^32 − 1) + 1``: LKH's 0 means the clock).
        max_trials: LKH ``MAX_TRIALS`` per run, or ``None`` for LKH's default.
        time_limit_s: LKH ``TOTAL_TIME_LIMIT`` [s], or ``None``.
    """
    lines = [f"RUNS = {runs}", f"SEED = {seed % (2**32 - 1) + 1}", "PROBLEM_FILE = :stdin:"]
    if max_trials is not None:
        lines.append(f"MAX_TRIALS = {max_trials}")
    if time_limit_s is not None:
        lines.append(f"TOTAL_TIME_LIMIT = {time_limit_s:g}")
    return "\n".join(lines) + "\n"


def _order_from_cycle(problem: TourProblem, cycle: np.ndarray) -> np.ndarray | None:
    """The targets' visiting order from LKH's cycle, or ``None`` if the dummy is misplaced."""
    n = problem.n
    if problem.closed:
        return np.roll(cycle, -int(np.nonzero(cycle == problem.first)[0][0]))
    seq = np.roll(cycle, -int(np.nonzero(cycle == n)[0][0]))[1:]  # dummy removed
    if seq[0] == problem.first:
        return seq
    if seq[-1] == problem.first:
        return seq[::-1].copy()
    return None


def solve_lkh(
    problem: TourProblem,
    *,
    runs: int = 10,
    seed: int = 0,
    max_trials: int | None = None,
    time_limit_s: float | None = None,
) -> TourResult:
    """Solve with LKH-3 (through elkai); the tour never uses a blocked pair.

    Args:
        problem: The tour problem (at most :data:`MAX_LKH_NODES` − 1 targets).
        runs: LKH ``RUNS``: independent Lin–Kernighan runs, the best is kept.
        seed: Seed (any integer >= 0; LKH gets ``seed + 1``); the run is reproducible.
        max_trials: LKH ``MAX_TRIALS`` per run (default: the number of nodes).
        time_limit_s: LKH ``TOTAL_TIME_LIMIT`` [s] (checked between runs).

    Returns:
        The tour (solver ``"lkh"``, canonical order, length [m] from the problem's own lengths,
        ``optimal=False``); ``info`` holds the weight unit [m], LKH's integer length, the runs
        and the attempts.

    Raises:
        InputError: elkai is not installed (the message says how to install it), or the
            problem is too large, or bad ``runs``/``seed``.
        InfeasibleError: A simple necessary condition fails (:meth:`TourProblem.
            check_feasible`), or LKH's tour uses a blocked pair in both attempts (no
            collision-free tour is likely to exist; the exact solver proves it for ≤ 18).
    """
    _check_runs_seed(runs, seed)
    start = time.perf_counter()
    module = _elkai()
    problem.check_feasible()
    n = problem.n
    if n + (not problem.closed) >= MAX_LKH_NODES:
        raise InputError(f"the lkh solver handles fewer than {MAX_LKH_NODES} targets, got {n}")
    info = {"runs": runs, "max_trials": max_trials, "time_limit_s": time_limit_s}
    if n + (not problem.closed) < 5:  # LKH needs ≥ 3 nodes; tiny cases are enumerated
        from swarmplan.tour.exact import solve_exact

        exact = solve_exact(problem)
        return TourResult(
            "lkh", exact.order, exact.length, exact.history, 0, time.perf_counter() - start,
            seed=int(seed), info={**info, "enumerated": True},
        )  # fmt: skip
    weights, unit = lkh_weights(problem)
    found = _feasible_tour(module, problem, weights, runs, int(seed), max_trials, time_limit_s)
    if found is None:
        raise InfeasibleError(
            f"LKH found no collision-free tour through all {n} targets in two attempts "
            f"({len(problem.blocked)} blocked pairs): every tour it reached uses a blocked "
            "pair, so none is likely to exist; --solver exact proves it for up to 18 targets"
        )
    order, length, lkh_units, attempts = found
    return TourResult(
        solver="lkh",
        order=order,
        length=length,
        history=np.array([length]),
        best_iteration=0,
        time_s=time.perf_counter() - start,
        seed=int(seed),
        info={**info, "weight_unit_m": unit, "lkh_length": lkh_units, "attempts": attempts},
    )


def _check_runs_seed(runs: int, seed: int) -> None:
    """Refuse a ``runs`` below 1 or a negative ``seed`` (:class:`InputError`)."""
    if not (isinstance(runs, int) and runs >= 1):
        raise InputError(f"runs must be an integer >= 1, got {runs!r}")
    if not (isinstance(seed, int | np.integer) and seed >= 0):
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")


def _feasible_tour(
    module: ModuleType,
    problem: TourProblem,
    weights: np.ndarray,
    runs: int,
    seed: int,
    max_trials: int | None,
    time_limit_s: float | None,
) -> tuple[np.ndarray, float, int, int] | None:
    """LKH's tour that uses no blocked pair, in at most two attempts (seeds ``seed``, ``seed + 1``).

    Returns:
        ``(order, length, lkh_length, attempts)``: the canonical order, its length [m] from the
        problem's own lengths, LKH's length [weight units] and the attempts taken; ``None`` when
        both tours use a blocked pair (or misplace the open tour's dummy).
    """
    text = _tsplib(weights)
    for attempt in range(2):
        params = _parameters(runs, seed + attempt, max_trials, time_limit_s)
        cycle = _solve_cycle(module, params, text, len(weights))
        order = _order_from_cycle(problem, cycle)
        if order is None:
            continue
        order = problem.canonical(order)
        length = problem.tour_length(order)
        if np.isfinite(length):
            assert problem.is_tour(order)
            return order, length, int(weights[cycle, np.roll(cycle, -1)].sum()), attempt + 1
    return None


def _solve_cycle(module: ModuleType, params: str, text: str, nodes: int) -> np.ndarray:
    """One LKH call: the cycle through all ``nodes`` nodes, 0-based.

    Raises:
        RuntimeError: LKH failed, or returned something that is not a permutation.
    """
    try:
        cycle = np.asarray(module.solve_problem(params, text), dtype=int) - 1
    except SystemError as exc:  # LKH's error path returns without a Python exception
        raise RuntimeError(f"LKH failed on a {nodes}-node problem: {exc}") from None
    if cycle.shape != (nodes,) or not np.array_equal(np.sort(cycle), np.arange(nodes)):
        raise RuntimeError(f"LKH returned a tour that is not a permutation ({len(cycle)})")
    return cycle


REFERENCE_MISSING = (
    "LKH-3 gives the reference beyond the exact solver's reach; "
    "install it with pip install 'swarmplan[lkh]'"
)
"""Why a heuristic tour has no reference length (elkai missing, or LKH found no tour)."""


REFERENCE_MANY_RUNS_MAX = 200
"""Largest number of targets whose reference tour takes 10 LKH runs (1 run above)."""


def reference_runs(n: int) -> int:
    """LKH ``RUNS`` of a reference tour: 10 up to :data:`REFERENCE_MANY_RUNS_MAX` targets, 1 above.

    Decision: at 500 uniform random targets (the hardening test's scene) 1, 2, 3 and 10 runs
    gave the same length, in 1.8, 4.0, 6.5 and 20.4 s (2026-12-21); at 1000, 5–15 s for 1 run.
    """
    return 10 if n <= REFERENCE_MANY_RUNS_MAX else 1


def reference_length(
    problem: TourProblem, *, runs: int | None = None, seed: int = 0
) -> float | None:
    """LKH's tour length [m] as a reference for heuristic results, or ``None``.

    ``None`` when elkai is not installed or LKH finds no collision-free tour (a reference is
    extra information: it never fails the caller). Costs as much as :func:`solve_lkh`
    (about a second at 150 targets with the default :func:`reference_runs`).
    """
    if not lkh_available():
        return None
    try:
        runs = reference_runs(problem.n) if runs is None else runs
        return solve_lkh(problem, runs=runs, seed=seed).length
    except InfeasibleError:
        return None
