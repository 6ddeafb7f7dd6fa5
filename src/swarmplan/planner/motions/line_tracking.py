"""Track a straight end-effector line with IK, so the joints move continuously along it.

Between two targets the end effector follows the straight segment that the ordering checked
(the paper's Section 3.1). :func:`track_line` walks that segment in steps of at most ``spacing``
and solves each step's position by damped least squares from the previous waypoint, so consecutive
waypoints are close in joint space and the motion is continuous. The arm's redundancy (null space
of the position Jacobian) is used for two secondary aims, in this order of weight:

1. **Arrive at the planned configuration.** The null-space motion pulls towards the joint-space
   interpolation ``q_from + s (q_to − q_from)``, so at the end of the line the arm is in the IK
   solution ``q_to`` that the planner chose for the next target (checked to 1e-9 rad; if the
   self-motion cannot reach it, extra waypoints move the arm in the null space at the target,
   and as a last resort the remaining gap is closed by a short joint-space line, reported in
   :attr:`TrackedLine.joint_space_tail`).
2. **Keep whole-arm clearance.** When a clearance callable is given and the arm comes within
   ``link_margin + clearance_buffer`` of an obstacle, the finite-difference gradient of the
   clearance is added to the null-space motion.

The robot executes straight joint-space lines between consecutive waypoints; the planner checks
those lines with :meth:`swarmplan.collision.ArmChecker.motion_clear`. With ``spacing`` = 1 mm the
end effector leaves the line between waypoints by far less than a micrometre
(:attr:`TrackedLine.max_line_error` measures it at the waypoints and midpoints).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmplan.geometry import point_segment_distance
from swarmplan.ik import ClearanceFn
from swarmplan.robot import Robot


@dataclass(frozen=True)
class TrackedLine:
    """Waypoints that carry the end effector along a straight line.

    Attributes:
        waypoints: Configurations from ``q_from`` to ``q_to`` inclusive, shape (M, nq).
        max_line_error: Largest distance of the end effector from the line, at the waypoints
            and at the midpoints of the joint-space lines between them [m].
        max_position_error: Largest distance of a waypoint's end effector from its point on the
            line [m].
        joint_space_tail: Number of final waypoints added by a plain joint-space line because
            the self-motion could not reach ``q_to`` (0 when the tracking ended exactly there).
    """

    waypoints: np.ndarray
    max_line_error: float
    max_position_error: float
    joint_space_tail: int


class _Tracker:
    def __init__(
        self,
        robot: Robot,
        clearance: ClearanceFn | None,
        link_margin: float,
        clearance_buffer: float,
        damping: float,
        max_joint_step: float,
    ) -> None:
        self.robot = robot
        self.lower, self.upper = robot.lower, robot.upper
        self.clearance = clearance
        self.link_margin = link_margin
        self.buffer = clearance_buffer
        self.damping = damping
        self.max_joint_step = max_joint_step

    def _clearance_push(self, q: np.ndarray) -> np.ndarray:
        if self.clearance is None:
            return np.zeros_like(q)
        h = 1e-5
        Q = np.vstack([q, q + h * np.eye(len(q))])
        d = np.asarray(self.clearance(Q), dtype=float)
        if not np.isfinite(d[0]) or d[0] > self.link_margin + self.buffer:
            return np.zeros_like(q)
        grad = (d[1:] - d[0]) / h
        norm = np.linalg.norm(grad)
        if not np.isfinite(norm) or norm == 0.0:
            return np.zeros_like(q)
        urgency = (
            1.0
            if np.isinf(self.buffer)
            else min(1.0, (self.link_margin + self.buffer - d[0]) / self.buffer)
        )
        return urgency * self.max_joint_step * grad / norm

    def step(self, q: np.ndarray, p_ref: np.ndarray, q_ref: np.ndarray, iterations: int = 6):
        """Reach p_ref from q; the first iteration also drifts towards q_ref in the null space."""
        robot = self.robot
        for it in range(iterations):
            e = p_ref - robot.fk(q)
            if it > 0 and np.linalg.norm(e) < 1e-11:
                break
            J = robot.jacobian(q)
            J_pinv = J.T @ np.linalg.inv(J @ J.T + self.damping**2 * np.eye(3))
            dq = J_pinv @ e
            if it == 0:
                drift = q_ref - q
                size = np.linalg.norm(drift)
                if size > self.max_joint_step:
                    drift *= self.max_joint_step / size
                z = drift + self._clearance_push(q)
                dq += z - J_pinv @ (J @ z)
            q = np.clip(q + dq, self.lower, self.upper)
        return q


def track_line(
    robot: Robot,
    q_from: np.ndarray,
    q_to: np.ndarray,
    p_from: np.ndarray,
    p_to: np.ndarray,
    spacing: float = 1e-3,
    *,
    clearance: ClearanceFn | None = None,
    link_margin: float = 0.0,
    clearance_buffer: float = 0.02,
    damping: float = 1e-6,
    max_joint_step: float = 0.02,
) -> TrackedLine:
    """Waypoints that move the end effector along the segment ``p_from → p_to``.

    Args:
        robot: The arm.
        q_from: Configuration at the start of the line (its end effector is at ``p_from``).
        q_to: Configuration wanted at the end (its end effector is at ``p_to``).
        p_from: Start of the line [m].
        p_to: End of the line [m].
        spacing: Largest end-effector step between waypoints along the line [m].
        clearance: Optional whole-arm clearance ``Q (N, nq) -> (N,)`` [m].
        link_margin: Clearance to keep [m].
        clearance_buffer: Distance above the margin at which the clearance push starts [m].
        damping: Damping of the least-squares steps [m].
        max_joint_step: Largest null-space drift per iteration [rad].

    Returns:
        The tracked line (waypoints include both ends).
    """
    q_from = np.asarray(q_from, dtype=float)
    q_to = np.asarray(q_to, dtype=float)
    p_from = np.asarray(p_from, dtype=float)
    p_to = np.asarray(p_to, dtype=float)
    tracker = _Tracker(robot, clearance, link_margin, clearance_buffer, damping, max_joint_step)
    length = float(np.linalg.norm(p_to - p_from))
    steps = max(1, int(np.ceil(length / spacing)))
    # Joint-space distance may need more steps than the line does (self-motion at a target).
    steps = max(steps, int(np.ceil(np.max(np.abs(q_to - q_from)) / max_joint_step)))
    waypoints = [q_from]
    refs = [p_from]
    q = q_from
    for k in range(1, steps + 1):
        s = k / steps
        p_ref = p_from + s * (p_to - p_from)
        q_ref = q_from + s * (q_to - q_from)
        q = tracker.step(q, p_ref, q_ref)
        waypoints.append(q)
        refs.append(p_ref)
    # Settle into q_to by self-motion at the target, then close any remaining gap.
    tail = 0
    for _ in range(200):
        if np.max(np.abs(q - q_to)) < 1e-9:
            break
        q = tracker.step(q, p_to, q_to)
        waypoints.append(q)
        refs.append(p_to)
    if np.max(np.abs(q - q_to)) >= 1e-9:
        gap = int(np.ceil(np.max(np.abs(q_to - q)) / max_joint_step))
        for k in range(1, gap + 1):
            waypoints.append(q + k / gap * (q_to - q))
            refs.append(p_to)
        tail = gap
    waypoints[-1] = q_to
    W = np.asarray(waypoints)
    P = robot.fk_batch(W)
    mid = robot.fk_batch(0.5 * (W[1:] + W[:-1])) if len(W) > 1 else P
    line_error = max(
        float(point_segment_distance(P, p_from, p_to).max()),
        float(point_segment_distance(mid, p_from, p_to).max()),
    )
    position_error = float(np.linalg.norm(P - np.asarray(refs), axis=1).max())
    return TrackedLine(W, line_error, position_error, tail)


def improve_clearance(
    robot: Robot,
    q: np.ndarray,
    clearance: ClearanceFn,
    link_margin: float,
    *,
    goal: float | None = None,
    iterations: int = 400,
    max_joint_step: float = 0.02,
) -> np.ndarray:
    """Move the arm in its self-motion (end effector fixed) to increase whole-arm clearance.

    A local method: gradient ascent of the clearance projected on the null space of the position
    Jacobian, the end effector held by least-squares corrections. It stops when the clearance
    reaches ``goal`` (default ``link_margin`` + 1 mm) or stops improving.

    Args:
        robot: The arm.
        q: Start configuration (its end-effector position is kept) [rad or m].
        clearance: Whole-arm clearance ``Q (N, nq) -> (N,)`` [m].
        link_margin: Clearance the arm must keep [m].
        goal: Clearance to reach [m].
        iterations: Largest number of steps.
        max_joint_step: Largest joint step [rad].

    Returns:
        The configuration reached (``q`` itself if nothing better was found).
    """
    goal = link_margin + 1e-3 if goal is None else goal
    p = robot.fk(q)
    tracker = _Tracker(robot, clearance, goal, np.inf, 1e-6, max_joint_step)
    best_q, best_d = np.asarray(q, dtype=float), float(clearance(np.asarray(q)[None])[0])
    current, stall = best_q, 0
    for _ in range(iterations):
        if best_d >= goal:
            break
        current = tracker.step(current, p, current)
        d = float(clearance(current[None])[0])
        if d > best_d + 1e-7 and np.linalg.norm(robot.fk(current) - p) < 1e-10:
            best_q, best_d, stall = current, d, 0
        else:
            stall += 1
            if stall > 20:
                break
    return best_q
