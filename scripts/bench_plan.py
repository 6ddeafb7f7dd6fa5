"""The planner's stage times: configuration sets (``method = "sets"``) against the single-
configuration planner (``method = "single"``, the planner before the clutter work) in one run.

    .venv/bin/python scripts/bench_plan.py                  # every scene below
    .venv/bin/python scripts/bench_plan.py --scenes paper,ur5_post --seed 1

Scenes: the paper's (at ``link_margin`` 1 mm, where it can be planned), the stock-arm scenes
(``ur5_cell``, ``panda_shelf``), the two clutter scenes
(``ur5_post``, ``panda_under_shelf``), the harder Table-1 scenes (``pillars24``, ``forest30``)
and a generated one of 60 targets among the paper's cylinders (``gen60``,
:mod:`arm_scenes`, seed 0). Each is planned with both methods, one after the other, in this
process (so the machine's load is shared); per plan it prints every stage's wall time, the
total, whether the plan is complete (exit code ``plan`` would give), the executed tour length,
the joint movement and the exact distance queries the plan made (plan.json's ``checks``), and
per scene the ratio of the two totals. The single method cannot
plan most clutter (it exits 1 there; its time is still printed, marked ``x``).

Every plan runs in a child process (the same for both methods), stopped after ``--timeout``
seconds (300): the single method needs more than that on ``gen60``. Progress goes to stderr;
the table to stdout.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from queue import Empty

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arm_scenes import write_scene

from swarmplan.errors import SwarmplanError
from swarmplan.planner import plan
from swarmplan.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
SCENES = {
    "paper": (ROOT / "scenes" / "paper.toml", 1.0),  # (file, link_margin in the scene unit)
    "ur5_cell": (ROOT / "scenes" / "ur5_cell.toml", None),
    "panda_shelf": (ROOT / "scenes" / "panda_shelf.toml", None),
    "ur5_post": (ROOT / "scenes" / "ur5_post.toml", None),
    "panda_under_shelf": (ROOT / "scenes" / "panda_under_shelf.toml", None),
    "pillars24": (ROOT / "scenes" / "pillars24.toml", None),
    "forest30": (ROOT / "scenes" / "forest30.toml", None),
    "gen60": (None, None),
}
STAGES = ("configurations", "order", "selection", "ik", "track", "motions")


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def load(name: str, method: str, tmp: Path):
    path, margin = SCENES[name]
    if path is None:
        path = tmp / "gen60.toml"  # written once by main
    scene = load_scene(path)
    if margin is not None:
        scene = replace(scene, collision=replace(scene.collision, link_margin=margin * scene.scale))
    return replace(scene, plan=replace(scene.plan, method=method))


def run(name: str, method: str, seed: int, tmp: Path, timeout_s: float) -> dict:
    """One plan in a child process (so a plan that runs too long can be stopped)."""
    log(f"{name} ({method}) ...")
    spawn = multiprocessing.get_context("spawn")
    queue = spawn.Queue()
    child = spawn.Process(target=_child, args=(queue, name, method, seed, tmp))
    t = time.perf_counter()
    child.start()
    try:
        row = queue.get(timeout=timeout_s)
    except Empty:
        child.terminate()
        row = {"scene": name, "method": method, "ok": False, "timings": {}, "length": np.nan}
        row |= {"unit": "", "movement": np.nan, "total": np.nan, "timeout": True}
        log(f"  {name} ({method}): stopped after {timeout_s:.0f} s")
        return row
    finally:
        child.join()
    row["total"] = time.perf_counter() - t  # includes the child's start (~1-2 s, both methods)
    return row


def _child(queue, name: str, method: str, seed: int, tmp: Path) -> None:
    queue.put(_plan_once(name, method, seed, tmp))


def _plan_once(name: str, method: str, seed: int, tmp: Path) -> dict:
    scene = load(name, method, tmp)
    t = time.perf_counter()
    try:
        result = plan(scene, seed=seed)
        ok, timings = result.ok, dict(result.timings)
        queries = result.checks.get("distance_queries", 0)
        length = scene.to_unit(result.tour_length)
        movement = np.rad2deg(result.movement) if result.movement is not None else np.nan
        if result.movement is None:
            movement = result.sequence.total_movement_deg
    except SwarmplanError as error:  # the single method gives up on some scenes
        ok, timings, length, movement, queries = False, {}, np.nan, np.nan, None
        log(f"  {name} ({method}): {error}")
    total = time.perf_counter() - t
    log(f"  {name} ({method}): {total:.1f} s, {'complete' if ok else 'NOT complete'}")
    return {
        "scene": name,
        "method": method,
        "ok": ok,
        "plan_s": total,
        "timeout": False,
        "timings": timings,
        "length": length,
        "unit": scene.units,
        "movement": movement,
        "queries": queries,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default=",".join(SCENES), help=", ".join(SCENES))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=300.0, help="most seconds per plan")
    args = ap.parse_args()
    names = [s for s in args.scenes.split(",") if s]
    unknown = [s for s in names if s not in SCENES]
    if unknown:
        print(f"bench_plan: unknown scenes {unknown} (valid: {', '.join(SCENES)})", file=sys.stderr)
        return 2
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        write_scene(Path(tmp) / "gen60.toml", 60, 0)
        for name in names:
            for method in ("sets", "single"):
                rows.append(run(name, method, args.seed, Path(tmp), args.timeout))
    stages = [s for s in STAGES if any(s in r["timings"] for r in rows)]
    others = sorted({k for r in rows for k in r["timings"]} - set(stages))
    head = f"{'scene':<18} {'method':<7} {'ok':<3}" + "".join(f"{s[:11]:>12}" for s in stages)
    head += f"{'other':>8}{'total s':>9}{'ratio':>7}  {'tour length':>16}  {'movement':>9}"
    head += f"  {'distances':>10}"
    print(f"wall times [s] per stage, seed {args.seed}; ratio = this total / the sets total")
    print(head)
    sets_total = {}
    for r in rows:
        t = r["timings"]
        if r["method"] == "sets":
            sets_total[r["scene"]] = r["total"]
        other = sum(t.get(k, 0.0) for k in others)
        line = f"{r['scene']:<18} {r['method']:<7} {'yes' if r['ok'] else 'x':<3}"
        line += "".join(f"{t[s]:>12.2f}" if s in t else f"{'-':>12}" for s in stages)
        if r["timeout"]:
            line += f"{'':>8}{'> ' + format(args.timeout, '.0f'):>9}{'':>7}  (stopped)"
            print(line)
            continue
        ratio = r["total"] / sets_total[r["scene"]]
        line += f"{other:>8.2f}{r['total']:>9.2f}{ratio:>7.2f}"
        line += f"  {r['length']:>12.4f} {r['unit']:<3}  {r['movement']:>7.1f} °"
        queries = r.get("queries")
        line += f"  {queries:>10d}" if queries is not None else f"  {'-':>10}"
        print(line)
    print(f"(other stages: {', '.join(others)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
