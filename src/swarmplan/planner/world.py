"""The World: the cell the planner works in, built once from a scene and passed down.

A :class:`World` holds the robot, the obstacles as coal objects (built once), the margins, the
whole-arm collision model, the end-effector segment distances, the joint limits and where the arm
must go (targets, start, tour shape). Every stage takes the World and its own settings object
(``[plan]``, ``[ik]``, ``[order]``); none takes the scene. This is the one place a
:class:`~swarmplan.scene.Scene` is taken apart: the algorithm packages (``collision/``,
``tour/``, ``ik/``) take primitives, and the functions here build those from a scene.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from swarmplan.collision import (
    ArmChecker,
    CoalObstacle,
    DistanceMatrix,
    box_obstacle,
    check_targets,
    cylinder_obstacle,
    distance_matrix_from,
    mesh_obstacle,
    sphere_obstacle,
)
from swarmplan.errors import SceneError
from swarmplan.ik import ClearanceFn
from swarmplan.planner.timing.timed_motion import JointLimits
from swarmplan.robot import Robot
from swarmplan.scene import Box, Cylinder, Mesh, Obstacle, Scene, Sphere
from swarmplan.scene.shapes import load_mesh, obstacle_transform
from swarmplan.tour import MAX_EXACT_NODES, TourProblem


def build_obstacle(
    shape: Obstacle, index: int, scene_file: str | Path | None = None
) -> CoalObstacle:
    """One scene shape as a coal obstacle at its world pose (see :mod:`swarmplan.scene.shapes`).

    Raises:
        SceneError: A mesh file that is not a readable triangle mesh.
    """
    T = obstacle_transform(shape)
    if isinstance(shape, Cylinder):
        return cylinder_obstacle(shape.name, index, shape.radius, shape.z_max - shape.z_min, T)
    if isinstance(shape, Box):
        return box_obstacle(shape.name, index, shape.size, T)
    if isinstance(shape, Sphere):
        return sphere_obstacle(shape.name, index, shape.radius, T)
    if isinstance(shape, Mesh):
        return mesh_obstacle(shape.name, index, load_mesh(shape, index, scene_file), T)
    raise TypeError(f"unknown obstacle shape {type(shape).__name__}")  # pragma: no cover


def build_obstacles(
    shapes: Sequence[Obstacle], scene_file: str | Path | None = None
) -> tuple[CoalObstacle, ...]:
    """Build coal obstacles for scene shapes, in order (``scene_file`` is named in errors)."""
    return tuple(build_obstacle(s, i, scene_file) for i, s in enumerate(shapes))


def scene_obstacles(scene: Scene) -> tuple[CoalObstacle, ...]:
    """The scene's obstacles as coal objects."""
    return build_obstacles(scene.obstacles, scene.path)


def arm_checker(scene: Scene, n_threads: int | None = None) -> ArmChecker:
    """The scene's whole-arm checker: its robot, obstacles and ``[collision] link_margin``."""
    return ArmChecker(scene.robot, scene_obstacles(scene), scene.collision.link_margin, n_threads)


def scene_distance_matrix(
    scene: Scene, obstacles: tuple[CoalObstacle, ...] | None = None
) -> DistanceMatrix:
    """The scene's distance matrix (the paper's rule, with the scene's ``[collision] margin``).

    Args:
        scene: The scene.
        obstacles: Its obstacles as coal objects, when already built.

    Raises:
        TargetObstacleError: A target inside an obstacle or within ``margin`` of one (exit 2).
        SceneError: A mesh obstacle that cannot be read.
    """
    margin = scene.collision.margin
    obstacles = scene_obstacles(scene) if obstacles is None else obstacles
    check_targets(
        scene.targets, obstacles, margin, scale=scene.scale, unit=scene.units, file=str(scene.path)
    )
    return distance_matrix_from(scene.targets, obstacles, margin)


def tour_problem(scene: Scene, lengths: np.ndarray | None = None) -> TourProblem:
    """The scene's tour problem (``lengths`` default: the scene's distance matrix) [m]."""
    if lengths is None:
        lengths = scene_distance_matrix(scene).lengths
    return TourProblem(
        np.asarray(lengths, dtype=float),
        closed=scene.tour.closed,
        first=scene.tour.first,
        points=scene.targets,
    )


DEFAULT_ACCELERATION_PER_VELOCITY = 2.0
"""Acceleration limit of a joint whose scene gives none, per unit of its speed limit [1/s]:
``amax = 2 vmax``, full speed from rest in 0.5 s. URDFs carry no acceleration limits; this is
our default. UR5: 6.3 rad/s² (the UR arms limit joint torques, not accelerations; the MoveIt
configurations we found for them use 5–10 rad/s²). Panda: 4.35–5.2 rad/s², below libfranka's
joint acceleration limits of 7.5–20 rad/s². Scenes state their own with ``[robot]
max_acceleration``."""


def joint_limits(scene: Scene) -> JointLimits:
    """The joint speed and acceleration limits the scene's motions are timed with (SI).

    Speed: the scene's ``[robot] max_velocity`` where given, else the URDF's
    (:attr:`~swarmplan.robot.Robot.velocity_limit`). Acceleration: the scene's ``[robot]
    max_acceleration``, else :data:`DEFAULT_ACCELERATION_PER_VELOCITY` × the speed limit.

    Raises:
        SceneError: A joint has no usable speed limit (the URDF has none, or 0) and the scene
            gives none (exit 2, naming ``robot.max_velocity``).
    """
    robot = scene.robot
    given = scene.joint_limits
    if given.velocity is not None:
        velocity = np.array(given.velocity, dtype=float)
    else:
        velocity = robot.velocity_limit
        usable = (velocity > 0) & np.isfinite(velocity)
        missing = [n for n, ok in zip(robot.joint_names, usable, strict=True) if not ok]
        if missing:
            raise SceneError(
                f"the robot's URDF gives no velocity limit for {', '.join(missing)}; "
                "give [robot] max_velocity (deg/s; one number or one per moving joint)",
                file=str(scene.path),
                field="robot.max_velocity",
            )
    if given.acceleration is not None:
        acceleration = np.array(given.acceleration, dtype=float)
    else:
        acceleration = DEFAULT_ACCELERATION_PER_VELOCITY * velocity
    return JointLimits(velocity, acceleration)


def clearance_function(checker: ArmChecker) -> ClearanceFn:
    """Whole-arm clearance for the IK penalty: link–obstacle distance, −margin if self-colliding."""
    margin = checker.link_margin

    def clearance(Q: np.ndarray) -> np.ndarray:
        check = checker.check_batch(Q)
        d = np.array(check.min_distance, dtype=float)
        self_hit = ~check.clear & (d >= margin)
        d[self_hit] = -max(margin, 1e-3)
        return d

    return clearance


@dataclass(frozen=True)
class World:
    """The cell, built once from a scene: the arm, what it must avoid, and where it must go (SI).

    Attributes:
        robot: The robot (locked joints removed).
        obstacles: The obstacles as coal objects at their world poses.
        checker: The whole-arm collision model (robot and obstacles), keeping ``link_margin``.
        matrix: The end-effector segment distance matrix (the paper's rule with ``[collision]
            margin``; blocked pairs at inf) [m].
        limits: The joint speed and acceleration limits motions are timed with.
        targets: Target points, shape (n, 3) [m].
        start: The start configuration [rad or m].
        closed: Whether the tour returns to its first target.
        first: Index of the target visited first.
        scale: Metres per unit of the scene's length unit (what outputs and messages use).
    """

    robot: Robot
    obstacles: tuple[CoalObstacle, ...]
    checker: ArmChecker
    matrix: DistanceMatrix
    limits: JointLimits
    targets: np.ndarray
    start: np.ndarray
    closed: bool
    first: int
    scale: float = 1.0

    @classmethod
    def from_scene(
        cls,
        scene: Scene,
        matrix: DistanceMatrix | None = None,
        n_threads: int | None = None,
        timed: Callable[[str], AbstractContextManager] | None = None,
    ) -> World:
        """Build the scene's world, its obstacles once.

        Args:
            scene: A loaded scene.
            matrix: Its distance matrix, when already computed (worker processes get the
                parent's).
            n_threads: Threads of the collision model (default: its own).
            timed: ``timed(stage)`` context manager around the two costly parts
                (``distance_matrix``, ``collision_model``), for stage timings.

        Raises:
            SceneError: Bad or missing joint limits, or a mesh that cannot be read (exit 2).
            TargetObstacleError: A target inside an obstacle or too close to one (exit 2).
        """
        clock = timed or (lambda stage: nullcontext())
        limits = joint_limits(scene)  # bad or missing limits fail before the work
        obstacles = scene_obstacles(scene)
        if matrix is None:
            with clock("distance_matrix"):
                matrix = scene_distance_matrix(scene, obstacles)
        with clock("collision_model"):
            checker = ArmChecker(scene.robot, obstacles, scene.collision.link_margin, n_threads)
        return cls(
            robot=scene.robot,
            obstacles=obstacles,
            checker=checker,
            matrix=matrix,
            limits=limits,
            targets=scene.targets,
            start=scene.start,
            closed=scene.tour.closed,
            first=scene.tour.first,
            scale=scene.scale,
        )

    @property
    def link_margin(self) -> float:
        """Clearance every link keeps from the obstacles along every motion [m]."""
        return self.checker.link_margin

    @cached_property
    def clearance(self) -> ClearanceFn:
        """The checker's clearance as a callable (IK penalty, clearance pushes)."""
        return clearance_function(self.checker)

    def keeps_margin(self, Q: np.ndarray) -> np.ndarray:
        """Which configurations keep ``link_margin`` (coal's collision test, no distance)."""
        return self.checker.check_batch(np.atleast_2d(Q), distances=False).clear

    @property
    def exact_ok(self) -> bool:
        """Whether the exact tour solver can run on this many targets."""
        return len(self.targets) <= MAX_EXACT_NODES

    def tour_problem(
        self, lengths: np.ndarray | None = None, blocked: set[tuple[int, int]] = frozenset()
    ) -> TourProblem:
        """The tour problem on ``lengths`` (default: the segment matrix), ``blocked`` removed [m].

        Args:
            lengths: Edge costs (n, n) [m]; inf: blocked.
            blocked: Edges (i, j) to block as well.
        """
        base = self.matrix.lengths if lengths is None else lengths
        costs = np.array(base, dtype=float)
        for i, j in blocked:
            costs[i, j] = costs[j, i] = np.inf
        return TourProblem(costs, closed=self.closed, first=self.first, points=self.targets)
