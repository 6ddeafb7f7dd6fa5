"""Stream solver progress to the viewer without slowing the solver: `LiveProgress`.

Solvers report through plain callbacks; a :class:`LiveProgress` turns them into drawing calls,
sending at most one update per ``min_interval_s`` for each kind (tour, swarm). Each send is a
round trip to the meshcat server (about a millisecond), so unthrottled per-iteration updates
from a swarm of hundreds of particles would cost more than the solving. :meth:`flush` sends
the last state that was held back.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from swarmplan.scene import Scene
from swarmplan.viz.draw import clear_live, show_best_tour, show_swarm_points
from swarmplan.viz.viewer import Viewer


class LiveProgress:
    """Throttled live drawing of the best tour and of swarm end-effector points.

    Args:
        viewer: The viewer (its scene should already be drawn with ``show_scene``).
        scene: The scene whose targets tours index and whose robot gives swarm FK.
        min_interval_s: Least time between two sends of the same kind [s].
        clock: Monotonic clock [s] (a parameter so tests can drive it).

    Attributes:
        sent: Number of updates sent, by kind (``"tour"``, ``"swarm"``).
    """

    def __init__(
        self,
        viewer: Viewer,
        scene: Scene,
        min_interval_s: float = 0.1,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.viewer = viewer
        self.scene = scene
        self.min_interval_s = float(min_interval_s)
        self.clock = clock
        self.sent = {"tour": 0, "swarm": 0}
        self._last = {"tour": -np.inf, "swarm": -np.inf}
        self._pending: dict[str, object] = {}

    def _due(self, kind: str, value: object) -> bool:
        now = self.clock()
        if now - self._last[kind] >= self.min_interval_s:
            self._last[kind] = now
            self._pending.pop(kind, None)
            self.sent[kind] += 1
            return True
        self._pending[kind] = value
        return False

    def tour(self, order: Sequence[int]) -> None:
        """Report the best tour so far (target indices in visiting order)."""
        order = [int(i) for i in order]
        if self._due("tour", order):
            show_best_tour(self.viewer, self.scene, order)

    def swarm_points(self, points: np.ndarray) -> None:
        """Report swarm end-effector positions, shape (n, 3) [m]."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if self._due("swarm", ("points", points)):
            show_swarm_points(self.viewer, points)

    def swarm_configurations(self, q: np.ndarray) -> None:
        """Report swarm particles as joint values, shape (n, nq) [rad or m] (FK done here)."""
        q = np.asarray(q, dtype=float).reshape(-1, self.scene.robot.nq)
        if self._due("swarm", ("q", q)):
            show_swarm_points(self.viewer, self.scene.robot.fk_batch(q))

    def flush(self) -> None:
        """Send the latest held-back update of each kind."""
        pending, self._pending = self._pending, {}
        if "tour" in pending:
            show_best_tour(self.viewer, self.scene, pending["tour"])
            self.sent["tour"] += 1
        if "swarm" in pending:
            kind, value = pending["swarm"]
            points = self.scene.robot.fk_batch(value) if kind == "q" else value
            show_swarm_points(self.viewer, points)
            self.sent["swarm"] += 1

    def clear(self) -> None:
        """Remove everything streamed so far."""
        self._pending = {}
        clear_live(self.viewer)
