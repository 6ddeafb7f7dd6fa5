"""A robot read from its URDF with ``xml.etree``: joints, links, collision geometry, numpy FK.

Conventions (URDF): a joint's child link frame is ``T_parent · origin(xyz, rpy) · motion(q)``,
with ``motion`` a rotation about ``axis`` (revolute, continuous) or a translation along it
(prismatic); ``rpy`` is ``Rz(y) Ry(p) Rx(r)``. Lengths are metres, angles radians.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from .transforms import axis_angle_batch, make_transform, rpy_matrix

MOVING_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Joint:
    name: str
    type: str  # revolute | continuous | prismatic | fixed
    parent: str
    child: str
    origin: np.ndarray  # 4x4
    axis: np.ndarray  # unit 3-vector
    lower: float = -np.inf
    upper: float = np.inf
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)


@dataclass(frozen=True)
class Geometry:
    """One collision element of a link, in the link frame."""

    link: str
    name: str
    kind: str  # box | cylinder | sphere | capsule | mesh
    origin: np.ndarray  # 4x4, link frame → geometry frame
    size: np.ndarray | None = None  # box edges
    radius: float = 0.0
    length: float = 0.0
    vertices: np.ndarray | None = None  # mesh, geometry frame, scaled [m]
    faces: np.ndarray | None = None


@dataclass
class RobotModel:
    name: str
    root: str
    links: list[str]
    joints: dict[str, Joint]
    geometries: list[Geometry]
    disabled_pairs: set[frozenset[str]] = field(default_factory=set)  # SRDF, by link name
    source: str = ""

    def joint_to_child(self) -> dict[str, Joint]:
        return {j.child: j for j in self.joints.values()}

    def ordered_joints(self) -> list[Joint]:
        """Joints with every parent link placed before its children (breadth first)."""
        by_parent: dict[str, list[Joint]] = {}
        for j in self.joints.values():
            by_parent.setdefault(j.parent, []).append(j)
        order, frontier = [], [self.root]
        while frontier:
            link = frontier.pop(0)
            for j in by_parent.get(link, []):
                order.append(j)
                frontier.append(j.child)
        return order


def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    values = np.array([float(v) for v in text.split()])
    if values.size != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return values


def _origin(element) -> np.ndarray:
    o = element.find("origin") if element is not None else None
    if o is None:
        return np.eye(4)
    return make_transform(rpy_matrix(_floats(o.get("rpy"), 3)), _floats(o.get("xyz"), 3))


def resolve_uri(uri: str, urdf_path: Path, package_dirs: list[Path]) -> Path:
    """A mesh path: ``package://pkg/rest`` looked up in ``package_dirs``, else file-relative."""
    if uri.startswith("file://"):
        return Path(uri[len("file://") :])
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        for base in package_dirs:
            if (base / rest).exists():
                return base / rest
        raise FileNotFoundError(f"{uri} not found under {[str(p) for p in package_dirs]}")
    p = Path(uri)
    return p if p.is_absolute() else urdf_path.parent / p


def _mesh_geometry(link, name, origin, element, urdf_path, package_dirs) -> Geometry:
    path = resolve_uri(element.get("filename"), urdf_path, package_dirs)
    mesh = trimesh.load(str(path), force="mesh")
    scale = _floats(element.get("scale"), 3, 1.0)
    vertices = np.asarray(mesh.vertices, dtype=float) * scale
    faces = np.asarray(mesh.faces, dtype=np.int64)
    return Geometry(link, name, "mesh", origin, vertices=vertices, faces=faces)


def _geometry(link: str, name: str, collision, urdf_path, package_dirs) -> Geometry:
    origin = _origin(collision)
    geo = collision.find("geometry")
    shape = next(iter(geo))
    if shape.tag == "box":
        return Geometry(link, name, "box", origin, size=_floats(shape.get("size"), 3))
    if shape.tag in ("cylinder", "capsule"):
        radius, length = float(shape.get("radius")), float(shape.get("length"))
        return Geometry(link, name, shape.tag, origin, radius=radius, length=length)
    if shape.tag == "sphere":
        return Geometry(link, name, "sphere", origin, radius=float(shape.get("radius")))
    if shape.tag == "mesh":
        return _mesh_geometry(link, name, origin, shape, urdf_path, package_dirs)
    raise ValueError(f"link {link}: unsupported collision geometry <{shape.tag}>")


def _joint(element) -> Joint:
    jtype = element.get("type")
    axis = _floats(element.find("axis").get("xyz") if element.find("axis") is not None else None, 3)
    if not axis.any():
        axis = np.array([1.0, 0.0, 0.0])  # the URDF default
    limit = element.find("limit")
    lower, upper = -np.inf, np.inf
    if limit is not None and jtype in ("revolute", "prismatic"):
        lower, upper = float(limit.get("lower", 0.0)), float(limit.get("upper", 0.0))
    mimic = element.find("mimic")
    mimic_spec = None
    if mimic is not None:
        mimic_spec = (
            mimic.get("joint"),
            float(mimic.get("multiplier", 1.0)),
            float(mimic.get("offset", 0.0)),
        )
    if jtype not in (*MOVING_TYPES, "fixed"):
        raise ValueError(f"joint {element.get('name')}: unsupported type {jtype!r}")
    return Joint(
        element.get("name"),
        jtype,
        element.find("parent").get("link"),
        element.find("child").get("link"),
        _origin(element),
        axis / np.linalg.norm(axis),
        lower,
        upper,
        mimic_spec,
    )


def read_srdf_disabled(path: Path) -> set[frozenset[str]]:
    """Link pairs an SRDF's ``disable_collisions`` elements exclude from self-collision."""
    root = ET.parse(path).getroot()
    return {frozenset((e.get("link1"), e.get("link2"))) for e in root.iter("disable_collisions")}


def load_urdf(
    path: str | Path, package_dirs: list[Path] | None = None, srdf: Path | None = None
) -> RobotModel:
    """Parse a URDF file (collision elements only; meshes are loaded with trimesh)."""
    path = Path(path)
    package_dirs = list(package_dirs or [])
    root = ET.parse(path).getroot()
    links = [e.get("name") for e in root.findall("link")]
    joints = {j.name: j for j in (_joint(e) for e in root.findall("joint"))}
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise ValueError(f"{path}: expected one root link, found {roots}")
    geometries = []
    for e in root.findall("link"):
        for k, c in enumerate(e.findall("collision")):
            name = c.get("name") or f"{e.get('name')}_{k}"
            geometries.append(_geometry(e.get("name"), name, c, path, package_dirs))
    disabled = read_srdf_disabled(srdf) if srdf else set()
    return RobotModel(root.get("name"), roots[0], links, joints, geometries, disabled, str(path))


class Kinematics:
    """Batched forward kinematics of a model with some joints moving and the rest held.

    Args:
        model: The robot.
        moving: Names of the joints whose values make up a configuration, in order.
        held: Values of other non-fixed joints (missing ones are 0; mimic joints follow).
    """

    def __init__(self, model: RobotModel, moving: list[str], held: dict[str, float] | None = None):
        self.model = model
        self.moving = list(moving)
        for name in self.moving:
            if name not in model.joints or model.joints[name].type not in MOVING_TYPES:
                raise ValueError(f"{name!r} is not a moving joint of {model.name}")
        self.held = dict(held or {})
        self.order = model.ordered_joints()
        self.link_index = {name: k for k, name in enumerate(model.links)}
        self.lower = np.array([model.joints[n].lower for n in self.moving])
        self.upper = np.array([model.joints[n].upper for n in self.moving])
        self.kinds = [model.joints[n].type for n in self.moving]

    def joint_values(self, Q: np.ndarray) -> dict[str, np.ndarray]:
        """Every non-fixed joint's value per sample (held and mimic joints included)."""
        Q = np.atleast_2d(Q)
        values = {name: Q[:, k] for k, name in enumerate(self.moving)}
        for j in self.order:
            if j.type == "fixed" or j.name in values:
                continue
            if j.mimic is not None and j.name not in self.held:
                master, mult, off = j.mimic
                base = values.get(master, np.full(len(Q), self.held.get(master, 0.0)))
                values[j.name] = mult * base + off
            else:
                values[j.name] = np.full(len(Q), self.held.get(j.name, 0.0))
        return values

    def link_poses(self, Q: np.ndarray) -> np.ndarray:
        """World poses of every link, shape (N, n_links, 4, 4), for configurations (N, n)."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        n = len(Q)
        values = self.joint_values(Q)
        T = np.empty((n, len(self.model.links), 4, 4))
        T[:, self.link_index[self.model.root]] = np.eye(4)
        for j in self.order:
            parent = T[:, self.link_index[j.parent]] @ j.origin
            if j.type == "fixed":
                T[:, self.link_index[j.child]] = parent
                continue
            motion = np.tile(np.eye(4), (n, 1, 1))
            if j.type == "prismatic":
                motion[:, :3, 3] = values[j.name][:, None] * j.axis
            else:
                motion[:, :3, :3] = axis_angle_batch(j.axis, values[j.name])
            T[:, self.link_index[j.child]] = parent @ motion
        return T

    def frame_position(self, Q: np.ndarray, frame: str) -> np.ndarray:
        """Position of a link (or of a joint's child frame) per configuration, (N, 3)."""
        link = self.frame_link(frame)
        return self.link_poses(Q)[:, self.link_index[link], :3, 3]

    def frame_link(self, frame: str) -> str:
        if frame in self.link_index:
            return frame
        if frame in self.model.joints:
            return self.model.joints[frame].child
        raise ValueError(f"unknown frame {frame!r} of {self.model.name}")

    def within_limits(self, Q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """Per sample and joint: inside [lower, upper] (within ``tol``), shape (N, n)."""
        Q = np.atleast_2d(Q)
        lo, hi = self.lower - tol, self.upper + tol
        return np.greater_equal(Q, lo) & np.less_equal(Q, hi)

    def levers(self) -> np.ndarray:
        """Per moving joint, how far a point of the arm can move per unit of that joint.

        A revolute joint turning by dq moves a point at most ``r · |dq|``, ``r`` its distance
        to the joint's axis, which is at most the sum of the joint-origin offsets down to the
        point's link plus the point's distance to its link origin (triangle inequality; a
        prismatic joint on the way adds its largest extension). A prismatic joint moves every
        point below it by exactly ``|dq|``: lever 1.
        """
        by_child = self.model.joint_to_child()
        reach = {}  # link -> max distance of its geometry (and frame) from its origin
        for g in self.model.geometries:
            reach[g.link] = max(reach.get(g.link, 0.0), geometry_extent(g))
        levers = np.zeros(len(self.moving))
        for k, name in enumerate(self.moving):
            if self.model.joints[name].type == "prismatic":
                levers[k] = 1.0
                continue
            for link in self.model.links:
                chain, cur = 0.0, link
                below = False
                while cur in by_child:
                    j = by_child[cur]
                    if j.name == name:
                        below = True
                        break
                    chain += np.linalg.norm(j.origin[:3, 3])
                    if j.type == "prismatic":
                        chain += max(abs(j.lower), abs(j.upper))
                    cur = j.parent
                if below:
                    levers[k] = max(levers[k], chain + reach.get(link, 0.0))
        return levers


def geometry_extent(g: Geometry) -> float:
    """Largest distance of a geometry's points from its link's origin."""
    offset = np.linalg.norm(g.origin[:3, 3])
    if g.kind == "sphere":
        return offset + g.radius
    if g.kind in ("cylinder", "capsule"):
        half = g.length / 2 + (g.radius if g.kind == "capsule" else 0.0)
        return offset + float(np.hypot(g.radius, half))
    if g.kind == "box":
        return offset + float(np.linalg.norm(g.size) / 2)
    return offset + float(np.max(np.linalg.norm(g.vertices, axis=1)))
