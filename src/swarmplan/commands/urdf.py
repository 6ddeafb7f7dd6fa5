"""``swarmplan urdf TABLE [-o OUT]``: write the URDF of a DH table file."""

from __future__ import annotations

import argparse
import sys

from swarmplan.io import files
from swarmplan.robot.dh import load_dh_table, urdf_string


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``urdf`` sub-command."""
    p = sub.add_parser(
        "urdf",
        help="write the URDF of a DH table file",
        description="Write the URDF (metres, revolute joints with limits, "
        "collision and visual geometry) of a standard-DH table file.",
    )
    p.add_argument("table", help="DH table file (TOML), e.g. robots/table1_arm.toml")
    p.add_argument("-o", "--output", help="URDF file to write (default: stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the URDF."""
    text = urdf_string(load_dh_table(args.table))
    if args.output:
        files.write_text(args.output, text)
        print(f"wrote {args.output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0
