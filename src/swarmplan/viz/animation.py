"""Joint waypoints → a meshcat animation of the robot's links (replay and scrub in the browser).

Each waypoint becomes one keyframe: Pinocchio FK places every visual geometry, and the keyframe
holds each link's position and orientation. three.js interpolates between keyframes
(position linearly, orientation by slerp), so keyframes need not be dense; long plans are
thinned with :func:`keyframe_indices` while keeping chosen waypoints (the targets).

A timed plan plays in real time instead: :func:`real_time_keyframes` samples its trajectory at
evenly spaced playback frames (a ``speed`` below 1 slows it down).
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
        speed: For a timed plan played in real time, the playback speed (1: real time,
            0.5: half speed); ``None`` when the keyframes are waypoints, one per frame.
        cycle_time_s: For a timed plan, its cycle time [s].
    """

    frames: int
    fps: float
    duration_s: float
    speed: float | None = None
    cycle_time_s: float | None = None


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


def real_time_keyframes(
    times: np.ndarray, configurations: np.ndarray, fps: float, max_frames: int, speed: float = 1.0
) -> tuple[np.ndarray, float]:
    """Configurations of a timed trajectory at evenly spaced playback frames.

    Frame ``k`` shows the trajectory at ``t = k · speed / fps``, so the animation plays in real
    time at ``speed = 1`` (slower below 1). A trajectory longer than ``max_frames`` frames gets
    fewer frames per second instead (three.js interpolates between keyframes).

    Args:
        times: Sample times of the trajectory, increasing, from 0 [s].
        configurations: Its configurations at those times, shape (N, nq) [rad or m].
        fps: Playback frames per second wanted [1/s].
        max_frames: Most keyframes.
        speed: Playback speed (positive).

    Returns:
        The keyframes' configurations (K, nq) (linear interpolation between the samples) and
        the frames per second they play at.
    """
    if not (fps > 0 and speed > 0):
        raise InputError(f"fps and speed must be positive, got {fps!r} and {speed!r}")
    times = np.asarray(times, dtype=float)
    configurations = np.asarray(configurations, dtype=float)
    playback = float(times[-1] - times[0]) / speed
    frames = int(np.ceil(playback * fps - 1e-9)) + 1
    if frames > max_frames:
        frames = max(2, max_frames)
        fps = (frames - 1) / playback
    at = np.minimum(times[0] + np.arange(frames) * speed / fps, times[-1])
    keys = np.column_stack(
        [np.interp(at, times, configurations[:, j]) for j in range(configurations.shape[1])]
    )
    return keys, float(fps)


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
