"""Scene files (TOML): the robot, its start, obstacles, targets and solver settings → `Scene`.

The file's ``units`` (``mm``, ``cm`` or ``m``) applies to every length in it; angles are degrees.
Everything is converted to SI once, here; :attr:`Scene.scale` converts back for output.
Every problem is reported as one :class:`~swarmplan.errors.SceneError` line naming the file and
the field. See ``scenes/paper.toml`` for a complete example and the README for the schema.

The settings sections are parsed into typed, frozen fields of :class:`Scene`, with their
defaults when a section is absent: ``[tour]``, ``[collision]`` and the ``[robot]`` joint limits by
:mod:`swarmplan.scene.task_sections`, ``[order]`` and ``[ik]`` (solvers and their presets) by
:mod:`swarmplan.scene.solver_sections`, ``[plan]`` by :mod:`swarmplan.scene.plan_section`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from swarmplan.errors import RobotError, SceneError
from swarmplan.robot import Robot, joint_unit_factor
from swarmplan.scene.fields import Fields, read_toml
from swarmplan.scene.plan_section import PlanSettings, parse_plan
from swarmplan.scene.shapes import Box, Cylinder, Mesh, Obstacle, Sphere
from swarmplan.scene.solver_sections import IKSettings, OrderSettings, parse_ik, parse_order
from swarmplan.scene.task_sections import (
    CollisionSettings,
    JointLimitSettings,
    TourSettings,
    parse_collision,
    parse_joint_limits,
    parse_tour,
)
from swarmplan.scene.units import METRES_PER_UNIT

OBSTACLE_TYPES = ("box", "cylinder", "mesh", "sphere")


@dataclass(frozen=True)
class Scene:
    """A validated scene in SI units.

    Attributes:
        path: The scene file.
        name: Scene name.
        units: The file's length unit (``mm``, ``cm`` or ``m``); outputs use it.
        scale: Metres per file unit.
        robot: The loaded robot (locked joints removed).
        start: Start configuration, one value per moving joint [rad or m].
        obstacles: Obstacle shapes [m].
        targets: Target points, shape (n, 3) [m].
        tour: ``[tour]``: closed or open, first target.
        collision: ``[collision]``: segment and link margins.
        order: ``[order]``: the tour solver and its parameters.
        ik: ``[ik]``: the IK solver, its cost and parameters.
        plan: ``[plan]``: how the planner builds motions.
        joint_limits: ``[robot] max_velocity`` / ``max_acceleration`` (SI, ``None`` where not
            given; resolved with the URDF's by :func:`swarmplan.planner.world.joint_limits`).
    """

    path: Path
    name: str
    units: str
    scale: float
    robot: Robot
    start: np.ndarray
    obstacles: tuple[Obstacle, ...]
    targets: np.ndarray
    tour: TourSettings = field(default_factory=TourSettings)
    collision: CollisionSettings = field(default_factory=CollisionSettings)
    order: OrderSettings = field(default_factory=OrderSettings)
    ik: IKSettings = field(default_factory=IKSettings)
    plan: PlanSettings = field(default_factory=PlanSettings)
    joint_limits: JointLimitSettings = field(default_factory=JointLimitSettings)

    @property
    def closed(self) -> bool:
        """Whether the tour returns to its first target (``tour.closed``)."""
        return self.tour.closed

    @property
    def first(self) -> int:
        """Index of the target visited first (``tour.first``)."""
        return self.tour.first

    def to_unit(self, value_m: Any) -> Any:
        """Convert a length (or array of lengths) from metres to the scene's unit."""
        return np.asarray(value_m, dtype=float) / self.scale

    def joint_values_to_display(self, q: np.ndarray) -> np.ndarray:
        """Joint values for output: degrees for revolute joints, the scene unit for prismatic."""
        return np.asarray(q, dtype=float) * self.robot.display_factors(self.scale)


def _load_robot(
    section: Fields, base: Path, scale: float
) -> tuple[Robot, np.ndarray, JointLimitSettings]:
    sources = [k for k in ("urdf", "example_robot_data", "dh") if section.has(k)]
    if len(sources) != 1:
        raise section.fail(
            None,
            "give exactly one of urdf, example_robot_data or dh"
            + (f" (found {', '.join(sources)})" if sources else ""),
        )
    kind = sources[0]
    ee_frame = section.string("ee_frame", None) if section.has("ee_frame") else None
    locked_fields = section.sub("locked")
    locked_raw = {k: locked_fields.number(k) for k in list(locked_fields.table)}
    try:
        if kind == "urdf":
            path = section.path_value("urdf", base)
            if not path.is_file():
                raise section.fail("urdf", f"URDF file not found: {path}")
            probe = Robot.from_urdf(path)
        elif kind == "dh":
            path = section.path_value("dh", base)
            if not path.is_file():
                raise section.fail("dh", f"DH table file not found: {path}")
            probe = Robot.from_dh(path)
        else:
            probe = Robot.from_example_robot_data(section.string("example_robot_data"))
    except SceneError:
        raise
    except RobotError as exc:
        if exc.file is not None:  # the robot's own file (a DH table, a URDF) and its field
            raise
        raise section.fail(kind, exc.message, exc.choices) from None
    # Locked values are degrees (revolute) or the file's unit (prismatic): convert per joint,
    # and keep them within the joint's limits like the start.
    full_kinds = probe.full_joint_kinds()
    full_limits = probe.full_joint_limits()
    locked = {}
    for name, value in locked_raw.items():
        jkind = full_kinds.get(name, "revolute")
        factor = joint_unit_factor(jkind, scale, to_si=True)
        locked[name] = value * factor
        if name in full_limits:
            lo, hi = full_limits[name]
            if not lo - 1e-12 <= locked[name] <= hi + 1e-12:
                unit = "deg" if jkind == "revolute" else _unit_name(scale)
                raise locked_fields.fail(
                    name,
                    f"{value:g} {unit} is outside the limits of joint {name!r} "
                    f"[{lo / factor:g}, {hi / factor:g}] {unit}",
                )
    try:
        robot = probe.rebuild(ee_frame, locked)
    except RobotError as exc:
        key = "ee_frame" if "frame" in exc.message else "locked"
        raise section.fail(key, exc.message, exc.choices) from None
    try:
        robot.require_moving_joints()
    except RobotError as exc:
        raise section.fail("ee_frame" if section.has("ee_frame") else kind, exc.message) from None
    start_file = section.vector("start", robot.nq)
    factors = robot.si_factors(scale)  # file value → SI
    start = start_file * factors
    lower, upper = robot.lower, robot.upper
    for i, (value, lo, hi) in enumerate(zip(start, lower, upper, strict=True)):
        if not lo - 1e-12 <= value <= hi + 1e-12:
            f = factors[i]
            unit = "deg" if robot.joint_kinds[i] == "revolute" else _unit_name(scale)
            raise section.fail(
                f"start[{i}]",
                f"{start_file[i]:g} {unit} is outside joint {robot.joint_names[i]!r}'s limits "
                f"[{lo / f:g}, {hi / f:g}] {unit}",
            )
    limits = parse_joint_limits(section, factors, robot.joint_names)
    section.finish()
    return robot, start, limits


def _unit_name(scale: float) -> str:
    return next((name for name, size in METRES_PER_UNIT.items() if size == scale), "file units")


def _obstacle(item: Fields, index: int, base: Path, s: float) -> Obstacle:
    kind = item.string("type", choices=OBSTACLE_TYPES)
    name = item.string("name", f"obstacles[{index}]")
    if kind == "cylinder":
        center = item.length_vector("center", s, 2)
        radius = item.length("radius", s, positive=True)
        z = item.length_vector("z", s, 2)
        if not z[0] < z[1]:
            got = (z / s).tolist()
            raise item.fail("z", f"expected [bottom, top] with bottom < top, got {got}")
        shape: Obstacle = Cylinder(name, center, radius, float(z[0]), float(z[1]))
    elif kind == "box":
        center = item.length_vector("center", s, 3)
        size = item.length_vector("size", s, 3) / s
        if np.any(size <= 0):
            raise item.fail("size", f"expected 3 positive edge lengths, got {size.tolist()}")
        rpy = np.deg2rad(_angles(item, "rpy_deg"))
        shape = Box(name, center, size * s, rpy)
    elif kind == "sphere":
        center = item.length_vector("center", s, 3)
        radius = item.length("radius", s, positive=True)
        shape = Sphere(name, center, radius)
    else:
        path = item.path_value("file", base)
        if not path.is_file():
            raise item.fail("file", f"mesh file not found: {path}")
        scale = item.number("scale", 1.0, positive=True, maximum=1e6) * s
        position = item.length_vector("position", s, 3, [0.0, 0.0, 0.0])
        rpy = np.deg2rad(_angles(item, "rpy_deg"))
        shape = Mesh(name, path, scale, position, rpy)
    item.finish()
    return shape


def _angles(item: Fields, key: str) -> np.ndarray:
    """Three angles [deg], each within ±1e6 deg (beyond, cos and sin lose every digit)."""
    values = item.vector(key, 3, [0.0, 0.0, 0.0])
    for i, v in enumerate(values):
        if abs(v) > 1e6:
            raise item.fail(f"{key}[{i}]", f"expected an angle within ±1e6 deg, got {v:g}")
    return values


def _targets(fields: Fields, s: float) -> np.ndarray:
    """``[targets] points`` in metres; the same point twice is refused (a tour visits once)."""
    targets = fields.length_matrix("points", s, 3)
    seen: dict[tuple[float, ...], int] = {}
    for i, p in enumerate(targets):
        key = tuple(np.round(p, 12).tolist())
        if key in seen:
            raise fields.fail(
                f"points[{i}]",
                f"the same point as points[{seen[key]}]; list each target once",
            )
        seen[key] = i
    fields.finish()
    return targets


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file.

    Args:
        path: The TOML scene file.

    Returns:
        The scene in SI units, with its robot loaded.

    Raises:
        SceneError: One line naming the file and field of the first problem found.
    """
    path = Path(path)
    top = Fields(read_toml(path), str(path))
    base = path.parent
    name = top.string("name", path.stem)
    units = top.string("units", choices=METRES_PER_UNIT)
    s = METRES_PER_UNIT[units]
    robot_hint = 'urdf = "arm.urdf", example_robot_data = "ur5" or dh = "arm.toml", and start'
    robot, start, joint_limits = _load_robot(top.sub("robot", None, hint=robot_hint), base, s)
    obstacles = tuple(_obstacle(item, i, base, s) for i, item in enumerate(top.subs("obstacles")))
    targets = _targets(top.sub("targets", None, hint="points = [[x, y, z], ...]"), s)
    tour = parse_tour(top.sub("tour"), len(targets))
    collision = parse_collision(top.sub("collision"), s)
    order = parse_order(top.sub("order"), len(targets))
    ik = parse_ik(top.sub("ik"), s, robot.nq)
    plan = parse_plan(top.sub("plan"), s)
    top.finish()
    return Scene(
        path=path,
        name=name,
        units=units,
        scale=s,
        robot=robot,
        start=start,
        obstacles=obstacles,
        targets=targets,
        tour=tour,
        collision=collision,
        order=order,
        ik=ik,
        plan=plan,
        joint_limits=joint_limits,
    )
