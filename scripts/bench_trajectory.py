"""Cycle times of TOPP-RA trajectories against trapezoid baselines, on the same plans.

    python scripts/bench_trajectory.py [--scenes paper,ur5_cell,panda_shelf] [--seed 0]

Plans each scene once (the paper scene with ``--link-margin-paper``, 1 mm by default: at 5 mm it
has no complete plan) and times its motions three ways, in the same run, under the same limits
(:func:`swarmplan.planner.world.joint_limits`) and with the same dwells:

* **TOPP-RA**: the plan's own trajectory (``[plan] timing = "auto"``; every smooth path
  re-checked with the arm, see :mod:`swarmplan.planner.timing.trajectory`);
* **waypoint trapezoids**: every waypoint-to-waypoint line of every motion a synchronised
  trapezoid, stopping at each waypoint (what executing the checked polylines naively costs);
* **direct lines where clear**: each motion whose straight joint-space line from its first to its
  last configuration is whole-arm clear (``motion_clear``) as one synchronised trapezoid on that
  line, the others with their TOPP-RA time. A yardstick, not a plan: for a line motion the direct
  joint line does not keep the end effector on the segment.

Prints, per scene, the three cycle times, the ratios TOPP-RA / baseline, which timing methods
were used, and the wall time of the parametrisation itself (every TOPP-RA and closed-form timing,
rejected candidates included), of the smooth paths' re-checks, and of the whole stage.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

from swarmplan.planner import plan
from swarmplan.planner.timing.methods import trapezoid_direct, trapezoid_waypoints
from swarmplan.planner.world import arm_checker, joint_limits
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Plan each scene, time it three ways and print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="paper,ur5_cell,panda_shelf")
    parser.add_argument(
        "--link-margin-paper",
        type=float,
        default=1.0,
        help="link margin for the paper scene [mm] (5 is infeasible)",
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rows = []
    for name in args.scenes.split(","):
        scene = load_scene(ROOT / "scenes" / f"{name}.toml")
        if name == "paper":
            collision = replace(scene.collision, link_margin=args.link_margin_paper * 1e-3)
            scene = replace(scene, collision=collision)
        t0 = time.perf_counter()
        result = plan(scene, seed=args.seed)
        planning = time.perf_counter() - t0
        trajectory = result.trajectory
        assert trajectory is not None
        limits = joint_limits(scene)
        checker = arm_checker(scene)
        dwell = trajectory.dwell_time_s
        waypoint_s = dwell + sum(
            trapezoid_waypoints(m.waypoints, limits).duration_s for m in result.motions
        )
        direct_s, clear_lines = dwell, 0
        for motion, timing in zip(result.motions, trajectory.motions, strict=True):
            W = motion.waypoints
            line = W[[0, -1]]
            if checker.motion_clear(line).clear:
                clear_lines += 1
                direct_s += trapezoid_direct(W[0], W[-1], limits).duration_s
            else:
                direct_s += timing.duration_s
        methods = Counter(m.method for m in trajectory.motions)
        rejected = sum(len(m.rejected) for m in trajectory.motions)
        status = "complete and clear" if result.ok else f"NOT ok: {result.problems[0]}"
        cycle = trajectory.cycle_time_s
        print(f"\n{name}: {len(result.motions)} motions, plan {planning:.1f} s, {status}")
        print(
            f"  TOPP-RA cycle            {cycle:8.3f} s  "
            f"({', '.join(f'{k} {v}' for k, v in sorted(methods.items()))}; {rejected} rejected)"
        )
        print(
            f"  waypoint trapezoids      {waypoint_s:8.3f} s  "
            f"TOPP-RA / waypoint trapezoids = {cycle / waypoint_s:.3f}"
        )
        print(
            f"  direct lines where clear {direct_s:8.3f} s  "
            f"TOPP-RA / direct = {cycle / direct_s:.3f} "
            f"({clear_lines} of {len(result.motions)} direct lines clear)"
        )
        stage = result.timings["trajectory"]
        print(
            f"  parametrisation {trajectory.compute_time_s:.3f} s, re-checks "
            f"{trajectory.check_time_s:.3f} s, trajectory stage {stage:.3f} s"
        )
        rows.append((name, cycle, waypoint_s, direct_s, trajectory.compute_time_s))
    print(
        "\n| scene | TOPP-RA [s] | waypoint trapezoids [s] | ratio | direct where clear [s] "
        "| ratio | parametrisation [s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, cycle, waypoint_s, direct_s, compute in rows:
        print(
            f"| {name} | {cycle:.3f} | {waypoint_s:.3f} | {cycle / waypoint_s:.3f} "
            f"| {direct_s:.3f} | {cycle / direct_s:.3f} | {compute:.3f} |"
        )


if __name__ == "__main__":
    main()
