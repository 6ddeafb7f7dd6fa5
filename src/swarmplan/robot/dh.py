"""Standard Denavit–Hartenberg tables of revolute joints → URDF (written with yourdfpy).

Convention (standard DH, as in the paper's Eq. 1): ``A_i = Rz(θ_i + offset_i) · Tz(d_i) ·
Tx(a_i) · Rx(α_i)``. In the URDF, joint *i* turns about the z axis of DH frame *i−1*; the constant
part ``Tz(d) Tx(a) Rx(α)`` of row *i−1* becomes the origin of joint *i*, and that of the last row
becomes the fixed joint to the end-effector link (named by ``ee_frame``, ``tool`` by default),
whose origin is DH frame *n*.

Link geometry (the same shapes for collision and visual): link *i* is drawn in its own frame
(DH frame *i−1* turned by θ_i) as cylinders of radius ``link_radius`` along the two DH segments,
first ``d_i`` along z then ``a_i`` along x, with a sphere of the same radius where they meet and at
the link's far end, so each link is a capsule chain. The base is a cylinder of ``base.radius`` and
``base.height`` standing on z = 0 below the first joint's column; the tool is a sphere of
``tool.radius`` at the end-effector point.

A DH file is TOML::

    name = "table1_arm"
    units = "mm"                 # lengths; angles in degrees
    link_radius = 10
    ee_frame = "tool"
    [base]
    radius = 30
    height = 10
    [tool]
    radius = 6
    [[joints]]                   # one per joint, base to tip
    d = 60
    a = 0
    alpha = 90
    offset = 0                   # optional θ offset
    limits = [-180, 180]
    max_velocity = 180           # optional joint speed limit [deg/s], written to the URDF

A row without ``max_velocity`` gets the table's ``velocity`` (a top-level key in rad/s, default
2.0, kept for older tables). The URDF's ``<limit velocity=…>`` is what the planner times motions
with (:func:`swarmplan.planner.world.joint_limits`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from swarmplan.errors import RobotError
from swarmplan.geometry import homogeneous, rotation_from_rpy
from swarmplan.io.fields import Fields, read_toml
from swarmplan.io.interrupts import import_guarded
from swarmplan.io.units import METRES_PER_UNIT

if TYPE_CHECKING:
    import yourdfpy

ROBOT_RGBA = (1.0, 0.55, 0.0, 1.0)
"""Colour of the arm's links (orange); the browser test looks for it."""
BASE_RGBA = (0.35, 0.35, 0.38, 1.0)
TOOL_RGBA = (0.85, 0.1, 0.1, 1.0)


@dataclass(frozen=True)
class DHJoint:
    """One row of a standard DH table (SI units).

    Attributes:
        d: Offset along the previous z axis [m].
        a: Length along the new x axis [m].
        alpha: Twist about the new x axis [rad].
        offset: Constant added to the joint angle θ [rad].
        lower: Lower joint limit [rad].
        upper: Upper joint limit [rad].
        name: Joint name in the URDF.
        velocity: Speed limit [rad/s]; ``None`` takes the table's ``velocity``.
    """

    d: float
    a: float
    alpha: float
    offset: float
    lower: float
    upper: float
    name: str
    velocity: float | None = None


@dataclass(frozen=True)
class DHTable:
    """A serial arm of revolute joints given by a standard DH table (SI units).

    Attributes:
        name: Robot name.
        joints: The rows, base to tip.
        link_radius: Radius of every link's capsule chain [m].
        base_radius: Radius of the base cylinder [m] (0: no base body).
        base_height: Height of the base cylinder, standing on z = 0 [m].
        tool_radius: Radius of the tool sphere at the end effector [m] (0: none).
        ee_frame: Name of the end-effector link / frame at the origin of DH frame n.
        effort: Effort limit written to every joint [N·m].
        velocity: Velocity limit written to every joint without its own [rad/s].
    """

    name: str
    joints: tuple[DHJoint, ...]
    link_radius: float
    base_radius: float = 0.0
    base_height: float = 0.0
    tool_radius: float = 0.0
    ee_frame: str = "tool"
    effort: float = 10.0
    velocity: float = 2.0
    source: str = field(default="", compare=False)

    def transforms(self, q: np.ndarray) -> list[np.ndarray]:
        """Return the 4×4 transforms ``⁰T_i`` of DH frames 1…n for joint angles ``q`` [rad].

        This is the textbook product of Eq. (1)–(2), independent of the URDF; tests compare it
        with Pinocchio's FK on the generated URDF.
        """
        out, T = [], np.eye(4)
        for joint, theta in zip(self.joints, np.asarray(q, dtype=float), strict=True):
            T = T @ dh_matrix(theta + joint.offset, joint.d, joint.a, joint.alpha)
            out.append(T.copy())
        return out


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH transform ``Rz(θ) Tz(d) Tx(a) Rx(α)`` (Eq. 1 with its typo fixed)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def load_dh_table(path: str | Path) -> DHTable:
    """Read a DH table file (TOML, see the module docstring) into SI units.

    Raises:
        RobotError: On a missing file, a syntax error or a bad field (one line, file and field).
    """
    path = Path(path)
    top = Fields(read_toml(path, RobotError), str(path), error=RobotError)
    unit = top.string("units", "mm", choices=METRES_PER_UNIT)
    s = METRES_PER_UNIT[unit]
    name = top.string("name", path.stem)
    link_radius = top.length("link_radius", s, positive=True)
    ee_frame = top.string("ee_frame", "tool")
    effort = top.number("effort", 10.0, positive=True, maximum=1e9)
    velocity = top.number("velocity", 2.0, positive=True, maximum=1e9)
    base = top.sub("base")
    base_radius = base.length("radius", s, 0.0, minimum=0.0)
    base_height = base.length("height", s, 0.0, minimum=0.0)
    base.finish()
    tool = top.sub("tool")
    tool_radius = tool.length("radius", s, 0.0, minimum=0.0)
    tool.finish()
    rows = top.subs("joints")
    if not rows:
        raise top.fail("joints", "expected at least one [[joints]] row")
    joints = []
    for i, row in enumerate(rows):
        limits = row.vector("limits", 2)
        if not limits[0] < limits[1]:
            raise row.fail("limits", f"expected lower < upper, got {limits.tolist()}")
        speed = row.number("max_velocity", positive=True) if row.has("max_velocity") else None
        joints.append(
            DHJoint(
                d=row.length("d", s),
                a=row.length("a", s),
                alpha=np.deg2rad(row.number("alpha")),
                offset=np.deg2rad(row.number("offset", 0.0)),
                lower=float(np.deg2rad(limits[0])),
                upper=float(np.deg2rad(limits[1])),
                name=row.string("name", f"joint{i + 1}"),
                velocity=None if speed is None else float(np.deg2rad(speed)),
            )
        )
        row.finish()
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        raise top.fail("joints", f"joint names must be unique, got {names}")
    top.finish()
    return DHTable(
        name=name,
        joints=tuple(joints),
        link_radius=link_radius,
        base_radius=base_radius,
        base_height=base_height,
        tool_radius=tool_radius,
        ee_frame=ee_frame,
        effort=effort,
        velocity=velocity,
        source=str(path),
    )


def _yourdfpy():
    """yourdfpy, imported on first use (it imports trimesh, whose import guards catch Ctrl-C)."""
    return import_guarded("yourdfpy")


def _origin(xyz: tuple[float, float, float], rpy: tuple[float, float, float] = (0, 0, 0)):
    """The 4×4 URDF origin of ``xyz`` [m] and roll-pitch-yaw ``rpy`` [rad]."""
    return homogeneous(rotation_from_rpy(rpy), xyz)


def _shape(name: str, origin: np.ndarray, geometry: yourdfpy.Geometry, material: str):
    yourdfpy = _yourdfpy()
    visual = yourdfpy.Visual(
        name=name, origin=origin, geometry=geometry, material=yourdfpy.Material(name=material)
    )
    collision = yourdfpy.Collision(name=name, origin=origin, geometry=geometry)
    return visual, collision


def _link_shapes(name: str, d: float, a: float, radius: float, end_radius: float):
    """Capsule chain of one DH link in its own frame: d along z, then a along x."""
    yourdfpy = _yourdfpy()
    shapes = []
    if abs(d) > 0:
        cyl = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=radius, length=abs(d)))
        shapes.append(_shape(f"{name}_d", _origin((0, 0, d / 2)), cyl, "robot"))
    if abs(a) > 0:
        cyl = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=radius, length=abs(a)))
        shapes.append(_shape(f"{name}_a", _origin((a / 2, 0, d), (0, np.pi / 2, 0)), cyl, "robot"))
    if abs(d) > 0 and abs(a) > 0:
        ball = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=radius))
        shapes.append(_shape(f"{name}_elbow", _origin((0, 0, d)), ball, "robot"))
    if end_radius > 0 and (abs(d) > 0 or abs(a) > 0):
        ball = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=end_radius))
        shapes.append(_shape(f"{name}_end", _origin((a, 0, d)), ball, "robot"))
    return shapes


def _inertial(mass: float = 0.1) -> yourdfpy.Inertial:
    yourdfpy = _yourdfpy()
    return yourdfpy.Inertial(origin=np.eye(4), mass=mass, inertia=np.eye(3) * 1e-4)


def dh_to_urdf(table: DHTable) -> yourdfpy.URDF:
    """Build the URDF of a DH table (see the module docstring for the layout)."""
    yourdfpy = _yourdfpy()
    links, joints = [], []
    base_shapes = []
    if table.base_radius > 0 and table.base_height > 0:
        geom = yourdfpy.Geometry(
            cylinder=yourdfpy.Cylinder(radius=table.base_radius, length=table.base_height)
        )
        base_shapes.append(_shape("base", _origin((0, 0, table.base_height / 2)), geom, "base"))
    links.append(
        yourdfpy.Link(
            name="base_link",
            inertial=_inertial(1.0),
            visuals=[v for v, _ in base_shapes],
            collisions=[c for _, c in base_shapes],
        )
    )
    parent, origin = "base_link", np.eye(4)
    n = len(table.joints)
    for i, joint in enumerate(table.joints):
        link = f"link{i + 1}"
        end_radius = table.link_radius if i < n - 1 else 0.0
        shapes = _link_shapes(link, joint.d, joint.a, table.link_radius, end_radius)
        links.append(
            yourdfpy.Link(
                name=link,
                inertial=_inertial(),
                visuals=[v for v, _ in shapes],
                collisions=[c for _, c in shapes],
            )
        )
        joints.append(
            yourdfpy.Joint(
                name=joint.name,
                type="revolute",
                parent=parent,
                child=link,
                origin=origin @ dh_matrix(joint.offset, 0.0, 0.0, 0.0),
                axis=np.array([0.0, 0.0, 1.0]),
                limit=yourdfpy.Limit(
                    effort=table.effort,
                    velocity=table.velocity if joint.velocity is None else joint.velocity,
                    lower=joint.lower,
                    upper=joint.upper,
                ),
            )
        )
        parent, origin = link, dh_matrix(0.0, joint.d, joint.a, joint.alpha)
    tool_shapes = []
    if table.tool_radius > 0:
        ball = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=table.tool_radius))
        tool_shapes.append(_shape("tool_tip", np.eye(4), ball, "tool"))
    links.append(
        yourdfpy.Link(
            name=table.ee_frame,
            inertial=_inertial(0.01),
            visuals=[v for v, _ in tool_shapes],
            collisions=[c for _, c in tool_shapes],
        )
    )
    joints.append(
        yourdfpy.Joint(
            name=f"{table.ee_frame}_joint",
            type="fixed",
            parent=parent,
            child=table.ee_frame,
            origin=origin,
        )
    )
    materials = [
        yourdfpy.Material(name="robot", color=yourdfpy.Color(rgba=np.array(ROBOT_RGBA))),
        yourdfpy.Material(name="base", color=yourdfpy.Color(rgba=np.array(BASE_RGBA))),
        yourdfpy.Material(name="tool", color=yourdfpy.Color(rgba=np.array(TOOL_RGBA))),
    ]
    robot = yourdfpy.Robot(name=table.name, links=links, joints=joints, materials=materials)
    return yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)


def urdf_string(table: DHTable) -> str:
    """Return the URDF XML text of a DH table (deterministic, for committing and diffing)."""
    from lxml import etree

    element = dh_to_urdf(table).write_xml()
    return etree.tostring(element, pretty_print=True, encoding="unicode")


def write_urdf(table: DHTable, path: str | Path) -> Path:
    """Write the URDF of a DH table to ``path`` and return the path."""
    from swarmplan.io.files import write_text

    return write_text(path, urdf_string(table))
