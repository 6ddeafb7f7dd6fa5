"""``swarmplan collide SCENE [--json]``: blocked target pairs and whole-arm clearance of a scene.

Prints the pairs whose straight end-effector segment meets an obstacle (the paper's rule with the
scene's ``[collision] margin``), each target's clearance from the obstacles, and the whole arm's
clearance at the start configuration (links vs obstacles with ``link_margin``, and
self-collision). Target indices are 0-based; lengths are in the scene's unit.

Exit status: 0 whenever the scene is well formed (blocked pairs are information; whether a tour
still exists is for ``swarmplan order``), 2 for bad input — including a target inside an obstacle
or within ``margin`` of one.
"""

from __future__ import annotations

import argparse

import numpy as np

from swarmplan.collision import ArmChecker, check_targets, distance_matrix_from
from swarmplan.commands.common import print_json
from swarmplan.ik.tables import format_table
from swarmplan.planner.report.plan_json import LENGTH_DECIMALS
from swarmplan.planner.world import scene_obstacles
from swarmplan.scene import Scene, load_scene


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``collide`` sub-command."""
    p = sub.add_parser(
        "collide",
        help="blocked target pairs and whole-arm clearance",
        description="Check a scene's straight end-effector segments between targets against "
        "the obstacles (exact, with coal), each target's clearance, and the whole arm at the "
        "start configuration. Exit 0 unless the input is bad (2).",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    p.set_defaults(func=run)


def report(scene: Scene) -> dict:
    """The collision report as a JSON-ready dict (lengths in the scene's unit, 0-based indices).

    Raises:
        TargetObstacleError: A target inside or within ``margin`` of an obstacle.
        SceneError: A mesh obstacle that cannot be read.
    """
    settings = scene.collision
    obstacles = scene_obstacles(scene)
    clearance = check_targets(
        scene.targets,
        obstacles,
        settings.margin,
        scale=scene.scale,
        unit=scene.units,
        file=str(scene.path),
    )
    matrix = distance_matrix_from(scene.targets, obstacles, settings.margin)
    names = matrix.obstacles
    u = scene.to_unit

    def finite(x: float) -> float | None:
        return float(u(x)) if np.isfinite(x) else None

    checker = ArmChecker(scene.robot, obstacles, settings.link_margin)
    start = checker.check(scene.start)
    problems = []
    if not start.clear:
        what = "link" if start.self_collision else "obstacle"
        problems.append(
            f"start configuration is not clear: link {start.link!r} meets {what} {start.obstacle!r}"
        )
    return {
        "scene": scene.name,
        "unit": scene.units,
        "margin": float(u(settings.margin)),
        "link_margin": float(u(settings.link_margin)),
        "targets": len(scene.targets),
        "pairs": matrix.pairs,
        "blocked": [[i, j] for i, j in matrix.blocked],
        "blocked_details": [
            {
                "pair": [i, j],
                "obstacle": names[matrix.nearest[i, j]],
                "obstacles": matrix.blocking(i, j),
                "clearance": float(u(matrix.min_distance[i, j])),
            }
            for i, j in matrix.blocked
        ],
        "target_clearance": [
            {
                "target": i,
                "clearance": finite(d),
                "obstacle": names[k] if k >= 0 else None,
            }
            for i, (d, k) in enumerate(zip(clearance.distance, clearance.obstacle, strict=True))
        ],
        "start": {
            "clear": start.clear,
            "clearance": finite(start.min_distance),
            "link": start.link,
            "obstacle": start.obstacle,
            "self_collision": start.self_collision,
        },
        "problems": problems,
    }


def run(args: argparse.Namespace) -> int:
    """Check and print."""
    scene = load_scene(args.scene)
    info = report(scene)
    if args.json:
        print_json(info)
        return 0
    unit = info["unit"]
    decimals = LENGTH_DECIMALS.get(unit, 6)  # 1 µm in every unit
    print(
        f"scene {info['scene']!r}: {info['targets']} targets, margin {info['margin']:g} {unit}, "
        f"link margin {info['link_margin']:g} {unit}"
    )
    print(f"{len(info['blocked'])} of {info['pairs']} target pairs blocked (0-based indices):")
    if info["blocked"]:
        rows = [
            [
                d["pair"][0],
                d["pair"][1],
                ", ".join(d["obstacles"]),
                f"{d['clearance']:.{decimals}f}",
            ]
            for d in info["blocked_details"]
        ]
        print(format_table(["i", "j", "blocked by", f"clearance [{unit}]"], rows))
    print("target clearance from the obstacles:")
    rows = [
        [
            t["target"],
            "-" if t["clearance"] is None else f"{t['clearance']:.{decimals}f}",
            t["obstacle"] or "-",
        ]
        for t in info["target_clearance"]
    ]
    print(format_table(["target", f"clearance [{unit}]", "closest obstacle"], rows))
    s = info["start"]
    where = f"closest: link {s['link']!r} – {s['obstacle']!r}" if s["link"] else "no obstacles"
    distance = "-" if s["clearance"] is None else f"{s['clearance']:.{decimals}f} {unit}"
    print(f"whole arm at start: {'clear' if s['clear'] else 'NOT clear'}, {distance} ({where})")
    for problem in info["problems"]:
        print(f"problem: {problem}")
    return 0
