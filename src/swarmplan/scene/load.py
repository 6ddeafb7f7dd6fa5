"""Scene files (TOML): the robot, its start, obstacles, targets and solver settings → `Scene`.

The file's ``units`` (``mm``, ``cm`` or ``m``) applies to every length in it; angles are degrees.
Everything is converted to SI once, here; :attr:`Scene.scale` converts back for output.
Every problem is reported as one :class:`~swarmplan.errors.SceneError` line naming the file and
the field. See ``scenes/paper.toml`` for a complete example and ``docs/scenes.md`` for the schema.
:meth:`Scene.build` makes the same scene in Python: it writes its arguments as the table a file
would hold and validates that with the same code (:func:`scene_from_table`).

The settings sections are parsed into typed, frozen fields of :class:`Scene`, with their
defaults when a section is absent: ``[tour]``, ``[collision]`` and the ``[robot]`` joint limits by
:mod:`swarmplan.scene.task_sections`, ``[order]`` and ``[ik]`` (solvers and their presets) by
:mod:`swarmplan.scene.solver_sections`, ``[plan]`` by :mod:`swarmplan.scene.plan_section`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from swarmplan.errors import RobotError, SceneError
from swarmplan.io.fields import Fields, read_toml
from swarmplan.io.units import METRES_PER_UNIT
from swarmplan.robot import Robot, joint_unit_factor
from swarmplan.scene.geometry_sections import parse_obstacle, parse_targets
from swarmplan.scene.plan_section import PlanSettings, parse_plan
from swarmplan.scene.shapes import Obstacle
from swarmplan.scene.solver_sections import IKSettings, OrderSettings, parse_ik, parse_order
from swarmplan.scene.tables import BUILD_FILE, robot_table, scene_table
from swarmplan.scene.task_sections import (
    CollisionSettings,
    JointLimitSettings,
    TourSettings,
    parse_collision,
    parse_joint_limits,
    parse_tour,
)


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

    @classmethod
    def build(
        cls,
        *,
        robot: Robot | str | Path,
        targets: ArrayLike,
        start: ArrayLike,
        obstacles: Iterable[Obstacle] = (),
        units: str = "mm",
        name: str = "scene",
        ee_frame: str | None = None,
        locked: Mapping[str, float] | None = None,
        max_velocity: float | ArrayLike | None = None,
        max_acceleration: float | ArrayLike | None = None,
        tour: TourSettings | Mapping[str, Any] | None = None,
        collision: CollisionSettings | Mapping[str, Any] | None = None,
        order: OrderSettings | Mapping[str, Any] | None = None,
        ik: IKSettings | Mapping[str, Any] | None = None,
        plan: PlanSettings | Mapping[str, Any] | None = None,
    ) -> Scene:
        """Build a validated scene in Python, without a file.

        The arguments are written as the table a scene file would hold and validated by the
        same code as :func:`load_scene` (:mod:`swarmplan.scene.tables`), so a built scene and
        the file that says the same are the same scene. Fields are named as in the file
        (``robot.start[2]``, ``obstacles[1].radius``, ``targets.points[4]``). An example is in
        ``docs/scenes.md`` and ``examples/build_ur5_cell.py``.

        Args:
            robot: A :class:`~swarmplan.robot.Robot` (used as it is), or its source: an
                example-robot-data name (``"ur5"``, ``"panda"``), a URDF path or a DH table
                path (``.toml``); relative paths start from the current directory.
            targets: Target points, shape (n, 3) [units].
            start: Start configuration, one value per moving joint [deg, or units for a
                prismatic joint].
            obstacles: :class:`Box`, :class:`Cylinder`, :class:`Sphere` and :class:`Mesh`
                shapes with their lengths in ``units`` (angles ``rpy`` in radians).
            units: The length unit of every length given: ``mm``, ``cm`` or ``m``.
            name: The scene's name (plan.json's ``scene``; ``out/<name>`` by default).
            ee_frame: The end-effector frame (default: the source's last frame; a given
                robot's own).
            locked: Joint name → value held fixed [deg, or units]; replaces a given robot's.
            max_velocity: Joint speed limit, one for all or one per moving joint [deg/s, or
                units/s] (default: the URDF's).
            max_acceleration: Joint acceleration limit, likewise [deg/s², or units/s²]
                (default: twice the speed limit per second).
            tour: ``[tour]``, as a settings object (SI) or a mapping of the file's keys.
            collision: ``[collision]``, likewise (a mapping's lengths in ``units``).
            order: ``[order]``, likewise.
            ik: ``[ik]``, likewise.
            plan: ``[plan]``, likewise (a mapping's lengths in ``units``, angles in degrees).

        Returns:
            The scene in SI units; its :attr:`path` is ``<Scene.build>`` (there is no file).

        Raises:
            SceneError: One line naming the field of the first problem found.
        """
        robot_keys, given = robot_table(robot)
        optional = {
            "ee_frame": ee_frame,
            "locked": locked,
            "max_velocity": max_velocity,
            "max_acceleration": max_acceleration,
        }
        robot_keys |= {"start": start} | {k: v for k, v in optional.items() if v is not None}
        sections = {"tour": tour, "collision": collision, "order": order, "ik": ik, "plan": plan}
        table = scene_table(
            robot=robot_keys,
            obstacles=obstacles,
            targets=targets,
            units=units,
            name=name,
            sections=sections,
        )
        return scene_from_table(Fields(table, BUILD_FILE), Path.cwd(), Path(BUILD_FILE), given)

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
    section: Fields, base: Path, scale: float, given: Robot | None = None
) -> tuple[Robot, np.ndarray, JointLimitSettings]:
    """The robot, its start [SI] and joint limits from ``[robot]`` (``given``: already built)."""
    kind = None if given is not None else _robot_source_key(section)
    ee_frame = section.string("ee_frame", None) if section.has("ee_frame") else None
    locked_fields = section.sub("locked")
    locked_raw = {k: locked_fields.number(k) for k in list(locked_fields.table)}
    probe = given if given is not None else _robot_probe(section, kind, base)
    locked = _locked_values(locked_fields, locked_raw, probe, scale)
    if given is not None and ee_frame is None and not locked:
        robot = given  # a built robot as it is: its own frame and locked joints
    else:
        if given is not None and ee_frame is None:
            ee_frame = given.ee_frame
        try:
            robot = probe.rebuild(ee_frame, locked)
        except RobotError as exc:
            key = "ee_frame" if "frame" in exc.message else "locked"
            raise section.fail(key, exc.message, exc.choices) from None
    try:
        robot.require_moving_joints()
    except RobotError as exc:
        raise section.fail("ee_frame" if section.has("ee_frame") else kind, exc.message) from None
    start = _start(section, robot, scale)
    limits = parse_joint_limits(section, robot.si_factors(scale), robot.joint_names)
    section.finish()
    return robot, start, limits


def _robot_source_key(section: Fields) -> str:
    sources = [k for k in ("urdf", "example_robot_data", "dh") if section.has(k)]
    if len(sources) != 1:
        raise section.fail(
            None,
            "give exactly one of urdf, example_robot_data or dh"
            + (f" (found {', '.join(sources)})" if sources else ""),
        )
    return sources[0]


def _robot_probe(section: Fields, kind: str, base: Path) -> Robot:
    """The robot of ``[robot]``'s source, before its frame and locked joints are applied."""
    try:
        if kind == "urdf":
            path = section.path_value("urdf", base)
            if not path.is_file():
                raise section.fail("urdf", f"URDF file not found: {path}")
            return Robot.from_urdf(path)
        if kind == "dh":
            path = section.path_value("dh", base)
            if not path.is_file():
                raise section.fail("dh", f"DH table file not found: {path}")
            return Robot.from_dh(path)
        return Robot.from_example_robot_data(section.string("example_robot_data"))
    except SceneError:
        raise
    except RobotError as exc:
        if exc.file is not None:  # the robot's own file (a DH table, a URDF) and its field
            raise
        raise section.fail(kind, exc.message, exc.choices) from None


def _locked_values(
    locked_fields: Fields, locked_raw: dict[str, float], probe: Robot, scale: float
) -> dict[str, float]:
    """``locked``'s values [SI], each within its joint's limits like the start.

    Locked values are degrees (revolute) or the file's unit (prismatic): converted per joint.
    """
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
    return locked


def _start(section: Fields, robot: Robot, scale: float) -> np.ndarray:
    """``start`` [SI]: one value per moving joint, each within its limits."""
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
    return start


def _unit_name(scale: float) -> str:
    return next((name for name, size in METRES_PER_UNIT.items() if size == scale), "file units")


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
    return scene_from_table(Fields(read_toml(path), str(path)), path.parent, path)


def scene_from_table(top: Fields, base: Path, path: Path, robot: Robot | None = None) -> Scene:
    """Validate a scene's top-level table (a file's, or :meth:`Scene.build`'s) into a Scene.

    Args:
        top: The table, with the file its messages name.
        base: The folder relative paths in it start from.
        path: The scene file (:attr:`Scene.path`).
        robot: An already built robot; ``[robot]`` then holds no source.

    Raises:
        SceneError: One line naming the file and field of the first problem found.
    """
    name = top.string("name", path.stem)
    units = top.string("units", choices=METRES_PER_UNIT)
    s = METRES_PER_UNIT[units]
    robot_hint = 'urdf = "arm.urdf", example_robot_data = "ur5" or dh = "arm.toml", and start'
    robot_section = top.sub("robot", None, hint=robot_hint)
    robot, start, joint_limits = _load_robot(robot_section, base, s, robot)
    obstacles = tuple(
        parse_obstacle(item, i, base, s) for i, item in enumerate(top.subs("obstacles"))
    )
    targets = parse_targets(top.sub("targets", None, hint="points = [[x, y, z], ...]"), s)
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
