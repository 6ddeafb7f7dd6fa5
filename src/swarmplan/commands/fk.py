"""``swarmplan fk ROBOT --deg Q1 … Qn [--frame F] [--json]``: forward kinematics of one frame."""

from __future__ import annotations

import argparse

import numpy as np

from swarmplan.commands.common import load_robot_source, print_json
from swarmplan.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``fk`` sub-command."""
    p = sub.add_parser(
        "fk",
        help="position of a frame for given joint values",
        description="Print a frame's world position for joint values given in degrees "
        "(prismatic joints in the output unit). ROBOT is a URDF path, a DH table file, a scene "
        "file or an example-robot-data name.",
    )
    p.add_argument("robot", help="URDF, DH table, scene file or example-robot-data name")
    p.add_argument(
        "--deg",
        nargs="+",
        type=float,
        required=True,
        metavar="Q",
        help="one value per moving joint, base to tip [deg]",
    )
    p.add_argument("--frame", help="frame name (default: the end-effector frame)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the frame position."""
    source = load_robot_source(args.robot)
    robot = source.robot
    values = np.asarray(args.deg, dtype=float)
    if values.shape != (robot.nq,) or not np.all(np.isfinite(values)):
        problem = (
            f"got {values.size} values" if values.size != robot.nq else "values must be finite"
        )
        raise InputError(
            f"expected {robot.nq} finite joint values ({', '.join(robot.joint_names)}), {problem}",
            field="--deg",
        )
    q = values * robot.si_factors(source.scale)
    frame = args.frame or robot.ee_frame
    position = robot.fk(q, frame) / source.scale
    if args.json:
        print_json({"position": position.tolist(), "unit": source.unit, "frame": frame})
    else:
        x, y, z = position
        print(f"{frame}: ({x:.4f}, {y:.4f}, {z:.4f}) {source.unit}")
        if not robot.within_limits(q):
            print("note: the configuration is outside the joint limits")
    return 0
