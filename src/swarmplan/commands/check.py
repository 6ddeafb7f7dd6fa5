"""``swarmplan check SCENE [--json]``: validate a scene and print its summary."""

from __future__ import annotations

import argparse

import numpy as np

from swarmplan.commands.common import print_json
from swarmplan.ik.tables import format_table
from swarmplan.robot import joint_unit_factor
from swarmplan.scene import Box, Cylinder, Mesh, Scene, Sphere, load_scene


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``check`` sub-command."""
    p = sub.add_parser(
        "check",
        help="validate a scene file and print a summary",
        description="Validate a scene file (exit 2 with one line on a problem) "
        "and print its robot, joints with limits, targets and obstacles.",
    )
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.set_defaults(func=run)


def describe_obstacle(shape, scene: Scene) -> dict:
    """A JSON-ready description of one obstacle in the scene's unit."""
    u = scene.to_unit
    if isinstance(shape, Cylinder):
        return {
            "name": shape.name,
            "type": "cylinder",
            "center": u(shape.center).tolist(),
            "radius": float(u(shape.radius)),
            "z": [float(u(shape.z_min)), float(u(shape.z_max))],
        }
    if isinstance(shape, Box):
        return {
            "name": shape.name,
            "type": "box",
            "center": u(shape.center).tolist(),
            "size": u(shape.size).tolist(),
            "rpy_deg": np.rad2deg(shape.rpy).tolist(),
        }
    if isinstance(shape, Sphere):
        return {
            "name": shape.name,
            "type": "sphere",
            "center": u(shape.center).tolist(),
            "radius": float(u(shape.radius)),
        }
    assert isinstance(shape, Mesh)
    return {
        "name": shape.name,
        "type": "mesh",
        "file": str(shape.file),
        "position": u(shape.position).tolist(),
    }


def locked_display(scene: Scene) -> dict[str, float]:
    """The locked joints' values as a file holds them: degrees, or the scene unit (prismatic)."""
    kinds = scene.robot.full_joint_kinds()
    return {
        name: round(value * joint_unit_factor(kinds.get(name, "revolute"), scene.scale), 9)
        for name, value in scene.robot.locked.items()
    }


def summary(scene: Scene) -> dict:
    """The scene summary as a JSON-ready dict (lengths in the scene's unit, angles in deg)."""
    from swarmplan.planner.world import joint_limits

    robot = scene.robot
    lower = scene.joint_values_to_display(robot.lower)
    upper = scene.joint_values_to_display(robot.upper)
    limits = joint_limits(scene)  # per second and per second², in the display units
    vmax = scene.joint_values_to_display(limits.velocity)
    amax = scene.joint_values_to_display(limits.acceleration)
    return {
        "scene": scene.name,
        "unit": scene.units,
        "robot": {
            "source": robot.source,
            "ee_frame": robot.ee_frame,
            "locked": locked_display(scene),
        },
        "joints": [
            {
                "name": n,
                "kind": k,
                "lower": float(lo),
                "upper": float(hi),
                "start": float(s),
                "max_velocity": float(v),
                "max_acceleration": float(a),
            }
            for n, k, lo, hi, s, v, a in zip(
                robot.joint_names,
                robot.joint_kinds,
                lower,
                upper,
                scene.joint_values_to_display(scene.start),
                vmax,
                amax,
                strict=True,
            )
        ],
        "start_position": scene.to_unit(robot.fk(scene.start)).tolist(),
        "targets": scene.to_unit(scene.targets).tolist(),
        "tour": {"closed": scene.closed, "first": scene.first},
        "obstacles": [describe_obstacle(o, scene) for o in scene.obstacles],
    }


def run(args: argparse.Namespace) -> int:
    """Validate and summarise."""
    scene = load_scene(args.scene)
    info = summary(scene)
    if args.json:
        print_json(info)
        return 0
    unit = scene.units
    decimals = {"mm": 3, "cm": 4, "m": 6}.get(unit, 6)  # 1 µm in every unit
    print(f"scene {scene.name!r} ({scene.path}), lengths in {unit}")
    print(
        f"robot {info['robot']['source']}, end effector {scene.robot.ee_frame!r}"
        + (f", locked {info['robot']['locked']} (deg or {unit})" if scene.robot.locked else "")
    )
    rows = [
        [
            j["name"],
            j["kind"],
            *(f"{j[k]:.3f}" for k in ("lower", "upper", "start")),
            *(f"{j[k]:.1f}" for k in ("max_velocity", "max_acceleration")),
        ]
        for j in info["joints"]
    ]
    headers = ["joint", "kind", "lower", "upper", "start", "max vel. /s", "max acc. /s²"]
    print(format_table(headers, rows))
    print(f"(revolute joints in deg, prismatic in {unit})")
    x, y, z = info["start_position"]
    print(f"start end-effector position: ({x:.4f}, {y:.4f}, {z:.4f}) {unit}")
    print(
        f"{len(info['targets'])} targets, tour {'closed' if scene.closed else 'open'}, "
        f"first target {scene.first}:"
    )
    print(
        format_table(
            ["#", "x", "y", "z"],
            [[i, *(f"{c:.{decimals}f}" for c in p)] for i, p in enumerate(info["targets"])],
        )
    )
    print(f"{len(scene.obstacles)} obstacles:")
    for o in info["obstacles"]:
        fields = ", ".join(f"{k}={v}" for k, v in o.items() if k not in ("name", "type"))
        print(f"  {o['name']}: {o['type']} {fields}")
    return 0
