"""How much checking a process has done: configurations tested and exact distance queries.

Every :class:`~swarmplan.collision.arm.ArmChecker` adds to one process-wide :data:`COUNT`:
``configurations``, the configurations whose whole arm was tested for collision (coal's
booleans, one per configuration whatever the number of pairs), and ``distances``, the exact
link–obstacle distance queries (one GJK distance of one pair each; the bounds that let most
pairs be skipped are not counted). The planner reads the count before and after a plan
(:func:`since`); worker processes return theirs with their results and the parent adds them
(:func:`add`), so the figure is the same for any number of workers.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class QueryCount:
    """Checks made (see the module docstring)."""

    configurations: int = 0
    distances: int = 0

    def copy(self) -> QueryCount:
        """A snapshot."""
        return QueryCount(self.configurations, self.distances)


COUNT = QueryCount()
"""This process's checks so far."""


def since(before: QueryCount) -> QueryCount:
    """The checks made since the snapshot ``before``."""
    return QueryCount(
        COUNT.configurations - before.configurations, COUNT.distances - before.distances
    )


def add(other: QueryCount) -> None:
    """Add checks made elsewhere (a worker process) to this process's count."""
    COUNT.configurations += other.configurations
    COUNT.distances += other.distances
