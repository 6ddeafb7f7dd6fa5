"""Build a UR5 work cell in Python (no scene file) and plan it.

A UR5 from example-robot-data over a table, with a post standing on the table between the
targets: ``Scene.build`` takes the robot, the obstacle shapes and the targets in millimetres,
validates them like a scene file, and ``swarmplan.plan`` orders the eight targets, picks a
configuration for each and checks the whole arm along every motion.

Run (about 25 s of CPU on a busy 2-core machine; ``--quick``: smaller configuration sets and
quicker IK, about 20 s)::

    python examples/build_ur5_cell.py [--quick] [--out DIR]

It prints every motion (its kind, the end effector's path, the arm's clearance) and writes the
plan to DIR (default: a new temporary folder).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import swarmplan
from swarmplan import Box, Cylinder

TARGETS_MM = [
    [350, -300, 150],
    [500, -350, 250],
    [650, -250, 150],
    [700, -50, 160],
    [650, 150, 150],
    [550, 250, 350],
    [600, 350, 150],
    [400, 380, 120],
]
QUICK = {"set_size": 4, "set_anchors": 2, "set_samples": 16, "direction": "forward"}
"""[plan] keys of a quicker plan: fewer configurations per target, the tour one way round."""


def main() -> None:
    """Build the cell, plan it, print its motions and write the plan."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sets, quicker IK")
    parser.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="swarmplan-ur5-"))

    scene = swarmplan.Scene.build(
        robot="ur5",
        ee_frame="tool0",
        units="mm",
        name="ur5_table",
        start=[0, -90, 90, -90, -90, 0],  # degrees, one per joint
        obstacles=[
            Box("table", center=[500, 0, -50], size=[600, 1000, 100]),  # top face at z = 0
            Cylinder("post", center=[500, 0], radius=40, z_min=0, z_max=250),
        ],
        targets=TARGETS_MM,
        collision={"margin": 10, "link_margin": 10},  # every link keeps 10 mm
        plan=QUICK if args.quick else None,
        ik={"preset": "fast"} if args.quick else None,  # fewer particles and iterations
    )
    result = swarmplan.plan(scene, seed=0)

    print(f"{'motion':<12} {'kind':<12} {'path [mm]':>10} {'clearance [mm]':>15}")
    for m in result.motions:
        leg = f"{'start' if m.start is None else m.start} -> {m.end}"
        path, clearance = scene.to_unit(m.ee_path_length), scene.to_unit(m.clearance_bound)
        print(f"{leg:<12} {m.kind:<12} {path:10.1f} {clearance:15.1f}")
    print(f"complete: {result.ok}")
    print(f"tour length: {scene.to_unit(result.tour_length):.1f} mm")
    print(f"cycle time: {result.trajectory.cycle_time_s:.3f} s")
    print(f"wrote {swarmplan.write_plan(result, out)['plan']}")


if __name__ == "__main__":
    main()
