"""Edges between targets: the motions that can join them and what an edge costs the tour.

An edge ``{i, j}`` is judged between the two targets' configuration sets:

* **Line edge.** When some pair of configurations is joined by a checked line motion
  (:class:`~swarmplan.planner.motions.ladder.Ladder`), the edge is a line edge: its motions are line
  motions only, and it costs the tour the segment's length (the end effector moves along it).
* **Free edge.** Otherwise (and with ``[plan] motions = "any"``), a free joint-space motion
  (:func:`~swarmplan.planner.motions.free_motion.plan_free_motion`, RRT-Connect, every polyline
  checked with the whole arm by :func:`~swarmplan.planner.motions.check.check_path`) joins the
  closest pair of clear configurations that OMPL can join; the edge costs the tour that motion's
  end-effector path length. With ``motions = "line"`` (the paper's strict rule) such an edge is
  blocked.
* A pair whose segment meets an obstacle (the paper's rule, ``[collision] margin``) can never be
  a line edge: with ``motions = "any"`` it is a free edge, with ``"line"`` it is blocked.

Motions are reversible: a motion from ``i`` to ``j`` run backwards is a motion from ``j`` to
``i`` along the same joint-space lines, so one ladder and one set of free motions serve both
directions. Everything is computed lazily and cached (:class:`EdgeBook`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from swarmplan.collision.bounds import ee_lever_arms
from swarmplan.collision.ee_path import ee_path_length
from swarmplan.planner.configurations.sets import ConfigurationSet
from swarmplan.planner.motions.check import check_path
from swarmplan.planner.motions.free_motion import (
    FreeMotionSettings,
    plan_free_motion,
    shorten_free_path,
)
from swarmplan.planner.motions.ladder import Ladder, LadderSettings, LineMotion
from swarmplan.planner.seeds import Seeds
from swarmplan.planner.world import World
from swarmplan.scene.plan_section import PlanSettings

FREE_PAIRS_TRIED = 3
"""Closest configuration pairs tried by OMPL before a free edge counts as impossible."""

SHORTCUT_ATTEMPTS = 30
"""Random shortcuts tried when simplifying a free motion (each checked with the whole arm)."""


@dataclass(frozen=True)
class FreeMotion:
    """A checked free joint-space motion between two configurations.

    Attributes:
        start: Index of the start configuration in its set (``-1``: the start configuration).
        end: Index of the end configuration in its set.
        waypoints: Configurations, shape (M, nq) [rad or m], straight joint-space lines.
        ee_path_length: The end effector's path length [m].
        joint_path_length: Σ over the lines of Σ_j |Δq_j| [rad or m].
        min_clearance: Proven lower bound of the whole-arm clearance [m].
        shortened: Whether the path is shortcut already (``False``: OMPL's raw path, which
            proves the join exists; :meth:`EdgeBook.free_motion` shortens it when asked).
    """

    start: int
    end: int
    waypoints: np.ndarray
    ee_path_length: float
    joint_path_length: float
    min_clearance: float
    shortened: bool = True

    def reversed(self) -> FreeMotion:
        """The same motion run backwards."""
        return replace(self, start=self.end, end=self.start, waypoints=self.waypoints[::-1].copy())


@dataclass
class Edge:
    """What is known about the edge between targets ``i < j``.

    Attributes:
        i: The smaller target index.
        j: The larger one.
        kind: ``"line"``, ``"free"`` or ``"blocked"`` once judged, else ``None``.
        cost: What the edge costs the tour [m] once judged (inf when blocked).
        ladder: The ladder between the sets (line edges; ``None`` when not built).
        free: Checked free motions by (start, end) indices, ``None`` where OMPL failed.
    """

    i: int
    j: int
    kind: str | None = None
    cost: float = np.inf
    ladder: Ladder | None = None
    free: dict[tuple[int, int], FreeMotion | None] = field(default_factory=dict)


class EdgeBook:
    """Lazily judged edges of a plan and the motions that realise them.

    Args:
        world: The cell.
        settings: ``[plan]``: ``motions``, ``spacing``, ``line_tolerance``, ``free_iterations``.
        seeds: The plan's seed tree (free motions: stream ``("free", i, j, a, b)``).
        sets: The configuration set of every target.
    """

    def __init__(
        self,
        world: World,
        settings: PlanSettings,
        seeds: Seeds,
        sets: dict[int, ConfigurationSet],
    ) -> None:
        self.world = world
        self.settings = settings
        self.seeds = seeds
        self.sets = sets
        self.edges: dict[tuple[int, int], Edge] = {}
        self.reconfigurations: dict[tuple[int, int, int], LineMotion | None] = {}
        self.ee_levers = ee_lever_arms(world.robot)
        self.ladder_settings = LadderSettings(
            spacing=max(settings.spacing, 1e-3), tolerance=settings.line_tolerance
        )
        self.free_settings = FreeMotionSettings(
            max_iterations=settings.free_iterations, shortcut_attempts=SHORTCUT_ATTEMPTS
        )
        self.free_queries = 0
        self.from_start: dict[int, FreeMotion | None] = {}  # by end configuration

    def add_configurations(self, new: dict[int, np.ndarray]) -> None:
        """Add configurations to the targets' sets (the clear ones not already there).

        They are appended, so earlier indices and checked motions stay valid; each ladder gains
        the new configurations' lanes in one extension (an edge keeps its kind).

        Args:
            new: Target index → configurations, shape (M, nq) [rad or m].
        """
        added: dict[int, np.ndarray] = {}
        for target, Q in new.items():
            current = self.sets[target]
            configs, clearances = list(current.configurations), list(current.clearances)
            check = self.world.checker.check_batch(np.atleast_2d(Q))
            for q, clear, d in zip(np.atleast_2d(Q), check.clear, check.min_distance, strict=True):
                if clear and np.min(np.max(np.abs(np.array(configs) - q), axis=1)) >= 1e-9:
                    configs.append(q)
                    clearances.append(d)
            if len(configs) > len(current):
                added[target] = np.array(configs[len(current) :])
                self.sets[target] = replace(
                    current, configurations=np.array(configs), clearances=np.array(clearances)
                )
        for (i, j), edge in self.edges.items():
            if edge.ladder is not None and (i in added or j in added):
                edge.ladder.extend(starts=added.get(i), ends=added.get(j))

    # -- judging ------------------------------------------------------------------------------
    def judge(self, i: int, j: int) -> Edge:
        """Judge the edge ``{i, j}``: line, free or blocked, and its cost [m] (cached)."""
        key = (min(i, j), max(i, j))
        if key in self.edges and self.edges[key].kind is not None:
            return self.edges[key]
        edge = self.edges.setdefault(key, Edge(*key))
        a, b = key
        sa, sb = self.sets[a], self.sets[b]
        if not (sa.clear and sb.clear):
            edge.kind, edge.cost = "blocked", np.inf
            return edge
        world = self.world
        segment_blocked = not np.isfinite(world.matrix.lengths[a, b])
        if not segment_blocked and self._ladder(edge).best() is not None:
            edge.kind = "line"
            edge.cost = float(np.linalg.norm(world.targets[b] - world.targets[a]))
            return edge
        if self.settings.motions == "line":
            edge.kind, edge.cost = "blocked", np.inf
            return edge
        best = self._first_free(edge)
        edge.kind = "free" if best is not None else "blocked"
        edge.cost = best.ee_path_length if best is not None else np.inf
        return edge

    def _ladder(self, edge: Edge) -> Ladder:
        """The edge's ladder on the current sets (built when missing)."""
        if edge.ladder is None:
            world, a, b = self.world, edge.i, edge.j
            edge.ladder = Ladder(
                world.checker,
                self.sets[a].configurations,
                self.sets[b].configurations,
                world.targets[a],
                world.targets[b],
                self.ladder_settings,
            )
        return edge.ladder

    def _first_free(self, edge: Edge) -> FreeMotion | None:
        """The free motion of the closest pairs (in joint space) that OMPL can join."""
        A, B = self.sets[edge.i].configurations, self.sets[edge.j].configurations
        gap = np.abs(A[:, None, :] - B[None, :, :]).sum(axis=2)
        for flat in np.argsort(gap, axis=None)[:FREE_PAIRS_TRIED]:
            a, b = (int(v) for v in np.unravel_index(flat, gap.shape))
            motion = self.free_motion(edge.i, edge.j, a, b)
            if motion is not None:
                return motion
        return None

    # -- motions ------------------------------------------------------------------------------
    def free_motion(
        self, i: int, j: int, a: int, b: int, shortened: bool = True
    ) -> FreeMotion | None:
        """The checked free motion from config ``a`` of target ``i`` to ``b`` of ``j`` (cached).

        ``i = -1`` is the start configuration (``a`` is then ignored). With ``shortened=False``
        the motion may be OMPL's raw path: enough to know the join exists, at a fraction of the
        cost (the selection's search); the shortcut path, computed once when first asked for, is
        what a plan executes. Decision: a join counts as feasible when the raw path passes the
        whole-arm check as a whole (the shortcut path then falls back to it where it fails).
        """
        if i < 0:
            cache, pair, key = self.from_start, b, None
            qa, qb = self.world.start, self.sets[j].configurations[b]
            a = -1
        else:
            key = (min(i, j), max(i, j))
            cache = self.edges.setdefault(key, Edge(*key)).free
            pair = (a, b) if i < j else (b, a)
            a, b = pair
            qa, qb = self.sets[key[0]].configurations[a], self.sets[key[1]].configurations[b]
        if pair not in cache:
            cache[pair] = self._free(qa, qb, a, b, key)
        motion = cache[pair]
        if motion is not None and shortened and not motion.shortened:
            motion = cache[pair] = self._shortened(motion, key)
        return motion if motion is None or i < 0 or i < j else motion.reversed()

    def _free_seed(self, a: int, b: int, key: tuple[int, int] | None) -> int:
        n = len(self.world.targets)
        return self.seeds.seed("free", *(key if key is not None else (n, n)), a + 1, b + 1)

    def _motion_valid(self, W: np.ndarray) -> bool:
        return check_path(self.world.checker, W, "free", fast=True).clear

    def _free(self, qa, qb, a: int, b: int, key) -> FreeMotion | None:
        """OMPL's raw path from ``qa`` to ``qb``, proven by the whole-arm check."""
        checker, robot = self.world.checker, self.world.robot
        if not (checker.is_clear(qa) and checker.is_clear(qb)):
            return None
        self.free_queries += 1
        path = plan_free_motion(
            qa,
            qb,
            robot.lower,
            robot.upper,
            checker.is_clear,
            motion_valid=self._motion_valid,
            seed=self._free_seed(a, b, key),
            settings=replace(self.free_settings, simplify=False),
        )
        return None if path is None else self._motion(a, b, path.waypoints, shortened=False)

    def _shortened(self, raw: FreeMotion, key: tuple[int, int] | None) -> FreeMotion:
        """``raw`` shortcut (exactly as :func:`plan_free_motion` would have on its own)."""
        robot = self.world.robot
        path = shorten_free_path(
            raw.waypoints,
            robot.lower,
            robot.upper,
            self.world.checker.is_clear,
            motion_valid=self._motion_valid,
            seed=self._free_seed(raw.start, raw.end, key),
            settings=self.free_settings,
        )
        W = raw.waypoints if path is None else path.waypoints  # None: cannot be, raw was proven
        return self._motion(raw.start, raw.end, W, shortened=True)

    def _motion(self, a: int, b: int, waypoints: np.ndarray, shortened: bool) -> FreeMotion:
        W = np.array(waypoints)
        return FreeMotion(
            a,
            b,
            W,
            ee_path_length(self.world.robot, self.ee_levers, W),
            float(np.abs(np.diff(W, axis=0)).sum()),
            self.world.link_margin,
            shortened,
        )

    def line_motion(self, i: int, j: int, a: int, b: int) -> LineMotion | None:
        """The checked line motion from config ``a`` of target ``i`` to ``b`` of ``j``."""
        edge = self.judge(i, j)
        if edge.kind != "line":
            return None
        ladder = self._ladder(edge)
        motion = ladder.motion(a, b) if i < j else ladder.motion(b, a)
        return motion if motion is None or i < j else motion.reversed()

    def reconfigure_motion(self, t: int, a: int, b: int) -> LineMotion | None:
        """The checked self-motion at target ``t`` from configuration ``a`` to ``b`` (cached).

        A ladder of zero length with one lane: the arm drifts from ``a`` to ``b`` with the end
        effector held at the target.
        """
        key = (t, a, b)
        if key not in self.reconfigurations:
            Q, p = self.sets[t].configurations, self.world.targets[t]
            ladder = Ladder(self.world.checker, Q[a][None], Q[b][None], p, p, self.ladder_settings)
            motion = ladder.motion(0, 0)
            if motion is not None:
                motion = replace(motion, start=a, end=b)
            self.reconfigurations[key] = motion
        return self.reconfigurations[key]

    def line_bounds(self, i: int, j: int) -> np.ndarray:
        """Lower bounds of the line motions' joint movement, shape (|S_i|, |S_j|) (inf: none)."""
        edge = self.judge(i, j)
        if edge.kind != "line":
            return np.full((len(self.sets[i]), len(self.sets[j])), np.inf)
        bounds = self._ladder(edge).cost_bounds()
        return bounds if i < j else bounds.T
