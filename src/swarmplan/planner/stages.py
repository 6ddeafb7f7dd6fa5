"""Stage timings and progress: ``with stages.stage("order"):`` around each stage of a plan.

:class:`Stages` reports a stage's start and end through the plan's ``progress`` callback and adds
its wall time to :attr:`Stages.timings` (a stage entered twice adds up); ``step`` reports progress
inside a stage.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

Progress = Callable[[str, dict], None]
"""``progress(stage, info)``: called as stages start and finish (and per target in IK)."""


def silent(stage: str, info: dict) -> None:
    """The default progress callback: report nothing."""


@dataclass
class Stages:
    """The stages of one plan: their wall times, and the progress callback they report to.

    Attributes:
        report: The progress callback.
        timings: Wall time of each stage so far [s].
    """

    report: Progress = silent
    timings: dict[str, float] = field(default_factory=dict)

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time the block as stage ``name``, reporting its start and end."""
        self.report(name, {"event": "start"})
        started = time.perf_counter()
        try:
            yield
        finally:
            self.timings[name] = self.timings.get(name, 0.0) + time.perf_counter() - started
        self.report(name, {"event": "done", "seconds": self.timings[name]})

    def step(self, name: str, done: int, total: int | None) -> None:
        """Report progress inside stage ``name``: ``done`` of ``total`` (``None``: unknown)."""
        self.report(name, {"event": "step", "done": done, "total": total})
