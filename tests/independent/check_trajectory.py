"""An independent check of a plan's ``trajectory.csv`` (shares no code with swarmplan).

What the executed trajectory must satisfy (``docs/trajectories.md``; revolute joints in degrees,
lengths in the scene's unit, time in seconds):

- rows every ``1 / rate_hz`` from 0, the last at or just after ``cycle_time_s``, which is the
  sum of the motions' ``duration_s`` and ``dwell_s``;
- every joint's speed and acceleration within its limits, with ``SLACK`` (1 %) for the
  discretisation: the file's own ``qd``/``qdd`` columns, *and* the first and second divided
  differences of its positions (the mean-value theorem bounds them by the largest speed and
  acceleration in between, so they check the positions whatever the other columns say); the
  ``qd`` column agrees with central differences to ``amax · Δt / 2``. The limits are read here:
  speeds from the URDF's ``<limit velocity=…>`` (or the DH table's ``max_velocity``),
  overridden by the scene's ``[robot] max_velocity``; accelerations from the scene's
  ``[robot] max_acceleration``, else the documented default ``2 × speed`` per second;
- at every motion's start and end (``start_s``, ``start_s + duration_s``) the arm is at the
  motion's first and last waypoint: at rest there, a row ``τ`` away may be off by at most
  ``amax τ² / 2``;
- every row inside the joint position limits;
- during ``line`` motions the end effector within ``line_tolerance`` of the segment, during
  ``reconfigure`` motions of the target (independent FK at every row);
- at every row, every link at least ``link_margin`` from every obstacle (coal distances on the
  independent geometry) and no self-collision.
"""

from __future__ import annotations

import json
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .check_plan import CLEARANCE_SLACK_M, _Context, _segment_distance
from .robots import example_robot_data_files

SLACK = 0.01  # limits may be exceeded by 1 % (discretisation)
DEFAULT_ACCELERATION_PER_VELOCITY = 2.0  # docs/scenes.md's default: amax = 2 vmax per second
POSITION_ROUNDING_DEG = 2e-9  # the CSV's positions have 9 decimals
CHUNK = 2048


@dataclass
class TrajectoryReport:
    plan: Path
    failures: list[str] = field(default_factory=list)
    rows: int = 0
    max_velocity_ratio: float = 0.0  # largest |qd| / vmax over rows and joints (csv column)
    max_acceleration_ratio: float = 0.0  # largest |qdd| / amax (csv column)
    max_difference_velocity_ratio: float = 0.0  # largest |Δq/Δt| / vmax
    max_difference_acceleration_ratio: float = 0.0  # largest |Δ²q/Δt²| / amax
    max_end_miss_ratio: float = 0.0  # largest |q − waypoint| / (amax τ² / 2) near motion ends
    max_line_error: float = 0.0  # scene units, over line and reconfigure rows
    min_clearance: float = np.inf  # scene units
    cycle_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failures


def _urdf_speeds(spec: dict, scene_dir: Path) -> dict[str, float]:
    """Joint → speed limit written in the robot's file [rad/s or m/s]."""
    if "dh" in spec:
        path = Path(spec["dh"])
        table = tomllib.loads((path if path.is_absolute() else scene_dir / path).read_text())
        default = float(table.get("velocity", 2.0))
        return {
            row.get("name", f"joint{i + 1}"): (
                np.deg2rad(row["max_velocity"]) if "max_velocity" in row else default
            )
            for i, row in enumerate(table["joints"])
        }
    if "urdf" in spec:
        path = Path(spec["urdf"])
        urdf = path if path.is_absolute() else scene_dir / path
    else:
        urdf = example_robot_data_files(spec["example_robot_data"])[0]
    out = {}
    for joint in ET.parse(urdf).getroot().findall("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("velocity") is not None:
            out[joint.get("name")] = float(limit.get("velocity"))
    return out


def _per_joint(value, n: int, factor: np.ndarray) -> np.ndarray:
    values = np.full(n, float(value)) if not isinstance(value, list) else np.asarray(value, float)
    return values * factor


def read_limits(ctx: _Context) -> tuple[np.ndarray, np.ndarray]:
    """Per moving joint: speed and acceleration limits [rad/s, rad/s² or m/s, m/s²]."""
    spec = ctx.scene.robot
    n = len(ctx.kin.moving)
    if "max_velocity" in spec:
        vmax = _per_joint(spec["max_velocity"], n, ctx.factor)
    else:
        speeds = _urdf_speeds(spec, ctx.scene.path.parent)
        vmax = np.array([speeds[name] for name in ctx.kin.moving])
    if "max_acceleration" in spec:
        amax = _per_joint(spec["max_acceleration"], n, ctx.factor)
    else:
        amax = DEFAULT_ACCELERATION_PER_VELOCITY * vmax
    return vmax, amax


def read_csv(path: Path, joints: list[str]) -> tuple[np.ndarray, ...]:
    """``(t, motion, q, qd, qdd)`` of a trajectory.csv, in its units (columns by name)."""
    header = path.read_text().split("\n", 1)[0].strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)

    def columns(prefix: str) -> np.ndarray:
        index = []
        for name in joints:
            match = [k for k, h in enumerate(header) if h.startswith(f"{prefix}_{name}_")]
            if len(match) != 1:
                raise ValueError(f"{path}: no single column {prefix}_{name}_…")
            index.append(match[0])
        return data[:, index]

    t = data[:, header.index("t_s")]
    motion = data[:, header.index("motion")].astype(int)
    return t, motion, columns("q"), columns("qd"), columns("qdd")


def check_trajectory(plan_json_path: str | Path) -> TrajectoryReport:
    """Check a plan's trajectory.csv against its plan.json and scene (module docstring)."""
    path = Path(plan_json_path)
    plan = json.loads(path.read_text())
    ctx = _Context(plan, path)
    report = TrajectoryReport(path)
    info = plan["trajectory"]
    rate = float(info["rate_hz"])
    motions = plan["motions"]
    cycle = float(plan["cycle_time_s"])
    report.cycle_time_s = cycle
    expected_cycle = sum(m["duration_s"] + m["dwell_s"] for m in motions)
    if abs(cycle - expected_cycle) > 1e-6:
        report.failures.append(f"cycle_time_s {cycle} is not Σ duration + dwell {expected_cycle}")
    t, index, q_disp, qd_disp, qdd_disp = read_csv(path.parent / info["file"], ctx.kin.moving)
    report.rows = len(t)
    dt = 1.0 / rate
    if abs(t[0]) > 1e-9 or np.abs(np.diff(t) - dt).max() > 2e-6:
        report.failures.append(f"rows are not every 1/{rate:g} s from 0")
    if not cycle - 1e-6 <= t[-1] < cycle + dt + 1e-6:
        report.failures.append(f"last row at {t[-1]} s, the cycle ends at {cycle} s")
    f = ctx.factor  # display → SI per joint
    Q, QD, QDD = q_disp * f, qd_disp * f, qdd_disp * f
    vmax, amax = read_limits(ctx)

    # limits: the file's columns, and divided differences of its positions
    rounding = POSITION_ROUNDING_DEG * f
    report.max_velocity_ratio = float((np.abs(QD) / vmax).max())
    report.max_acceleration_ratio = float((np.abs(QDD) / amax).max())
    d1 = (np.abs(np.diff(Q, axis=0)) - 2 * rounding).clip(0) / dt
    d2 = (np.abs(Q[2:] - 2 * Q[1:-1] + Q[:-2]) - 4 * rounding).clip(0) / dt**2
    report.max_difference_velocity_ratio = float((d1 / vmax).max())
    report.max_difference_acceleration_ratio = float((d2 / amax).max())
    for name, ratio in (
        ("speed (qd column)", report.max_velocity_ratio),
        ("acceleration (qdd column)", report.max_acceleration_ratio),
        ("speed (position differences)", report.max_difference_velocity_ratio),
        ("acceleration (second differences)", report.max_difference_acceleration_ratio),
    ):
        if ratio > 1 + SLACK:
            report.failures.append(f"{name} reaches {ratio:.4f} of the limit")
    central = (Q[2:] - Q[:-2]) / (2 * dt)
    off = np.abs(QD[1:-1] - central) - (0.5 * amax * dt * (1 + SLACK) + rounding / dt + 1e-6 * f)
    if (off > 0).any():
        report.failures.append(f"qd column disagrees with the positions by {off.max():.3g}")
    bad = ~ctx.kin.within_limits(Q)
    if bad.any():
        report.failures.append(f"{bad.any(axis=1).sum()} rows outside the joint position limits")

    # motion ends: at rest at the waypoints
    worst = 0.0
    for k, m in enumerate(motions):
        W = ctx.q(m["waypoints_deg"])
        for when, q_ref in ((m["start_s"], W[0]), (m["start_s"] + m["duration_s"], W[-1])):
            for row in np.flatnonzero(np.abs(t - when) <= 1.5 * dt):
                tau = abs(t[row] - when)
                allowed = 0.5 * amax * tau**2 * (1 + SLACK) + rounding + 1e-9
                miss = np.abs(Q[row] - q_ref)
                worst = max(worst, float((miss / allowed).max()))
                if (miss > allowed).any():
                    report.failures.append(
                        f"motion {k}: row at {t[row]:.4f} s is {np.abs(Q[row] - q_ref).max():.3g}"
                        f" from its waypoint at {when:.4f} s"
                    )
        inside = index[(t > m["start_s"]) & (t < m["start_s"] + m["duration_s"])]
        if (inside != k).any():
            report.failures.append(f"motion {k}: rows inside it are not labelled {k}")
    report.max_end_miss_ratio = worst
    final = ctx.q(motions[-1]["waypoints_deg"])[-1]
    if np.abs(Q[-1] - final).max() > 1e-8:
        report.failures.append("the last row is not the last motion's last waypoint")

    # the end effector of line and reconfigure motions, the whole arm at every row
    sc = ctx.scene
    tol = float(plan["line_tolerance"])
    threshold = plan["link_margin"] * ctx.s - CLEARANCE_SLACK_M
    best = np.inf
    for c0 in range(0, len(Q), CHUNK):
        Qc = Q[c0 : c0 + CHUNK]
        T = ctx.kin.link_poses(Qc)
        EE = T[:, ctx.ee_index, :3, 3] / ctx.s
        for k in np.unique(index[c0 : c0 + CHUNK]):
            m = motions[k]
            kind = m.get("kind", "line")
            if kind == "free":
                continue
            rows = index[c0 : c0 + CHUNK] == k
            a = (
                ctx.ee_units(ctx.q(plan["start_deg"]))[0]
                if m["from"] == "start"
                else sc.targets[m["from"]]
            )
            b = a if kind == "reconfigure" else sc.targets[m["to"]]
            error = float(_segment_distance(EE[rows], a, b).max())
            report.max_line_error = max(report.max_line_error, error)
            if error > tol + 1e-9:
                report.failures.append(f"motion {k} ({kind}): end effector {error:.4g} off")
        out = ctx.world.check(Qc, threshold, best, link_poses=T)
        best = min(best, out.min_distance)
        if out.below:
            n, g, o, d = out.below[0]
            report.failures.append(
                f"row {c0 + n} (t = {t[c0 + n]:.3f} s): {ctx.world.geometries[g].link} is "
                f"{d / ctx.s:.4g} {ctx.unit} from {ctx.world.obstacles[o].name}"
            )
        if out.self_hits:
            report.failures.append(f"row {c0 + out.self_hits[0][0]}: self-collision")
    report.min_clearance = best / ctx.s
    return report
