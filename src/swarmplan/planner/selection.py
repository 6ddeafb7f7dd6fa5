"""Selection stage: one configuration per target, by a shortest path over the sets in tour order.

The layers of the search are, in order: the start configuration; for every target of the tour
its *arrival* and its *departure* configurations (both from its set); for a closed tour the
first target again (arrival and departure, the departure fixed to the first visit's); and the
start again with ``[plan] return_to_start``. Consecutive layers are joined by motions
(:mod:`~swarmplan.planner.motions.edges`):

* start → arrival, departure → start: a checked free motion;
* arrival → departure at one target: staying (the same configuration, nothing to do) or a
  *reconfiguration*, a checked self-motion with the end effector fixed at the target (a ladder
  of zero length);
* departure → next arrival: on a line edge, a checked line motion — or, only where no choice of
  configurations joins the edge by a line, a free motion, which costs :data:`FREE_ON_LINE_RAD`
  extra so that it is chosen last; on a free edge, a checked free motion.

A join costs the paper's joint movement between its two configurations, ``Σ_j |q_b − q_a|``
[rad] (Table 2's Σ|Δθ|, decision: the measure the paper minimises; each motion's own joint path
is reported next to it). Which joins count is ``[plan] selection``: ``"visits"`` (default, the
paper's Table 2) counts the start and every target once — the joins back to the first target
of a closed tour, or to the start, must still be feasible but cost nothing; ``"all"`` counts
every motion.

The search is lazy: joins not yet checked are assumed feasible (a line only where its ladder has
a candidate path), and after each shortest-path search the joins it uses
are checked (the motion computed) and set to infinity when no motion exists; the search repeats
until every join it uses is checked, which makes it the least total cost (movement plus the
free-on-line extras, :attr:`Selection.objective`) over the feasible choices. :func:`greedy`
is the baseline reported next to it: from the start, always the cheapest checked join to the
next layer.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from swarmplan.planner.motions.edges import EdgeBook, FreeMotion
from swarmplan.planner.motions.ladder import LineMotion

MAX_ROUNDS = 400
"""Most shortest-path searches for one fixed first configuration."""

START = -1
"""The start configuration, as a stop."""

FREE_ON_LINE_RAD = 4 * np.pi
"""Extra cost of a free motion on a line edge [rad]: it is chosen only when no line can do."""

Role = Literal["start", "arrive", "depart"]


@dataclass(frozen=True)
class Leg:
    """One motion between consecutive layers.

    Attributes:
        start: Target index it leaves (:data:`START`: the start configuration).
        end: Target index it reaches (:data:`START`: back to the start configuration).
        start_config: Index of the configuration it leaves in its target's set (-1: start).
        end_config: Index of the configuration it reaches (-1: start).
        kind: ``"line"``, ``"free"`` or ``"reconfigure"``.
        motion: The checked motion.
    """

    start: int
    end: int
    start_config: int
    end_config: int
    kind: str
    motion: LineMotion | FreeMotion


@dataclass(frozen=True)
class Selection:
    """The chosen configurations and the legs between them.

    Attributes:
        order: Target indices in visiting order.
        configs: Index of the configuration each visited target is reached in (its set).
        departures: Index of the configuration the arm leaves each target in (different from
            ``configs`` where it reconfigures there).
        legs: The motions, in execution order (staying at a target is no motion).
        movement: Σ_j |Δq_j| over the joins that count (``[plan] selection``) [rad].
        joint_path: Σ of the legs' joint path lengths [rad] (at least ``movement``).
        free_on_line: How many legs are free motions on line edges (each costs
            :data:`FREE_ON_LINE_RAD` extra in the search).
    """

    order: tuple[int, ...]
    configs: tuple[int, ...]
    departures: tuple[int, ...]
    legs: tuple[Leg, ...]
    movement: float
    joint_path: float
    free_on_line: int = 0

    @property
    def objective(self) -> float:
        """What the search minimises: ``movement`` plus the free-on-line extras [rad]."""
        return self.movement + FREE_ON_LINE_RAD * self.free_on_line


class _Joins:
    """The layers, the costs of joining consecutive ones (assumed until checked), the motions."""

    def __init__(
        self, book: EdgeBook, order: list[int], closed: bool, back: bool, count: str
    ) -> None:
        self.book = book
        layers: list[tuple[int, Role]] = [(START, "start")]
        for t in order:
            layers += [(t, "arrive"), (t, "depart")]
        self.repeat: int | None = None  # the closing departure layer, fixed to the first's
        if closed and len(order) > 1:
            layers += [(order[0], "arrive"), (order[0], "depart")]
            self.repeat = len(layers) - 1
        if back:
            layers.append((START, "start"))
        self.layers = layers
        counted = 2 * len(order) if count == "visits" else len(layers) - 1
        self.cost: list[np.ndarray] = []
        self.extra: list[np.ndarray] = []
        self.checked: list[np.ndarray] = []
        self.motions: list[dict[tuple[int, int], tuple[str, LineMotion | FreeMotion]]] = []
        for k in range(len(layers) - 1):
            movement, extra = self._assumed(k)
            if k >= counted:
                movement = np.where(np.isfinite(movement), 0.0, np.inf)
            self.cost.append(movement)
            self.extra.append(extra)
            self.checked.append(np.zeros(movement.shape, dtype=bool))
            self.motions.append({})

    def configs(self, t: int) -> np.ndarray:
        if t == START:
            return self.book.world.start[None]
        return self.book.sets[t].configurations

    def _assumed(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Assumed movement (inf: impossible) and extra cost of the joins from layer k."""
        (i, _), (j, _) = self.layers[k], self.layers[k + 1]
        A, B = self.configs(i), self.configs(j)
        movement = np.abs(A[:, None, :] - B[None, :, :]).sum(axis=2)
        extra = np.zeros_like(movement)
        book = self.book
        if i == START or j == START:
            return movement, extra
        if i == j:  # arrival → departure: stay, or reconfigure (assumed possible until checked)
            return movement, extra
        kind = book.judge(i, j).kind
        if kind == "line":
            line = np.isfinite(book.line_bounds(i, j))
            return movement, np.where(line, 0.0, FREE_ON_LINE_RAD)
        if kind == "free":
            return movement, extra
        return np.full_like(movement, np.inf), extra

    def total(self, k: int) -> np.ndarray:
        return self.cost[k] + self.extra[k]

    def check(self, k: int, a: int, b: int) -> bool:
        """Check the join of layer k's config ``a`` with layer k+1's ``b``; feasible?"""
        if self.checked[k][a, b]:
            return bool(np.isfinite(self.cost[k][a, b]))
        (i, _), (j, _) = self.layers[k], self.layers[k + 1]
        book = self.book
        found: tuple[str, LineMotion | FreeMotion] | None = None
        if START in (i, j):
            motion = _free_join(book, i, j, a, b, shortened=False)
            found = None if motion is None else ("free", motion)
        elif i == j:
            if a == b:
                found = ("stay", None)
            else:
                motion = book.reconfigure_motion(i, a, b)
                found = None if motion is None else ("reconfigure", motion)
        else:
            if self.extra[k][a, b] == 0.0 and book.judge(i, j).kind == "line":
                motion = book.line_motion(i, j, a, b)
                if motion is not None:
                    found = ("line", motion)
                else:  # no line after all: a free motion, at the extra cost
                    self.extra[k][a, b] = FREE_ON_LINE_RAD
            if found is None:
                motion = _free_join(book, i, j, a, b, shortened=False)
                found = None if motion is None else ("free", motion)
        self.checked[k][a, b] = True
        if found is None:
            self.cost[k][a, b] = np.inf
        else:
            self.motions[k][(a, b)] = found
        return found is not None


def _shortest(joins: _Joins, first: int | None) -> tuple[float, list[int]]:
    """Cheapest node per layer at the current costs.

    With ``first`` given, the first target's departure is fixed to it, and so is a closed
    tour's last departure.
    """
    cost = np.zeros(1)
    parents = []
    for k in range(len(joins.layers) - 1):
        total = cost[:, None] + joins.total(k)
        if first is not None and k + 1 in (2, joins.repeat):
            mask = np.full(total.shape[1], np.inf)
            mask[first] = 0.0
            total = total + mask[None, :]
        parent = np.argmin(total, axis=0)
        cost = total[parent, np.arange(total.shape[1])]
        parents.append(parent)
    end = int(np.argmin(cost))
    path = [end]
    for parent in reversed(parents):
        path.append(int(parent[path[-1]]))
    return float(cost[end]), path[::-1]


def select(
    book: EdgeBook,
    order: list[int],
    closed: bool,
    return_to_start: bool,
    count: str = "visits",
    on_round: Callable[[int], None] | None = None,
) -> Selection | None:
    """The least-joint-movement choice of configurations along ``order``, or ``None``.

    Args:
        book: The plan's edges and configuration sets.
        order: Target indices in visiting order.
        closed: Whether the tour returns to its first target.
        return_to_start: Whether the plan ends back at the start configuration.
        count: ``"visits"`` or ``"all"`` (see the module docstring).
        on_round: Called with the number of shortest-path searches so far (progress).

    Returns:
        The :class:`Selection`, or ``None`` when no choice joins every layer.
    """
    joins = _Joins(book, order, closed, return_to_start, count)
    firsts = range(len(joins.configs(order[0]))) if joins.repeat is not None else [None]
    best: tuple[float, list[int]] | None = None
    rounds = 0
    for first in firsts:
        for _ in range(MAX_ROUNDS):
            rounds += 1
            if on_round is not None:
                on_round(rounds)
            total, path = _shortest(joins, first)
            if not np.isfinite(total) or (best is not None and total >= best[0]):
                break
            unchecked = [
                k
                for k in range(len(joins.layers) - 1)
                if not joins.checked[k][path[k], path[k + 1]]
            ]
            if not unchecked:
                best = (total, path)
                break
            for k in unchecked:
                joins.check(k, path[k], path[k + 1])
    return None if best is None else _selection(joins, order, best[1])


def _selection(joins: _Joins, order: list[int], path: list[int]) -> Selection:
    legs = []
    for k in range(len(joins.layers) - 1):
        a, b = path[k], path[k + 1]
        kind, motion = joins.motions[k][(a, b)]
        if kind == "stay":
            continue
        (i, _), (j, _) = joins.layers[k], joins.layers[k + 1]
        if kind == "free":  # the search only needed to know it exists: now the shortcut path
            motion = _free_join(joins.book, i, j, a, b, shortened=True)
            assert motion is not None  # the search found this join feasible
        legs.append(Leg(i, j, a if i != START else -1, b if j != START else -1, kind, motion))
    joins_used = range(len(path) - 1)
    movement = float(sum(joins.cost[k][path[k], path[k + 1]] for k in joins_used))
    free_on_line = sum(int(joins.extra[k][path[k], path[k + 1]] > 0.0) for k in joins_used)
    joint_path = float(sum(leg.motion.joint_path_length for leg in legs))
    arrivals = tuple(path[1 : 1 + 2 * len(order) : 2])
    departures = tuple(path[2 : 2 + 2 * len(order) : 2])
    return Selection(
        tuple(order), arrivals, departures, tuple(legs), movement, joint_path, free_on_line
    )


def _free_join(
    book: EdgeBook, i: int, j: int, a: int, b: int, shortened: bool
) -> FreeMotion | None:
    """The free motion from config ``a`` of stop ``i`` to ``b`` of stop ``j``.

    Either stop may be :data:`START`. With ``shortened=False`` it may be OMPL's raw path, which
    is enough to know the join exists.
    """
    if i == START:
        return book.free_motion(START, j, 0, b, shortened)
    if j == START:
        motion = book.free_motion(START, i, 0, a, shortened)
        return None if motion is None else motion.reversed()
    return book.free_motion(i, j, a, b, shortened)


def greedy(
    book: EdgeBook, order: list[int], closed: bool, return_to_start: bool, count: str = "visits"
) -> Selection | None:
    """The greedy baseline: from the start, the cheapest checked join to the next layer.

    Returns:
        The :class:`Selection`, or ``None`` when the greedy choice gets stuck (a closed tour's
        return must reach the first target's chosen configuration).
    """
    joins = _Joins(book, order, closed, return_to_start, count)
    path = [0]
    for k in range(len(joins.layers) - 1):
        row = joins.total(k)[path[-1]]
        allowed = np.arange(len(row)) if k + 1 != joins.repeat else np.array([path[2]])
        chosen = None
        for b in allowed[np.argsort(row[allowed])]:
            if np.isfinite(row[b]) and joins.check(k, path[-1], int(b)):
                chosen = int(b)
                break
        if chosen is None:
            return None
        path.append(chosen)
    return _selection(joins, order, path)
