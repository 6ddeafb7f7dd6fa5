"""Parameters of one ACS/MACO run: :class:`MacoSettings`, its presets and its choices.

The solver that reads them is :func:`swarmplan.tour.colony.maco.solve_maco`.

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
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Literal

from swarmplan.errors import InputError

PheromoneModel = Literal["shared", "per_group"]
Merge = Literal["geometric", "arithmetic"]
Deposit = Literal["best", "ants"]
Elite = Literal["iteration", "best_so_far"]
Exchange = Literal["swap", "adopt", "none"]
Evaporate = Literal["all", "deposited"]
Preset = Literal["paper", "tuned"]

PRESETS: tuple[str, ...] = ("paper", "tuned")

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
            local search are the compiled ones (:mod:`swarmplan.tour.colony.candidate_acs`,
            :mod:`swarmplan.tour.search.neighbour_search`); ``None``: every target, the
            paper's Eq. 7 on full (n, n) matrices in numpy.
        candidates_min_n: Use candidate lists only from this many targets on; smaller problems
            take the numpy path (:mod:`swarmplan.tour.colony.maco`: the choice of path).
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
        harder ones (docs/ordering.md): 100, 98 and 100 of 100 runs reached the optimum or
        best known tour; on 150–1000 generated targets within 0.21 % of LKH-3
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
