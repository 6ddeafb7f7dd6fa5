"""One exception root for every error swarmplan reports to a user.

The command line prints ``str(error)`` as a single line and exits with ``error.exit_code``:
2 for bad input (:class:`InputError` and its children), 1 for a job that is impossible
(:class:`InfeasibleError`: a blocked tour, an unreachable target, a colliding motion) or a
solver that failed (:class:`SolverError`, :class:`ToppraError`).
"""

from __future__ import annotations

from collections.abc import Iterable


class SwarmplanError(Exception):
    """Root of every swarmplan error; its message is one line meant for a user."""

    exit_code: int = 2


class InputError(SwarmplanError):
    """Bad input: a file, field or value the user has to fix.

    Args:
        message: What is wrong and, where it helps, how to fix it.
        file: The file the value came from, if any.
        field: The dotted field path inside that file, e.g. ``targets.points[3]``.
        choices: Valid values, listed in the message when given.
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        field: str | None = None,
        choices: Iterable[str] | None = None,
    ) -> None:
        self.file = file
        self.field = field
        self.choices = sorted(choices) if choices is not None else None
        self.message = message
        super().__init__(self._format())

    def _format(self) -> str:
        head = ": ".join(part for part in (self.file, self.field) if part)
        text = f"{head}: {self.message}" if head else self.message
        if self.choices:
            text += f" (valid: {', '.join(self.choices)})"
        return text


class SceneError(InputError):
    """A scene file that cannot be read or does not validate."""


class TargetObstacleError(SceneError):
    """A target lies inside an obstacle or within the segment margin of one (exit 2).

    Attributes:
        target: The target's index (0-based).
        obstacle: The obstacle's name.
        clearance: The target's signed distance from the obstacle [m].
    """

    def __init__(
        self, message: str, *, target: int, obstacle: str, clearance: float, file: str | None = None
    ) -> None:
        self.target = target
        self.obstacle = obstacle
        self.clearance = clearance
        super().__init__(message, file=file, field=f"targets.points[{target}]")


class RobotError(InputError):
    """A robot that cannot be loaded, or an unknown robot name."""


class FrameError(RobotError):
    """An unknown frame name; the message lists the frames that exist."""


class InfeasibleError(SwarmplanError):
    """The input is valid but the job is impossible (blocked tour, unreachable target, ...)."""

    exit_code = 1


class UsageError(InputError):
    """A command line that does not parse (unknown option, missing argument, bad choice)."""


class SolverError(SwarmplanError):
    """A solver returned a result that fails its own contract (exit 1; a bug to report).

    Raised, for example, when a tour solver's order is not a permutation of the targets: the
    result is never used, whatever produced it.
    """

    exit_code = 1


class ToppraError(SwarmplanError):
    """TOPP-RA found no parametrisation, or none within the limits after grid refinement (exit 1).

    Raised by one timing method on one path (:mod:`swarmplan.planner.timing.toppra_run`); the
    trajectory stage catches it and tries the next path, down to stopping at every corner,
    which always exists, so a plan never fails with it.
    """

    exit_code = 1


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, with a note on what was kept (the command line prints it on its one line).

    Args:
        note: What the interrupted command kept or how to resume, e.g. ``kept 12 runs``.
    """

    def __init__(self, note: str = "") -> None:
        self.note = note
        super().__init__(note)
