"""The arm's collision geometry against the obstacles and itself, over batches of configurations.

Decisions are coal's exact distances (link–obstacle) and coal collide (link–link); the sphere
covers of :mod:`shapes` only skip pairs that are provably far. Self-collision: every pair of
geometries on *bodies* that are neither the same nor parent and child, where a body is a set of
links joined by fixed or held joints, minus the link pairs an SRDF disables. Touching counts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .robot_model import Kinematics
from .scene_file import Obstacle
from .shapes import coal_shape, collide, cover, exact_distance, signed_distance_to


@dataclass
class SampleCheck:
    """Link–obstacle and self-collision results over a batch of configurations."""

    below: list[tuple[int, int, int, float]] = field(default_factory=list)
    """(sample, geometry, obstacle, exact distance [m]) for every pair closer than the threshold."""
    min_distance: float = np.inf
    """Smallest exact link–obstacle distance found (exact whenever below the ``known_min``)."""
    min_at: tuple[int, int, int] | None = None
    self_hits: list[tuple[int, int]] = field(default_factory=list)
    """(sample, self pair index) of every touching pair of non-adjacent geometries."""


LIPSCHITZ_STRIDES = (64, 8, 1)
"""Row strides of the coarse-to-fine visit of a pair's rows (see ``ArmWorld._obstacle_pass``)."""

LIPSCHITZ_SLACK = 1e-9
"""Subtracted from a Lipschitz bound before it skips a row [m] (coal's distances are exact to
~1e-11 m with the checker's GJK tolerance)."""


def _shape_args(x) -> dict:
    return {
        "radius": x.radius,
        "length": x.length,
        "size": x.size,
        "vertices": x.vertices,
        "faces": x.faces,
    }


class ArmWorld:
    """A robot (with its configuration layout) among obstacles.

    Args:
        kin: The robot's kinematics (which joints move and where the others are held).
        obstacles: Obstacles in world coordinates [m].
    """

    def __init__(self, kin: Kinematics, obstacles: list[Obstacle]):
        self.kin = kin
        model = kin.model
        self.geometries = list(model.geometries)
        self.obstacles = list(obstacles)
        self.geom_link = np.array([kin.link_index[g.link] for g in self.geometries], dtype=int)
        self.geom_origin = np.array([g.origin for g in self.geometries]).reshape(-1, 4, 4)
        self.coal_geoms = [coal_shape(g.kind, **_shape_args(g)) for g in self.geometries]
        self.coal_obstacles = [coal_shape(o.kind, **_shape_args(o)) for o in self.obstacles]
        covers = [cover(g.kind, **_shape_args(g)) for g in self.geometries]
        for c, g in zip(covers, self.geometries, strict=True):
            if g.kind == "mesh":  # a slab ball's centre need not be inside the mesh
                c.inner[:] = -np.inf
        self.sphere_geom = np.concatenate(
            [np.full(len(c.radii), k) for k, c in enumerate(covers)]
        ).astype(int)
        self.sphere_centre = np.vstack([c.centres for c in covers]) if covers else np.zeros((0, 3))
        self.sphere_radius = np.concatenate([c.radii for c in covers]) if covers else np.zeros(0)
        self.sphere_inner = np.concatenate([c.inner for c in covers]) if covers else np.zeros(0)
        self.sphere_start = np.searchsorted(self.sphere_geom, np.arange(len(covers)))
        # one bounding ball per geometry (first-level filter for self pairs)
        self.ball_centre = np.zeros((len(covers), 3))
        self.ball_radius = np.zeros(len(covers))
        for k, c in enumerate(covers):
            centre = (c.centres.min(axis=0) + c.centres.max(axis=0)) / 2
            self.ball_centre[k] = centre
            self.ball_radius[k] = np.max(np.linalg.norm(c.centres - centre, axis=1) + c.radii)
        self.covers = covers
        self.self_pairs = self._self_pairs()

    # ---- structure -------------------------------------------------------------------------

    def _bodies(self) -> dict[str, int]:
        """Link → body id; links joined by fixed or held joints share a body."""
        model, moving = self.kin.model, set(self.kin.moving)
        body = {model.root: 0}
        for j in model.ordered_joints():
            body[j.child] = body[j.parent] if j.name not in moving else len(set(body.values()))
        return body

    def _self_pairs(self) -> list[tuple[int, int]]:
        model, moving = self.kin.model, set(self.kin.moving)
        body = self._bodies()
        adjacent = {
            frozenset((body[j.parent], body[j.child]))
            for j in model.joints.values()
            if j.name in moving
        }
        pairs = []
        for a, ga in enumerate(self.geometries):
            for b in range(a + 1, len(self.geometries)):
                gb = self.geometries[b]
                ba, bb = body[ga.link], body[gb.link]
                if ba == bb or frozenset((ba, bb)) in adjacent:
                    continue
                if frozenset((ga.link, gb.link)) in model.disabled_pairs:
                    continue
                pairs.append((a, b))
        return pairs

    # ---- batched poses and bounds ----------------------------------------------------------

    def geometry_poses(self, Q: np.ndarray, link_poses: np.ndarray | None = None) -> np.ndarray:
        """World pose of every robot geometry, (N, G, 4, 4) (from ``link_poses`` if given)."""
        T = self.kin.link_poses(Q) if link_poses is None else link_poses
        return T[:, self.geom_link] @ self.geom_origin

    def _sphere_centres(self, GP: np.ndarray) -> np.ndarray:
        """World centres of every cover ball, (N, S, 3)."""
        W = np.empty((len(GP), len(self.sphere_radius), 3))
        for g, c in enumerate(self.covers):
            s = slice(self.sphere_start[g], self.sphere_start[g] + len(c.radii))
            W[:, s] = c.centres @ GP[:, g, :3, :3].transpose(0, 2, 1) + GP[:, g, None, :3, 3]
        return W

    def obstacle_bounds(self, GP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of every (sample, geometry, obstacle) distance [m]."""
        shape = (len(GP), len(self.geometries), len(self.obstacles))
        lower, upper = np.full(shape, np.inf), np.full(shape, np.inf)
        if 0 in shape:
            return lower, upper
        W = self._sphere_centres(GP)
        for o, obs in enumerate(self.obstacles):
            sd = signed_distance_to(W, obs.kind, obs.pose, **_shape_args(obs))
            lower[:, :, o] = np.minimum.reduceat(sd - self.sphere_radius, self.sphere_start, axis=1)
            if obs.kind != "mesh":  # the bounding ball of a mesh obstacle gives no upper bound
                upper[:, :, o] = np.minimum.reduceat(
                    sd - self.sphere_inner, self.sphere_start, axis=1
                )
        return lower, upper

    def _self_candidates(self, GP: np.ndarray) -> list[tuple[int, int]]:
        """(sample, pair) whose cover balls overlap: the only ones that may touch."""
        if not self.self_pairs:
            return []
        a = np.array([p[0] for p in self.self_pairs])
        b = np.array([p[1] for p in self.self_pairs])
        C = (GP[..., :3, :3] @ self.ball_centre[:, :, None])[..., 0] + GP[..., :3, 3]
        gap = np.linalg.norm(C[:, a] - C[:, b], axis=-1) - self.ball_radius[a] - self.ball_radius[b]
        out = []
        for p in np.flatnonzero((gap <= 0).any(axis=0)):
            samples = np.flatnonzero(gap[:, p] <= 0)
            ga, gb = self.self_pairs[p]
            sa = slice(self.sphere_start[ga], self.sphere_start[ga] + len(self.covers[ga].radii))
            sb = slice(self.sphere_start[gb], self.sphere_start[gb] + len(self.covers[gb].radii))
            W = self._sphere_centres(GP[samples])
            d = np.linalg.norm(W[:, sa, None] - W[:, None, sb], axis=-1)
            d -= self.sphere_radius[sa][:, None] + self.sphere_radius[sb][None, :]
            out += [(int(s), int(p)) for s in samples[d.min(axis=(1, 2)) <= 0]]
        return out

    # ---- exact checks ----------------------------------------------------------------------

    def pair_distance(self, GP_n: np.ndarray, g: int, o: int) -> float:
        obs = self.obstacles[o]
        return exact_distance(self.coal_geoms[g], GP_n[g], self.coal_obstacles[o], obs.pose)

    def self_touch(self, GP_n: np.ndarray, p: int) -> bool:
        a, b = self.self_pairs[p]
        return collide(self.coal_geoms[a], GP_n[a], self.coal_geoms[b], GP_n[b])

    def check(
        self,
        Q: np.ndarray,
        threshold: float,
        known_min: float = np.inf,
        link_poses: np.ndarray | None = None,
        step: float | None = None,
    ) -> SampleCheck:
        """Exact distances of every pair that may be below ``threshold`` [m], the exact minimum
        whenever it is below ``known_min``, and every self-collision.

        ``step`` [m]: when given, no point of the arm moves more than this between two
        consecutive rows of ``Q`` (the dense samples of a motion), so a link–obstacle distance
        changes by at most ``step`` from one row to the next; see :meth:`_obstacle_pass`."""
        GP = self.geometry_poses(Q, link_poses)
        lower, _ = self.obstacle_bounds(GP)
        out = SampleCheck()
        if step is not None:
            self._obstacle_pass(GP, lower, threshold, known_min, step, out)
        else:
            self._obstacle_pass_unordered(GP, lower, threshold, known_min, out)
        for n, p in self._self_candidates(GP):
            if self.self_touch(GP[n], p):
                out.self_hits.append((n, p))
        return out

    def _obstacle_pass(
        self,
        GP: np.ndarray,
        lower: np.ndarray,
        threshold: float,
        known_min: float,
        step: float,
        out: SampleCheck,
    ) -> None:
        """The link–obstacle part of :meth:`check` on rows at most ``step`` apart.

        A link–obstacle separation distance is 1-Lipschitz in the links' motion, so an exact
        distance ``d(m)`` bounds every other row of the pair: ``d(n) ≥ d(m) − |n − m|·step``.
        Per (geometry, obstacle) pair, rows are visited coarse to fine (every
        :data:`LIPSCHITZ_STRIDES` row, then finer, then all): a row is computed only when
        its sphere bound and the Lipschitz bounds of the computed rows beside it are all
        below ``cut = max(threshold, best)`` (best: the smallest distance known). A skipped row
        is neither below the threshold nor a new minimum, and ``cut`` only shrinks, so every
        skip stays valid; the last level considers every row. Pairs go in increasing order of
        their smallest sphere bound, so the minimum is found early. Lipschitz bounds are only
        used while ``cut > 0`` (coal's penetration depths need not be Lipschitz).
        """
        n_obstacles = lower.shape[2]
        best = float(known_min)
        pair_lower = lower.min(axis=0)
        for flat in np.argsort(pair_lower, axis=None).tolist():
            g, o = divmod(flat, n_obstacles)
            if pair_lower[g, o] >= max(threshold, best):
                break  # so are all later pairs
            rows_all = np.flatnonzero(lower[:, g, o] < max(threshold, best))
            done_rows = np.zeros(0, dtype=int)
            done_d = np.zeros(0)
            for stride in LIPSCHITZ_STRIDES:
                cut = max(threshold, best)
                rows = rows_all[rows_all % stride == 0] if stride > 1 else rows_all
                rows = rows[~np.isin(rows, done_rows)]
                bound = lower[rows, g, o]
                if cut > 0 and len(done_rows):
                    k = np.searchsorted(done_rows, rows)
                    left = k > 0
                    km = k[left] - 1
                    lip = done_d[km] - (rows[left] - done_rows[km]) * step - LIPSCHITZ_SLACK
                    bound[left] = np.maximum(bound[left], lip)
                    right = k < len(done_rows)
                    kr = k[right]
                    lip = done_d[kr] - (done_rows[kr] - rows[right]) * step - LIPSCHITZ_SLACK
                    bound[right] = np.maximum(bound[right], lip)
                need = rows[bound < cut]
                found = np.empty(len(need))
                for i, n in enumerate(need.tolist()):
                    d = self.pair_distance(GP[n], g, o)
                    found[i] = d
                    if d < threshold:
                        out.below.append((n, g, o, d))
                    if d < out.min_distance:
                        out.min_distance, out.min_at = d, (n, g, o)
                    best = min(best, d)
                order = np.argsort(np.concatenate([done_rows, need]), kind="stable")
                done_rows = np.concatenate([done_rows, need])[order]
                done_d = np.concatenate([done_d, found])[order]
        out.below.sort()

    def _obstacle_pass_unordered(
        self,
        GP: np.ndarray,
        lower: np.ndarray,
        threshold: float,
        known_min: float,
        out: SampleCheck,
    ) -> None:
        """The link–obstacle part of :meth:`check` on rows in no particular order."""
        for n, g, o in np.argwhere(lower < threshold):
            d = self.pair_distance(GP[n], g, o)
            if d < threshold:
                out.below.append((int(n), int(g), int(o), d))
            if d < out.min_distance:
                out.min_distance, out.min_at = d, (int(n), int(g), int(o))
        best = min(out.min_distance, known_min)
        rest = np.argwhere((lower >= threshold) & (lower < best))
        order = np.argsort(lower[tuple(rest.T)]) if len(rest) else []
        for n, g, o in rest[order]:
            if lower[n, g, o] >= best:
                break
            d = self.pair_distance(GP[n], g, o)
            if d < out.min_distance:
                out.min_distance, out.min_at = d, (int(n), int(g), int(o))
                best = min(best, d)

    def configs_clear(
        self,
        Q: np.ndarray,
        threshold: float,
        GP: np.ndarray | None = None,
        lower: np.ndarray | None = None,
    ) -> np.ndarray:
        """Per configuration: every link ≥ ``threshold`` from every obstacle, no self-touch
        (``GP``, ``lower``: this batch's geometry poses and lower bounds, when known)."""
        GP = self.geometry_poses(Q) if GP is None else GP
        lower = self.obstacle_bounds(GP)[0] if lower is None else lower
        ok = np.ones(len(GP), dtype=bool)
        for n, g, o in np.argwhere(lower < threshold):
            if ok[n] and self.pair_distance(GP[n], g, o) < threshold:
                ok[n] = False
        for n, p in self._self_candidates(GP):
            if ok[n] and self.self_touch(GP[n], p):
                ok[n] = False
        return ok

    def clearance(self, q: np.ndarray) -> float:
        """Exact smallest link–obstacle distance of one configuration [m] (all pairs)."""
        GP = self.geometry_poses(np.atleast_2d(q))[0]
        return min(
            (
                self.pair_distance(GP, g, o)
                for g in range(len(GP))
                for o in range(len(self.obstacles))
            ),
            default=np.inf,
        )
