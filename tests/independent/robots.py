"""Where a scene's robot comes from: a URDF file, an example-robot-data name, or a DH table.

example-robot-data is used only to find files: its loader classes name the URDF/SRDF paths and
``getModelPath`` finds the installed ``robots`` folder. Nothing is built with Pinocchio here.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from .robot_model import Geometry, Joint, RobotModel, load_urdf
from .transforms import make_transform, rot_x, rot_y, rot_z

METRES_PER_UNIT = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def example_robot_data_files(name: str) -> tuple[Path, Path | None, list[Path]]:
    """The URDF, SRDF (or None) and package folders of an example-robot-data robot."""
    from example_robot_data.robots_loader import ROBOTS, getModelPath

    if name not in ROBOTS:
        raise ValueError(f"unknown example-robot-data robot {name!r}")
    loader = ROBOTS[name]  # the class: only its path attributes are read
    rel = Path(loader.path) / loader.urdf_subpath / loader.urdf_filename
    model_dir = Path(getModelPath(str(rel)))
    srdf = None
    if getattr(loader, "srdf_filename", ""):
        srdf = model_dir / loader.path / loader.srdf_subpath / loader.srdf_filename
    # meshes are package://example-robot-data/robots/<pkg>/... (or package://<pkg>/...)
    packages = [model_dir.parent.parent, model_dir.parent, model_dir]
    return model_dir / rel, srdf if srdf and srdf.exists() else None, packages


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH: ``Rz(θ) · Tz(d) · Tx(a) · Rx(α)``."""
    return (
        make_transform(rot_z(theta))
        @ make_transform(translation=[0.0, 0.0, d])
        @ make_transform(translation=[a, 0.0, 0.0])
        @ make_transform(rot_x(alpha))
    )


def read_dh_table(path: Path) -> dict:
    """A DH table file (TOML) in SI units: rows of d, a, alpha, offset, limits, name."""
    raw = tomllib.loads(Path(path).read_text())
    s = METRES_PER_UNIT[raw.get("units", "mm")]
    rows = []
    for i, row in enumerate(raw["joints"]):
        lo, hi = row["limits"]
        rows.append(
            {
                "name": row.get("name", f"joint{i + 1}"),
                "d": row["d"] * s,
                "a": row["a"] * s,
                "alpha": np.deg2rad(row["alpha"]),
                "offset": np.deg2rad(row.get("offset", 0.0)),
                "lower": np.deg2rad(lo),
                "upper": np.deg2rad(hi),
            }
        )
    return {
        "name": raw.get("name", Path(path).stem),
        "rows": rows,
        "link_radius": raw["link_radius"] * s,
        "ee_frame": raw.get("ee_frame", "tool"),
        "base_radius": raw.get("base", {}).get("radius", 0.0) * s,
        "base_height": raw.get("base", {}).get("height", 0.0) * s,
        "tool_radius": raw.get("tool", {}).get("radius", 0.0) * s,
    }


def _link_geometry(link: str, d: float, a: float, r: float, end: bool) -> list[Geometry]:
    """docs/paper.md's layout: a cylinder along z (d), then along x (a), balls at the joins."""
    out = []
    if d:
        out.append(
            Geometry(
                link,
                f"{link}_d",
                "cylinder",
                make_transform(None, [0, 0, d / 2]),
                radius=r,
                length=abs(d),
            )
        )
    if a:
        T = make_transform(rot_y(np.pi / 2), [a / 2, 0, d])
        out.append(Geometry(link, f"{link}_a", "cylinder", T, radius=r, length=abs(a)))
    if d and a:
        out.append(
            Geometry(link, f"{link}_elbow", "sphere", make_transform(None, [0, 0, d]), radius=r)
        )
    if end and (d or a):
        out.append(
            Geometry(link, f"{link}_end", "sphere", make_transform(None, [a, 0, d]), radius=r)
        )
    return out


def model_from_dh(path: Path) -> RobotModel:
    """The robot of a DH table: link i is DH frame i−1 turned by θ_i; the tool is DH frame n."""
    table = read_dh_table(path)
    r = table["link_radius"]
    links, joints, geoms = ["base_link"], {}, []
    if table["base_radius"] > 0 and table["base_height"] > 0:
        T = make_transform(None, [0, 0, table["base_height"] / 2])
        geoms.append(
            Geometry(
                "base_link",
                "base",
                "cylinder",
                T,
                radius=table["base_radius"],
                length=table["base_height"],
            )
        )
    parent, origin = "base_link", np.eye(4)
    n = len(table["rows"])
    z = np.array([0.0, 0.0, 1.0])
    for i, row in enumerate(table["rows"]):
        link = f"link{i + 1}"
        links.append(link)
        joints[row["name"]] = Joint(
            row["name"],
            "revolute",
            parent,
            link,
            origin @ make_transform(rot_z(row["offset"])),
            z,
            row["lower"],
            row["upper"],
        )
        geoms += _link_geometry(link, row["d"], row["a"], r, end=i < n - 1)
        parent, origin = link, dh_matrix(0.0, row["d"], row["a"], row["alpha"])
    ee = table["ee_frame"]
    links.append(ee)
    joints[f"{ee}_joint"] = Joint(f"{ee}_joint", "fixed", parent, ee, origin, z)
    if table["tool_radius"] > 0:
        geoms.append(Geometry(ee, f"{ee}_tip", "sphere", np.eye(4), radius=table["tool_radius"]))
    return RobotModel(table["name"], "base_link", links, joints, geoms, set(), str(path))


def load_robot(spec: dict, scene_dir: Path) -> RobotModel:
    """The robot named by a scene's ``[robot]`` table."""
    if "urdf" in spec:
        path = Path(spec["urdf"])
        path = path if path.is_absolute() else scene_dir / path
        return load_urdf(path, [path.parent, path.parent.parent])
    if "example_robot_data" in spec:
        urdf, srdf, packages = example_robot_data_files(spec["example_robot_data"])
        return load_urdf(urdf, packages, srdf)
    if "dh" in spec:
        path = Path(spec["dh"])
        return model_from_dh(path if path.is_absolute() else scene_dir / path)
    raise ValueError("[robot] needs urdf, example_robot_data or dh")
