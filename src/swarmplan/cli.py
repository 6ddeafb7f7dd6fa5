"""The ``swarmplan`` command line: ``main(argv)`` dispatches to the modules in ``commands/``.

Exit status: 0 on success, 1 when the job is impossible (:class:`InfeasibleError`), 2 on bad
input (:class:`InputError`, or a usage error). Errors print one line on stderr, never a traceback.
Each sub-command lives in ``swarmplan/commands/<name>.py`` with ``register(subparsers)``; heavy
optional parts (viewer, browser, Dask) are imported only by the command that needs them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from swarmplan import __version__
from swarmplan.errors import SwarmplanError

COMMANDS = ("urdf", "check", "fk", "collide", "order", "study", "ik", "plan", "view")
"""Sub-commands, in the order ``--help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="swarmplan",
        description="Plan robot-arm tasks: order targets (MACO), solve IK (QPSO), check the arm.",
    )
    parser.add_argument("--version", action="version", version=f"swarmplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"swarmplan.commands.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit status."""
    parser = build_parser()
    words = list(sys.argv[1:] if argv is None else argv)
    command = next((w for w in words if not w.startswith("-")), "")
    try:
        args = parser.parse_args(words)  # argument types may raise InputError (e.g. --seed)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return int(args.func(args) or 0)
    except SwarmplanError as exc:
        print(f"swarmplan {command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"swarmplan {command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:  # a path the user gave cannot be read or written
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"swarmplan {command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
