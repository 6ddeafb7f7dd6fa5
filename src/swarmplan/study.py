"""Repeated seeded MACO runs on an executor: the paper's statistical study (Figures 3–5).

A study is a list of :class:`RunSpec` (groups, run index, seed, settings). :func:`run_study`
submits them to any ``concurrent.futures``-style executor (a local process pool, or Dask's
``Client(address).get_executor()``) and hands every finished :class:`RunRecord` to a callback
as soon as it arrives, so the caller can append it to a file at once. :func:`summarise` and the
``plot_*`` functions turn records into the summary and the figures.

Seeds: run ``r`` of group count ``g`` with base seed ``s`` uses
``SeedSequence([s, g, r]).generate_state(1)[0]``, so every run is reproducible on its own and
independent of the executor and of the order in which runs finish.

Random parameters (Section 7.1, "ζ and ρ were randomly selected in each execution"): when asked,
each run draws ρ ~ U(0, 1] (the domain Eq. 6 allows) and one ζ ~ U[0, 1] kept for the whole run,
with β = 1 − ζ, from its own seed.
"""

from __future__ import annotations

import signal
import warnings
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, Future, as_completed
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.tour.colony.maco import MacoSettings, solve_maco
from swarmplan.tour.problem import TourProblem

PAPER_RESULTS_MM = {1: 2188.8189, 2: 2170.0261, 3: 2122.6391}
"""The paper's final lengths after 1000 iterations for g = 1, 2, 3 [mm] (Section 7.1)."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a study.

    Attributes:
        groups: Number of MACO groups.
        run: Run index within its group count (0-based).
        seed: Seed of the run's random generator.
        settings: MACO parameters (``groups`` already set).
        random_params: Whether ρ and ζ are drawn from the run's seed.
    """

    groups: int
    run: int
    seed: int
    settings: MacoSettings
    random_params: bool = False

    @property
    def key(self) -> tuple[int, int]:
        """``(groups, run)``: what identifies a run in ``runs.jsonl``."""
        return (self.groups, self.run)


@dataclass(frozen=True)
class RunRecord:
    """The outcome of one run (lengths in metres).

    Attributes:
        groups: Number of groups.
        run: Run index.
        seed: Seed used.
        length: Final best length [m].
        order: Best tour.
        history: Best-so-far length per iteration [m].
        best_iteration: Iteration at which the final best was found.
        time_s: Run time [s].
        rho: Evaporation rate used.
        zeta: Pheromone exponent used (``None``: drawn every iteration).
    """

    groups: int
    run: int
    seed: int
    length: float
    order: list[int]
    history: list[float]
    best_iteration: int
    time_s: float
    rho: float
    zeta: float | None

    @property
    def key(self) -> tuple[int, int]:
        """``(groups, run)``."""
        return (self.groups, self.run)

    def to_json(self, scale: float) -> dict[str, Any]:
        """JSON record with lengths in the scene unit (``scale`` metres per unit)."""
        d = asdict(self)
        d["length"] = self.length / scale
        d["history"] = [round(v / scale, 6) if np.isfinite(v) else None for v in self.history]
        return d

    @classmethod
    def from_json(
        cls, d: Any, scale: float, n_targets: int | None = None, first: int | None = None
    ) -> RunRecord:
        """Inverse of :meth:`to_json`, validating every field.

        Args:
            d: One parsed line of ``runs.jsonl``.
            scale: Metres per scene unit.
            n_targets: When given, ``order`` must visit each of this many targets once.
            first: When given, ``order`` must start at this target.

        Raises:
            ValueError: A record that is not a run of this study (a wrong type, an empty or
                non-finite history, a length that is not a positive finite number, an order
                that is not a tour); the caller drops it and runs it again.
        """
        if not isinstance(d, dict):
            raise ValueError("a record is a JSON object")
        fields = {k: d[k] for k in cls.__dataclass_fields__}
        for key in ("groups", "run", "seed", "best_iteration"):
            if not _is_int(fields[key]) or fields[key] < 0:
                raise ValueError(f"{key} must be an integer >= 0")
        length = _number(d["length"], "length")
        if not length > 0:
            raise ValueError("length must be positive")
        fields["length"] = length * scale
        history = d["history"]
        if not isinstance(history, list) or not history:
            raise ValueError("history must be a non-empty list")
        fields["history"] = [
            np.inf if v is None else _number(v, "history") * scale for v in history
        ]
        order = d["order"]
        if not isinstance(order, list) or not order or not all(_is_int(k) for k in order):
            raise ValueError("order must be a non-empty list of target indices")
        if n_targets is not None and sorted(order) != list(range(n_targets)):
            raise ValueError(f"order must visit each of the {n_targets} targets once")
        if first is not None and order[0] != first:
            raise ValueError(f"order must start at target {first}")
        fields["time_s"] = _number(d["time_s"], "time_s")
        fields["rho"] = _number(d["rho"], "rho")
        fields["zeta"] = None if d["zeta"] is None else _number(d["zeta"], "zeta")
        return cls(**fields)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _number(value: Any, key: str) -> float:
    """A finite float from a JSON number, else :class:`ValueError`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{key} must be a number")
    try:
        value = float(value)
    except OverflowError:
        raise ValueError(f"{key} is too large") from None
    if not np.isfinite(value):
        raise ValueError(f"{key} must be finite")
    return value


def run_seed(base_seed: int, groups: int, run: int) -> int:
    """The seed of run ``run`` with ``groups`` groups (see the module docstring)."""
    return int(np.random.SeedSequence([base_seed, groups, run]).generate_state(1)[0])


def study_specs(
    settings: MacoSettings,
    groups: Iterable[int],
    runs: int,
    base_seed: int = 0,
    random_params: bool = False,
) -> list[RunSpec]:
    """All runs of a study, ``runs`` for each group count."""
    specs = []
    for g in groups:
        ants = -(-settings.ants // g) * g  # Eq. 12 needs ants divisible by g
        per_g = replace(settings, groups=g, ants=ants)
        for r in range(runs):
            specs.append(RunSpec(g, r, run_seed(base_seed, g, r), per_g, random_params))
    return specs


def run_one(problem: TourProblem, spec: RunSpec) -> RunRecord:
    """Execute one run (a top-level function, so process pools can pickle it)."""
    settings = spec.settings
    if spec.random_params:
        rng = np.random.default_rng([spec.seed, 1])
        rho = 1.0 - float(rng.random())  # U(0, 1]
        zeta = float(rng.random())
        settings = replace(settings, rho=rho, zeta=zeta, beta=1.0 - zeta)
    result = solve_maco(problem, settings, seed=spec.seed)
    problem.check_tour(result.order, result.solver)
    return RunRecord(
        groups=spec.groups,
        run=spec.run,
        seed=spec.seed,
        length=result.length,
        order=[int(k) for k in result.order],
        history=[float(v) for v in result.history],
        best_iteration=result.best_iteration,
        time_s=result.time_s,
        rho=settings.rho,
        zeta=settings.zeta,
    )


def ignore_sigint() -> None:
    """Process-pool initializer: leave Ctrl-C to the parent, which stops the study cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_study(
    problem: TourProblem,
    specs: list[RunSpec],
    executor: Executor,
    on_record: Callable[[RunRecord], None],
) -> None:
    """Run ``specs`` on ``executor``, calling ``on_record`` for each run as soon as it ends.

    On ``KeyboardInterrupt`` the pending runs are cancelled and the interrupt re-raised; every
    record already passed to ``on_record`` is kept by the caller.
    """
    futures: list[Future] = [executor.submit(run_one, problem, spec) for spec in specs]
    try:
        for future in as_completed(futures):
            on_record(future.result())
    except BaseException:
        for future in futures:
            future.cancel()
        raise


# -- summary ---------------------------------------------------------------------------------
def _histories(records: list[RunRecord]) -> np.ndarray:
    """Best-so-far histories as one (runs, iterations) array; shorter ones are held flat."""
    length = max(len(r.history) for r in records)
    out = np.empty((len(records), length))
    for i, r in enumerate(records):
        h = np.asarray(r.history)
        out[i, : len(h)] = h
        out[i, len(h) :] = h[-1]
    return out


def summarise(
    records: list[RunRecord],
    scale: float,
    optimal_length: float | None = None,
    paper: dict[int, float] | None = None,
) -> dict[str, Any]:
    """Statistics per group count, lengths in the scene unit.

    Args:
        records: Finished runs.
        scale: Metres per scene unit.
        optimal_length: The exact optimum [m], when known.
        paper: The paper's reported length per group count [scene unit], when comparable.
    """
    out: dict[str, Any] = {}
    for g in sorted({r.groups for r in records}):
        rs = sorted((r for r in records if r.groups == g), key=lambda r: r.run)
        lengths = np.array([r.length for r in rs]) / scale
        best = rs[int(np.argmin(lengths))]
        stats: dict[str, Any] = {
            "runs": len(rs),
            "mean": float(lengths.mean()),
            "std": float(lengths.std(ddof=1)) if len(rs) > 1 else 0.0,
            "best": float(lengths.min()),
            "median": float(np.median(lengths)),
            "worst": float(lengths.max()),
            "mean_best_iteration": float(np.mean([r.best_iteration for r in rs])),
            "mean_time_s": float(np.mean([r.time_s for r in rs])),
            "best_order": best.order,
            "best_seed": best.seed,
        }
        reference = optimal_length / scale if optimal_length is not None else lengths.min()
        stats["reference"] = "optimal" if optimal_length is not None else "best of the study"
        stats["at_reference_fraction"] = float(np.mean(lengths <= reference * (1 + 1e-9)))
        stats["within_0.5pct_fraction"] = float(np.mean(lengths <= reference * 1.005))
        histories = _histories(rs) / scale
        if histories.shape[1] >= 200 and np.isfinite(histories[:, 199]).all():
            stats["mean_at_iteration_200"] = float(histories[:, 199].mean())
        if paper and g in paper:
            stats["paper"] = paper[g]
        out[str(g)] = stats
    return out


# -- figures ---------------------------------------------------------------------------------
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_convergence(
    records: list[RunRecord], path: Path, scale: float, unit: str, optimal: float | None = None
) -> None:
    """Fig. 4: best-so-far mean ± 3σ per iteration, one panel per group count."""
    plt = _pyplot()
    groups = sorted({r.groups for r in records})
    fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4), squeeze=False)
    for ax, g in zip(axes[0], groups, strict=True):
        h = _histories([r for r in records if r.groups == g]) / scale
        it = np.arange(1, h.shape[1] + 1)
        h = np.where(np.isfinite(h), h, np.nan)  # iterations before a run's first feasible tour
        with warnings.catch_warnings():  # an iteration where no run has a tour yet
            warnings.simplefilter("ignore", RuntimeWarning)
            mu, sigma = np.nanmean(h, axis=0), np.nanstd(h, axis=0)
        ax.plot(it, mu, color="C0", label="mean μ")
        ax.plot(it, mu + 3 * sigma, "--", color="C1", label="μ ± 3σ")
        ax.plot(it, mu - 3 * sigma, "--", color="C1")
        if optimal is not None:
            ax.axhline(optimal / scale, color="k", lw=0.8, label="optimum")
        ax.set_title(f"g = {g} ({len(h)} runs)")
        ax.set_xlabel("iteration")
        ax.set_ylabel(f"best tour length ({unit})")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_histogram(
    records: list[RunRecord], path: Path, scale: float, unit: str, optimal: float | None = None
) -> None:
    """Fig. 5: histogram of the final lengths, one panel per group count."""
    plt = _pyplot()
    groups = sorted({r.groups for r in records})
    lengths = {g: np.array([r.length for r in records if r.groups == g]) / scale for g in groups}
    lo = min(v.min() for v in lengths.values())
    hi = max(v.max() for v in lengths.values())
    bins = np.linspace(lo, hi + 1e-9 * max(hi, 1.0), 40)
    fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4), squeeze=False)
    for ax, g in zip(axes[0], groups, strict=True):
        ax.hist(lengths[g], bins=bins, color="C0")
        if optimal is not None:
            ax.axvline(optimal / scale, color="k", lw=0.8, label="optimum")
            ax.legend()
        ax.set_title(f"g = {g}: final lengths of {len(lengths[g])} runs")
        ax.set_xlabel(f"tour length ({unit})")
        ax.set_ylabel("runs")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_tour(
    targets_m: np.ndarray,
    obstacles: tuple,
    order: list[int],
    closed: bool,
    path: Path,
    scale: float,
    unit: str,
    title: str = "",
) -> None:
    """Fig. 3: the tour, the targets and the obstacles in the x–y projection."""
    from swarmplan.scene import Box, Cylinder, Sphere

    plt = _pyplot()
    from matplotlib.patches import Circle, Polygon

    fig, ax = plt.subplots(figsize=(6, 6))
    for ob in obstacles:
        if isinstance(ob, (Cylinder, Sphere)):
            c = np.asarray(ob.center)[:2] / scale
            ax.add_patch(Circle(tuple(c), ob.radius / scale, color="0.6", alpha=0.7))
            ax.annotate(ob.name, tuple(c), ha="center", va="center", fontsize=7)
        elif isinstance(ob, Box):
            yaw = float(ob.rpy[2])
            hx, hy = np.asarray(ob.size)[:2] / 2
            corners = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
            rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
            pts = (corners @ rot.T + np.asarray(ob.center)[:2]) / scale
            ax.add_patch(Polygon(pts, closed=True, color="0.6", alpha=0.7))
    p = np.asarray(targets_m)[:, :2] / scale
    seq = list(order) + ([order[0]] if closed else [])
    ax.plot(p[seq, 0], p[seq, 1], "-", color="C0", lw=1.2)
    ax.plot(p[:, 0], p[:, 1], "o", color="C3", ms=4)
    ax.plot(p[order[0], 0], p[order[0], 1], "s", color="C2", ms=8, label="first target")
    for k, (x, y) in enumerate(p):
        ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_title(title)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
