"""Line motions across configurations: a ladder graph along the segment, in the manner of Descartes.

To follow the straight segment ``p_a → p_b`` the arm may start from any configuration of the
first target's set and end in any of the second's. The ladder has one *rung* per point
``p_k = p_a + (k / R)(p_b − p_a)`` and one node per *lane* on every rung:

* **Lanes.** For every pair (start ``s``, end ``e``) a lane tracks the segment from ``s`` by
  damped least squares, one rung at a time, with a null-space drift towards the joint-space
  interpolation ``s + (k / R)(e − s)`` (at most ``max_joint_step`` per rung), so the end effector
  stays on the line while the arm's self-motion moves it towards ``e``. After the last rung the
  lane keeps drifting at ``p_b`` (``settle_rungs`` more nodes, the end effector fixed) until it
  reaches ``e``; the last node is ``e`` itself when the lane got there (within
  :data:`SNAP_RAD`).
* **Nodes** are valid when the end effector is on its point (within a tenth of the tolerance)
  and the arm is clear there; the whole-arm check of a node is made lazily, for the nodes of a
  candidate path, all at once. **Edges** join consecutive rungs, within a lane or across the lanes
  that leave the same start (switching the configuration it drifts towards) when the
  configurations are at most 1.5 ``max_joint_step`` apart; an edge costs its joint movement (L1,
  rad). Lanes are independent, so each start's lanes form a sub-ladder of their own, and a
  configuration added to either set (:meth:`Ladder.extend`) adds only its own lanes.
* **Search.** A shortest path through each start's rungs (dynamic programming) gives each
  pair's cheapest candidate; :meth:`Ladder.motion` then checks the candidate as it
  will be executed (:func:`~swarmplan.planner.motions.check.check_path`, the arm coarse to
  fine) — the whole arm along every joint-space line (proven ≥ ``link_margin``) and the end
  effector within the tolerance of the segment (proven) — and on a failure removes the
  failing edge and searches again. A pair is joined only by a path that passed both checks.

Rungs are at most ``spacing`` apart along the segment and there are enough of them that no lane
needs more than ``max_joint_step`` per rung, so the joint-space line between two rungs stays
close to the segment (its chord error is far below the tolerance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.collision import ArmChecker
from swarmplan.planner.motions.check import check_path
from swarmplan.planner.motions.tracking import track_lanes

SNAP_RAD = 1e-6
"""A lane whose last node is this close to its end configuration (every joint) ends there."""

MAX_RUNGS = 400
"""Most rungs of one ladder (long segments get a coarser spacing)."""

MAX_SEARCHES = 60
"""Most shortest-path searches of one pair (node checks and motion checks)."""


@dataclass(frozen=True)
class LadderSettings:
    """How a ladder is built.

    Attributes:
        spacing: Largest end-effector step between rungs [m].
        tolerance: Largest distance of the end effector from the segment, everywhere [m].
        max_joint_step: Largest joint change between consecutive nodes of a path [rad].
        settle_rungs: Nodes after the last rung where a lane drifts at ``p_b`` towards its end.
        damping: Damping of the least-squares steps [m].
        max_checks: Candidate paths checked per pair before the pair counts as not joined.
    """

    spacing: float = 2e-3
    tolerance: float = 1e-3
    max_joint_step: float = 0.03
    settle_rungs: int = 30
    damping: float = 1e-6
    max_checks: int = 6


@dataclass(frozen=True)
class LineMotion:
    """A checked motion along the segment from ``starts[start]`` to ``ends[end]``.

    Attributes:
        start: Index of the start configuration.
        end: Index of the end configuration.
        waypoints: Configurations, shape (M, nq) [rad or m]; first and last exactly the start
            and end configurations; executed as straight joint-space lines.
        line: ``(first, last)`` waypoint indices of the part that moves along the segment;
            before ``first`` and after ``last`` the arm changes configuration at a target (end
            effector fixed): a ladder settles into its end configuration at ``p_b``.
        joint_path_length: Σ over the joint-space lines of Σ_j |Δq_j| [rad or m].
        min_clearance: Proven lower bound of the whole-arm clearance along the motion [m].
        max_deviation: Proven bound of the end effector's distance from the segment [m].
    """

    start: int
    end: int
    waypoints: np.ndarray
    line: tuple[int, int]
    joint_path_length: float
    min_clearance: float
    max_deviation: float

    def reversed(self) -> LineMotion:
        """The same motion run backwards (from ``end`` to ``start``)."""
        last = len(self.waypoints) - 1
        return LineMotion(
            self.end,
            self.start,
            self.waypoints[::-1].copy(),
            (last - self.line[1], last - self.line[0]),
            self.joint_path_length,
            self.min_clearance,
            self.max_deviation,
        )


class _Lanes:
    """The lanes leaving one start configuration: nodes, what is known of them, transitions.

    A node is assumed clear until it is checked (:meth:`mark`); the transitions of a node found
    not clear are removed.
    """

    def __init__(self, layers: np.ndarray, on_point: np.ndarray, reaches: np.ndarray, step: float):
        self.layers = layers  # (layers, B, nq)
        self.on_point = on_point  # (layers, B) the end effector is on the rung's point
        self._step = step
        self.checked = np.zeros_like(on_point)
        self.checked[0] = True  # the start configuration is clear (it comes from a set)
        self._failed = np.zeros_like(on_point)
        self.reaches = reaches  # (B,) the lane ends in its end configuration
        diff = np.abs(layers[1:, :, None, :] - layers[:-1, None, :, :])  # (k, to, from, nq)
        cost = diff.sum(axis=3)
        ok = (diff.max(axis=3) <= 1.5 * step) | np.eye(layers.shape[1], dtype=bool)[None]
        ok &= on_point[1:, :, None] & on_point[:-1, None, :]
        self.costs = np.where(ok, cost, np.inf)  # (layers - 1, to, from)

    def with_lanes(self, layers: np.ndarray, on_point: np.ndarray, reaches: np.ndarray):
        """These lanes and more: what is known of the old ones (checks, removed edges) stays."""
        old = self.layers.shape[1]
        step = self._step
        merged = _Lanes(
            np.concatenate([self.layers, layers], axis=1),
            np.concatenate([self.on_point, on_point], axis=1),
            np.concatenate([self.reaches, reaches]),
            step,
        )
        merged.checked[:, :old] = self.checked
        merged.costs[:, :old, :old] = self.costs
        for k, lane in zip(*np.nonzero(self.checked & ~self._clear_known()), strict=True):
            merged.mark(np.array([k]), np.array([lane]), np.array([False]))
        return merged

    def _clear_known(self) -> np.ndarray:
        """Nodes checked and found clear (an unchecked node counts as not yet known)."""
        return self.checked & ~self._failed

    def mark(self, k: np.ndarray, lane: np.ndarray, clear: np.ndarray) -> None:
        """Record the checks of nodes (layer ``k``, ``lane``); remove the edges of failures."""
        self.checked[k, lane] = True
        self._failed[k[~clear], lane[~clear]] = True
        for kk, ll in zip(k[~clear], lane[~clear], strict=True):
            if kk < len(self.costs):
                self.costs[kk, :, ll] = np.inf
            if kk > 0:
                self.costs[kk - 1, ll, :] = np.inf

    def search(self) -> tuple[np.ndarray, np.ndarray]:
        """Cheapest cost to every lane's last node and the parent pointers, (B,), (k, B)."""
        B = self.layers.shape[1]
        cost = np.where(self.on_point[0], 0.0, np.inf)
        parents = np.empty((len(self.costs), B), dtype=int)
        for k, step in enumerate(self.costs):
            total = step + cost[None, :]  # (to, from)
            parents[k] = np.argmin(total, axis=1)
            cost = total[np.arange(B), parents[k]]
        return cost, parents


class Ladder:
    """The ladder of one segment between two sets of configurations (see the module docstring).

    With ``p_a == p_b`` it is a ladder of zero length: the lanes are self-motions of the arm at
    one point (a reconfiguration), checked with the end effector within the tolerance of it.

    Args:
        checker: The whole-arm checker (its robot is the arm): nodes are checked with its
            booleans, candidate paths with :func:`~swarmplan.planner.motions.check.check_path`.
        starts: Configurations at ``p_a``, shape (A, nq) [rad or m].
        ends: Configurations at ``p_b``, shape (B, nq).
        p_a: Start of the segment [m].
        p_b: End of the segment [m].
        settings: Ladder settings.
    """

    def __init__(
        self,
        checker: ArmChecker,
        starts: np.ndarray,
        ends: np.ndarray,
        p_a: np.ndarray,
        p_b: np.ndarray,
        settings: LadderSettings = LadderSettings(),
    ) -> None:
        self.checker = checker
        self.robot = checker.robot
        self.starts = np.atleast_2d(np.asarray(starts, dtype=float))
        self.ends = np.atleast_2d(np.asarray(ends, dtype=float))
        self.p_a, self.p_b = np.asarray(p_a, float), np.asarray(p_b, float)
        self.settings = settings
        self._motions: dict[tuple[int, int], LineMotion | None] = {}
        length = float(np.linalg.norm(self.p_b - self.p_a))
        gap = np.max(np.abs(self.ends[None] - self.starts[:, None]))
        self.rungs = min(
            MAX_RUNGS,
            max(
                1,
                int(np.ceil(length / settings.spacing)),
                int(np.ceil(gap / settings.max_joint_step)),
            ),
        )
        points = [
            self.p_a + (k / self.rungs) * (self.p_b - self.p_a) for k in range(self.rungs + 1)
        ]
        self._points = np.array(points + [self.p_b] * settings.settle_rungs)
        layers, valid, reaches = self._track(self.starts, self.ends)
        self._sub = [self._lanes(layers, valid, reaches, a) for a in range(len(self.starts))]

    # -- construction -------------------------------------------------------------------------
    def _track(self, S: np.ndarray, E: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Track the lanes of every (start, end) pair of ``S`` × ``E`` at once.

        Returns:
            Nodes (layers, |S|, |E|, nq), whether their end effector is on the rung's point
            (layers, |S|, |E|) and whether each lane ends in its end configuration (|S|, |E|).
        """
        s, robot = self.settings, self.robot
        nA, nB, nq = len(S), len(E), robot.nq
        S_l, E_l = np.repeat(S, nB, axis=0), np.tile(E, (nA, 1))
        chain = robot.chain_arrays
        nodes = track_lanes(
            np.ascontiguousarray(S_l),
            np.ascontiguousarray(E_l),
            np.ascontiguousarray(self._points),
            self.rungs,
            s.max_joint_step,
            s.damping,
            SNAP_RAD,
            robot.lower,
            robot.upper,
            chain.revolute,
            chain.index,
            chain.affine,
            chain.tip,
        )  # (layers, L, nq)
        n_layers = len(nodes)
        flat = nodes.reshape(-1, nq)
        near = np.linalg.norm(
            robot.fk_batch(flat) - np.repeat(self._points, len(S_l), axis=0), axis=1
        )
        valid = (near <= 0.1 * s.tolerance).reshape(n_layers, -1)
        reaches = (np.max(np.abs(nodes[-1] - E_l), axis=1) <= SNAP_RAD) & valid[-1]
        nodes[-1][reaches] = E_l[reaches]  # the last node of a lane that got there is its end
        return (
            nodes.reshape(n_layers, nA, nB, nq),
            valid.reshape(n_layers, nA, nB),
            reaches.reshape(nA, nB),
        )

    def _lanes(self, layers, valid, reaches, a: int) -> _Lanes:
        return _Lanes(layers[:, a], valid[:, a], reaches[a], self.settings.max_joint_step)

    def extend(self, starts: np.ndarray | None = None, ends: np.ndarray | None = None) -> None:
        """Add start or end configurations: only their own lanes are tracked."""
        if ends is not None and len(ends):
            ends = np.atleast_2d(ends)
            layers, valid, reaches = self._track(self.starts, ends)
            for a, sub in enumerate(self._sub):
                self._sub[a] = sub.with_lanes(layers[:, a], valid[:, a], reaches[a])
            self.ends = np.vstack([self.ends, ends])
        if starts is not None and len(starts):
            starts = np.atleast_2d(starts)
            layers, valid, reaches = self._track(starts, self.ends)
            self._sub += [self._lanes(layers, valid, reaches, a) for a in range(len(starts))]
            self.starts = np.vstack([self.starts, starts])

    # -- search --------------------------------------------------------------------------------
    def cost_bounds(self) -> np.ndarray:
        """Joint movement of each pair's cheapest candidate path, shape (A, B) (inf: none).

        A lower bound on the pair's motion: candidates still have to pass :meth:`motion`.
        """
        out = np.full((len(self.starts), len(self.ends)), np.inf)
        for a, sub in enumerate(self._sub):
            cost, _ = sub.search()
            out[a] = np.where(sub.reaches, cost, np.inf)
        return out

    def _path(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray] | None:
        sub = self._sub[a]
        cost, parents = sub.search()
        if not (sub.reaches[b] and np.isfinite(cost[b])):
            return None
        route = [b]
        for k in range(len(parents) - 1, -1, -1):
            route.append(int(parents[k, route[-1]]))
        route = np.array(route[::-1])
        return sub.layers[np.arange(len(route)), route], route

    def motion(self, a: int, b: int) -> LineMotion | None:
        """The checked line motion from start ``a`` to end ``b``, or ``None`` (cached)."""
        if (a, b) not in self._motions:
            self._motions[(a, b)] = self._find(a, b)
        return self._motions[(a, b)]

    def _find(self, a: int, b: int) -> LineMotion | None:
        s = self.settings
        sub = self._sub[a]
        checks = 0
        for _ in range(MAX_SEARCHES):
            found = self._path(a, b)
            if found is None:
                return None
            W, route = found
            layer = np.arange(len(route))
            todo = ~sub.checked[layer, route]
            if todo.any():  # check the path's unchecked nodes at once, then search again
                clear = self.checker.check_batch(W[todo], False).clear
                sub.mark(layer[todo], route[todo], clear)
                if not clear.all():
                    continue
            if checks == s.max_checks:
                return None
            checks += 1
            keep = np.concatenate([[True], np.any(W[1:] != W[:-1], axis=1)])
            W_kept, layers = W[keep], np.flatnonzero(keep)
            check = check_path(
                self.checker,
                W_kept,
                "line",
                self.p_a,
                self.p_b,
                s.tolerance,
                fast=True,
                stop_at_arm=True,
            )
            if check.clear:
                last = int(np.searchsorted(layers, self.rungs, side="right")) - 1
                return LineMotion(
                    a,
                    b,
                    W_kept,
                    (0, last),
                    float(np.abs(np.diff(W_kept, axis=0)).sum()),
                    check.clearance_bound,
                    check.ee.deviation_bound,
                )
            segment = check.segment
            if segment < 0 or segment + 1 >= len(layers):
                return None
            k0, k1 = layers[segment], layers[segment + 1]
            for k in range(k0, k1):  # remove every edge of the failing joint-space line
                sub.costs[k, route[k + 1], route[k]] = np.inf
        return None

    def best(self, max_pairs: int = 8) -> LineMotion | None:
        """The checked motion of least joint movement, trying the ``max_pairs`` cheapest pairs."""
        bounds = self.cost_bounds()
        for flat in np.argsort(bounds, axis=None)[:max_pairs]:
            a, b = np.unravel_index(flat, bounds.shape)
            if not np.isfinite(bounds[a, b]):
                return None
            motion = self.motion(int(a), int(b))
            if motion is not None:
                return motion
        return None
