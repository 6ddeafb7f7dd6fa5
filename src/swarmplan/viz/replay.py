"""Replay a plan in the viewer: its scene, tour and the whole motion as animation.

A :class:`PlanReplay` comes from a plan in memory (:meth:`PlanReplay.from_plan`, what
``swarmplan plan --viz`` shows) or from a saved ``plan.json`` (:func:`load_plan_replay`, what
``swarmplan view`` shows). The reader takes only what the viewer needs and ignores other keys,
so it keeps working as the plan format grows. The scene is reloaded from ``scene_file``
(relative to the plan's folder, or absolute) for the robot and the obstacles; the plan's joint
names must match that robot's.

A timed plan (plan.json with a ``trajectory`` whose ``file``, ``trajectory.csv``, is next to it)
plays in real time, or slower with ``speed``; a plan without one plays one waypoint per frame.
"""

from __future__ import annotations

import io
import itertools
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from swarmplan.errors import InputError
from swarmplan.io.fields import Fields
from swarmplan.io.strict_json import read_plan_json
from swarmplan.planner.result import Plan
from swarmplan.scene import Scene, load_scene
from swarmplan.viz.animation import (
    AnimationSummary,
    animate,
    keyframe_indices,
    real_time_keyframes,
)
from swarmplan.viz.colors import FREE_RGB
from swarmplan.viz.draw import ROOT, polyline, scene_extent, show_scene, show_tour, wide_polyline
from swarmplan.viz.viewer import Viewer

COLLIDING_RGB = (0.90, 0.05, 0.05)
"""End-effector path of a motion the plan reports as not clear (red)."""
MOTION_KINDS = ("line", "free", "reconfigure")
FREE_SAMPLES_PER_LINE = 16
"""End-effector points drawn per joint-space line of a free motion."""


@dataclass(frozen=True)
class MotionReplay:
    """One motion of a plan.

    Attributes:
        source: Target index it leaves, or ``"start"``.
        target: Target index it reaches, or ``"start"``.
        waypoints: Joint values, shape (m, nq) [rad or m].
        clear: Whether the plan found the whole arm clear along it.
        kind: ``"line"``, ``"free"`` or ``"reconfigure"`` (plan.json's ``kind``).
    """

    source: int | str
    target: int | str
    waypoints: np.ndarray
    clear: bool
    kind: str = "line"


@dataclass(frozen=True)
class PlanReplay:
    """What the viewer replays from a plan file.

    Attributes:
        path: The plan file (``None`` for a plan in memory).
        scene: The plan's scene (reloaded from ``scene_file`` for a plan file).
        order: Target indices in tour order.
        closed: Whether the tour returns to its first target.
        start: Start configuration [rad or m].
        motions: The motions in execution order.
        trajectory: The timed plan's samples ``(t [s], q (N, nq) [rad or m])``, or ``None``.
        cycle_time_s: The timed plan's cycle time [s], or ``None``.
    """

    path: Path | None
    scene: Scene
    order: tuple[int, ...]
    closed: bool
    start: np.ndarray
    motions: tuple[MotionReplay, ...]
    trajectory: tuple[np.ndarray, np.ndarray] | None = None
    cycle_time_s: float | None = None

    @classmethod
    def from_plan(cls, plan: Plan) -> PlanReplay:
        """The replay of a plan in memory (no file round trip)."""
        motions = tuple(
            MotionReplay(
                "start" if m.start is None else m.start,
                m.end,
                np.asarray(m.waypoints),
                m.clear,
                m.kind,
            )
            for m in plan.motions
        )
        scene = plan.scene
        replay = cls(None, scene, plan.order, scene.tour.closed, scene.start.copy(), motions)
        if plan.trajectory is None:
            return replay
        t, q, _, _, _ = plan.trajectory.sample_uniform()
        return replace(replay, trajectory=(t, q), cycle_time_s=plan.trajectory.cycle_time_s)

    def waypoints(self) -> tuple[np.ndarray, np.ndarray]:
        """All motions joined, shape (M, nq) [rad or m], and the index where each motion ends.

        A motion's first waypoint is dropped when it repeats the previous motion's last one.
        """
        parts, ends, count = [], [], 0
        previous = None
        for motion in self.motions:
            w = motion.waypoints
            if previous is not None and len(w) and np.allclose(w[0], previous, atol=1e-9):
                w = w[1:]
            if len(w):
                parts.append(w)
                count += len(w)
                previous = w[-1]
            ends.append(count - 1)
        if not parts:
            return self.start.reshape(1, -1).copy(), np.zeros(0, dtype=int)
        return np.vstack(parts), np.asarray(ends, dtype=int)


def free_path(robot, waypoints: np.ndarray) -> np.ndarray:
    """The end effector's path along a free motion's joint-space lines, (K, 3) [m]."""
    t = np.linspace(0.0, 1.0, FREE_SAMPLES_PER_LINE + 1)[:-1, None]
    W = np.asarray(waypoints, dtype=float)
    Q = np.vstack([*(a + t * (b - a) for a, b in itertools.pairwise(W)), W[-1:]])
    return robot.fk_batch(Q).copy()


def load_plan_replay(path: str | Path) -> PlanReplay:
    """Read a ``plan.json`` (:func:`~swarmplan.io.strict_json.read_plan_json`), reload its scene.

    Raises:
        InputError: If the file is missing, not JSON, lacks a needed field, or does not match
            its scene's robot (one line naming the file and field).
    """
    path = Path(path)
    fields = Fields(read_plan_json(path), str(path), error=InputError)
    scene_path = fields.path_value("scene_file", path.parent)
    if not scene_path.is_file():
        raise fields.fail("scene_file", f"scene file not found: {scene_path}")
    scene = load_scene(scene_path)
    robot = scene.robot
    joints = fields.sub("robot").raw("joints", None)
    if joints is not None and not (
        isinstance(joints, list) and all(isinstance(j, str) for j in joints)
    ):
        raise fields.fail("robot.joints", f"expected a list of joint names, got {joints!r:.60}")
    if joints is not None and list(joints) != robot.joint_names:
        raise fields.fail(
            "robot.joints",
            f"joints {joints} do not match the scene's robot ({', '.join(robot.joint_names)})",
        )
    factors = robot.si_factors(scene.scale)  # degrees (or the scene unit) → SI
    n = len(scene.targets)
    tour = fields.sub("tour")
    order = [int(v) for v in tour.vector("order")]
    for k, index in enumerate(order):
        if not 0 <= index < n or index != tour.table["order"][k]:
            raise tour.fail(f"order[{k}]", f"expected a target index in 0..{n - 1}, got {index}")
    closed = tour.boolean("closed", scene.closed)
    start = (
        fields.vector("start_deg", robot.nq) * factors if fields.has("start_deg") else scene.start
    )
    motions = []
    for item in fields.subs("motions"):
        source = item.raw("from")
        if source != "start":
            source = int(item.check_number(source, "from", integer=True))
        target = item.raw("to")
        if target != "start":  # a return to the start ([plan] return_to_start)
            target = int(item.check_number(target, "to", integer=True))
        waypoints = item.matrix("waypoints_deg", robot.nq) * factors
        kind = item.string("kind", "line", choices=MOTION_KINDS)
        motions.append(MotionReplay(source, target, waypoints, item.boolean("clear", True), kind))
    replay = PlanReplay(path, scene, tuple(order), closed, start, tuple(motions))
    timed = _read_trajectory(fields, path, robot.joint_names, factors)
    if timed is None:
        return replay
    trajectory, cycle = timed
    return replace(replay, trajectory=trajectory, cycle_time_s=cycle)


MAX_TRAJECTORY_BYTES = 256 * 2**20
"""Largest trajectory.csv the viewer reads [bytes] (an hour at 250 Hz of a 7-joint arm is ~100
MB; numpy's reader needs a few times the file in memory)."""


def _read_trajectory(
    fields: Fields, path: Path, joints: list[str], factors: np.ndarray
) -> tuple[tuple[np.ndarray, np.ndarray], float] | None:
    """The plan's ``trajectory.csv`` as ``((t, q), cycle time)``, or ``None`` without one.

    A plan.json without a ``trajectory`` (older plans), or whose file is not next to it (a
    plan.json copied alone), is replayed by its waypoints.
    """
    if not isinstance(fields.table.get("trajectory"), dict):
        return None
    section = fields.sub("trajectory")
    csv_path = section.path_value("file", path.parent, "trajectory.csv")
    if not csv_path.is_file():
        return None
    size = csv_path.stat().st_size
    if size > MAX_TRAJECTORY_BYTES:
        raise section.fail(
            "file",
            f"{csv_path} is {size / 2**20:.0f} MiB, more than the viewer reads "
            f"({MAX_TRAJECTORY_BYTES / 2**20:.0f} MiB); view the plan without it (move it away)",
        )
    try:
        text = csv_path.read_text(encoding="utf-8")
        header = text.partition("\n")[0].strip().split(",")
        data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as exc:
        raise section.fail("file", f"cannot read {csv_path}: {exc}") from None
    columns = []
    for name in joints:
        found = [k for k, h in enumerate(header) if h.startswith(f"q_{name}_")]
        if len(found) != 1 or data.shape[1] != len(header):
            raise section.fail("file", f"{csv_path} has no column q_{name}_… for joint {name}")
        columns.append(found[0])
    t = data[:, header.index("t_s")] if "t_s" in header else None
    if t is None or len(t) < 2 or not np.all(np.diff(t) > 0):
        raise section.fail("file", f"{csv_path}: expected increasing times in column t_s")
    if not np.all(np.isfinite(data)):
        row, column = np.argwhere(~np.isfinite(data))[0]
        raise section.fail(
            "file", f"{csv_path}: row {row + 1} has {data[row, column]} in column {header[column]}"
        )
    q = data[:, columns]
    cycle = section.number("cycle_time_s", float(t[-1]), minimum=0.0)
    return (t, q * factors), cycle


def show_plan(
    viewer: Viewer,
    replay: PlanReplay,
    fps: float = 30.0,
    max_frames: int = 900,
    speed: float = 1.0,
) -> AnimationSummary:
    """Draw a plan's scene and tour and send its motions as one animation.

    Args:
        viewer: The viewer.
        replay: The plan (:meth:`PlanReplay.from_plan` or :func:`load_plan_replay`).
        fps: Keyframes per second of playback [1/s].
        max_frames: Thin the waypoints to about this many keyframes (each motion's last
            waypoint, i.e. each target configuration, is kept); a timed plan gets at most this
            many keyframes (fewer per second when it is long).
        speed: A timed plan plays at this fraction of real time (1: real time).

    Returns:
        What the animation holds.
    """
    scene = replay.scene
    robot = scene.robot
    show_scene(viewer, scene, q=replay.start)
    _, size = scene_extent(scene, replay.start)
    show_tour(
        viewer,
        scene,
        replay.order,
        replay.closed,
        start_point=robot.fk(replay.start),
        marker=0.02 * size,
    )
    viewer[f"{ROOT}/free"].delete()
    for k, motion in enumerate(replay.motions):
        if motion.kind == "free" and len(motion.waypoints) > 1:
            polyline(viewer, f"{ROOT}/free/{k}", free_path(robot, motion.waypoints), FREE_RGB)
    viewer[f"{ROOT}/collisions"].delete()
    for k, motion in enumerate(replay.motions):
        if not motion.clear and len(motion.waypoints):
            trace = robot.fk_batch(motion.waypoints)
            wide_polyline(viewer, f"{ROOT}/collisions/{k}", trace, COLLIDING_RGB, 0.008 * size)
    if replay.trajectory is not None:
        keys, rate = real_time_keyframes(*replay.trajectory, fps, max_frames, speed)
        shown = animate(viewer, robot, keys, fps=rate)
        return replace(shown, speed=float(speed), cycle_time_s=replay.cycle_time_s)
    waypoints, ends = replay.waypoints()
    keep = keyframe_indices(len(waypoints), max_frames, keep=ends.tolist())
    return animate(viewer, robot, waypoints[keep], fps=fps)
