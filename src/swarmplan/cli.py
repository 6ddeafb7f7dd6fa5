"""The ``swarmplan`` command line: ``main(argv)`` dispatches to the modules in ``commands/``.

Exit status: 0 on success, 1 when the job is impossible (:class:`InfeasibleError`), 2 on bad
input (:class:`InputError`, or a usage error), 130 on Ctrl-C. Errors print one line on stderr,
never a traceback; so does a usage error (with the ``--help`` to read) and Ctrl-C at any moment.
Each sub-command lives in ``swarmplan/commands/<name>.py`` with ``register(subparsers)``; heavy
optional parts (viewer, browser, Dask) are imported only by the command that needs them, and
this module imports nothing heavy at the top, so Ctrl-C is handled from the first moment.

Warnings of the libraries underneath are not shown (the one-line contract holds for them too);
``SWARMPLAN_DEBUG=1`` shows them, and the traceback of an internal error.

The process entry point is :func:`run` (the ``swarmplan`` script, ``python -m swarmplan.cli``),
not :func:`main`: under load a Ctrl-C 0.4 s into ``plan`` once printed the one line and still
ended the process with SIGINT (status -2), past :func:`main`'s return (the interpreter, or C
code it ran, kept the interrupt). :func:`run` leaves with ``os._exit(130)`` as soon as
:func:`main` returns 130, after flushing, so nothing later can turn it into a signal death. A
Ctrl-C that Python wraps in another exception (``__set_name__`` in a class body being imported
turns it into a ``RuntimeError``) is still a Ctrl-C: 130 and the same line, never "internal
error".
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Sequence
from typing import NoReturn

from swarmplan import __version__
from swarmplan.errors import InputError, SwarmplanError, UsageError

COMMANDS = ("urdf", "check", "fk", "collide", "order", "study", "ik", "plan", "view")
"""Sub-commands, in the order ``--help`` lists them."""


class ArgumentParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line with the fix (exit 2)."""

    help_for: str | None = None
    """The command whose ``--help`` an error at the top level points to (set by :func:`main`)."""

    def error(self, message: str) -> NoReturn:
        """Raise :class:`UsageError` naming the ``--help`` to read instead of printing usage."""
        raise UsageError(f"{message} (see '{self.help_for or self.prog} --help')")


def build_parser() -> ArgumentParser:
    """Return the argument parser with every available sub-command."""
    parser = ArgumentParser(
        prog="swarmplan",
        description="Plan robot-arm tasks: order targets (MACO), solve IK (QPSO), check the arm.",
    )
    parser.add_argument("--version", action="version", version=f"swarmplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for name in COMMANDS:
        importlib.import_module(f"swarmplan.commands.{name}").register(sub)
    for command in sub.choices.values():
        command.add_argument("--max-memory", metavar="GIB", type=float, help=MEMORY_HELP)
    return parser


MEMORY_HELP = (
    "memory budget in GiB (default 2): a size setting, trajectory.csv or viewer animation that "
    "would need more is refused before it is allocated, naming the field"
)


def _memory_gib(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"expected a number of GiB, got {text!r}", field="--max-memory") from None


def _set_memory_budget(words: list[str]) -> None:
    """Set the process's memory budget from ``--max-memory`` (the default when not given)."""
    from swarmplan.io import memory

    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--max-memory", type=_memory_gib, default=memory.DEFAULT_GIB)
    known, _ = pre.parse_known_args(words)
    memory.set_budget(known.max_memory)


def _one_line(text: object) -> str:
    """The message on one line (a scene's names may hold newlines)."""
    return " ".join(str(text).split())


def _debug() -> bool:
    return os.environ.get("SWARMPLAN_DEBUG", "") not in ("", "0")


def _interrupted(exc: BaseException | None) -> bool:
    """Whether a Ctrl-C is the cause (or context) of ``exc``."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _report_interrupt(name: str, exc: BaseException) -> int:
    note = getattr(exc, "note", "")
    print(f"{name}: interrupted" + (f"; {_one_line(note)}" if note else ""), file=sys.stderr)
    return 130


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit status."""
    words = list(sys.argv[1:] if argv is None else argv)
    command = next((w for w in words if w in COMMANDS), "")
    name = f"swarmplan {command}" if command else "swarmplan"
    try:
        with warnings.catch_warnings():
            if not _debug():
                warnings.simplefilter("ignore")
            parser = build_parser()
            parser.help_for = name
            _set_memory_budget(words)  # before the other options: their sizes are checked on it
            args = parser.parse_args(words)  # argument types may raise InputError (e.g. --seed)
            if not getattr(args, "func", None):
                raise UsageError(f"give a command: {', '.join(COMMANDS)} (see 'swarmplan --help')")
            return int(args.func(args) or 0)
    except SwarmplanError as exc:
        print(f"{name}: error: {_one_line(exc)}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:
        return _report_interrupt(name, exc)
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:  # a path the user gave cannot be read or written
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{name}: error: {_one_line(f'{where}{exc.strerror or exc}')}", file=sys.stderr)
        return 2
    except MemoryError:
        if _debug():
            raise
        print(f"{name}: error: out of memory (lower the sizes in the scene)", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug of ours: still one line, unless debugging
        if _interrupted(exc):
            return _report_interrupt(name, exc)
        if _debug():
            raise
        text = _one_line(exc)[:300]
        print(
            f"{name}: internal error: {type(exc).__name__}: {text} "
            "(please report it; SWARMPLAN_DEBUG=1 shows the traceback)",
            file=sys.stderr,
        )
        return 1


def run() -> NoReturn:
    """The process entry point: exit with :func:`main`'s status, 130 on Ctrl-C in any case."""
    code = main()
    if code == 130:  # the interpreter may have been marked to end with SIGINT: leave now
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
