"""Draw in a :class:`~swarmplan.viz.viewer.Viewer`: robot, obstacles, targets, tours, swarms.

Everything lives under the meshcat path ``swarmplan/``:

==============================  ===============================================================
``swarmplan``                   shifted so the scene centre is the page origin (camera pivot)
``swarmplan/robot``             the robot's URDF visuals (Pinocchio's ``MeshcatVisualizer``)
``swarmplan/obstacles/<i>``     obstacle ``i`` (:data:`~swarmplan.viz.colors.OBSTACLE_RGB`)
``swarmplan/targets/<i>``       target ``i``: a sphere and a camera-facing label with its index
``swarmplan/tour``              the tour polyline, the approach line from the start and the
                                start marker (a dark cube labelled "start")
``swarmplan/collisions/<k>``    end-effector path of motion ``k`` when it is not clear (red, a
                                line and a band of points wider than the tour's line)
``swarmplan/live``              progress streamed while solving (best tour, swarm points)
``swarmplan/floor``, ``/axes``  floor grid on z = 0 and the world axes
==============================  ===============================================================

All positions are metres in the world frame.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from pathlib import Path

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from swarmplan.robot import Robot
from swarmplan.scene import Cylinder, Obstacle, Scene
from swarmplan.viz.colors import (
    APPROACH_RGB,
    BACKGROUND_BOTTOM_RGB,
    BACKGROUND_TOP_RGB,
    FLOOR_RGB,
    LIVE_TOUR_RGB,
    OBSTACLE_RGB,
    START_RGB,
    SWARM_RGB,
    TARGET_RGB,
    TOUR_RGB,
    rgb_to_int,
)
from swarmplan.viz.shapes import obstacle_geometry, text_sprite
from swarmplan.viz.viewer import Viewer

ROOT = "swarmplan"
ROBOT_PATH = f"{ROOT}/robot"
LIVE_PATH = f"{ROOT}/live"


def node_name(text: str) -> str:
    """A meshcat path element from any label (``/`` splits paths; keep names plain)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "unnamed"


def scene_extent(scene: Scene, q: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """Centre and size of the box around targets, obstacles, base and robot joints at ``q`` [m].

    ``q`` defaults to the scene's start configuration [rad or m].
    """
    robot = scene.robot
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, scene.start if q is None else np.asarray(q, float))
    points = [np.asarray(scene.targets, float).reshape(-1, 3), np.zeros((1, 3))]
    points += [np.asarray(placement.translation).reshape(1, 3) for placement in data.oMi]
    points.append(robot.fk(scene.start if q is None else np.asarray(q, float)).reshape(1, 3))
    for obstacle in scene.obstacles:
        points.append(_obstacle_points(obstacle))
    cloud = np.vstack(points)
    lo, hi = cloud.min(axis=0), cloud.max(axis=0)
    return 0.5 * (lo + hi), float(max(np.max(hi - lo), 0.1))


def _obstacle_points(obstacle: Obstacle) -> np.ndarray:
    """A few points spanning an obstacle (its centre, and a cylinder's axis ends) [m]."""
    if isinstance(obstacle, Cylinder):
        c = np.asarray(obstacle.center, float)[:2]
        return np.array([[*c, obstacle.z_min], [*c, obstacle.z_max]])
    return obstacle_geometry(obstacle).transform[:3, 3].reshape(1, 3)


def show_robot(
    viewer: Viewer, robot: Robot, q: np.ndarray | None = None, path: str = ROBOT_PATH
) -> MeshcatVisualizer:
    """Load the robot's visual geometry (URDF colours kept) and show it at ``q`` [rad or m].

    Pinocchio's ``MeshcatVisualizer`` colours each geometry with its ``meshColor``, which the
    URDF parser fills from the ``<material>`` colours (orange links for the Table-1 arm).
    Only visual geometry is sent; the robot's models are copied, never changed.

    Returns:
        The Pinocchio visualizer (also kept in ``viewer.robots[path]``).
    """
    viz = MeshcatVisualizer(robot.model, pin.GeometryModel(), robot.visual_model, copy_models=True)
    viz.initViewer(viewer=viewer.vis)
    viz.loadViewerModel(rootNodeName=path)
    viz.display(pin.neutral(robot.model) if q is None else np.asarray(q, dtype=float))
    viewer.robots[path] = viz
    return viz


def show_obstacles(viewer: Viewer, scene: Scene, rgb: Sequence[float] = OBSTACLE_RGB) -> None:
    """Draw the scene's obstacles under ``swarmplan/obstacles``."""
    viewer[f"{ROOT}/obstacles"].delete()
    material = mg.MeshPhongMaterial(color=rgb_to_int(rgb))
    for i, obstacle in enumerate(scene.obstacles):
        shape = obstacle_geometry(obstacle, i)
        node = viewer[f"{ROOT}/obstacles/{i}_{node_name(obstacle.name)}"]
        node.set_object(shape.geometry, material)
        node.set_transform(shape.transform)


def show_targets(
    viewer: Viewer,
    targets: np.ndarray,
    radius: float,
    labels: bool = True,
    rgb: Sequence[float] = TARGET_RGB,
) -> None:
    """Draw target spheres of ``radius`` [m], each labelled with its index, at ``targets`` [m]."""
    viewer[f"{ROOT}/targets"].delete()
    material = mg.MeshPhongMaterial(color=rgb_to_int(rgb))
    for i, point in enumerate(np.asarray(targets, float).reshape(-1, 3)):
        node = viewer[f"{ROOT}/targets/{i}"]
        sphere = node["sphere"]
        sphere.set_object(mg.Sphere(radius), material)
        sphere.set_transform(_translation(point))
        if labels:
            label = node["label"]
            label.set_object(text_sprite(str(i), 8.0 * radius))
            label.set_transform(_translation(point + np.array([0.0, 0.0, 3.0 * radius])))


def show_scene(viewer: Viewer, scene: Scene, q: np.ndarray | None = None) -> None:
    """Draw the robot (at ``q``, default the scene's start), obstacles and numbered targets.

    Also lays a floor grid sized to the scene (meshcat's own 20 m grid is hidden), makes the
    background a plain light grey (meshcat's default blue would resemble the obstacles) and
    points the camera at the scene.
    """
    center, size = scene_extent(scene, q)
    set_background(viewer)
    show_floor(viewer, center, size)
    show_robot(viewer, scene.robot, scene.start if q is None else q)
    show_obstacles(viewer, scene)
    show_targets(viewer, scene.targets, radius=0.012 * size)
    set_camera(viewer, center, size)


def set_background(
    viewer: Viewer,
    top_rgb: Sequence[float] = BACKGROUND_TOP_RGB,
    bottom_rgb: Sequence[float] = BACKGROUND_BOTTOM_RGB,
) -> None:
    """Set the background gradient (achromatic by default)."""
    viewer["/Background"].set_property("top_color", [float(c) for c in top_rgb])
    viewer["/Background"].set_property("bottom_color", [float(c) for c in bottom_rgb])


def show_floor(viewer: Viewer, center: np.ndarray, size: float, rgb: Sequence[float] = FLOOR_RGB):
    """Hide meshcat's grid; draw one on z = 0 around ``center`` [m], 1.3 × ``size`` wide, and axes.

    The axes (x red, y green, z blue; ``0.25 × size`` long) mark the world origin.

    The spacing is a round number (1, 2 or 5 × 10^k m) giving about 16 cells.
    """
    viewer["/Grid"].set_property("visible", False)
    half = 0.65 * size
    step = _round_step(2.0 * half / 16.0)
    lo = np.floor((np.asarray(center[:2]) - half) / step) * step
    hi = np.ceil((np.asarray(center[:2]) + half) / step) * step
    xs = np.arange(lo[0], hi[0] + 0.5 * step, step)
    ys = np.arange(lo[1], hi[1] + 0.5 * step, step)
    segments = [[[x, ys[0], 0.0], [x, ys[-1], 0.0]] for x in xs]
    segments += [[[xs[0], y, 0.0], [xs[-1], y, 0.0]] for y in ys]
    points = np.asarray(segments, dtype=np.float32).reshape(-1, 3)
    material = mg.LineBasicMaterial(color=rgb_to_int(rgb))
    viewer[f"{ROOT}/floor"].set_object(mg.LineSegments(mg.PointsGeometry(points.T), material))
    viewer[f"{ROOT}/axes"].set_object(mg.triad(0.25 * size))


def _round_step(raw: float) -> float:
    exponent = np.floor(np.log10(raw))
    for factor in (1.0, 2.0, 5.0, 10.0):
        if factor * 10**exponent >= raw:
            return float(factor * 10**exponent)
    return float(10 ** (exponent + 1))


def polyline(
    viewer: Viewer, path: str, points: np.ndarray, rgb: Sequence[float], closed: bool = False
) -> None:
    """Draw a polyline through ``points`` (n, 3) [m] at meshcat ``path``."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if closed and len(points) > 1:
        points = np.vstack([points, points[:1]])
    geometry = mg.PointsGeometry(points.T)
    viewer[path].set_object(mg.Line(geometry, mg.LineBasicMaterial(color=rgb_to_int(rgb))))


def wide_polyline(
    viewer: Viewer, path: str, points: np.ndarray, rgb: Sequence[float], width: float
) -> None:
    """A polyline that reads as wide: the line at ``path/line`` and a band of points.

    WebGL draws every line one pixel wide whatever its material says, so the band is a point
    cloud of size ``width`` [m] sampled every ``width / 2`` along the line (``path/band``).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    polyline(viewer, f"{path}/line", points, rgb)
    samples = [points[:1]]
    for a, b in itertools.pairwise(points):
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / (0.5 * width))))
        samples.append(a + np.linspace(0.0, 1.0, count + 1)[1:, None] * (b - a))
    band = np.vstack(samples).astype(np.float32)
    colors = np.tile(np.asarray(rgb, dtype=np.float32), (len(band), 1))
    viewer[f"{path}/band"].set_object(mg.PointCloud(band.T, colors.T, size=width))


def show_tour(
    viewer: Viewer,
    scene: Scene,
    order: Sequence[int],
    closed: bool | None = None,
    start_point: np.ndarray | None = None,
    path: str = f"{ROOT}/tour",
    rgb: Sequence[float] = TOUR_RGB,
    marker: float = 0.012,
) -> None:
    """Draw the tour through ``scene.targets`` in ``order`` (closed by default as the scene says).

    Args:
        viewer: The viewer.
        scene: The scene whose targets the order indexes.
        order: Target indices in visiting order.
        closed: Whether to draw the return leg; ``None`` takes ``scene.closed``.
        start_point: End-effector position before the first target [m]; when given, the
            approach line to the first target is drawn too (lighter colour).
        path: meshcat path of the drawing.
        rgb: Line colour.
        marker: Edge of the start marker's cube [m] (with ``start_point``).
    """
    order = [int(i) for i in order]
    closed = scene.closed if closed is None else closed
    points = np.asarray(scene.targets, float)[order]
    polyline(viewer, f"{path}/line", points, rgb, closed=closed)
    if start_point is not None:
        start = np.asarray(start_point, float).reshape(3)
        node = viewer[f"{path}/start"]
        cube = node["marker"]
        cube.set_object(mg.Box([marker] * 3), mg.MeshPhongMaterial(color=rgb_to_int(START_RGB)))
        cube.set_transform(_translation(start))
        node["label"].set_object(text_sprite("start", 6.0 * marker))
        node["label"].set_transform(_translation(start + np.array([0.0, 0.0, 3.0 * marker])))
        if order:
            approach = np.vstack([start.reshape(1, 3), points[:1]])
            polyline(viewer, f"{path}/approach", approach, APPROACH_RGB)


def show_best_tour(viewer: Viewer, scene: Scene, order: Sequence[int]) -> None:
    """Live progress: replace the streamed best tour (``swarmplan/live/tour``)."""
    show_tour(viewer, scene, order, path=f"{LIVE_PATH}/tour", rgb=LIVE_TOUR_RGB)


def show_swarm_points(
    viewer: Viewer,
    points: np.ndarray,
    size: float = 0.006,
    rgb: Sequence[float] = SWARM_RGB,
    path: str = f"{LIVE_PATH}/swarm",
) -> None:
    """Live progress: replace the streamed point cloud (e.g. QPSO end-effector points) [m].

    Args:
        viewer: The viewer.
        points: Positions, shape (n, 3) [m].
        size: Point size [m].
        rgb: Colour of every point.
        path: meshcat path of the cloud.
    """
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    colors = np.tile(np.asarray(rgb, dtype=np.float32), (len(points), 1))
    viewer[path].set_object(mg.PointCloud(points.T, colors.T, size=size))


def clear_live(viewer: Viewer) -> None:
    """Remove everything streamed under ``swarmplan/live``."""
    viewer[LIVE_PATH].delete()


def set_camera(viewer: Viewer, center: np.ndarray, size: float) -> None:
    """Frame a scene of ``size`` [m] around ``center`` [m] (world).

    meshcat 0.3.2's orbit camera always looks at, and turns about, the page's origin, and the
    Python side cannot move that pivot. So the whole ``swarmplan`` tree is shifted by
    ``-center`` (the drawing keeps its world coordinates inside that tree), the camera is put
    at a distance fitting ``size``, and meshcat's own axes (which would sit at the scene
    centre) are hidden; :func:`show_floor` draws axes at the world origin instead.
    """
    viewer[ROOT].set_transform(_translation(-np.asarray(center, float)))
    viewer["/Axes"].set_property("visible", False)
    direction = np.array([-0.2, -1.0, 0.65])  # from -y (slightly -x), above
    x, y, z = 0.95 * size * direction / np.linalg.norm(direction)
    viewer["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])


def write_html(viewer: Viewer, path: str | Path) -> Path:
    """Write the viewer's scene, with its animation, as one self-contained HTML file.

    The page embeds the meshcat viewer script and every drawing command, so it opens without a
    server or network (the animation plays once on load; replay and scrub in the
    *Animations* panel).

    Returns:
        The written path.
    """
    from swarmplan.io import files

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return files.write_text(path, viewer.static_html())


def _translation(point: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = np.asarray(point, float)
    return T
