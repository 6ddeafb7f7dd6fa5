"""The meshcat viewer without a browser: shapes, server lifecycle, and what reaches the page.

What the page receives is read back from the server's static HTML, which embeds every drawing
command as base64 msgpack; decoding it checks colours, sizes, poses and the animation against
independent references (the scene's numbers, `Robot.fk`'s own chain, hand-built rotations).
"""

from __future__ import annotations

import base64
import json
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import numpy as np
import pytest
import umsgpack

from swarmplan.errors import InputError
from swarmplan.scene import Box, Cylinder, Mesh, Sphere
from swarmplan.viz import (
    COLLIDING_RGB,
    OBSTACLE_RGB,
    ROBOT_RGB,
    TARGET_RGB,
    Viewer,
    animate,
    keyframe_indices,
    load_plan_replay,
    show_plan,
    show_scene,
    show_swarm_points,
    show_tour,
    write_html,
)
from swarmplan.viz.colors import rgb_to_int
from swarmplan.viz.shapes import obstacle_geometry
from tests.paper_data import TABLE2_DEG
from tests.viz.fixture_plan import FIXTURE_ORDER, STEPS, write_fixture_plan


# -- helpers ----------------------------------------------------------------------------------
def decode_commands(html: str) -> list[dict]:
    """The meshcat commands embedded in a static page, in page order."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def by_path(commands: list[dict], kind: str) -> dict[str, dict]:
    return {c["path"]: c for c in commands if c["type"] == kind}


def matrix(command: dict) -> np.ndarray:
    return np.asarray(command["matrix"], dtype=float).reshape(4, 4).T


def object_color(command: dict) -> int:
    return command["object"]["materials"][0]["color"]


def url_answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=2) as response:
            return response.status == 200
    except (urllib.error.URLError, ConnectionError, TimeoutError):
        return False


def listening_addresses(port: int) -> set[str]:
    """Hex local addresses of the sockets listening on ``port`` (Linux ``/proc/net/tcp*``)."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            with open(table, encoding="ascii") as handle:
                lines = handle.read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.rsplit(":", 1)
            if state == "0A" and int(hex_port, 16) == port:
                found.add(address)
    if not found:
        pytest.skip("cannot read listening sockets from /proc/net/tcp")
    return found


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.fixture(scope="module")
def shared_viewer():
    v = Viewer.start()
    try:
        yield v
    finally:
        v.close()
    assert v.server.poll() is not None


@pytest.fixture
def viewer(shared_viewer):
    """The module's viewer with an empty scene (its server is started once per module)."""
    shared_viewer["/"].delete()
    return shared_viewer


@pytest.fixture
def own_viewer():
    v = Viewer.start()
    try:
        yield v
    finally:
        v.close()
    assert v.server.poll() is not None


# -- shapes and colours -------------------------------------------------------------------------
def test_rgb_to_int_packs_bytes():
    assert rgb_to_int(ROBOT_RGB) == 0xFF8C00
    assert rgb_to_int((0.0, 0.0, 1.0)) == 0x0000FF
    assert rgb_to_int((2.0, -1.0, 0.5)) == 0xFF0080


def test_cylinder_axis_is_turned_onto_world_z():
    cyl = Cylinder("c", np.array([0.15, 0.21]), 0.02, 0.0, 0.25)
    shape = obstacle_geometry(cyl)
    lowered = shape.geometry.lower({})
    assert lowered["type"] == "CylinderGeometry"
    assert lowered["height"] == pytest.approx(0.25)
    assert lowered["radiusTop"] == lowered["radiusBottom"] == pytest.approx(0.02)
    # three.js cylinders span local y in [-h/2, h/2]: their ends must land on the z range.
    top = shape.transform @ np.array([0.0, 0.125, 0.0, 1.0])
    bottom = shape.transform @ np.array([0.0, -0.125, 0.0, 1.0])
    np.testing.assert_allclose(top[:3], [0.15, 0.21, 0.25], atol=1e-12)
    np.testing.assert_allclose(bottom[:3], [0.15, 0.21, 0.0], atol=1e-12)
    # A point at the radius along local x stays horizontal.
    rim = shape.transform @ np.array([0.02, 0.0, 0.0, 1.0])
    assert rim[2] == pytest.approx(0.125)


def test_box_and_mesh_use_urdf_rpy():
    rpy = np.array([0.3, -0.7, 1.1])
    expected = rot_z(1.1) @ rot_y(-0.7) @ rot_x(0.3)
    box = obstacle_geometry(Box("b", np.array([0.1, 0.2, 0.3]), np.array([0.4, 0.5, 0.6]), rpy))
    np.testing.assert_allclose(box.transform[:3, :3], expected, atol=1e-12)
    np.testing.assert_allclose(box.transform[:3, 3], [0.1, 0.2, 0.3])
    lowered = box.geometry.lower({})
    assert (lowered["width"], lowered["height"], lowered["depth"]) == (0.4, 0.5, 0.6)
    sphere = obstacle_geometry(Sphere("s", np.array([0.1, -0.2, 0.3]), 0.05))
    assert sphere.geometry.lower({})["radius"] == 0.05
    np.testing.assert_allclose(sphere.transform[:3, :3], np.eye(3))
    np.testing.assert_allclose(sphere.transform[:3, 3], [0.1, -0.2, 0.3])


def test_mesh_vertices_are_scaled(tmp_path):
    import trimesh

    file = tmp_path / "cube.stl"
    trimesh.creation.box(extents=(20.0, 40.0, 60.0)).export(file)
    mesh = Mesh("m", file, 1e-3, np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.0, np.pi / 2]))
    shape = obstacle_geometry(mesh)
    extent = shape.geometry.vertices.max(axis=0) - shape.geometry.vertices.min(axis=0)
    np.testing.assert_allclose(extent, [0.02, 0.04, 0.06], rtol=1e-6)
    assert shape.geometry.faces.shape == (12, 3)
    np.testing.assert_allclose(shape.transform[:3, :3], rot_z(np.pi / 2), atol=1e-12)


def test_keyframe_indices_keep_ends_and_targets():
    np.testing.assert_array_equal(keyframe_indices(5, 10), np.arange(5))
    picked = keyframe_indices(1000, 50, keep=[17, 401, 999])
    assert picked[0] == 0 and picked[-1] == 999
    assert {17, 401}.issubset(set(picked.tolist()))
    assert 50 <= len(picked) <= 53
    assert np.all(np.diff(picked) > 0)
    assert keyframe_indices(0, 10).size == 0


# -- server lifecycle ---------------------------------------------------------------------------
@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_viewer_serves_on_loopback_and_stops(own_viewer):
    viewer = own_viewer
    assert viewer.url.startswith("http://127.0.0.1:")
    assert viewer.zmq_url.startswith("tcp://127.0.0.1:")
    assert url_answers(viewer.url)
    port = int(re.search(r":(\d+)/", viewer.url).group(1))
    assert listening_addresses(port) == {"0100007F"}  # 127.0.0.1 only, not 0.0.0.0 or ::
    viewer.close()
    assert viewer.server.poll() is not None
    assert not url_answers(viewer.url)
    viewer.close()  # idempotent


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_two_viewers_get_different_ports():
    with Viewer.start() as a, Viewer.start() as b:
        assert a.url != b.url and a.zmq_url != b.zmq_url
    assert a.server.poll() is not None and b.server.poll() is not None


def test_connect_to_running_server_and_to_nothing(viewer):
    other = Viewer.connect(viewer.zmq_url)
    try:
        assert other.url == viewer.url
        assert other.server is None
    finally:
        other.close()
    assert viewer.server.poll() is None  # closing a client leaves the server alone
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        free = s.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(InputError, match="no meshcat server answered"):
        Viewer.connect(f"tcp://127.0.0.1:{free}", timeout_s=0.5)
    assert time.monotonic() - start < 5


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_server_stops_when_its_parent_is_killed():
    code = (
        "from swarmplan.viz import Viewer\n"
        "v = Viewer.start()\n"
        "print(v.url, flush=True)\n"
        "import time; time.sleep(60)\n"
    )
    parent = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        url = parent.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:")
        assert url_answers(url)
    finally:
        parent.kill()
        parent.wait(timeout=10)
        parent.stdout.close()
    deadline = time.monotonic() + 10
    while url_answers(url) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not url_answers(url), "the orphaned meshcat server kept running"


# -- what the page receives ---------------------------------------------------------------------
def test_scene_colours_sizes_and_poses(viewer, paper_scene):
    robot = paper_scene.robot
    show_scene(viewer, paper_scene)
    show_tour(viewer, paper_scene, list(range(15)), start_point=robot.fk(paper_scene.start))
    commands = decode_commands(viewer.static_html())
    objects = by_path(commands, "set_object")
    transforms = by_path(commands, "set_transform")

    links = [p for p in objects if p.startswith("/meshcat/swarmplan/robot/visuals/link")]
    assert len(links) == 9
    assert {object_color(objects[p]) for p in links} == {rgb_to_int(ROBOT_RGB)}
    obstacles = sorted(p for p in objects if p.startswith("/meshcat/swarmplan/obstacles/"))
    assert obstacles == [
        "/meshcat/swarmplan/obstacles/0_cylinder_A",
        "/meshcat/swarmplan/obstacles/1_cylinder_B",
    ]
    for path, obstacle in zip(obstacles, paper_scene.obstacles, strict=True):
        assert object_color(objects[path]) == rgb_to_int(OBSTACLE_RGB)
        geometry = objects[path]["object"]["geometries"][0]
        assert geometry["height"] == pytest.approx(obstacle.z_max - obstacle.z_min)
        top = matrix(transforms[path]) @ np.array([0, geometry["height"] / 2, 0, 1])
        np.testing.assert_allclose(top[:3], [*obstacle.center, obstacle.z_max], atol=1e-9)

    # The tool sphere sits at the end-effector frame: compare with Robot.fk's own chain.
    tool = matrix(transforms["/meshcat/swarmplan/robot/visuals/tool_0"])
    np.testing.assert_allclose(tool[:3, 3], robot.fk(paper_scene.start), atol=1e-9)

    spheres = [f"/meshcat/swarmplan/targets/{i}/sphere" for i in range(15)]
    for i, path in enumerate(spheres):
        assert object_color(objects[path]) == rgb_to_int(TARGET_RGB)
        np.testing.assert_allclose(matrix(transforms[path])[:3, 3], paper_scene.targets[i])
    label = objects["/meshcat/swarmplan/targets/7/label"]["object"]
    assert label["object"]["type"] == "Sprite"
    assert label["textures"][0] == {**label["textures"][0], "type": "_text", "text": "7"}

    line = objects["/meshcat/swarmplan/tour/line"]["object"]
    assert line["object"]["type"] == "Line"
    # Closed tour: 16 points, first repeated at the end.
    assert "/meshcat/swarmplan/tour/approach" in objects
    # The whole tree is shifted so the scene centre is the page origin (the camera pivot).
    shift = matrix(transforms["/meshcat/swarmplan"])
    np.testing.assert_allclose(shift[:3, :3], np.eye(3))
    center = -shift[:3, 3]
    lo = np.minimum(paper_scene.targets.min(axis=0), 0.0)
    hi = paper_scene.targets.max(axis=0)
    assert np.all(center > lo - 0.1) and np.all(center < hi)
    properties = [c for c in commands if c["type"] == "set_property"]
    assert {
        "path": "/Grid",
        "property": "visible",
        "value": False,
        "type": "set_property",
    } in properties


def test_animation_keyframes_follow_fk(viewer, paper_scene):
    robot = paper_scene.robot
    waypoints = np.linspace(np.deg2rad(TABLE2_DEG[0]), np.deg2rad(TABLE2_DEG[3]), 25)
    summary = animate(viewer, robot, waypoints, fps=10.0)
    assert (summary.frames, summary.fps) == (25, 10.0)
    assert summary.duration_s == pytest.approx(2.4)
    commands = decode_commands(viewer.static_html())
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in command["animations"]}
    assert len(clips) == len(robot.visual_model.geometryObjects)
    tool = clips["/meshcat/swarmplan/robot/visuals/tool_0"]
    assert tool["fps"] == 10.0
    tracks = {t["name"]: t for t in tool["tracks"]}
    positions = tracks[".position"]["keys"]
    assert [k["time"] for k in positions] == list(range(25))
    expected = robot.fk_batch(waypoints)
    got = np.array([k["value"] for k in positions])
    np.testing.assert_allclose(got, expected, atol=1e-9)
    assert tracks[".quaternion"]["type"] == "quaternion"
    with pytest.raises(InputError, match="shape"):
        animate(viewer, robot, waypoints[:, :3])


def test_live_points_replace_each_other(viewer):
    rng = np.random.default_rng(3)
    show_swarm_points(viewer, rng.uniform(size=(40, 3)))
    show_swarm_points(viewer, rng.uniform(size=(7, 3)))
    objects = by_path(decode_commands(viewer.static_html()), "set_object")
    cloud = objects["/meshcat/swarmplan/live/swarm"]["object"]
    assert cloud["object"]["type"] == "Points"
    position = cloud["geometries"][0]["data"]["attributes"]["position"]
    assert position["itemSize"] == 3 and len(position["array"].data) == 7 * 3 * 4


def test_live_progress_is_throttled_and_flushed(viewer, paper_scene):
    from swarmplan.viz import LiveProgress

    now = [0.0]
    live = LiveProgress(viewer, paper_scene, min_interval_s=0.1, clock=lambda: now[0])
    rng = np.random.default_rng(5)
    last_q = None
    for step in range(50):  # 50 reports 10 ms apart: 0.5 s → 5 sends of each kind
        now[0] = 0.01 * step
        live.tour(rng.permutation(15))
        last_q = rng.uniform(-1, 1, size=(20, paper_scene.robot.nq))
        live.swarm_configurations(last_q)
    assert live.sent == {"tour": 5, "swarm": 5}
    live.flush()
    assert live.sent == {"tour": 6, "swarm": 6}
    objects = by_path(decode_commands(viewer.static_html()), "set_object")
    cloud = objects["/meshcat/swarmplan/live/swarm"]["object"]["geometries"][0]
    sent = np.frombuffer(cloud["data"]["attributes"]["position"]["array"].data, dtype=np.float32)
    expected = paper_scene.robot.fk_batch(last_q)  # the flushed, latest swarm
    np.testing.assert_allclose(sent.reshape(-1, 3), expected, atol=1e-6)  # x, y, z interleaved
    assert "/meshcat/swarmplan/live/tour/line" in objects
    live.clear()
    objects = by_path(decode_commands(viewer.static_html()), "set_object")
    assert not any(p.startswith("/meshcat/swarmplan/live") for p in objects)


def test_plan_replay_marks_colliding_motions(viewer, tmp_path):
    replay = load_plan_replay(write_fixture_plan(tmp_path))
    summary = show_plan(viewer, replay, fps=20.0)
    assert summary.frames == len(FIXTURE_ORDER) * STEPS - 2
    html = viewer.static_html()
    commands = decode_commands(html)
    objects = by_path(commands, "set_object")
    collisions = sorted(p for p in objects if p.startswith("/meshcat/swarmplan/collisions/"))
    # Motion 2 collides: a red line and a wider band of red points (WebGL lines are 1 px).
    assert collisions == [
        "/meshcat/swarmplan/collisions/2/band",
        "/meshcat/swarmplan/collisions/2/line",
    ]
    line = objects["/meshcat/swarmplan/collisions/2/line"]
    assert object_color(line) == rgb_to_int(COLLIDING_RGB)
    band = objects["/meshcat/swarmplan/collisions/2/band"]["object"]
    tour_line = objects["/meshcat/swarmplan/tour/line"]
    assert band["materials"][0]["size"] > 0 and "size" not in tour_line["object"]["materials"][0]
    # The start configuration is marked (a cube at the start's end-effector point and a label).
    marker = by_path(commands, "set_transform")["/meshcat/swarmplan/tour/start/marker"]
    np.testing.assert_allclose(
        matrix(marker)[:3, 3], replay.scene.robot.fk(replay.start), atol=1e-6
    )
    assert "/meshcat/swarmplan/tour/start/label" in objects
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    tool = {a["path"]: a["clip"] for a in command["animations"]}[
        "/meshcat/swarmplan/robot/visuals/tool_0"
    ]
    keys = {t["name"]: t for t in tool["tracks"]}[".position"]["keys"]
    np.testing.assert_allclose(
        keys[-1]["value"], replay.scene.robot.fk(np.deg2rad(TABLE2_DEG[2])), atol=1e-9
    )
    # Thinning keeps every target configuration.
    thin = show_plan(viewer, replay, max_frames=5)
    assert thin.frames == 5 + 2  # 5 spread keyframes plus the 2 inner motion ends
    out = write_html(viewer, tmp_path / "sub" / "page.html")
    assert out.stat().st_size > 100_000  # the viewer script is embedded


def test_free_motions_draw_their_end_effector_path(viewer, tmp_path):
    """A free motion's end-effector path (its joint-space lines through FK, not the straight
    tour segment) is drawn in its own colour; line motions get none."""
    import json

    from swarmplan.viz.colors import FREE_RGB

    path = write_fixture_plan(tmp_path, plan_options={"colliding": ()})
    plan = json.loads(path.read_text())
    plan["motions"][1]["kind"] = "free"
    plan["motions"][1]["waypoints_deg"] = plan["motions"][1]["waypoints_deg"][::5]  # 2 lines
    path.write_text(json.dumps(plan))
    replay = load_plan_replay(path)
    assert [m.kind for m in replay.motions] == ["line", "free", "line"]
    show_plan(viewer, replay)
    objects = by_path(decode_commands(viewer.static_html()), "set_object")
    drawn = sorted(p for p in objects if p.startswith("/meshcat/swarmplan/free/"))
    assert drawn == ["/meshcat/swarmplan/free/1"]
    line = objects["/meshcat/swarmplan/free/1"]
    assert object_color(line) == rgb_to_int(FREE_RGB)
    W = replay.motions[1].waypoints
    middle = replay.scene.robot.fk(0.5 * (W[0] + W[1]))  # a point between two waypoints
    position = line["object"]["geometries"][0]["data"]["attributes"]["position"]
    points = np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3)
    assert len(points) == 2 * 16 + 1
    np.testing.assert_allclose(points[8], middle, atol=1e-6)
    plan["motions"][1]["kind"] = "teleport"
    path.write_text(json.dumps(plan))
    with pytest.raises(InputError, match="kind"):
        load_plan_replay(path)


def write_timed_fixture(tmp_path, cycle_s: float = 2.0):
    """The fixture plan with a trajectory.csv: its joined waypoints at constant speed in time."""
    from swarmplan.viz import load_plan_replay

    plan = write_fixture_plan(tmp_path)
    waypoints, _ = load_plan_replay(plan).waypoints()
    t = np.linspace(0.0, cycle_s, len(waypoints))
    header = "t_s,motion," + ",".join(f"q_joint{j}_deg" for j in range(1, 6))
    rows = [
        ",".join([f"{ti:.6f}", "0", *(f"{v:.9f}" for v in np.rad2deg(q))])
        for ti, q in zip(t, waypoints, strict=True)
    ]
    (tmp_path / "trajectory.csv").write_text("\n".join([header, *rows]) + "\n")
    data = json.loads(plan.read_text())
    data["cycle_time_s"] = cycle_s
    data["trajectory"] = {"file": "trajectory.csv", "cycle_time_s": cycle_s}
    plan.write_text(json.dumps(data))
    return plan, t, waypoints


@pytest.mark.parametrize(("speed", "frames"), [(1.0, 21), (0.5, 41)])
def test_timed_plan_plays_in_real_time(viewer, tmp_path, speed, frames):
    plan, t, waypoints = write_timed_fixture(tmp_path)
    replay = load_plan_replay(plan)
    assert replay.cycle_time_s == 2.0 and replay.trajectory is not None
    summary = show_plan(viewer, replay, fps=10.0, speed=speed)
    # 2 s of trajectory at `speed`: 2 / speed s of playback, 10 keyframes a second
    assert (summary.frames, summary.fps, summary.speed) == (frames, 10.0, speed)
    assert summary.duration_s == pytest.approx(2.0 / speed)
    commands = decode_commands(viewer.static_html())
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    tool = {a["path"]: a["clip"] for a in command["animations"]}[
        "/meshcat/swarmplan/robot/visuals/tool_0"
    ]
    keys = {k["name"]: k for k in tool["tracks"]}[".position"]["keys"]
    robot = replay.scene.robot
    # keyframe k shows the trajectory at t = k · speed / fps (linear between the csv's rows)
    for k in (0, 7, frames - 1):
        at = min(k * speed / 10.0, 2.0)
        q = np.array([np.interp(at, t, waypoints[:, j]) for j in range(5)])
        np.testing.assert_allclose(keys[k]["value"], robot.fk(q), atol=1e-6)
    # a long trajectory gets fewer keyframes per second, not a shorter playback
    thin = show_plan(viewer, replay, fps=10.0, max_frames=5, speed=speed)
    assert thin.frames == 5 and thin.duration_s == pytest.approx(2.0 / speed)


@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_view_prints_the_cycle_time_and_rejects_a_bad_speed(tmp_path, capsys):
    from swarmplan.cli import main

    plan, _, _ = write_timed_fixture(tmp_path, cycle_s=3.5)
    page = tmp_path / "view.html"
    assert main(["view", str(plan), "--html", str(page), "--speed", "0.5"]) == 0
    out, err = capsys.readouterr()
    assert "cycle time 3.500 s" in out
    assert "7.0 s at 30 fps, 0.5 × real time" in err
    assert main(["view", str(plan), "--speed", "0"]) == 2
    assert "--speed: expected a positive number" in capsys.readouterr().err


# -- the command ------------------------------------------------------------------------------
@pytest.mark.slow  # more than 5 s (fast-tier durations, 2026-12-21)
def test_view_command_writes_html(tmp_path, capsys):
    from swarmplan.cli import main

    plan = write_fixture_plan(tmp_path)
    page = tmp_path / "view.html"
    assert main(["view", str(plan), "--html", str(page), "--fps", "15"]) == 0
    out, err = capsys.readouterr()
    # The command's own server ends when it exits: its URL would be dead, so it is not shown.
    assert "meshcat: http" not in out
    assert f"wrote {page}" in out
    assert "34 keyframes" in err
    commands = decode_commands(page.read_text(encoding="utf-8"))
    assert sum(c["type"] == "set_animation" for c in commands) == 1


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["view", "nope.json"], "nope.json: plan file not found"),
        (["view", "PLAN", "--fps", "0"], "--fps: expected a positive number"),
        (["view", "PLAN", "--max-frames", "1"], "--max-frames: expected at least 2"),
    ],
)
def test_view_command_bad_input_exits_2(tmp_path, capsys, argv, fragment):
    from swarmplan.cli import main

    plan = write_fixture_plan(tmp_path)
    argv = [str(plan) if a == "PLAN" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("swarmplan view: error: ") and fragment in err
    assert "\n" not in err
