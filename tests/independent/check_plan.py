"""An independent check of a swarmplan ``plan.json`` (shares no code with swarmplan).

What a plan must satisfy (the plan.json schema of ``docs/plan-json.md``; lengths in the scene's
unit, revolute joints in degrees):

- every target listed once with the scene's position, its ``q_deg`` inside the URDF limits and
  reaching the position within ``reach_tolerance`` (1e-6 scene units unless the plan states
  one); the tour visits every target once from the scene's ``first``;
- the motions chain up: the first starts at ``start_deg``, each next one where the previous one
  ended, in the tour's order; each ends with the end effector on its target's point, and the
  last motion at a target (a ``reconfigure`` may follow an arrival) ends at its ``q_deg``;
- the robot executes straight joint-space lines between consecutive waypoints: each line is
  sampled so that no point of the arm moves more than ``MAX_STEP_M`` (0.1 mm) between samples
  (:meth:`Kinematics.levers`), and at every sample every link keeps ``link_margin`` (− 1e-6 mm)
  from every obstacle (coal's exact distance) and no two non-adjacent links touch;
- motion kinds: ``line`` (the default) keeps the end effector within ``line_tolerance`` (1 scene
  unit when missing) of the segment from the motion's start point to its target at every sample;
  ``reconfigure`` keeps it within that of the target; ``free`` is unconstrained;
- ``tour.length`` is the sum of the end-effector path lengths of the motions between targets
  (segment lengths for lines, measured from the samples for free motions; ``ee_path_length``
  per motion when the plan gives it).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .robot_model import Kinematics
from .robots import load_robot
from .scene_file import SceneSpec, read_scene
from .world import ArmWorld

MAX_STEP_M = 1e-4  # no point of the arm moves more than this between samples
CLEARANCE_SLACK_M = 1e-9  # link_margin − 1e-6 mm
CHUNK = 4096  # samples per batched FK / bound evaluation


@dataclass(frozen=True)
class Failure:
    check: str  # structure | reach | limits | continuity | clearance | self_collision | line | tour
    message: str
    motion: int | None = None
    target: int | None = None
    value: float | None = None  # the worst number (scene units), where there is one
    at: tuple[int, float] | None = None  # (waypoint line, parameter t) of the worst sample

    def __str__(self) -> str:
        return f"[{self.check}] {self.message}"


@dataclass
class MotionResult:
    index: int
    label: str  # "start → 3", "3 → 7"
    kind: str
    samples: int = 0
    min_clearance: float = np.inf  # scene units
    line_error: float = 0.0  # scene units (line and reconfigure motions)
    ee_path_length: float = 0.0  # scene units, from the samples


@dataclass
class CheckReport:
    plan: Path
    unit: str
    failures: list[Failure] = field(default_factory=list)
    min_clearance: float = np.inf
    min_clearance_at: str = ""
    max_line_error: float = 0.0
    max_line_error_at: str = ""
    samples: int = 0
    motions: list[MotionResult] = field(default_factory=list)
    tour_length: float | None = None  # the plan's
    tour_length_expected: float | None = None  # ours

    @property
    def ok(self) -> bool:
        return not self.failures

    def fail(self, check: str, message: str, motion=None, target=None, value=None, at=None):
        self.failures.append(Failure(check, message, motion, target, value, at))

    def summary(self) -> str:
        u = self.unit
        head = (
            f"{self.plan}: {'OK' if self.ok else f'{len(self.failures)} failure(s)'}; "
            f"{self.samples} samples, min clearance {self.min_clearance:.6g} {u}"
            f" ({self.min_clearance_at}), max line error {self.max_line_error:.3g} {u}"
            f" ({self.max_line_error_at})"
        )
        return "\n".join([head, *(f"  {f}" for f in self.failures)])


# ---- helpers ---------------------------------------------------------------------------------


def _segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    L2 = float(ab @ ab)
    t = np.zeros(len(P)) if L2 == 0 else np.clip((P - a) @ ab / L2, 0.0, 1.0)
    return np.linalg.norm(P - (a + t[:, None] * ab), axis=1)


def dense_samples(W: np.ndarray, levers: np.ndarray, max_step: float):
    """Samples of the straight lines between consecutive waypoints (internal units), with the
    line index and parameter of each; no arm point moves more than ``max_step`` between two."""
    Qs, line, ts = [W[:1]], [0], [0.0]
    for i in range(len(W) - 1):
        delta = W[i + 1] - W[i]
        n = max(1, int(np.ceil(float(levers @ np.abs(delta)) / max_step)))
        t = np.arange(1, n + 1) / n
        Qs.append(W[i] + t[:, None] * delta)
        line += [i] * n
        ts += list(t)
    return np.vstack(Qs), np.array(line), np.array(ts)


class _Context:
    """The scene, robot and unit conversions a plan is checked against."""

    def __init__(self, plan: dict, plan_path: Path):
        self.plan = plan
        self.scene: SceneSpec = read_scene(plan_path.parent / plan["scene_file"])
        sc = self.scene
        self.unit, self.s = sc.unit, sc.scale
        model = load_robot(sc.robot, sc.path.parent)
        moving = list(plan["robot"]["joints"])
        held = {}
        for name, value in sc.locked.items():
            kind = model.joints[name].type
            held[name] = value * sc.scale if kind == "prismatic" else np.deg2rad(value)
        self.kin = Kinematics(model, moving, held)
        self.factor = np.array(
            [self.s if k == "prismatic" else np.pi / 180 for k in self.kin.kinds]
        )
        self.world = ArmWorld(self.kin, sc.obstacles)
        self.ee = plan["robot"].get("ee_frame") or sc.ee_frame
        self.ee_index = self.kin.link_index[self.kin.frame_link(self.ee)]
        self.levers = self.kin.levers()
        self.reach_tol = float(plan.get("reach_tolerance", 1e-6))  # scene units

    def q(self, values_deg) -> np.ndarray:
        """Plan values (deg / scene unit) → internal (rad / m)."""
        return np.asarray(values_deg, dtype=float) * self.factor

    def ee_units(self, Q: np.ndarray) -> np.ndarray:
        return self.kin.frame_position(Q, self.ee) / self.s

    def fmt(self, metres: float) -> str:
        return f"{metres / self.s:.6g} {self.unit}"


# ---- the checks ------------------------------------------------------------------------------


def _check_targets(ctx: _Context, report: CheckReport) -> dict[int, dict]:
    plan, sc = ctx.plan, ctx.scene
    tol = ctx.reach_tol
    targets: dict[int, dict] = {}
    for t in plan["targets"]:
        i = int(t["index"])
        if i in targets:
            report.fail("structure", f"target {i} is listed twice", target=i)
        targets[i] = t
        if not 0 <= i < len(sc.targets):
            report.fail("structure", f"target {i} is not a scene target", target=i)
            continue
        if np.max(np.abs(np.asarray(t["position"]) - sc.targets[i])) > 1e-9 * max(
            1.0, np.max(np.abs(sc.targets[i]))
        ):
            report.fail(
                "structure",
                f"target {i}: position {t['position']} is not the scene's {sc.targets[i].tolist()}",
                target=i,
            )
        q = ctx.q(t["q_deg"])
        if not ctx.kin.within_limits(q).all():
            report.fail("limits", f"target {i}: q_deg {t['q_deg']} outside the limits", target=i)
        error = float(np.linalg.norm(ctx.ee_units(q)[0] - sc.targets[i]))
        if error > tol:
            report.fail(
                "reach",
                f"target {i}: q_deg reaches {ctx.ee_units(q)[0].round(6).tolist()}, "
                f"{error:.3g} {ctx.unit} from {sc.targets[i].tolist()} (> {tol:g})",
                target=i,
            )
    missing = sorted(set(range(len(sc.targets))) - set(targets))
    if missing:
        report.fail("structure", f"targets {missing} have no configuration")
    return targets


def _check_tour_structure(ctx: _Context, report: CheckReport) -> None:
    plan, sc = ctx.plan, ctx.scene
    order = list(plan["tour"]["order"])
    if sorted(order) != list(range(len(sc.targets))):
        report.fail("structure", f"tour.order {order} is not a permutation of the targets")
    if order and order[0] != sc.first:
        report.fail("structure", f"tour starts at {order[0]}, the scene's first is {sc.first}")
    if bool(plan["tour"].get("closed", sc.closed)) != sc.closed:
        report.fail("structure", f"tour.closed is not the scene's {sc.closed}")
    expected = order + ([order[0]] if sc.closed and order else [])
    reached = []
    for m in plan["motions"]:
        if not reached or reached[-1] != m["to"]:
            reached.append(m["to"])
    if reached != expected:
        report.fail("structure", f"motions reach {reached}, the tour is {expected}")
    previous = "start"
    for k, m in enumerate(plan["motions"]):
        if m["from"] != previous:
            report.fail("continuity", f"motion {k} is from {m['from']}, previous end {previous}", k)
        previous = m["to"]


def _motion_kind(m: dict) -> str:
    return m.get("kind", "line")


def _check_motion(
    ctx, report, k, m, q_prev, targets, default_tol, last_of_visit
) -> tuple[np.ndarray, float]:
    """Check one motion; returns its last configuration and its nominal EE path length.

    ``last_of_visit``: no later motion stays at this motion's target (a ``reconfigure`` may
    follow an arrival; the last motion at a target ends at its ``q_deg``)."""
    kind = _motion_kind(m)
    label = f"{m['from']} → {m['to']}"
    result = MotionResult(k, label, kind)
    report.motions.append(result)
    where = f"motion {k} ({label})"
    W = ctx.q(m["waypoints_deg"])
    if W.ndim != 2 or W.shape[1] != len(ctx.kin.moving) or len(W) == 0:
        report.fail("structure", f"{where}: waypoints are not {len(ctx.kin.moving)}-vectors", k)
        return q_prev, 0.0
    deg_or_unit = 1.0 / ctx.factor
    gap = np.max(np.abs(W[0] - q_prev) * deg_or_unit)
    if gap > 1e-6:
        report.fail("continuity", f"{where} starts {gap:.3g} deg/unit from the previous end", k)
    target = targets.get(m["to"])
    sc = ctx.scene
    if 0 <= m["to"] < len(sc.targets):
        # every arrival is at the target's point (the reach tolerance plus what 1e-6 deg of
        # rounding in the waypoints can move the end effector)
        slack = float(ctx.levers @ (1e-6 * ctx.factor)) / ctx.s
        miss = float(np.linalg.norm(ctx.ee_units(W[-1])[0] - sc.targets[m["to"]]))
        if miss > ctx.reach_tol + slack:
            report.fail(
                "reach",
                f"{where} ends with the end effector {miss:.3g} {ctx.unit} from target {m['to']}",
                k,
                m["to"],
                miss,
            )
    if target is not None and last_of_visit:
        end_gap = np.max(np.abs(W[-1] - ctx.q(target["q_deg"])) * deg_or_unit)
        if end_gap > 1e-6:
            report.fail(
                "continuity",
                f"{where} ends {end_gap:.3g} deg/unit from target {m['to']}'s q_deg",
                k,
                m["to"],
            )
    bad = ~ctx.kin.within_limits(W)
    if bad.any():
        w, j = np.argwhere(bad)[0]
        report.fail(
            "limits",
            f"{where}: waypoint {w} has {ctx.kin.moving[j]} = "
            f"{m['waypoints_deg'][w][j]:.6g} outside [{ctx.kin.lower[j] * deg_or_unit[j]:.6g}, "
            f"{ctx.kin.upper[j] * deg_or_unit[j]:.6g}] ({bad.sum()} values)",
            k,
        )
    # the end-effector reference of the motion
    b = sc.targets[m["to"]] if 0 <= m["to"] < len(sc.targets) else None
    if m["from"] == "start":
        a = ctx.ee_units(ctx.q(ctx.plan["start_deg"]))[0]
    else:
        a = sc.targets[m["from"]]
    tol = float(m.get("line_tolerance", default_tol))
    Q, line, ts = dense_samples(W, ctx.levers, MAX_STEP_M)
    result.samples = len(Q)
    threshold = ctx.plan["link_margin"] * ctx.s - CLEARANCE_SLACK_M
    below, self_hits, ee = [], [], []
    best, best_at = np.inf, None
    for c0 in range(0, len(Q), CHUNK):
        Qc = Q[c0 : c0 + CHUNK]
        T = ctx.kin.link_poses(Qc)
        ee.append(T[:, ctx.ee_index, :3, 3] / ctx.s)
        out = ctx.world.check(Qc, threshold, best, link_poses=T, step=MAX_STEP_M)
        below += [(c0 + n, g, o, d) for n, g, o, d in out.below]
        self_hits += [(c0 + n, p) for n, p in out.self_hits]
        if out.min_distance < best:
            best, best_at = out.min_distance, (c0 + out.min_at[0], *out.min_at[1:])
    EE = np.vstack(ee)
    result.ee_path_length = float(np.sum(np.linalg.norm(np.diff(EE, axis=0), axis=1)))

    def at(n: int) -> str:
        return f"line {line[n]}→{line[n] + 1} t={ts[n]:.4f}"

    if best_at is not None:
        n, g, o = best_at
        result.min_clearance = best / ctx.s
        if result.min_clearance < report.min_clearance:
            report.min_clearance = result.min_clearance
            report.min_clearance_at = (
                f"{where} {at(n)}: {ctx.world.geometries[g].name} – {ctx.world.obstacles[o].name}"
            )
    if below:
        n, g, o, d = min(below, key=lambda x: x[3])
        first = below[0]
        report.fail(
            "clearance",
            f"{where}: {len(below)} sample pairs closer than link_margin "
            f"{ctx.plan['link_margin']:g} {ctx.unit}; worst {ctx.fmt(d)} "
            f"({ctx.world.geometries[g].name} – {ctx.world.obstacles[o].name}) at {at(n)}; "
            f"first at {at(first[0])}; the plan says clear={m.get('clear')}, "
            f"min_clearance={m.get('min_clearance')}",
            k,
            m["to"],
            d / ctx.s,
            (int(line[n]), float(ts[n])),
        )
    if self_hits:
        n, p = self_hits[0]
        ga, gb = ctx.world.self_pairs[p]
        report.fail(
            "self_collision",
            f"{where}: {len(self_hits)} samples with touching links, first "
            f"{ctx.world.geometries[ga].name} – {ctx.world.geometries[gb].name} at {at(n)}",
            k,
            m["to"],
            at=(int(line[n]), float(ts[n])),
        )
    if kind in ("line", "reconfigure") and b is not None:
        err = _segment_distance(EE, a, b) if kind == "line" else np.linalg.norm(EE - b, axis=1)
        n = int(np.argmax(err))
        result.line_error = float(err[n])
        if result.line_error > report.max_line_error:
            report.max_line_error = result.line_error
            report.max_line_error_at = f"{where} {at(n)}"
        if result.line_error > tol:
            report.fail(
                "line",
                f"{where} ({kind}): the end effector leaves its "
                f"{'segment' if kind == 'line' else 'target'} by {result.line_error:.6g} "
                f"{ctx.unit} (> line_tolerance {tol:g}) at {at(n)}, "
                f"{int(np.sum(err > tol))} samples outside",
                k,
                m["to"],
                result.line_error,
                (int(line[n]), float(ts[n])),
            )
    elif kind not in ("line", "reconfigure", "free"):
        report.fail("structure", f"{where}: unknown kind {kind!r}", k)
    nominal = 0.0
    if m["from"] != "start" and b is not None:
        if kind == "line":
            nominal = float(np.linalg.norm(b - a))
        elif kind == "free":
            nominal = result.ee_path_length
    return W[-1], nominal


def _check_tour_length(ctx, report, nominal: list[float], any_free: bool) -> None:
    plan, sc = ctx.plan, ctx.scene
    L = float(plan["tour"]["length"])
    report.tour_length = L
    motions = plan["motions"]
    between = [k for k, m in enumerate(motions) if m["from"] != "start"]
    stated = [motions[k].get("ee_path_length") for k in between]
    if between and all(v is not None for v in stated):
        expected, rel = float(np.sum(stated)), 1e-6
        for k, v in zip(between, stated, strict=True):
            mine = report.motions[k].ee_path_length
            kind = report.motions[k].kind
            ref = nominal[k] if kind == "line" else mine
            tol = 1e-6 if kind == "line" else 1e-3
            if kind != "reconfigure" and abs(v - ref) > tol * max(ref, 1e-12):
                report.fail(
                    "tour",
                    f"motion {k}: ee_path_length {v:.9g} but measured {ref:.9g} {ctx.unit}",
                    k,
                )
    else:
        expected = float(np.sum([nominal[k] for k in between]))
        rel = 1e-3 if any_free else 1e-6
    order = list(plan["tour"]["order"])
    pts = sc.targets[order + ([order[0]] if sc.closed and order else [])]
    straight = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    report.tour_length_expected = expected
    if abs(L - expected) > rel * max(expected, 1e-12):
        report.fail(
            "tour",
            f"tour.length {L:.9g} but the motions between targets sum to {expected:.9g} "
            f"{ctx.unit} (straight tour {straight:.9g})",
        )


def check_plan(
    plan_json_path: str | Path, default_line_tolerance: float | None = None
) -> CheckReport:
    """Check a plan.json against its scene; see the module docstring for every rule."""
    path = Path(plan_json_path)
    plan = json.loads(path.read_text())
    ctx = _Context(plan, path)
    report = CheckReport(path, ctx.unit)
    default_tol = 1.0 if default_line_tolerance is None else default_line_tolerance
    start = ctx.q(plan["start_deg"])
    if len(start) != len(ctx.kin.moving):
        report.fail("structure", f"start_deg has {len(start)} values for {ctx.kin.moving}")
        return report
    scene_start = ctx.q(ctx.scene.start) if ctx.scene.start else start
    if np.max(np.abs(scene_start - start) / ctx.factor) > 1e-6:
        report.fail("structure", f"start_deg {plan['start_deg']} is not the scene's start")
    if not ctx.kin.within_limits(start).all():
        report.fail("limits", f"start_deg {plan['start_deg']} outside the limits")
    targets = _check_targets(ctx, report)
    _check_tour_structure(ctx, report)
    q_prev, nominal = start, []
    motions = plan["motions"]
    for k, m in enumerate(motions):
        last = k + 1 == len(motions) or motions[k + 1]["to"] != m["to"]
        q_prev, length = _check_motion(ctx, report, k, m, q_prev, targets, default_tol, last)
        nominal.append(length)
    report.samples = sum(r.samples for r in report.motions)
    any_free = any(r.kind == "free" for r in report.motions)
    _check_tour_length(ctx, report, nominal, any_free)
    return report
