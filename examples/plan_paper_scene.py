"""Plan the paper's scene end to end: order, IK, whole-arm motions, timing, outputs.

The Table-1 arm, two cylinders and 15 targets (``scenes/paper.toml``). The scene asks every link
to keep 5 mm from the cylinders, which no configuration of targets 11 and 13 can; like the
README's first command (``swarmplan plan scenes/paper.toml --link-margin 1``), this plans it with
a 1 mm link margin, and the plan is complete.

Run (``--quick``: smaller configuration sets and quicker IK, about 25 s of CPU on a busy
2-core machine; the full settings about 45 s)::

    python examples/plan_paper_scene.py [--quick] [--out DIR]

It prints each stage's time, the tour and its length, and writes plan.json, the CSVs and the
plots to DIR (default: a new temporary folder).
"""

from __future__ import annotations

import argparse
import tempfile
from dataclasses import replace
from pathlib import Path

import swarmplan

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "paper.toml"


def main() -> None:
    """Load the paper scene at a 1 mm link margin, plan it and write the plan."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sets, quicker IK")
    parser.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="swarmplan-paper-"))

    scene = swarmplan.load_scene(SCENE)  # validated, in SI units
    # What --link-margin 1 does: 1 in the scene's unit (mm), held in metres.
    collision = replace(scene.collision, link_margin=1 * scene.scale)
    scene = replace(scene, collision=collision)
    if args.quick:  # fewer configurations, quicker IK, one direction: a little longer tour
        quick = replace(scene.plan, set_size=4, set_anchors=2, set_samples=16, direction="forward")
        scene = replace(scene, plan=quick, ik=replace(scene.ik, preset="fast"))

    def progress(stage: str, info: dict) -> None:
        if info.get("event") == "done":
            print(f"  {stage:<16} {info['seconds']:6.2f} s")

    result = swarmplan.plan(scene, seed=0, progress=progress)
    paths = swarmplan.write_plan(result, out)

    print(f"complete: {result.ok}")
    print(f"tour: {' '.join(str(i) for i in result.order)}")
    print(f"tour length: {scene.to_unit(result.tour_length):.1f} mm (the paper's: 2122.6 mm)")
    kinds = [m.kind for m in result.motions]
    print(f"motions: {kinds.count('line')} line, {kinds.count('free')} free")
    print(f"cycle time: {result.trajectory.cycle_time_s:.3f} s")
    print(f"wrote {paths['plan']}")


if __name__ == "__main__":
    main()
