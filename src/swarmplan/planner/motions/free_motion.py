"""Deterministic, quiet joint-space free-motion planning with OMPL's RRT-Connect.

The one entry point is :func:`plan_free_motion`: plan a collision-free joint-space polyline from
``start`` to ``goal`` inside the joint limits, given the caller's whole-arm state check
``is_valid(q)`` and, optionally, the caller's exact polyline check ``motion_valid(W)``.

Decisions (OMPL 2.0.1, nanobind bindings; see NOTES.md for the evidence):

* **Space.** Joint space is the box ``[lower, upper]``: an ``ob.RealVectorStateSpace`` with the
  joint limits. A revolute joint limited to [-pi, pi] is an interval, not a circle: there is no
  wrap-around, so every waypoint and every straight edge stays inside the limits.
* **Straight line first.** If the straight start-goal edge passes the checks, it is returned as
  is (two waypoints) without calling OMPL.
* **Determinism.** The bindings cannot install a custom state sampler (no
  ``setStateSamplerAllocator``), so sampling stays OMPL's. Every OMPL ``RNG`` (the planner's state
  sampler, the GNAT nearest-neighbour pivot selectors, the space's random default projection)
  draws its seed from one process-global seed generator when it is constructed, and
  ``ou.RNG.setSeed(s)`` re-seeds that generator even after seeds were handed out (OMPL then logs
  an error, which is silenced). So each OMPL solve calls ``setSeed`` with a value derived from
  ``(seed, solve index)`` right before it builds fresh OMPL objects, under a process-wide lock.
  Termination is an iteration budget counted in a Python ``PlannerTerminationCondition``
  (evaluated once per RRT-Connect iteration); wall-clock time is only a safety cap. Hence any
  path that *is* returned is bit-identical for the same inputs and seed; hitting the time cap can
  only turn a success into ``None``. Simplification is our own numpy shortcutting driven by a
  ``numpy.random.Generator`` seeded from ``seed`` and bounded by an attempt count, never by time.
* **Checks.** OMPL checks its edges discretely (``resolution`` x the joint-box diagonal per step,
  OMPL's ``DiscreteMotionValidator``); our shortcuts use ``motion_valid`` on the candidate edge
  when it is given (it proves the whole edge), else the same discrete check. When
  ``motion_valid`` is given, every raw OMPL edge is checked with it; an edge it rejects (a thin
  obstacle between discrete samples) is repaired by re-planning that edge with OMPL at
  ``repair_refinement`` times the resolution, at most ``max_repairs`` times in total, else
  ``None``. The final polyline must pass ``motion_valid`` as
  a whole (if the simplified one does not, the unsimplified one is tried, else ``None``).
* **Quiet, threads.** The OMPL solve itself, silent and serialised, is
  :func:`~swarmplan.planner.motions.rrt_connect.rrt_connect`.
"""

from __future__ import annotations

import functools
import itertools
import math
import operator
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from swarmplan.planner.motions.free_settings import FreeMotionSettings
from swarmplan.planner.motions.rrt_connect import rrt_connect, seed_for_solve
from swarmplan.planner.motions.shortcut import simplify_path

__all__ = ["FreeMotionSettings", "FreePath", "plan_free_motion", "shorten_free_path"]

StateCheck = Callable[[np.ndarray], bool]
"""``is_valid(q)``: True when joint configuration ``q`` (nq,) [rad] is collision-free."""
MotionCheck = Callable[[np.ndarray], bool]
"""``motion_valid(W)``: True when polyline ``W`` (M, nq) [rad], straight joint-space edges, is
collision-free (the caller's exact check)."""

_SHORTCUT_STREAM = 0x5C0DE  # SeedSequence key separating the shortcut stream from OMPL's seeds


@dataclass(frozen=True, eq=False)
class FreePath:
    """A planned joint-space polyline and what it cost.

    Attributes:
        waypoints: (M, nq) joint values [rad], M >= 2, read-only; the first row is ``start`` and
            the last is ``goal``, exactly. Executed as straight joint-space edges.
        planning_time_s: Wall-clock time [s] of the straight-line try, OMPL solves and repairs.
        simplify_time_s: Wall-clock time [s] of the shortcutting and the final check.
        states_checked: Calls of ``is_valid`` (start and goal included).
        motions_checked: Calls of ``motion_valid``.
        iterations: RRT-Connect iterations over all OMPL solves.
        ompl_solves: OMPL solves (0 when the straight line was valid; 1 + repairs otherwise).
        repaired_edges: OMPL edges rejected by ``motion_valid`` and re-planned.
    """

    waypoints: np.ndarray
    planning_time_s: float
    simplify_time_s: float
    states_checked: int
    motions_checked: int
    iterations: int
    ompl_solves: int
    repaired_edges: int

    @property
    def length(self) -> float:
        """Joint-space Euclidean length [rad] of the polyline."""
        return float(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1).sum())


def plan_free_motion(
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    is_valid: StateCheck,
    *,
    motion_valid: MotionCheck | None = None,
    seed: int = 0,
    settings: FreeMotionSettings | None = None,
) -> FreePath | None:
    """Plan a collision-free joint-space path from ``start`` to ``goal``.

    Args:
        start: (nq,) start configuration [rad].
        goal: (nq,) goal configuration [rad].
        lower: (nq,) lower joint limits [rad]; ``lower < upper`` element-wise.
        upper: (nq,) upper joint limits [rad].
        is_valid: Whole-arm state check; gets a fresh float64 (nq,) array.
        motion_valid: Optional exact check of a polyline (M, nq) [rad] of straight joint-space
            edges. When given, the returned path passes it.
        seed: Non-negative integer; equal inputs and seed give bit-identical waypoints.
        settings: Budgets and tolerances; ``FreeMotionSettings()`` when ``None``.

    Returns:
        The path, or ``None`` when none was found within the budget (iterations, time cap,
        repairs).

    Raises:
        ValueError: Malformed arrays or limits, a negative seed, or a start/goal that is outside
            the limits or rejected by ``is_valid`` (the message names which).
    """
    settings = FreeMotionSettings() if settings is None else settings
    seed = operator.index(seed)
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    lower, upper = _as_limits(lower, upper)
    start = _as_configuration("start", start, lower, upper)
    goal = _as_configuration("goal", goal, lower, upper)

    t0 = time.perf_counter()
    query = _Query(is_valid, motion_valid, lower, upper, settings, seed, t0 + settings.max_time_s)
    if not query.valid(start):
        raise ValueError("start configuration is invalid: is_valid(start) returned False")
    if not query.valid(goal):
        raise ValueError("goal configuration is invalid: is_valid(goal) returned False")

    if query.edge_ok(start, goal, settings.resolution):
        raw = np.stack([start, goal])
    else:
        raw = query.solve(start, goal, settings.resolution)
        if raw is None:
            return None
        raw[0], raw[-1] = start, goal
    t1 = time.perf_counter()

    path = _shorten(raw, query) if settings.simplify else _proven(raw, query)
    if path is None:
        return None
    return _free_path(query, path, t1 - t0, time.perf_counter() - t1)


def shorten_free_path(
    raw: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    is_valid: StateCheck,
    *,
    motion_valid: MotionCheck | None = None,
    seed: int = 0,
    settings: FreeMotionSettings | None = None,
) -> FreePath | None:
    """The simplification :func:`plan_free_motion` does, on a path it returned unsimplified.

    ``plan_free_motion(..., settings=replace(s, simplify=False))`` followed by this call with the
    same arguments gives the same waypoints as ``plan_free_motion(..., settings=s)`` whenever the
    raw path passes ``motion_valid`` as a whole (the raw path the first call returns always
    does). So a caller can first learn *whether* two configurations are joined and shorten only
    the motions it keeps.

    Args:
        raw: (M, nq) waypoints from ``plan_free_motion`` with ``simplify=False`` [rad].
        lower: Lower joint limits [rad], as given to ``plan_free_motion``.
        upper: Upper joint limits [rad].
        is_valid: The same state check.
        motion_valid: The same polyline check.
        seed: The same seed.
        settings: The same settings (``simplify`` is ignored).

    Returns:
        The shortened path (the raw one where shortening does not pass ``motion_valid``), or
        ``None`` when not even the raw path passes it.
    """
    settings = FreeMotionSettings() if settings is None else settings
    lower, upper = _as_limits(lower, upper)
    t0 = time.perf_counter()
    query = _Query(is_valid, motion_valid, lower, upper, settings, seed, t0 + settings.max_time_s)
    raw = np.array(raw, dtype=np.float64)
    path = _shorten(raw, query)
    return None if path is None else _free_path(query, path, 0.0, time.perf_counter() - t0)


def _shorten(raw: np.ndarray, query: _Query) -> np.ndarray | None:
    """Shortcut ``raw``; the raw path where that fails ``motion_valid``, else ``None``."""
    if len(raw) <= 2:
        return _proven(raw, query)
    path = simplify_path(raw, query, np.random.default_rng([query.seed, _SHORTCUT_STREAM]))
    if query.motion_valid is not None and not query.motion_ok(path):
        return _proven(raw, query)
    return path


def _proven(path: np.ndarray, query: _Query) -> np.ndarray | None:
    """``path`` if it passes ``motion_valid`` as a whole (or none is given), else ``None``."""
    return path if query.motion_valid is None or query.motion_ok(path) else None


def _free_path(query: _Query, path: np.ndarray, planning_s: float, simplify_s: float) -> FreePath:
    waypoints = np.array(path, dtype=np.float64)
    waypoints.flags.writeable = False
    return FreePath(
        waypoints=waypoints,
        planning_time_s=planning_s,
        simplify_time_s=simplify_s,
        states_checked=query.states_checked,
        motions_checked=query.motions_checked,
        iterations=query.iterations,
        ompl_solves=query.ompl_solves,
        repaired_edges=query.repaired_edges,
    )


class _Query:
    """Mutable state of one :func:`plan_free_motion` call: checks, counters, budgets.

    Holds no OMPL object, so the callbacks OMPL stores (which refer to it) create no reference
    cycle through C++.
    """

    def __init__(
        self,
        is_valid: StateCheck,
        motion_valid: MotionCheck | None,
        lower: np.ndarray,
        upper: np.ndarray,
        settings: FreeMotionSettings,
        seed: int,
        deadline: float,
    ) -> None:
        self.is_valid = is_valid
        self.motion_valid = motion_valid
        self.lower = lower
        self.upper = upper
        self.settings = settings
        self.seed = seed
        self.deadline = deadline
        self.extent = float(np.linalg.norm(upper - lower))  # OMPL's getMaximumExtent()
        self.states_checked = 0
        self.motions_checked = 0
        self.iterations = 0
        self.ompl_solves = 0
        self.repaired_edges = 0
        self.error: BaseException | None = None

    # -- checks ---------------------------------------------------------------------------------

    def valid(self, q: np.ndarray) -> bool:
        """Counted ``is_valid`` on a copy of ``q`` (the caller may keep or modify it)."""
        self.states_checked += 1
        return bool(self.is_valid(q.copy()))

    def motion_ok(self, polyline: np.ndarray) -> bool:
        """Counted ``motion_valid(polyline)``; True when no motion check was given."""
        if self.motion_valid is None:
            return True
        self.motions_checked += 1
        return bool(self.motion_valid(np.array(polyline, dtype=np.float64)))

    def discrete_ok(self, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
        """OMPL-style discrete edge check; ``a`` is assumed valid, ``b`` and interior are checked.

        Interior points ``a + (b - a) k / n`` (``n = ceil(|b - a| / (resolution * extent))``) are
        checked in bisection order, like ``ob.DiscreteMotionValidator``.
        """
        if not self.valid(b):
            return False
        n = math.ceil(float(np.linalg.norm(b - a)) / (resolution * self.extent))
        delta = b - a
        return all(self.valid(a + delta * (k / n)) for k in _bisection_order(n))

    def edge_ok(self, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
        """Edge a-b: ``motion_valid`` when given, else the discrete check.

        ``motion_valid`` proves the whole edge, so the discrete check would add nothing.
        """
        if self.motion_valid is not None:
            return self.valid(b) and self.motion_ok(np.stack([a, b]))
        return self.discrete_ok(a, b, resolution)

    # -- OMPL with repairs ----------------------------------------------------------------------

    def solve(self, a: np.ndarray, b: np.ndarray, resolution: float) -> np.ndarray | None:
        """RRT-Connect a -> b, then re-plan each edge ``motion_valid`` rejects (finer resolution).

        Returns:
            (M, nq) waypoints from ``a`` to ``b`` or ``None``.

        Raises:
            BaseException: Whatever ``is_valid`` raised inside OMPL.
        """
        if time.perf_counter() > self.deadline:
            return None
        ompl_seed = seed_for_solve(self.seed, self.ompl_solves)
        self.ompl_solves += 1
        raw = rrt_connect(a, b, resolution, ompl_seed, self)
        if self.error is not None:
            error, self.error = self.error, None
            raise error
        if raw is None or self.motion_valid is None:
            return raw
        out = [raw[0]]
        for p, q in itertools.pairwise(raw):
            if not self.motion_ok(np.stack([p, q])):
                if self.repaired_edges >= self.settings.max_repairs:
                    return None
                self.repaired_edges += 1
                fine = resolution * self.settings.repair_refinement
                sub = self.solve(p, q, fine)
                if sub is None:
                    return None
                out.extend(sub[1:-1])
            out.append(q)
        return np.array(out)


@functools.lru_cache(maxsize=1024)
def _bisection_order(n: int) -> tuple[int, ...]:
    """Indices 1..n-1 in OMPL's breadth-first bisection order."""
    order: list[int] = []
    queue = deque([(1, n - 1)] if n >= 2 else [])
    while queue:
        lo, hi = queue.popleft()
        mid = (lo + hi) // 2
        order.append(mid)
        if lo < mid:
            queue.append((lo, mid - 1))
        if hi > mid:
            queue.append((mid + 1, hi))
    return tuple(order)


def _as_limits(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Validate joint limits [rad]: equal 1-D shapes, finite, lower < upper."""
    lo = np.array(lower, dtype=np.float64)
    hi = np.array(upper, dtype=np.float64)
    if lo.ndim != 1 or lo.size == 0 or lo.shape != hi.shape:
        raise ValueError(f"lower and upper must be equal 1-D shapes, got {lo.shape}, {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("joint limits must be finite")
    bad = np.flatnonzero(~(lo < hi))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"joint {k}: lower limit {lo[k]} must be below upper limit {hi[k]}")
    return lo, hi


def _as_configuration(name: str, q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Validate ``start``/``goal`` [rad]: shape (nq,), finite, within the limits."""
    arr = np.array(q, dtype=np.float64)
    if arr.shape != lower.shape:
        raise ValueError(f"{name} must have shape {lower.shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} configuration must be finite, got {arr.tolist()}")
    out = np.flatnonzero((arr < lower) | (arr > upper))
    if out.size:
        k = int(out[0])
        raise ValueError(
            f"{name} configuration is outside the joint limits: joint {k} = {arr[k]} "
            f"not in [{lower[k]}, {upper[k]}]"
        )
    return arr
