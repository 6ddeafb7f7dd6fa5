"""Read a written plan back: plan.json (strict JSON) and trajectory.csv (the timed motion).

plan.json holds the tour, every motion (kind, waypoints, clearance, timing) and the joint
limits the trajectory was timed under; trajectory.csv samples the executed motion at
``rate_hz``: time, motion index, and per joint its position, speed and acceleration (degrees
for revolute joints). Both are plain files any language reads; this reads them with ``json``
and numpy, prints the motions and each joint's peak speed against its limit, and plots the
joint angles over time. The fields are described in ``docs/plan-json.md``.

Run (about 12 s of CPU without DIR: it first plans a small Table-1 arm scene into a temporary
folder; a second with one)::

    python examples/read_plan_outputs.py [DIR]     # DIR: a folder `swarmplan plan` wrote

It writes ``joint_angles.png`` next to the plan.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def small_plan() -> Path:
    """Plan four of the paper's targets (and its cylinder A) and write them to a new folder."""
    import swarmplan

    scene = swarmplan.Scene.build(
        robot=ROOT / "robots" / "table1_arm.urdf",
        ee_frame="tool",
        units="mm",
        name="small",
        start=[-80, 30, -30, -45, -80],
        obstacles=[swarmplan.Cylinder("A", center=[150, 210], radius=20, z_min=0, z_max=250)],
        targets=[[400, 0, 60], [265, 52, 115], [312, 87, 193], [355, 100, 258]],
        collision={"link_margin": 1},
        plan={"set_size": 4, "set_anchors": 2, "set_samples": 16, "direction": "forward"},
        ik={"preset": "fast"},  # small sets and quick IK: a quick plan
    )
    out = Path(tempfile.mkdtemp(prefix="swarmplan-small-"))
    swarmplan.write_plan(swarmplan.plan(scene, seed=0), out)
    return out


def main() -> None:
    """Read plan.json and trajectory.csv, print what they hold and plot the joints."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", nargs="?", type=Path, help="a plan folder (default: plan one)")
    args = parser.parse_args()
    folder = args.dir or small_plan()

    plan = json.loads((folder / "plan.json").read_text(encoding="utf-8"))
    unit, tour = plan["unit"], plan["tour"]
    print(f"scene {plan['scene']!r}: complete {plan['ok']}, tour {tour['order']}")
    print(f"tour length {tour['length']:.1f} {unit}, cycle time {plan['cycle_time_s']:.3f} s")
    for m in plan["motions"]:
        bound = m["clearance_bound"]  # null: no obstacle within reach, or not clear
        clearance = f"clearance >= {bound:.2f} {unit}" if bound is not None else "no bound"
        leg = f"{m['from']} -> {m['to']}"
        print(f"  {leg:<12} {m['kind']:<11} {m['duration_s']:6.3f} s  {clearance}")

    timing = plan["trajectory"]
    path = folder / timing["file"]
    header = path.open(encoding="utf-8").readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    column = {name: data[:, i] for i, name in enumerate(header)}
    t = column["t_s"]
    print(f"trajectory.csv: {len(t)} rows at {timing['rate_hz']:g} Hz")
    joints = plan["robot"]["joints"]
    for name, limit, unit_j in zip(
        joints, timing["max_velocity"], timing["joint_units"], strict=True
    ):
        peak = np.abs(column[f"qd_{name}_{unit_j}_s"]).max()
        print(f"  {name}: peak speed {peak:6.1f} of {limit:6.1f} {unit_j}/s ({peak / limit:.0%})")

    import matplotlib

    matplotlib.use("Agg")  # files only, no window
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    for name, unit_j in zip(joints, timing["joint_units"], strict=True):
        ax.plot(t, column[f"q_{name}_{unit_j}"], label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint position [deg]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(folder / "joint_angles.png", dpi=100)
    print(f"wrote {folder / 'joint_angles.png'}")


if __name__ == "__main__":
    main()
