"""Joint waypoints → a meshcat animation of the robot's links (replay and scrub in the browser).

Each waypoint becomes one keyframe: Pinocchio FK places every visual geometry, and the keyframe
holds each link's position and orientation. three.js interpolates between keyframes
(position linearly, orientation by slerp), so keyframes need not be dense; long plans are
thinned with :func:`keyframe_indices` while keeping chosen waypoints (the targets).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import meshcat.animation
import numpy as np
import pinocchio as pin

from swarmplan.errors import InputError
from swarmplan.robot import Robot
from swarmplan.viz.draw import ROBOT_PATH, show_robot
from swarmplan.viz.viewer import Viewer


@dataclass(frozen=True)
class AnimationSummary:
    """What :func:`animate` sent.

    Attributes:
        frames: Number of keyframes.
        fps: Keyframes per second of playback [1/s].
        duration_s: Playback time of the whole animation [s].
    """

    frames: int
    fps: float
    duration_s: float


def keyframe_indices(count: int, max_frames: int, keep: Sequence[int] = ()) -> np.ndarray:
    """Indices of at most about ``max_frames`` waypoints out of ``count``, evenly spread.

    The first and last waypoints and every index in ``keep`` are always included (so the
    result may exceed ``max_frames`` by ``len(keep)``).
    """
    if count <= 0:
        return np.zeros(0, dtype=int)
    if count <= max_frames:
        return np.arange(count)
    spread = np.round(np.linspace(0, count - 1, max(2, max_frames))).astype(int)
    extra = np.asarray([k for k in keep if 0 <= k < count], dtype=int)
    return np.unique(np.concatenate([spread, extra, [0, count - 1]]))


def animate(
    viewer: Viewer,
    robot: Robot,
    waypoints: np.ndarray,
    fps: float = 30.0,
    path: str = ROBOT_PATH,
    play: bool = True,
    repetitions: int = 1,
) -> AnimationSummary:
    """Send an animation of the robot through ``waypoints`` (one keyframe each).

    The robot is drawn first (at the first waypoint) unless ``show_robot`` already drew it
    at ``path``. The viewer keeps a single animation: this replaces any earlier one.

    Args:
        viewer: The viewer.
        robot: The robot whose visuals move.
        waypoints: Joint values, shape (M, nq) [rad or m].
        fps: Keyframes per second of playback [1/s].
        path: meshcat path where the robot was drawn.
        play: Start playing when the page receives it.
        repetitions: How many times it plays.

    Raises:
        InputError: If ``waypoints`` is not (M, nq) with M >= 1, or ``fps`` <= 0.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    if waypoints.ndim != 2 or waypoints.shape[1] != robot.nq or len(waypoints) == 0:
        raise InputError(f"waypoints must have shape (M, {robot.nq}), got {waypoints.shape}")
    if not fps > 0:
        raise InputError(f"fps must be positive, got {fps!r}")
    viz = viewer.robots.get(path) or show_robot(viewer, robot, waypoints[0], path)
    model, visual_model = viz.model, viz.visual_model
    data, visual_data = model.createData(), pin.GeometryData(visual_model)
    names = [
        viz.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
        for geometry in visual_model.geometryObjects
    ]
    anim = meshcat.animation.Animation(default_framerate=fps)
    for frame_index, q in enumerate(waypoints):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, visual_model, visual_data)
        with anim.at_frame(viewer.vis, frame_index) as frame:
            for k, name in enumerate(names):
                frame[name].set_transform(visual_data.oMg[k].homogeneous)
    viewer.vis.set_animation(anim, play=play, repetitions=repetitions)
    frames = len(waypoints)
    return AnimationSummary(frames, float(fps), (frames - 1) / fps)
