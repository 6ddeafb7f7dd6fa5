"""`TourProblem`: the targets' pairwise straight-line lengths with blocked pairs at infinity.

A tour visits every target once, starting at :attr:`TourProblem.first`; a closed tour returns to
it. A pair whose straight end-effector segment meets an obstacle is *blocked* (infinite length)
and can never be an edge of a tour (the paper's Section 3.1).

Decisions:
    * Lengths must be symmetric (segments have no direction); solvers rely on it.
    * A closed tour's start does not change its length, so the first target is fixed without loss
      of generality; its direction is whatever the solver found (both have the same length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.errors import InfeasibleError, InputError


def _checked_lengths(lengths: np.ndarray) -> np.ndarray:
    """A read-only float copy of a length matrix, its diagonal 0, or :class:`InputError`."""
    d = np.array(lengths, dtype=float)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] < 1:
        raise InputError(f"tour lengths must be a square (n, n) matrix, got shape {d.shape}")
    np.fill_diagonal(d, 0.0)
    if np.isnan(d).any() or (d < 0).any():
        raise InputError("tour lengths must be non-negative numbers or inf (blocked)")
    both_inf = np.isinf(d) & np.isinf(d.T)
    with np.errstate(invalid="ignore"):
        finite_diff = np.where(both_inf, 0.0, np.abs(d - d.T))
    if np.isinf(d).sum() != both_inf.sum() or (finite_diff > 1e-9 * (1 + np.abs(d))).any():
        raise InputError("tour lengths must be symmetric (a segment has no direction)")
    d.setflags(write=False)
    return d


@dataclass(frozen=True)
class _TourProblemFields:
    """What a :class:`TourProblem` stores, normalised by its constructor before it is built."""

    lengths: np.ndarray
    closed: bool
    first: int
    points: np.ndarray | None
    names: tuple[str, ...]


class TourProblem(_TourProblemFields):
    """Order ``n`` targets into the shortest feasible tour (frozen).

    The constructor checks and normalises its arguments (read-only float copies, the diagonal
    set to 0, default names) and then builds the frozen fields from them.

    Args:
        lengths: Symmetric (n, n) matrix of segment lengths [m], ``np.inf`` for blocked pairs;
            the diagonal is ignored.
        closed: Whether the tour returns to its first target.
        first: Index of the target visited first.
        points: Optional (n, 3) target positions [m] (for plots only).
        names: Optional labels of the targets (for messages).

    Raises:
        InputError: On a malformed matrix (shape, NaN, negative or asymmetric entries) or a
            ``first`` out of range.
    """

    def __init__(
        self,
        lengths: np.ndarray,
        closed: bool = True,
        first: int = 0,
        points: np.ndarray | None = None,
        names: tuple[str, ...] = (),
    ) -> None:
        d = _checked_lengths(lengths)
        n = d.shape[0]
        if not 0 <= int(first) < n:
            raise InputError(f"first target must be an index below {n}, got {first}")
        p = None
        if points is not None:
            p = np.array(points, dtype=float).reshape(n, 3)
            p.setflags(write=False)
        labels = tuple(names) or tuple(f"target {i}" for i in range(n))
        super().__init__(d, bool(closed), int(first), p, labels)

    @classmethod
    def from_points(
        cls,
        points: np.ndarray,
        blocked: list[tuple[int, int]] | None = None,
        closed: bool = True,
        first: int = 0,
    ) -> TourProblem:
        """Euclidean problem on (n, 2) or (n, 3) points [m], with optional blocked pairs."""
        p = np.asarray(points, dtype=float)
        d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
        for i, j in blocked or ():
            d[i, j] = d[j, i] = np.inf
        p3 = np.hstack([p, np.zeros((len(p), 3 - p.shape[1]))]) if p.shape[1] < 3 else p
        return cls(d, closed=closed, first=first, points=p3)

    # -- facts ------------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of targets."""
        return int(self.lengths.shape[0])

    @property
    def finite(self) -> np.ndarray:
        """(n, n) boolean: pairs that may be edges (off-diagonal and not blocked)."""
        f = np.isfinite(self.lengths)
        np.fill_diagonal(f, False)
        return f

    @property
    def blocked(self) -> list[tuple[int, int]]:
        """Blocked pairs (i, j) with i < j."""
        i, j = np.nonzero(np.triu(~np.isfinite(self.lengths), 1))
        return [(int(a), int(b)) for a, b in zip(i, j, strict=True)]

    def tour_length(self, order: np.ndarray | list[int]) -> float:
        """Length of a tour given as a visiting order [m] (``inf`` if it uses a blocked pair)."""
        return float(self.tour_lengths(np.asarray(order, dtype=int)[None, :])[0])

    def tour_lengths(self, orders: np.ndarray) -> np.ndarray:
        """Lengths of many tours, ``orders`` shape (m, n) → (m,) [m]."""
        orders = np.asarray(orders, dtype=int)
        d = self.lengths
        total = d[orders[:, :-1], orders[:, 1:]].sum(axis=1)
        if self.closed and orders.shape[1] > 1:
            total = total + d[orders[:, -1], orders[:, 0]]
        return total

    def is_tour(self, order: np.ndarray | list[int]) -> bool:
        """Whether ``order`` is a permutation of all targets starting at :attr:`first`."""
        o = np.asarray(order)
        return (
            o.shape == (self.n,)
            and int(o[0]) == self.first
            and np.array_equal(np.sort(o), np.arange(self.n))
        )

    def check_tour(self, order: np.ndarray | list[int], solver: str = "solver") -> None:
        """Raise unless ``order`` is a permutation of every target starting at :attr:`first`.

        Every tour a solver returns goes through this before anything uses it: a tour that
        skips targets must never reach a plan as a short, "complete" one.

        Raises:
            SolverError: Naming the solver and what is wrong with the tour (exit 1).
        """
        from swarmplan.errors import SolverError

        o = np.asarray(order)
        if o.ndim == 1 and o.size and self.is_tour(o):
            return
        shown = " ".join(str(int(v)) for v in o.ravel()[:20]) + (" ..." if o.size > 20 else "")
        raise SolverError(
            f"the {solver} tour [{shown}] is not a visit of each of the {self.n} targets once "
            f"from target {self.first}; the result was discarded (a solver bug: please report "
            "it with the scene; other [order] settings may avoid it)"
        )

    def check_feasible(self) -> None:
        """Raise when a simple necessary condition for a feasible tour fails.

        Closed tours need every target to have at least two unblocked neighbours, open tours at
        least one, and the unblocked pairs must connect all targets. Passing this check does not
        prove a tour exists (the exact solver does, for small instances).

        Raises:
            InfeasibleError: Naming the target or the disconnected group of targets.
        """
        n = self.n
        if n <= 1:
            return
        finite = self.finite
        degree = finite.sum(axis=1)
        need = 2 if self.closed and n >= 3 else 1
        for k in range(n):
            if degree[k] < need:
                free = [int(j) for j in np.nonzero(finite[k])[0]]
                raise InfeasibleError(
                    f"no collision-free tour: {self.names[k]} (index {k}) has "
                    f"{degree[k]} unblocked neighbour{'s' if degree[k] != 1 else ''} "
                    f"{free}, a {'closed' if self.closed else 'open'} tour needs {need}"
                )
        seen = np.zeros(n, dtype=bool)
        seen[self.first] = True
        frontier = [self.first]
        while frontier:
            nxt = np.nonzero(finite[frontier].any(axis=0) & ~seen)[0]
            seen[nxt] = True
            frontier = list(nxt)
        if not seen.all():
            cut = [int(k) for k in np.nonzero(~seen)[0]]
            raise InfeasibleError(
                f"no collision-free tour: targets {cut} cannot be reached from target "
                f"{self.first} through unblocked pairs"
            )

    def canonical(self, order: np.ndarray) -> np.ndarray:
        """The tour as reported, starting at :attr:`first`.

        A closed tour is rotated to start at :attr:`first` and runs in the direction whose
        second target has the smaller index (both directions have the same length; the plan may
        still reverse it). Open tours are returned unchanged.
        """
        o = np.asarray(order, dtype=int)
        if self.closed and len(o) > 2:
            k = int(np.nonzero(o == self.first)[0][0])
            o = np.roll(o, -k)
            if o[1] > o[-1]:
                o = np.concatenate([o[:1], o[1:][::-1]])
        return o.copy()
