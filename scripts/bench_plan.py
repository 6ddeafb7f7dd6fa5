"""Time each stage of ``swarmplan plan`` on the paper, UR5 and Panda scenes.

    python scripts/bench_plan.py [--scenes paper,ur5_cell,panda_shelf] [--link-margin-paper 1]

Prints the wall time of every stage (distance matrix, ordering, exact ordering, IK, motion
tracking and checking, edge screening) and the total, with the share of each stage, so the
stage that dominates is visible whatever the machine's load.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

from swarmplan.planner import plan
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Plan each scene once and print its stage timings."""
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
    for name in args.scenes.split(","):
        scene = load_scene(ROOT / "scenes" / f"{name}.toml")
        if name == "paper":
            collision = replace(scene.collision, link_margin=args.link_margin_paper * 1e-3)
            scene = replace(scene, collision=collision)
        t0 = time.perf_counter()
        result = plan(scene, seed=args.seed)
        total = time.perf_counter() - t0
        status = "complete and clear" if result.ok else f"NOT ok: {result.problems[0]}"
        print(
            f"{name}: {total:.2f} s in all, {len(result.arm_blocked)} arm-blocked edges, {status}"
        )
        for stage, seconds in result.timings.items():
            print(f"  {stage:16} {seconds:7.3f} s  {100 * seconds / total:5.1f} %")


if __name__ == "__main__":
    main()
