"""The scene's geometry sections, validated into SI: ``[[obstacles]]`` and ``[targets]``.

Example::

    [[obstacles]]
    type = "cylinder"          # vertical: axis centre x, y and a z range
    center = [150, 210]
    radius = 20
    z = [0, 250]
    [[obstacles]]
    type = "box"               # center, size, optional rpy_deg; also "sphere" (center, radius)
    center = [0, 0, -5]        # and "mesh" (file, scale, position, rpy_deg)
    size = [800, 800, 10]
    [targets]
    points = [[400, 0, 60], [265, 52, 115]]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from swarmplan.io.fields import Fields
from swarmplan.scene.shapes import Box, Cylinder, Mesh, Obstacle, Sphere

OBSTACLE_TYPES = ("box", "cylinder", "mesh", "sphere")


def parse_obstacle(item: Fields, index: int, base: Path, s: float) -> Obstacle:
    """Parse one ``[[obstacles]]`` table (lengths in the scene's unit, ``s`` m each) into SI.

    Args:
        item: The table.
        index: Its place in the list (the default name is ``obstacles[index]``).
        base: The folder a mesh's relative ``file`` starts from.
        s: Metres per scene unit.
    """
    kind = item.string("type", choices=OBSTACLE_TYPES)
    name = item.string("name", f"obstacles[{index}]")
    if kind == "cylinder":
        center = item.length_vector("center", s, 2)
        radius = item.length("radius", s, positive=True)
        z = item.length_vector("z", s, 2)
        if not z[0] < z[1]:
            got = (z / s).tolist()
            raise item.fail("z", f"expected [bottom, top] with bottom < top, got {got}")
        shape: Obstacle = Cylinder(name, center, radius, float(z[0]), float(z[1]))
    elif kind == "box":
        center = item.length_vector("center", s, 3)
        size = item.length_vector("size", s, 3) / s
        if np.any(size <= 0):
            raise item.fail("size", f"expected 3 positive edge lengths, got {size.tolist()}")
        rpy = np.deg2rad(_angles(item, "rpy_deg"))
        shape = Box(name, center, size * s, rpy)
    elif kind == "sphere":
        center = item.length_vector("center", s, 3)
        radius = item.length("radius", s, positive=True)
        shape = Sphere(name, center, radius)
    else:
        path = item.path_value("file", base)
        if not path.exists():
            raise item.fail("file", f"mesh file not found: {path}")
        if not path.is_file():
            raise item.fail(
                "file", f"mesh {path} is not a regular file; give an STL, OBJ, PLY, OFF or GLB file"
            )
        scale = item.number("scale", 1.0, positive=True, maximum=1e6) * s
        position = item.length_vector("position", s, 3, [0.0, 0.0, 0.0])
        rpy = np.deg2rad(_angles(item, "rpy_deg"))
        shape = Mesh(name, path, scale, position, rpy)
    item.finish()
    return shape


def _angles(item: Fields, key: str) -> np.ndarray:
    """Three angles [deg], each within ±1e6 deg (beyond, cos and sin lose every digit)."""
    values = item.vector(key, 3, [0.0, 0.0, 0.0])
    for i, v in enumerate(values):
        if abs(v) > 1e6:
            raise item.fail(f"{key}[{i}]", f"expected an angle within ±1e6 deg, got {v:g}")
    return values


def parse_targets(fields: Fields, s: float) -> np.ndarray:
    """``[targets] points`` in metres; the same point twice is refused (a tour visits once)."""
    targets = fields.length_matrix("points", s, 3)
    seen: dict[tuple[float, ...], int] = {}
    for i, p in enumerate(targets):
        key = tuple(np.round(p, 12).tolist())
        if key in seen:
            raise fields.fail(
                f"points[{i}]",
                f"the same point as points[{seen[key]}]; list each target once",
            )
        seen[key] = i
    fields.finish()
    return targets
