"""Ant colony system (ACS, the paper's Eq. 6–11) and multigroup ant colony (MACO, Eq. 12–14).

All ants of an iteration build their tours together, one construction step at a time. Ants
start at the problem's first target. ``groups = 1`` is plain ACS.

**Two paths, one algorithm** (the choice of path):

* *numpy* (``candidates = None``, and every problem below ``candidates_min_n`` targets): each
  of the ``n − 1`` steps is one set of numpy operations on (ants, n) arrays; pheromone and
  heuristic are full (n, n) matrices; the local search is the exact best-improvement 2-opt +
  Or-opt of :mod:`swarmplan.tour.local_search`, O(n²) per applied move. The ``paper`` preset
  always takes it (the study numbers of docs/ordering.md are unchanged, bit for bit).
* *candidate lists* (``candidates = k``): what ACS implementations do at scale. Each ant
  chooses among the k nearest unblocked targets of its position (:mod:`swarmplan.tour.
  neighbours`), pheromone is stored on those (n, k) edge slots only (O(n·k)), construction is
  compiled (:mod:`swarmplan.tour.candidate_acs`) and the local search is neighbour-list 2-opt
  + Or-opt with don't-look bits, optionally sequential 3-opt and Lin–Kernighan chains of them
  (:mod:`swarmplan.tour.neighbour_search`), all with numba. From :data:`REFERENCE_MIN_N`
  (200) targets on, an ant's search starts only from the targets whose tour neighbours differ
  from the best tour so far: at 500–1000 targets that halves the time per iteration for the
  same quality (0.14–0.20 % above LKH-3 either way); below it costs reliability
  (scenes/pillars24.toml: 87 % instead of 100 % of runs at the best known tour; 150 generated
  targets: 2 of 80 runs more than 0.2 % above LKH instead of 0 of 80, the worst 0.26 % instead
  of 0.11 %) for a saving that matters little there (1.7× per iteration).

The ``tuned`` preset takes the candidate path from 50 targets on (k = 12, 3-opt, chains of up
to 5): below that the numpy path is fast (0.2–0.6 s) and needs no compiler start-up (importing
numba and loading its cached kernels costs ≈ 0.4 s per process); above it the numpy local
search grows as n³ (150 targets: 18 s where the candidate path takes 0.4–1 s; 1000 targets:
4–9 s, 0.14–0.20 % above LKH-3's tour). Measured with
``scripts/bench_scale.py`` and ``scripts/bench_order.py --reliability [--candidates]``. Blocked
pairs stay exact on both paths: they are never candidates, have η = 0, and a tour that uses one
has length ``inf`` and is never returned (:class:`InfeasibleError` when no ant finds another).

Construction (Eq. 7–10): ant at node ``a`` moves to an unvisited ``k`` with probability
∝ τ(a, k)^ζ · η(a, k)^β, η = 1/d (Eq. 9), by roulette wheel (Eq. 8, 10); with probability ``q0``
it takes the arg-max instead (ACS's pseudo-random proportional rule; ``q0 = 0`` in the paper
preset, whose Eq. 7 is pure roulette). Blocked pairs have η = 0 and are never chosen. An ant
whose remaining targets are all blocked from its position is *stuck*: it completes its
permutation through blocked pairs, so its length is ``inf`` and it never deposits. If the
weights of all feasible moves underflow to zero, the ant picks uniformly among them.

Decisions where the paper is vague (each switchable in :class:`MacoSettings`):

* ``pheromone`` — the per-group pheromone. ``"shared"`` (default): one pheromone matrix for
  all groups; each group *d* forms its increment Δτ_Gd from its best tour (Eq. 14) and Eq. 13
  merges them into the global pool. ``"per_group"``: each group also keeps its own matrix τ_d,
  updated by Eq. 11 with its own best, and builds its tours on √(τ_d · τ), the geometric mean of
  its own trail and the shared pool (which is still updated by Eq. 13).
* ``merge`` — Eq. 13's ``"geometric"`` mean (as printed: Π_d Δτ_Gd^(1/g), which is non-zero only
  on edges that lie on *every* group's best tour, so only the groups' consensus is reinforced),
  or the ``"arithmetic"`` mean (every group's best tour is reinforced, 1/g as much).
* ``deposit`` — Eq. 14's increment on the best tour's edges: ``"best"`` (default) Q / L_best of
  the group's best tour (as in Eq. 11); ``"ants"``: Σ Q / L_m over the group's ants *m* whose
  tour also uses that edge (our reading of Eq. 14's sum over ants).
* ``elite`` — which tour deposits: each group's ``"iteration"`` best (the paper: "L_best ... the
  optimal path found in the current iteration") or the run's ``"best_so_far"`` (classic ACS).
* ``exchange`` — the "random exchange" of the groups' best-tour nodes (only when g ≥ 2):
  ``"swap"`` (default): in each group's iteration-best tour two random targets (never the fixed
  first) exchange places, and the result is kept when it is not longer; ``"adopt"``: each group
  compares its best with a random other group's best and takes it when that one is shorter;
  ``"none"``.
* ``evaporate`` — Eq. 11/13 as printed evaporate ``"all"`` edges each iteration; ACS proper
  evaporates only the deposited (``"deposited"``) edges.

Other fixed choices: Q = 1 with lengths in metres (Q only scales τ, which a common exponent
cancels), τ0 = Q / L_nn for the paper rule and 1 / (n · L_nn) for ACS with local update, where
L_nn is the nearest-neighbour tour length (or n · mean feasible pair length when that tour is
blocked); τ never drops below τ0 · 1e-100 (guards against underflow when ρ → 1). The ACS local
update τ ← (1 − ξ) τ + ξ τ0 is applied once per step to the edges the ants just took (an edge
taken by several ants in the same step is updated once); it acts on this iteration's working
copy of the pheromone, so it spreads the ants of one iteration while the pool itself changes
only through the global update.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import Literal

import numpy as np

from swarmplan.errors import InfeasibleError, InputError
from swarmplan.tour.local_search import nearest_neighbour, search_matrix, two_opt_batch
from swarmplan.tour.problem import TourProblem
from swarmplan.tour.result import TourResult

PheromoneModel = Literal["shared", "per_group"]
Merge = Literal["geometric", "arithmetic"]
Deposit = Literal["best", "ants"]
Elite = Literal["iteration", "best_so_far"]
Exchange = Literal["swap", "adopt", "none"]
Evaporate = Literal["all", "deposited"]
Preset = Literal["paper", "tuned"]

PRESETS: tuple[str, ...] = ("paper", "tuned")

REFERENCE_MIN_N = 200
"""From this many targets on, the candidate path's local search starts from the targets whose
tour neighbours differ from the best tour so far only (module docstring)."""
_CHOICES = {
    "pheromone": ("shared", "per_group"),
    "merge": ("geometric", "arithmetic"),
    "deposit": ("best", "ants"),
    "elite": ("iteration", "best_so_far"),
    "exchange": ("swap", "adopt", "none"),
    "evaporate": ("all", "deposited"),
}


@dataclass(frozen=True)
class MacoSettings:
    """Parameters of one ACS/MACO run (defaults are the paper's Section 7.1).

    Attributes:
        ants: Ants per iteration, |T_ant|, split into ``groups`` groups of |T_ant|/g (Eq. 12).
        iterations: Number of iterations.
        groups: Number of groups g (1 = plain ACS).
        rho: Evaporation rate ρ of the global update (Eq. 11, 13), in (0, 1].
        zeta: Pheromone exponent ζ; ``None`` draws ζ ~ U[0, 1] every iteration.
        beta: Heuristic exponent β; ``None`` uses β = 1 − ζ.
        q0: Probability of the greedy arg-max move (ACS pseudo-random proportional rule).
        xi: ACS local-update rate ξ (0 = no local update).
        local_search: Improve each group's best ``local_search_ants`` tours of the iteration
            with 2-opt + Or-opt.
        local_search_ants: How many of each group's best tours the local search improves.
        pheromone: Per-group pheromone model (module docstring).
        merge: How Eq. 13 merges the groups' increments.
        deposit: Eq. 14's increment rule.
        elite: Which tour deposits pheromone.
        exchange: The "random exchange" between groups' best tours.
        evaporate: Which edges evaporate in the global update.
        patience: Stop once the best tour has not improved for this many iterations
            (``None``: always run every iteration); the history is then shorter.
        candidates: ``k``: ants choose among each target's k nearest unblocked targets
            (ACS candidate lists), pheromone is kept on those edges only, and construction and
            local search are the compiled ones (:mod:`swarmplan.tour.candidate_acs`,
            :mod:`swarmplan.tour.neighbour_search`); ``None``: every target, the paper's Eq. 7
            on full (n, n) matrices in numpy.
        candidates_min_n: Use candidate lists only from this many targets on; smaller problems
            take the numpy path (module docstring: the choice of path).
        three_opt: On the candidate-list path, the local search also tries sequential 3-opt
            moves (ignored by the numpy path, whose search is 2-opt + Or-opt).
        lk_depth: With ``three_opt``: chain up to this many 3-opt moves Lin–Kernighan style
            when no single move improves (1: none).
    """

    ants: int = 120
    iterations: int = 1000
    groups: int = 1
    rho: float = 0.4
    zeta: float | None = None
    beta: float | None = None
    q0: float = 0.0
    xi: float = 0.0
    local_search: bool = False
    local_search_ants: int = 1
    pheromone: PheromoneModel = "shared"
    merge: Merge = "geometric"
    deposit: Deposit = "best"
    elite: Elite = "iteration"
    exchange: Exchange = "swap"
    evaporate: Evaporate = "all"
    patience: int | None = None
    candidates: int | None = None
    candidates_min_n: int = 0
    three_opt: bool = False
    lk_depth: int = 1

    def __post_init__(self) -> None:
        if not (isinstance(self.groups, int) and self.groups >= 1):
            raise InputError(f"groups must be an integer >= 1, got {self.groups!r}")
        if not (isinstance(self.ants, int) and self.ants >= self.groups):
            raise InputError(f"ants must be an integer >= groups ({self.groups}), got {self.ants}")
        if self.ants % self.groups:
            raise InputError(
                f"ants ({self.ants}) must split evenly into {self.groups} groups (Eq. 12)"
            )
        if not (isinstance(self.iterations, int) and self.iterations >= 1):
            raise InputError(f"iterations must be an integer >= 1, got {self.iterations!r}")
        if not 0.0 < self.rho <= 1.0:
            raise InputError(f"rho must be in (0, 1], got {self.rho}")
        for name in ("zeta", "beta"):
            value = getattr(self, name)
            if value is not None and not 0.0 <= value <= 20.0:
                raise InputError(f"{name} must be in [0, 20], got {value}")
        if self.patience is not None and not (
            isinstance(self.patience, int) and self.patience >= 1
        ):
            raise InputError(f"patience must be an integer >= 1, got {self.patience!r}")
        if self.candidates is not None and not (
            isinstance(self.candidates, int) and self.candidates >= 2
        ):
            raise InputError(f"candidates must be an integer >= 2, got {self.candidates!r}")
        if not (isinstance(self.lk_depth, int) and self.lk_depth >= 1):
            raise InputError(f"lk_depth must be an integer >= 1, got {self.lk_depth!r}")
        if not (isinstance(self.candidates_min_n, int) and self.candidates_min_n >= 0):
            raise InputError(
                f"candidates_min_n must be an integer >= 0, got {self.candidates_min_n!r}"
            )
        if not 0.0 <= self.q0 <= 1.0 or not 0.0 <= self.xi <= 1.0:
            raise InputError(f"q0 and xi must be in [0, 1], got {self.q0}, {self.xi}")
        for name, choices in _CHOICES.items():
            if getattr(self, name) not in choices:
                raise InputError(
                    f"unknown {name} {getattr(self, name)!r}", field=name, choices=choices
                )

    @classmethod
    def preset(cls, name: str, **overrides: object) -> MacoSettings:
        """Named parameter sets, with keyword overrides.

        ``paper``: the paper's Section 7.1 (120 ants, 1000 iterations, ρ = 0.4, ζ ~ U[0, 1] per
        iteration, β = 1 − ζ, pure roulette, Eq. 13 merge), always on the numpy path.
        ``tuned``: ACS with ζ = 1, β = 5, q0 = 0.5, ρ = 0.1 on the best-so-far tour, local
        update ξ = 0.1, local search on every ant's tour, 8 ants, at most 200 iterations,
        stopping after 100 without improvement, one group; from 50 targets on with candidate
        lists of 12 and 2-opt + Or-opt + 3-opt with Lin–Kernighan chains of up to 5 moves,
        below on the numpy path with 2-opt + Or-opt. Measured on the paper scene and two
        harder ones (docs/ordering.md): every run of 100 reached the best known tour, within
        50 iterations; on 150–1000 generated targets within 0.21 % of LKH-3
        (``scripts/bench_scale.py``).

        Overrides that are ``None`` keep the preset's value (use :func:`dataclasses.replace` to
        set a field to ``None``).
        """
        if name == "paper":
            base = cls()
        elif name == "tuned":
            base = cls(
                ants=8,
                iterations=200,
                groups=1,
                rho=0.1,
                zeta=1.0,
                beta=5.0,
                q0=0.5,
                xi=0.1,
                local_search=True,
                local_search_ants=8,
                elite="best_so_far",
                exchange="adopt",
                evaporate="deposited",
                patience=100,
                candidates=12,
                candidates_min_n=50,
                three_opt=True,
                lk_depth=5,
            )
        else:
            raise InputError(f"unknown preset {name!r}", field="preset", choices=PRESETS)
        overrides = {k: v for k, v in overrides.items() if v is not None}
        if "groups" in overrides and "ants" not in overrides:
            g = int(overrides["groups"])  # type: ignore[arg-type]
            overrides["ants"] = -(-base.ants // g) * g  # round ants up to a multiple of g
        return replace(base, **overrides)  # type: ignore[arg-type]

    def to_dict(self) -> dict:
        """Plain dict of the settings (JSON-friendly)."""
        return asdict(self)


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
        The best tour, its length [m], the best-so-far history per iteration and the iteration
        at which the final best was found.

    Raises:
        InfeasibleError: When the problem is provably infeasible (a target without enough
            unblocked neighbours, disconnected targets) or no ant found a feasible tour.
    """
    s = settings or MacoSettings()
    start_time = time.perf_counter()
    problem.check_feasible()
    rng = np.random.default_rng(seed)
    n, g, m = problem.n, s.groups, s.ants
    first = problem.first
    if n <= 2:
        order = np.array([first] + [k for k in range(n) if k != first])
        length = problem.tour_length(order)
        return TourResult(
            "maco", order, length, np.full(s.iterations, length), 1, 0.0, seed, info=s.to_dict()
        )

    colony = _colony(problem, s)
    l_nn = _nn_length(problem)
    tau0 = (1.0 / (n * l_nn)) if s.xi > 0 else 1.0 / l_nn
    tau_floor = tau0 * 1e-100
    n_tau = g if s.pheromone == "per_group" else 1
    tau_shared = np.full(colony.shape, tau0)
    tau_group = np.full((n_tau, *colony.shape), tau0)
    group_of_ant = np.arange(m) // (m // g)
    group_index = group_of_ant if n_tau > 1 else np.zeros(m, dtype=int)

    best_order = None
    best_length = np.inf
    best_iteration = 0
    history = np.empty(s.iterations)
    it = -1
    for it in range(s.iterations):
        zeta = float(rng.random()) if s.zeta is None else s.zeta
        beta = (1.0 - zeta) if s.beta is None else s.beta
        if s.pheromone == "per_group":
            tau_build = np.sqrt(tau_group * tau_shared[None])
        else:
            tau_build = tau_shared[None].copy()  # local updates must not touch the pool
        orders = colony.construct(rng, tau_build, group_index, zeta, beta, tau0)
        lengths = problem.tour_lengths(orders)

        if s.local_search:
            colony.improve(orders, lengths, g, s.local_search_ants, best_order)
        elite_orders, elite_lengths = _group_bests(orders, lengths, group_of_ant, g)
        if g >= 2 and s.exchange != "none":
            _exchange(problem, rng, s.exchange, elite_orders, elite_lengths)

        k_best = int(np.argmin(elite_lengths))
        if elite_lengths[k_best] < best_length - 1e-12 * max(best_length, 1e-300) or (
            best_order is None and np.isfinite(elite_lengths[k_best])
        ):
            best_length = float(elite_lengths[k_best])
            best_order = elite_orders[k_best].copy()
            if on_improve is not None and np.isfinite(best_length):
                on_improve(it + 1, problem.canonical(best_order), best_length)
            best_iteration = it + 1
        history[it] = best_length

        if s.elite == "best_so_far" and best_order is not None:
            dep_orders = np.repeat(best_order[None], g, axis=0)
            dep_lengths = np.full(g, best_length)
        else:
            dep_orders, dep_lengths = elite_orders, elite_lengths
        increments = colony.increments(dep_orders, dep_lengths, orders, lengths, group_of_ant)
        merged = _merge(increments, s.merge)
        tau_shared = _update(tau_shared, merged, s.rho, s.evaporate, tau_floor)
        if s.pheromone == "per_group":
            for k in range(g):
                tau_group[k] = _update(tau_group[k], increments[k], s.rho, s.evaporate, tau_floor)
        if progress is not None:
            progress(it + 1, best_length)  # type: ignore[operator]
        if (
            s.patience is not None
            and best_order is not None
            and it + 1 - best_iteration >= (s.patience)
        ):
            break
    history = history[: it + 1]

    if best_order is None:
        raise InfeasibleError(
            f"no ant found a collision-free tour in {it + 1} iterations "
            f"({len(problem.blocked)} blocked pairs); try --solver exact to prove whether one "
            "exists"
        )
    return TourResult(
        solver="maco",
        order=problem.canonical(best_order),
        length=best_length,
        history=history,
        best_iteration=best_iteration,
        time_s=time.perf_counter() - start_time,
        seed=seed,
        info=s.to_dict(),
    )


def _colony(problem: TourProblem, s: MacoSettings) -> _DenseColony | _CandidateColony:
    """The path for this problem size (module docstring: the choice of path)."""
    if s.candidates is not None and problem.n >= s.candidates_min_n:
        return _CandidateColony(problem, s)
    return _DenseColony(problem, s)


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
        p = self.problem
        return _construct(
            rng, tau, self.log_eta, self.finite, p.first, group_index, zeta, beta, self.s, tau0
        )

    def improve(self, orders, lengths, g: int, k: int, best) -> None:
        _improve(self.problem, orders, lengths, None, g, k, self.search)

    def increments(self, dep_orders, dep_lengths, orders, lengths, group_of_ant) -> np.ndarray:
        return _increments(
            self.problem, dep_orders, dep_lengths, orders, lengths, group_of_ant, self.s
        )


class _CandidateColony:
    """The compiled path: candidate lists, pheromone on (n, k) slots, neighbour-list search."""

    def __init__(self, problem: TourProblem, s: MacoSettings) -> None:
        from swarmplan.tour.neighbour_search import search_scale
        from swarmplan.tour.neighbours import candidate_lists

        self.problem, self.s = problem, s
        self.lists = candidate_lists(problem, s.candidates or 2)
        with np.errstate(divide="ignore"):
            self.log_eta = -np.log(self.lists.lengths)  # padding: -inf, so η^β = 0
        self.shape = self.lists.neighbours.shape
        self._scale = search_scale(problem)
        self._beta = None
        self._eta_beta = None

    def construct(self, rng, tau, group_index, zeta, beta, tau0) -> np.ndarray:
        from swarmplan.tour.candidate_acs import construct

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
        from swarmplan.tour.neighbour_search import neighbour_two_opt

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
        from swarmplan.tour.candidate_acs import edge_slots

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


def _group_bests(
    orders: np.ndarray, lengths: np.ndarray, group_of_ant: np.ndarray, g: int
) -> tuple[np.ndarray, np.ndarray]:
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
