"""Whole-arm collision checks: the robot's collision geometry and the obstacles in one model.

One Pinocchio ``GeometryModel`` (built by :mod:`~swarmplan.collision.arm_geometry`) holds the
robot's URDF collision geometry (copied, never mutated) plus every obstacle (on the universe
joint, at its world pose). Collision pairs:

- every robot geometry with every obstacle, with coal's ``security_margin`` set to
  ``link_margin``: a link closer than ``link_margin`` to an obstacle is a collision;
- self-collision: every pair of robot geometries on joints that are neither the same joint nor
  parent and child (several geometry objects hang on one joint: the Table-1 tool sphere sits on
  joint 5 through a fixed joint), minus the pairs an SRDF disables (``robot.srdf_path``). Self
  pairs use a small margin, ``self_margin`` (by default the motion check's sampling step,
  ``link_margin / 2`` or 1 mm): links may come close but not that close, which is what lets
  :func:`~swarmplan.collision.motion.motion_clear` prove that they never touch between samples.

:meth:`ArmChecker.check_batch` is the batched path swarms and motions call: the booleans come
from ``pin.computeCollisionsInParallel`` on a ``GeometryPool`` (C++ threads, no Python per
pair), the clearances from a second model that holds only the link–obstacle pairs. For the
clearances, a numpy forward kinematics of the whole batch gives a lower bound on every pair's
distance (the sphere around each link geometry against the exact signed distance of a box,
cylinder or sphere obstacle); each configuration then computes exact distances in increasing
bound and stops at the first positive bound not below the smallest distance found, so the
minimum is the one over all pairs, usually after one or two GJK calls instead of all (``scripts/
bench_collision.py`` measures both against the one-by-one :meth:`ArmChecker.check`,
which computes every pair).

Mesh robots (example-robot-data UR5, Panda): by default every BVH mesh of the robot's
collision geometry is replaced by its convex hull (qhull,
:func:`~swarmplan.collision.arm_geometry.convex_hull`) on the checker's copy. BVH mesh–primitive
distances cost ~2.5 ms a UR5 configuration; GJK on the hulls is ~20x faster. A hull contains its
mesh, so the answers stay conservative: hull clearances are ≤ the mesh ones and a configuration
clear with hulls is clear with meshes (``convex_hulls=False`` checks the meshes). The hull's
vertices are mesh vertices, so :func:`~swarmplan.collision.bounds.lever_arms` (computed from the
meshes' bounding boxes) bounds the hulls too.

Decision: ``min_distance`` is the clearance between the links and the *obstacles* (the quantity
``link_margin`` constrains); self-collision only makes a configuration not clear.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from swarmplan.collision.arm_geometry import (
    add_obstacle_pairs,
    add_obstacles,
    add_self_pairs,
    clearance_data,
    clearance_model,
    robot_geometry,
)
from swarmplan.collision.arm_geometry import convex_hull as convex_hull
from swarmplan.collision.bounds import PairBounds, lever_arms
from swarmplan.collision.motion import (
    MotionCheck,
    motion_clear,
    motion_clear_fast,
    motion_step,
)
from swarmplan.collision.obstacles import CoalObstacle
from swarmplan.collision.queries import COUNT

PARALLEL_MIN_BATCH = 4096
"""Smallest batch checked with several threads: below it, waking OpenMP threads costs more
than it saves (measured: 2 threads on 100 configurations run ~10x slower than 1)."""

SMALL_BATCH = 8
"""Batches smaller than this get every link–obstacle pair's distance without the bounds: the
numpy bounds cost 0.5–0.9 ms a call, every pair 40–130 µs a configuration on the repository's
scenes (16–77 pairs; the same numbers either way, measured 2026-12-21)."""

BOUND_CHUNK = 8192
"""Configurations whose pair bounds are computed at once (bounds the numpy buffers' memory)."""


@dataclass(frozen=True)
class ConfigCheck:
    """Whole-arm check of one configuration.

    Attributes:
        clear: No link within ``link_margin`` of an obstacle and no self-collision.
        min_distance: Smallest signed distance between a link and an obstacle [m]
            (``inf`` without obstacles; negative: penetration).
        link: The link (frame) of the closest link–obstacle pair, or of the first colliding
            pair when not clear (empty without obstacles and collisions).
        obstacle: The obstacle of that pair; for a self-collision, the other link.
        self_collision: Whether the reported pair is two links of the arm.
    """

    clear: bool
    min_distance: float
    link: str
    obstacle: str
    self_collision: bool = False


@dataclass(frozen=True)
class ConfigsCheck:
    """Whole-arm check of many configurations.

    Attributes:
        clear: Per configuration, shape (N,) bool.
        min_distance: Link–obstacle clearance per configuration, shape (N,) [m]
            (``nan`` when distances were not requested, ``inf`` without obstacles).
    """

    clear: np.ndarray
    min_distance: np.ndarray


class ArmChecker:
    """Collision checks of the whole arm against obstacles and itself.

    Args:
        robot: The robot (its collision model is copied).
        obstacles: The obstacles (see :mod:`swarmplan.collision.obstacles`).
        link_margin: Clearance every link keeps from obstacles [m].
        n_threads: Threads for batches of at least :data:`PARALLEL_MIN_BATCH` configurations
            (default: the machine's CPU count); smaller batches use one.
        convex_hulls: Replace every BVH mesh of the robot's collision geometry by its convex
            hull (on this checker's copy; ``robot.collision_model`` is untouched). Mesh–primitive
            distances on a BVH cost ~0.1 ms a pair; GJK on a hull a few µs. A hull contains its
            mesh, so the check stays conservative: hull clearances are ≤ the mesh ones, a
            configuration clear with hulls is clear with meshes (the converse may fail within the
            hull–mesh gap, and self-collision is checked between hulls too). ``False`` checks
            the meshes themselves.
    """

    def __init__(
        self,
        robot,
        obstacles: Sequence[CoalObstacle] = (),
        link_margin: float = 0.0,
        n_threads: int | None = None,
        convex_hulls: bool = True,
        self_margin: float | None = None,
    ) -> None:
        if link_margin < 0:
            raise ValueError(f"link_margin must be >= 0, got {link_margin}")
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.link_margin = float(link_margin)
        self.self_margin = float(motion_step(link_margin) if self_margin is None else self_margin)
        self.n_threads = max(1, int(n_threads or os.cpu_count() or 1))
        model = robot.model
        self._model = model
        self._data = model.createData()
        self.convex_hulls = bool(convex_hulls)
        gm = robot_geometry(robot, self.convex_hulls)
        self.n_robot_geoms = n_rob = gm.ngeoms
        self._names = [model.frames[g.parentFrame].name for g in gm.geometryObjects]
        self._names += add_obstacles(gm, self.obstacles)
        add_self_pairs(gm, robot, n_rob)
        add_obstacle_pairs(gm, n_rob)
        self.geometry_model = gm
        self._is_obstacle_pair = np.array([p.second >= n_rob for p in gm.collisionPairs], bool)
        self.geometry_data = self._new_data(gm)
        self._pool = pin.GeometryPool(model, gm, self.n_threads)
        for gd in self._pool.getGeometryDatas():
            self._set_margins(gd)
        # The same pairs with the margins inflated for a sampling step (one pool per level,
        # built on first use): a sample clear of them proves the margins along half a step of
        # travel either side.
        self.inflated_margin = self.link_margin + 0.5 * motion_step(self.link_margin)
        self._inflated_pools: dict[int, pin.GeometryPool] = {}
        # A second model with only the link–obstacle pairs, for clearances.
        self._distance_model = dm = clearance_model(gm, n_rob)
        self._distance_data = clearance_data(dm)
        pairs = (
            np.array([p.first for p in dm.collisionPairs], int),
            np.array([p.second - n_rob for p in dm.collisionPairs], int),
        )
        self._bounds = PairBounds.build(
            robot, list(dm.geometryObjects)[:n_rob], self.obstacles, pairs
        )
        self.lever_arms = lever_arms(robot)
        """Per joint, the farthest any collision geometry point can be from its axis [m/rad]."""

    def _new_data(self, gm: pin.GeometryModel) -> pin.GeometryData:
        gd = pin.GeometryData(gm)
        self._set_margins(gd)
        return gd

    def _set_margins(
        self,
        gd: pin.GeometryData,
        link_margin: float | None = None,
        self_margin: float | None = None,
    ) -> None:
        link_margin = self.link_margin if link_margin is None else link_margin
        self_margin = self.self_margin if self_margin is None else self_margin
        for k, is_obstacle in enumerate(self._is_obstacle_pair):
            margin = link_margin if is_obstacle else self_margin
            gd.collisionRequests[k].security_margin = margin

    def inflated_step(self, level: int = 0) -> float:
        """The step :meth:`clear_inflated` covers at ``level``: ``motion_step · 2**level`` [m]."""
        return motion_step(self.link_margin) * 2.0**level

    def _inflated_pool(self, level: int) -> pin.GeometryPool:
        if level not in self._inflated_pools:
            step = self.inflated_step(level)
            pool = pin.GeometryPool(self._model, self.geometry_model, self.n_threads)
            extra = step - motion_step(self.link_margin)  # 0 at level 0
            for gd in pool.getGeometryDatas():
                self._set_margins(gd, self.link_margin + 0.5 * step, self.self_margin + extra)
            self._inflated_pools[level] = pool
        return self._inflated_pools[level]

    @property
    def collision_pairs(self) -> list[tuple[str, str]]:
        """Checked pairs as (geometry, geometry) names."""
        objs = self.geometry_model.geometryObjects
        return [
            (objs[p.first].name, objs[p.second].name) for p in self.geometry_model.collisionPairs
        ]

    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(f"expected a configuration of {self.robot.nq} values, got {q.shape}")
        return q

    def _closest_obstacle(self, q: np.ndarray) -> tuple[float, int, int]:
        dm, dd = self._distance_model, self._distance_data
        k = pin.computeDistances(self._model, self._data, dm, dd, q)
        COUNT.distances += len(dm.collisionPairs)
        pair = dm.collisionPairs[k]
        return float(dd.distanceResults[k].min_distance), pair.first, pair.second

    def is_clear(self, q: np.ndarray) -> bool:
        """Whether one configuration ``q`` is clear (the booleans of :meth:`check`, fastest)."""
        q = self._check_q(q)
        gm, gd = self.geometry_model, self.geometry_data
        COUNT.configurations += 1
        return not pin.computeCollisions(self._model, self._data, gm, gd, q, True)

    def check(self, q: np.ndarray) -> ConfigCheck:
        """Check one configuration ``q`` [rad or m]: clearance and the closest link/obstacle."""
        q = self._check_q(q)
        gm, gd = self.geometry_model, self.geometry_data
        COUNT.configurations += 1
        pin.computeCollisions(self._model, self._data, gm, gd, q, False)
        hits = [k for k, r in enumerate(gd.collisionResults) if r.isCollision()]
        if self.obstacles:
            distance, a, b = self._closest_obstacle(q)
            link, other = self._names[a], self._names[b]
        else:
            distance, link, other = float("inf"), "", ""
        obstacle_hits = [k for k in hits if self._is_obstacle_pair[k]]
        self_hits = [k for k in hits if not self._is_obstacle_pair[k]]
        if not obstacle_hits and self_hits:
            pair = gm.collisionPairs[self_hits[0]]
            return ConfigCheck(
                False, distance, self._names[pair.first], self._names[pair.second], True
            )
        return ConfigCheck(not hits, distance, link, other, False)

    def clearance_bounds(self, Q: np.ndarray) -> np.ndarray:
        """Lower bounds of the link–obstacle clearances of many configurations [m].

        Vectorised (:class:`~swarmplan.collision.bounds.PairBounds`, no GJK); ``inf`` without
        obstacles. Only valid where the configuration is not penetrating an obstacle (a
        clearance the bound puts at or below 0 must be computed).
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if not self.obstacles:
            return np.full(len(Q), np.inf)
        if self._bounds is None:
            return np.full(len(Q), -np.inf)
        out = np.empty(len(Q))
        for start in range(0, len(Q), BOUND_CHUNK):
            out[start : start + BOUND_CHUNK] = self._bounds.clearance(
                Q[start : start + BOUND_CHUNK]
            )
        return out

    def clear_inflated(self, Q: np.ndarray, level: int = 0) -> np.ndarray:
        """Booleans of many configurations with margins inflated for a sampling step.

        With ``step = inflated_step(level)``, the obstacle margin is ``link_margin + step / 2``
        and the self margin ``self_margin + step − motion_step(link_margin)``: a configuration
        that passes keeps both margins wherever no point moves more than ``step / 2`` from it
        (level 0: :attr:`inflated_margin`). No distances, just coal's collision tests (see
        :func:`~swarmplan.collision.motion.motion_clear_fast`).
        """
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        threads = self.n_threads if len(Q) >= PARALLEL_MIN_BATCH else 1
        COUNT.configurations += len(Q)
        hit = pin.computeCollisionsInParallel(
            threads, self._inflated_pool(level), np.asfortranarray(Q.T), True, False
        )
        return ~np.asarray(hit, dtype=bool).reshape(len(Q))

    def check_batch(self, Q: np.ndarray, distances: bool = True) -> ConfigsCheck:
        """Check many configurations at once.

        Args:
            Q: Configurations, shape (N, nq) [rad or m].
            distances: Also compute each configuration's link–obstacle clearance (exact: the
                minimum over every pair, computing only the pairs a bounding-sphere lower bound
                cannot rule out; skip it when only the booleans are needed: ~1.5-2x faster).
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.robot.nq:
            raise ValueError(
                f"expected configurations of shape (N, {self.robot.nq}), got {Q.shape}"
            )
        n = len(Q)
        if n == 0:
            return ConfigsCheck(np.zeros(0, bool), np.zeros(0))
        threads = self.n_threads if n >= PARALLEL_MIN_BATCH else 1
        COUNT.configurations += n
        hit = pin.computeCollisionsInParallel(
            threads, self._pool, np.asfortranarray(Q.T), True, False
        )
        clear = ~np.asarray(hit, dtype=bool).reshape(n)
        if not distances:
            return ConfigsCheck(clear, np.full(n, np.nan))
        if not self.obstacles:
            return ConfigsCheck(clear, np.full(n, np.inf))
        return ConfigsCheck(clear, self._clearances(Q))

    def _clearances(self, Q: np.ndarray) -> np.ndarray:
        """Link–obstacle clearance of each configuration, exact for the checked geometry [m].

        The same numbers as :meth:`check` (which computes every pair): each pair's
        distance is a function of the placements alone (no GJK warm start).

        With :class:`PairBounds`, each configuration's pairs are visited in increasing lower
        bound and the visit stops at the first positive bound not below the smallest distance
        found: every skipped pair is separated by at least that much, so the minimum is the one
        over all pairs. Pairs whose bound is not positive are always computed: coal's
        penetration depths are not the exact minimal translations (a sphere in a cylinder can
        come out deeper than it is), so a bound is only compared with GJK distances.
        """
        model, data = self._model, self._data
        dm, dd = self._distance_model, self._distance_data
        out = np.empty(len(Q))
        if self._bounds is None or len(Q) < SMALL_BATCH:
            results = dd.distanceResults
            for i, q in enumerate(Q):
                out[i] = results[pin.computeDistances(model, data, dm, dd, q)].min_distance
            COUNT.distances += len(Q) * len(dm.collisionPairs)
            return out
        update, distance = pin.updateGeometryPlacements, pin.computeDistance
        inf = float("inf")
        queries = 0
        for start in range(0, len(Q), BOUND_CHUNK):
            chunk = Q[start : start + BOUND_CHUNK]
            lower = self._bounds.lower(chunk)
            order = np.argsort(lower, axis=1)
            lower = np.take_along_axis(lower, order, axis=1)
            for i, q in enumerate(chunk):
                update(model, data, dm, dd, q)
                best = inf
                for k, bound in zip(order[i].tolist(), lower[i].tolist(), strict=True):
                    if bound >= best and bound > 0:
                        break
                    d = distance(dm, dd, k).min_distance
                    queries += 1
                    if d < best:
                        best = d
                out[start + i] = best
        COUNT.distances += queries
        return out

    def motion_clear(self, waypoints: np.ndarray) -> MotionCheck:
        """Check a joint-space polyline; see :func:`swarmplan.collision.motion.motion_clear`."""
        return motion_clear(self, waypoints)

    def motion_is_clear(self, waypoints: np.ndarray) -> tuple[bool, int]:
        """Whether a polyline is proven clear, and its first failing segment (-1 if none).

        See :func:`swarmplan.collision.motion.motion_clear_fast`.
        """
        return motion_clear_fast(self, waypoints)
