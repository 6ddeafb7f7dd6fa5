"""Where a robot comes from: its Pinocchio models, read from a URDF, example-robot-data or DH.

With the models, what the :class:`~swarmplan.robot.model.Robot` needs to know of their origin.

Each reader returns a :class:`ModelSource`; ``Robot.from_source`` builds the robot (reduction,
locked joints, end-effector frame). urdfdom prints its errors on file descriptor 2: every parse
runs inside :func:`~swarmplan.robot.urdf_check.captured_stderr`, and a failure becomes one
:class:`~swarmplan.errors.RobotError` naming the file and urdfdom's own reason.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from swarmplan.errors import RobotError
from swarmplan.robot.urdf_check import (
    UrdfFacts,
    captured_stderr,
    inspect_text,
    inspect_urdf,
    urdfdom_message,
)


@dataclass(frozen=True)
class ModelSource:
    """Pinocchio models of a robot and where they came from.

    Attributes:
        model: The kinematic model (full: no joint removed yet).
        collision_model: Its collision geometry.
        visual_model: Its visual geometry.
        name: A display name.
        source: A path or an example-robot-data name.
        ee_frame: The end-effector frame the source names (a DH table does), else ``None``.
        srdf_path: An SRDF listing collision pairs to disable, if the robot ships one.
        urdf_path: The URDF file, when there is one (the viewer uses it).
        urdf_facts: What :func:`~swarmplan.robot.urdf_check.inspect_urdf` found in the URDF.
    """

    model: pin.Model
    collision_model: pin.GeometryModel
    visual_model: pin.GeometryModel
    name: str
    source: str
    ee_frame: str | None = None
    srdf_path: str | None = None
    urdf_path: str | None = None
    urdf_facts: UrdfFacts | None = None


def read_urdf(path: str | Path, package_dirs: list[str] | None = None) -> ModelSource:
    """Read a URDF file (meshes resolved relative to it or ``package_dirs``).

    Raises:
        RobotError: If the file does not exist or Pinocchio cannot load it (urdfdom's reason).
    """
    path = Path(path)
    if not path.is_file():
        raise RobotError("URDF file not found", file=str(path))
    facts = inspect_urdf(path)
    dirs = [str(path.parent), *(package_dirs or [])]
    try:
        with captured_stderr() as printed:  # urdfdom prints its errors on fd 2
            model = pin.buildModelFromUrdf(str(path))
            collision = pin.buildGeomFromUrdf(model, str(path), pin.COLLISION, package_dirs=dirs)
            visual = pin.buildGeomFromUrdf(model, str(path), pin.VISUAL, package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        detail = urdfdom_message(printed)
        reason = detail or str(exc)
        raise RobotError(f"Pinocchio cannot load this URDF: {reason}", file=str(path)) from None
    return ModelSource(
        model,
        collision,
        visual,
        name=model.name,
        source=str(path),
        urdf_path=str(path),
        urdf_facts=facts,
    )


def read_example_robot_data(name: str) -> ModelSource:
    """Read a stock robot of example-robot-data (e.g. ``ur5``, ``panda``).

    Raises:
        RobotError: If example-robot-data has no such robot (with the closest name).
    """
    import example_robot_data as erd
    from example_robot_data.robots_loader import ROBOTS

    if name not in ROBOTS:
        close = difflib.get_close_matches(name, list(ROBOTS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise RobotError(f"unknown example-robot-data robot {name!r}{hint}", choices=ROBOTS)
    loader = ROBOTS[name]()
    with captured_stderr():
        wrapper = erd.load(name)
    urdf_path = getattr(loader, "df_path", None)
    facts = None
    if urdf_path and Path(urdf_path).is_file():
        facts = inspect_text(Path(urdf_path).read_bytes(), urdf_path)
    return ModelSource(
        wrapper.model,
        wrapper.collision_model,
        wrapper.visual_model,
        name=name,
        source=name,
        srdf_path=getattr(loader, "srdf_path", None),
        urdf_path=urdf_path,
        urdf_facts=facts,
    )


def read_dh(path: str | Path) -> ModelSource:
    """Build the models of a DH table file through its generated URDF (in memory)."""
    from swarmplan.robot.dh import load_dh_table, urdf_string

    table = load_dh_table(path)
    xml = urdf_string(table)
    with captured_stderr():
        model = pin.buildModelFromXML(xml)
        collision = pin.buildGeomFromUrdfString(model, xml, pin.COLLISION)
        visual = pin.buildGeomFromUrdfString(model, xml, pin.VISUAL)
    return ModelSource(
        model, collision, visual, name=table.name, source=str(path), ee_frame=table.ee_frame
    )
