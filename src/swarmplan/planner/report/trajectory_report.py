"""Report a plan's trajectory: plan.json fields, ``trajectory.csv``, the velocity/acceleration plot.

Units as everywhere in the outputs: time in seconds, revolute joints in degrees (deg/s,
deg/s²), prismatic joints in the scene's unit (unit/s, unit/s²), lengths in the scene's unit.

``trajectory.csv`` has one row per sample at ``t = i / rate_hz`` (``[plan] rate_hz``, default
250 Hz) from 0 to just past the cycle time, the arm at rest at its final configuration in the
last row. Columns: ``t_s``, ``motion`` (index into plan.json's ``motions``: the motion being
executed, or whose end the arm rests at), then per joint ``q_<joint>_<unit>``, then
``qd_<joint>_<unit>_s``, then ``qdd_<joint>_<unit>_s2``. Accelerations step (bang-bang
profiles): a row's value is the one just after its time.
"""

from __future__ import annotations

import io
from collections import Counter
from pathlib import Path

import numpy as np

from swarmplan.planner.result import Plan
from swarmplan.planner.timing.trajectory import MotionTiming, Trajectory
from swarmplan.scene.limits import check_trajectory_rows

CSV_NAME = "trajectory.csv"
PLOT_NAME = "trajectory.png"


def _units(plan: Plan) -> list[str]:
    unit = plan.scene.units
    return ["deg" if k == "revolute" else unit for k in plan.scene.robot.joint_kinds]


def _display(plan: Plan, values: np.ndarray) -> np.ndarray:
    return plan.scene.joint_values_to_display(values)


def motion_fields(plan: Plan, timing: MotionTiming) -> dict:
    """The plan.json fields of one timed motion (added to its ``motions`` entry)."""
    u = plan.scene.to_unit
    line_error = timing.line_error
    return {
        "duration_s": round(timing.duration_s, 9),
        "start_s": round(timing.start_s, 9),
        "dwell_s": timing.dwell_s,
        "timing_method": timing.method,
        "timing_deviation_deg": round(float(np.rad2deg(timing.timed.max_deviation_rad)), 9),
        "timed_clearance_bound": float(u(timing.clearance_bound))
        if np.isfinite(timing.clearance_bound)
        else None,
        "timed_line_error": None if not np.isfinite(line_error) else float(u(line_error)),
        "timing_rejected": [
            {
                "method": r.method,
                "budget_deg": round(float(np.rad2deg(r.budget_rad)), 9),
                "duration_s": round(r.duration_s, 9),
                "reason": r.reason,
            }
            for r in timing.rejected
        ],
    }


def trajectory_fields(plan: Plan) -> dict:
    """The plan.json ``trajectory`` object (the cycle time is also a top-level field)."""
    trajectory = plan.trajectory
    assert trajectory is not None
    settings = plan.scene.plan
    methods = Counter(m.method for m in trajectory.motions)
    return {
        "file": CSV_NAME,
        "plot": PLOT_NAME,
        "cycle_time_s": round(trajectory.cycle_time_s, 9),
        "motion_time_s": round(trajectory.motion_time_s, 9),
        "dwell_time_s": round(trajectory.dwell_time_s, 9),
        "dwell_s": trajectory.dwell_s,
        "rate_hz": trajectory.rate_hz,
        "max_velocity": _display(plan, trajectory.limits.velocity).round(9).tolist(),
        "max_acceleration": _display(plan, trajectory.limits.acceleration).round(9).tolist(),
        "joint_units": _units(plan),
        "timing": settings.timing,
        "timing_deviation_deg": round(float(np.rad2deg(settings.timing_deviation)), 9),
        "check_allowance": float(plan.scene.to_unit(trajectory.allowance)),
        "methods": dict(sorted(methods.items())),
    }


def trajectory_csv(plan: Plan) -> str:
    """``trajectory.csv`` (see the module docstring).

    Raises:
        InputError: The file would not fit in the memory budget
            (:func:`~swarmplan.scene.limits.check_trajectory_rows`), before it is made.
    """
    trajectory = plan.trajectory
    assert trajectory is not None
    rows = trajectory.uniform_rows()
    check_trajectory_rows(
        rows,
        trajectory.limits.nq,
        trajectory.cycle_time_s,
        trajectory.rate_hz,
        file=str(plan.scene.path),
    )
    t, q, qd, qdd, motion = trajectory.sample_uniform()
    names = plan.scene.robot.joint_names
    units = _units(plan)
    header = ["t_s", "motion"]
    header += [f"q_{n}_{u}" for n, u in zip(names, units, strict=True)]
    header += [f"qd_{n}_{u}_s" for n, u in zip(names, units, strict=True)]
    header += [f"qdd_{n}_{u}_s2" for n, u in zip(names, units, strict=True)]
    table = np.column_stack([t, motion, _display(plan, q), _display(plan, qd), _display(plan, qdd)])
    nq = len(names)
    fmt = ["%.6f", "%d"] + ["%.9f"] * nq + ["%.6f"] * (2 * nq)
    buffer = io.StringIO()
    np.savetxt(buffer, table, fmt=fmt, delimiter=",", header=",".join(header), comments="")
    return buffer.getvalue()


def plot_trajectory(plan: Plan, path: Path) -> None:
    """Joint velocities and accelerations against time, with each joint's limits dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trajectory = plan.trajectory
    assert trajectory is not None
    t, _, qd, qdd, _ = trajectory.sample_uniform()
    vel, acc = _display(plan, qd), _display(plan, qdd)
    vmax = _display(plan, trajectory.limits.velocity)
    amax = _display(plan, trajectory.limits.acceleration)
    units = _units(plan)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, name in enumerate(plan.scene.robot.joint_names):
        c = colours[j % len(colours)]
        axes[0].plot(t, vel[:, j], color=c, lw=0.9, label=name)
        axes[1].plot(t, acc[:, j], color=c, lw=0.7)
    for ax, limits in ((axes[0], vmax), (axes[1], amax)):
        for value in np.unique(np.round(limits, 6)):
            joints = [str(j + 1) for j in np.flatnonzero(np.isclose(limits, value, rtol=1e-6))]
            for sign in (1, -1):
                ax.axhline(sign * value, color="0.3", ls="--", lw=0.8)
            ax.annotate(
                f"±{value:.4g} (joint{'s' if len(joints) > 1 else ''} {', '.join(joints)})",
                (1.0, value),
                xycoords=("axes fraction", "data"),
                xytext=(-4, 2),
                textcoords="offset points",
                ha="right",
                va="bottom",
                fontsize=7,
                color="0.3",
            )
    for m in trajectory.motions[1:]:
        for ax in axes:
            ax.axvline(m.start_s, color="0.85", lw=0.6, zorder=0)
    unit = units[0] if len(set(units)) == 1 else "deg or " + plan.scene.units
    axes[0].set_ylabel(f"joint velocity [{unit}/s]")
    axes[1].set_ylabel(f"joint acceleration [{unit}/s²]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(
        f"{plan.scene.name}: cycle time {trajectory.cycle_time_s:.2f} s "
        "(TOPP-RA; dashed: the joints' limits, grey: motion boundaries)",
        fontsize=10,
    )
    axes[0].legend(fontsize=7, ncol=min(7, len(vmax)), loc="lower left")
    for ax, limits in ((axes[0], vmax), (axes[1], amax)):
        ax.set_ylim(-1.25 * limits.max(), 1.25 * limits.max())
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")  # ``path``: the staging file of write_plan
    plt.close(fig)


def summary_lines(trajectory: Trajectory, n_targets: int) -> list[str]:
    """The terminal summary's lines about the trajectory."""
    methods = Counter(m.method for m in trajectory.motions)
    used = ", ".join(f"{name} {count}" for name, count in sorted(methods.items()))
    rejected = sum(len(m.rejected) for m in trajectory.motions)
    lines = [
        f"cycle time {trajectory.cycle_time_s:.3f} s: motions {trajectory.motion_time_s:.3f} s "
        f"+ dwell {trajectory.dwell_time_s:.3f} s ({trajectory.dwell_s:g} s at each of "
        f"{n_targets} targets); timed by {used}",
        f"  parametrisation {trajectory.compute_time_s:.2f} s, smooth paths re-checked with the "
        f"arm in {trajectory.check_time_s:.2f} s ({rejected} rejected); trajectory.csv at "
        f"{trajectory.rate_hz:g} Hz",
    ]
    return lines
