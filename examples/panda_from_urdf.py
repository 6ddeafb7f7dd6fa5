"""Plan a Franka Panda loaded from a URDF file: any arm with a URDF works the same way.

example-robot-data ships the Panda's URDF; ``Robot.from_urdf`` reads it (its meshes through
``package_dirs``), and ``Scene.build`` takes the robot as it is. The Panda reaches five points
over its table and beside a crate, lengths in metres; its fingers, which do not move the hand's
frame, are locked automatically.

Run (about 20 s of CPU on a busy 2-core machine)::

    python examples/panda_from_urdf.py [--out DIR]

It prints the robot, the chosen configuration of every target and the plan's length and
cycle time, and writes the plan to DIR (default: a new temporary folder).
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

import swarmplan
from swarmplan import Box


def panda_urdf() -> tuple[Path, Path]:
    """The Panda's URDF in example-robot-data and the folder its ``package://`` paths start in."""
    from example_robot_data.robots_loader import PandaLoader, getModelPath

    relative = os.path.join(PandaLoader.path, PandaLoader.urdf_subpath, PandaLoader.urdf_filename)
    models = Path(getModelPath(relative)).resolve()  # .../share/example-robot-data/robots
    return models / relative, models.parents[1]


def main() -> None:
    """Load the Panda from its URDF, build the scene, plan it and write the plan."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="swarmplan-panda-"))

    urdf, packages = panda_urdf()
    robot = swarmplan.Robot.from_urdf(urdf, ee_frame="panda_hand_tcp", package_dirs=[packages])
    print(f"{urdf.name}: {robot.nq} moving joints {', '.join(robot.joint_names)}")

    scene = swarmplan.Scene.build(
        robot=robot,
        units="m",
        name="panda_block",
        start=[0, -45, 0, -135, 0, 90, 45],  # degrees: the "ready" pose
        obstacles=[
            Box("table", center=[0.5, 0.0, -0.02], size=[0.6, 0.9, 0.04]),  # top at z = 0
            Box("crate", center=[0.55, 0.3, 0.08], size=[0.2, 0.15, 0.16]),
        ],
        targets=[
            [0.4, -0.25, 0.2],
            [0.55, -0.15, 0.3],
            [0.6, 0.05, 0.2],
            [0.45, 0.1, 0.4],
            [0.55, 0.3, 0.3],  # above the crate
        ],
        collision={"margin": 0.01, "link_margin": 0.01},  # 1 cm
    )
    result = swarmplan.plan(scene, seed=0)

    for step in result.sequence.steps:  # in visiting order
        q = np.round(np.degrees(step.result.q)).astype(int)
        print(f"target {step.index}: q = {q.tolist()} deg")
    print(f"complete: {result.ok}")
    print(f"tour length: {result.tour_length * 1000:.1f} mm")
    print(f"cycle time: {result.trajectory.cycle_time_s:.3f} s")
    print(f"wrote {swarmplan.write_plan(result, out)['plan']}")


if __name__ == "__main__":
    main()
