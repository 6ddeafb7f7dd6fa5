"""Tests of free_motion: correctness, budgets, errors, determinism, silence, motion repair."""

from __future__ import annotations

import hashlib
import itertools
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from ompl import util as ou

from swarmplan.planner.motions.free_motion import (
    FreeMotionSettings,
    FreePath,
    plan_free_motion,
    shorten_free_path,
)

HERE = Path(__file__).resolve().parent
URDF = HERE.parents[1] / "robots" / "table1_arm.urdf"


# -- scenes ---------------------------------------------------------------------------------------

LO2 = np.array([-1.0, -1.0])
HI2 = np.array([1.0, 1.0])


def gap_wall(q: np.ndarray) -> bool:
    """2-D: a wall |x| < 0.05 with a narrow gap 0.30 < y < 0.36."""
    return not (abs(q[0]) < 0.05 and not 0.30 < q[1] < 0.36)


def ring(q: np.ndarray) -> bool:
    """2-D: a closed square ring 0.2 < max(|x|, |y|) < 0.4 around the origin."""
    return not 0.2 < max(abs(q[0]), abs(q[1])) < 0.4


THIN = 0.004  # half-thickness of the thin wall [rad]
THIN_GAP = (0.5, 0.7)


def thin_wall(q: np.ndarray) -> bool:
    """2-D: a wall |x| < 0.004 with a gap 0.5 < y < 0.7 (thinner than OMPL's check step)."""
    return not (abs(q[0]) < THIN and not THIN_GAP[0] < q[1] < THIN_GAP[1])


def thin_wall_motion(w: np.ndarray) -> bool:
    """Exact check of a 2-D polyline against :func:`thin_wall` (clip each edge to the slab)."""
    for a, b in itertools.pairwise(np.asarray(w)):
        dx = b[0] - a[0]
        if abs(dx) < 1e-15:
            if abs(a[0]) >= THIN:
                continue
            t0, t1 = 0.0, 1.0
        else:
            ta, tb = (-THIN - a[0]) / dx, (THIN - a[0]) / dx
            t0, t1 = max(0.0, min(ta, tb)), min(1.0, max(ta, tb))
            if t0 > t1:
                continue
        y0, y1 = a[1] + (b[1] - a[1]) * t0, a[1] + (b[1] - a[1]) * t1
        if not (THIN_GAP[0] < min(y0, y1) and max(y0, y1) < THIN_GAP[1]):
            return False
    return True


NQ6 = 6
LO6 = np.full(NQ6, -np.pi)
HI6 = np.full(NQ6, np.pi)
_BOX_RNG = np.random.default_rng(7)
BOXES6 = [  # (centre, half-size) in joint space [rad]
    (c, h)
    for c, h in zip(
        _BOX_RNG.uniform(-2.5, 2.5, size=(12, NQ6)),
        _BOX_RNG.uniform(0.3, 0.9, size=(12, NQ6)),
        strict=True,
    )
    if np.any(np.abs(c) > h)  # keep the origin free
]


def boxes6(q: np.ndarray) -> bool:
    """6-D: a slab |q0| < 0.3 with a window (1.0 < q1 < 1.8, |q2| < 0.5) plus random boxes."""
    if abs(q[0]) < 0.3 and not (1.0 < q[1] < 1.8 and abs(q[2]) < 0.5):
        return False
    return not any(np.all(np.abs(q - c) < h) for c, h in BOXES6)


START6 = np.array([-2.0, 0.0, 0.0, 0.0, 0.0, 0.0])
GOAL6 = np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def dense(w: np.ndarray, step: float) -> np.ndarray:
    """Resample a polyline so consecutive points are at most ``step`` [rad] apart."""
    pts = [w[0]]
    for a, b in itertools.pairwise(w):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        pts.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    return np.array(pts)


def dense_motion(is_valid, step: float):
    """A motion check that samples each edge every ``step`` [rad] (stand-in for an exact one)."""

    def motion_valid(w: np.ndarray) -> bool:
        return all(is_valid(q) for q in dense(w, step))

    return motion_valid


def assert_path(path: FreePath | None, start, goal, is_valid, step: float = 1e-3) -> None:
    assert path is not None
    w = path.waypoints
    assert w.ndim == 2 and w.shape[0] >= 2 and w.dtype == np.float64
    assert np.array_equal(w[0], np.asarray(start, dtype=float))
    assert np.array_equal(w[-1], np.asarray(goal, dtype=float))
    assert all(is_valid(q) for q in dense(w, step))


def digest(path: FreePath) -> str:
    return hashlib.sha256(path.waypoints.tobytes()).hexdigest()


def run_python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code],
        check=False,
        cwd=HERE,
        capture_output=True,
        text=True,
        timeout=120,
    )


# -- planning -------------------------------------------------------------------------------------


def test_narrow_gap_2d() -> None:
    start, goal = [-0.6, -0.5], [0.6, -0.5]
    path = plan_free_motion(
        start, goal, LO2, HI2, gap_wall, motion_valid=dense_motion(gap_wall, 1e-3), seed=1
    )
    assert_path(path, start, goal, gap_wall)
    assert path.ompl_solves >= 1 and path.iterations > 0 and path.states_checked > 0
    assert path.length < 2.5  # the gap detour is about 1.8; shortcutting works
    assert not path.waypoints.flags.writeable


def test_straight_line_needs_no_ompl() -> None:
    path = plan_free_motion([-0.6, -0.5], [-0.2, 0.5], LO2, HI2, gap_wall)
    assert path is not None and path.ompl_solves == 0
    assert path.waypoints.tolist() == [[-0.6, -0.5], [-0.2, 0.5]]


@pytest.mark.slow
def test_boxes_6d() -> None:
    path = plan_free_motion(
        START6, GOAL6, LO6, HI6, boxes6, motion_valid=dense_motion(boxes6, 0.01), seed=3
    )
    assert_path(path, START6, GOAL6, boxes6, step=0.01)
    assert path.ompl_solves >= 1


def test_boxes_6d_without_motion_check_passes_discrete_check() -> None:
    settings = FreeMotionSettings(resolution=0.002)
    path = plan_free_motion(START6, GOAL6, LO6, HI6, boxes6, seed=5, settings=settings)
    assert path is not None
    step = settings.resolution * float(np.linalg.norm(HI6 - LO6))
    assert all(boxes6(q) for q in dense(path.waypoints, step))


def test_enclosed_start_returns_none_within_budget() -> None:
    settings = FreeMotionSettings(max_iterations=2000)
    t0 = time.perf_counter()
    assert plan_free_motion([0.0, 0.0], [0.8, 0.8], LO2, HI2, ring, settings=settings) is None
    assert time.perf_counter() - t0 < 10.0


def test_time_cap_is_a_safety_net() -> None:
    settings = FreeMotionSettings(max_iterations=10**9, max_time_s=0.3)
    t0 = time.perf_counter()
    assert plan_free_motion([0.0, 0.0], [0.8, 0.8], LO2, HI2, ring, settings=settings) is None
    assert time.perf_counter() - t0 < 3.0


# -- errors ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("start", "goal", "match"),
    [
        ([0.0, 0.0], [0.6, 0.0], "start configuration is invalid"),
        ([-0.6, 0.0], [0.0, -0.5], "goal configuration is invalid"),
        ([-1.5, 0.0], [0.6, 0.0], "start configuration is outside the joint limits: joint 0"),
        ([-0.6, 0.0], [0.6, 1.2], "goal configuration is outside the joint limits: joint 1"),
        ([-0.6, np.nan], [0.6, 0.0], "start configuration must be finite"),
        ([-0.6, 0.0, 0.0], [0.6, 0.0], "start must have shape"),
    ],
)
def test_invalid_start_goal(start, goal, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        plan_free_motion(start, goal, LO2, HI2, gap_wall)


def test_invalid_limits_seed_settings() -> None:
    with pytest.raises(ValueError, match="joint 1: lower limit"):
        plan_free_motion([0.0, 0.0], [0.1, 0.1], [-1.0, 1.0], [1.0, 1.0], gap_wall)
    with pytest.raises(ValueError, match="seed"):
        plan_free_motion([-0.6, 0.0], [-0.5, 0.0], LO2, HI2, gap_wall, seed=-1)
    with pytest.raises(ValueError, match="resolution"):
        FreeMotionSettings(resolution=0.0)
    with pytest.raises(ValueError, match="planner"):
        FreeMotionSettings(planner="prm")  # type: ignore[arg-type]


def test_is_valid_exception_propagates_and_state_recovers() -> None:
    calls = 0

    def flaky(q: np.ndarray) -> bool:
        nonlocal calls
        calls += 1
        if calls > 50:
            raise RuntimeError("collision backend died")
        return gap_wall(q)

    with pytest.raises(RuntimeError, match="backend died"):
        plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, flaky, seed=2)
    a = plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall, seed=2)
    b = plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall, seed=2)
    assert a is not None and b is not None and digest(a) == digest(b)


def test_log_level_restored() -> None:
    ou.setLogLevel(ou.LOG_WARN)
    try:
        plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall)
        assert ou.getLogLevel() == ou.LOG_WARN
    finally:
        ou.setLogLevel(ou.LOG_NONE)


# -- motion_valid repair --------------------------------------------------------------------------

THIN_SETTINGS = FreeMotionSettings(resolution=0.05)  # check step 0.14 > wall thickness 0.008
THIN_START, THIN_GOAL = np.array([-0.5, -0.5]), np.array([0.45, -0.5])


def test_thin_wall_missed_without_motion_check() -> None:
    path = plan_free_motion(THIN_START, THIN_GOAL, LO2, HI2, thin_wall, settings=THIN_SETTINGS)
    assert path is not None
    assert not thin_wall_motion(path.waypoints)  # OMPL-style discrete checks hop the wall


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_thin_wall_repaired_with_motion_check(seed: int) -> None:
    path = plan_free_motion(
        THIN_START,
        THIN_GOAL,
        LO2,
        HI2,
        thin_wall,
        motion_valid=thin_wall_motion,
        seed=seed,
        settings=THIN_SETTINGS,
    )
    if path is None:  # allowed by the contract, but these seeds should all succeed
        pytest.fail("no path")
    assert thin_wall_motion(path.waypoints)
    assert_path(path, THIN_START, THIN_GOAL, thin_wall, step=1e-4)
    assert path.motions_checked > 0 and path.repaired_edges >= 1  # these seeds need repairs


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_shortening_later_gives_the_same_path(seed: int) -> None:
    """Raw path now, shortcut later (the selection's lazy joins) = shortcut at once."""
    args = (THIN_START, THIN_GOAL, LO2, HI2, thin_wall)
    kwargs = {"motion_valid": thin_wall_motion, "seed": seed}
    at_once = plan_free_motion(*args, **kwargs, settings=THIN_SETTINGS)
    raw = plan_free_motion(*args, **kwargs, settings=replace(THIN_SETTINGS, simplify=False))
    assert at_once is not None and raw is not None
    assert thin_wall_motion(raw.waypoints) and len(raw.waypoints) > len(at_once.waypoints)
    later = shorten_free_path(raw.waypoints, LO2, HI2, thin_wall, **kwargs, settings=THIN_SETTINGS)
    assert later is not None
    np.testing.assert_array_equal(later.waypoints, at_once.waypoints)
    # a raw path the motion check rejects as a whole is no path
    never = shorten_free_path(
        raw.waypoints, LO2, HI2, thin_wall, motion_valid=lambda w: False, seed=seed
    )
    assert never is None


def test_motion_check_always_rejecting_gives_none() -> None:
    settings = FreeMotionSettings(max_repairs=2)
    path = plan_free_motion(
        [-0.6, -0.5],
        [0.6, -0.5],
        LO2,
        HI2,
        gap_wall,
        motion_valid=lambda w: False,
        settings=settings,
    )
    assert path is None


def test_repair_budget_zero_gives_none_when_an_edge_fails() -> None:
    settings = FreeMotionSettings(resolution=0.05, max_repairs=0)
    results = [
        plan_free_motion(
            THIN_START,
            THIN_GOAL,
            LO2,
            HI2,
            thin_wall,
            motion_valid=thin_wall_motion,
            seed=s,
            settings=settings,
        )
        for s in range(6)
    ]
    for r in results:
        assert r is None or (thin_wall_motion(r.waypoints) and r.repaired_edges == 0)


# -- determinism ----------------------------------------------------------------------------------

DET_SETTINGS = FreeMotionSettings(range=0.3)


def _det_plan(seed: int) -> FreePath:
    path = plan_free_motion(START6, GOAL6, LO6, HI6, boxes6, seed=seed, settings=DET_SETTINGS)
    assert path is not None
    return path


@pytest.mark.slow
def test_deterministic_in_process() -> None:
    a = _det_plan(11)
    other = plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall, seed=99)
    rng = ou.RNG()  # unrelated OMPL RNG use between calls
    rng.uniform01()
    b = _det_plan(11)
    c = _det_plan(12)
    d = _det_plan(11)
    assert other is not None
    assert a.waypoints.tobytes() == b.waypoints.tobytes() == d.waypoints.tobytes()
    assert a.states_checked == b.states_checked and a.iterations == b.iterations
    assert c.waypoints.tobytes() != a.waypoints.tobytes()


def test_deterministic_with_repairs() -> None:
    def run() -> FreePath:
        path = plan_free_motion(
            THIN_START,
            THIN_GOAL,
            LO2,
            HI2,
            thin_wall,
            motion_valid=thin_wall_motion,
            seed=6,
            settings=THIN_SETTINGS,
        )
        assert path is not None and path.ompl_solves > 1
        return path

    first = run()
    _det_plan(1)
    assert digest(run()) == digest(first)


@pytest.mark.slow
def test_deterministic_across_processes() -> None:
    here = digest(_det_plan(11))
    code = (
        "from test_free_motion import _det_plan, digest, plan_free_motion, gap_wall, LO2, HI2\n"
        "plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall, seed=5)\n"
        "print(digest(_det_plan(11)))\n"
    )
    out = run_python(code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == here


# -- silence --------------------------------------------------------------------------------------

SILENT_SCRIPT = """
import numpy as np
from test_free_motion import (HI2, LO2, FreeMotionSettings, gap_wall, plan_free_motion, ring,
                              thin_wall, thin_wall_motion, THIN_START, THIN_GOAL, THIN_SETTINGS)
assert plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, gap_wall) is not None
assert plan_free_motion(THIN_START, THIN_GOAL, LO2, HI2, thin_wall, motion_valid=thin_wall_motion,
                        settings=THIN_SETTINGS) is not None
assert plan_free_motion([0.0, 0.0], [0.8, 0.8], LO2, HI2, ring,
                        settings=FreeMotionSettings(max_iterations=300)) is None
try:
    plan_free_motion([0.0, 0.0], [0.6, 0.0], LO2, HI2, gap_wall)
except ValueError:
    pass
def boom(q):
    if abs(q[0]) < 0.3:
        raise RuntimeError("boom")
    return True
try:
    plan_free_motion([-0.6, -0.5], [0.6, -0.5], LO2, HI2, lambda q: gap_wall(q) and boom(q))
except RuntimeError as exc:
    kept = exc  # an exception kept alive until exit must not keep OMPL objects alive
"""


@pytest.mark.slow
def test_silent_subprocess() -> None:
    out = run_python(SILENT_SCRIPT)
    assert out.returncode == 0, out.stderr
    assert out.stdout == ""
    assert out.stderr == ""


def test_raw_ompl_is_noisy_control() -> None:
    """Control: the same OMPL calls without our hygiene print logs and nanobind leak reports."""
    code = (
        "from ompl import base as ob, geometric as og\n"
        "space = ob.RealVectorStateSpace(2); space.setBounds(-1.0, 1.0)\n"
        "si = ob.SpaceInformation(space); si.setStateValidityChecker(lambda s: True); si.setup()\n"
        "a = si.allocState(); b = si.allocState(); a[0:2] = [0.0, 0.0]; b[0:2] = [0.5, 0.5]\n"
        "pdef = ob.ProblemDefinition(si); pdef.setStartAndGoalStates(a, b)\n"
        "p = og.RRTConnect(si); p.setProblemDefinition(pdef); p.setup(); p.solve(1.0)\n"
    )
    out = run_python(code)
    assert "RRTConnect" in out.stdout + out.stderr
    assert "nanobind: leaked" in out.stderr


# -- a real arm (Pinocchio + coal) ----------------------------------------------------------------


@pytest.fixture(scope="module")
def arm():
    pin = pytest.importorskip("pinocchio")
    coal = pytest.importorskip("coal")
    model = pin.buildModelFromUrdf(str(URDF))
    geom = pin.buildGeomFromUrdf(model, str(URDF), pin.COLLISION)
    arm_ids = [i for i, g in enumerate(geom.geometryObjects) if g.parentJoint > 0]
    placement = pin.SE3(np.eye(3), np.array([0.25, 0.0, 0.1]))  # vertical cylinder, z 0..0.2
    obstacle = pin.GeometryObject("pole", 0, 0, placement, coal.Cylinder(0.03, 0.2))
    pole = geom.addGeometryObject(obstacle)
    for i in arm_ids:
        geom.addCollisionPair(pin.CollisionPair(i, pole))
    data, gdata = model.createData(), geom.createData()

    def is_valid(q: np.ndarray) -> bool:
        return not pin.computeCollisions(model, data, geom, gdata, q, True)

    return model, is_valid


def test_pinocchio_arm_around_pole(arm) -> None:
    model, is_valid = arm
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    start = np.array([-1.0, 0.3, 0.3, 0.0, 0.0])
    goal = np.array([1.0, 0.3, 0.3, 0.0, 0.0])
    assert is_valid(start) and is_valid(goal)
    assert not all(is_valid(q) for q in dense(np.stack([start, goal]), 0.01))
    motion_valid = dense_motion(is_valid, 0.005)

    times, checks = [], []
    for seed in range(5):
        t0 = time.perf_counter()
        path = plan_free_motion(
            start, goal, lower, upper, is_valid, motion_valid=motion_valid, seed=seed
        )
        times.append(time.perf_counter() - t0)
        assert_path(path, start, goal, is_valid, step=0.005)
        checks.append(
            (path.states_checked, path.motions_checked, path.iterations, len(path.waypoints))
        )
    t0 = time.perf_counter()
    n = 2000
    for _ in range(n):
        is_valid(start)
    per_check = (time.perf_counter() - t0) / n
    print(
        f"\narm: is_valid {per_check * 1e6:.1f} us; per query "
        f"{', '.join(f'{t * 1e3:.0f}' for t in times)} ms; "
        f"(states, motions, iterations, waypoints) {checks}"
    )
