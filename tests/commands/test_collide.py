"""`swarmplan collide`: the report, its JSON, and bad input exiting 2 with one line."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from swarmplan.cli import main
from swarmplan.planner.world import scene_distance_matrix
from swarmplan.scene import load_scene
from tests import helpers, toml_writer
from tests.helpers import ROBOTS, SCENES
from tests.paper_data import PAPER_BLOCKED

DATA = helpers.DATA / "collision"


def scene_doc(obstacles, targets=None, collision=None):
    doc = {
        "name": "t",
        "units": "mm",
        "robot": {"urdf": str(ROBOTS / "table1_arm.urdf"), "ee_frame": "tool",
                  "start": [-80, 30, -30, -45, -80]},
        "targets": {"points": targets or [[400, 0, 60], [265, 52, 115], [150, 150, 150]]},
        "obstacles": obstacles,
    }  # fmt: skip
    if collision:
        doc["collision"] = collision
    return doc


def write(tmp_path, doc, name="scene.toml"):
    path = tmp_path / name
    path.write_text(toml_writer.dumps(doc))
    return str(path)


def run_json(capsys, path):
    code = main(["collide", path, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_paper_scene_json(capsys):
    code, out = run_json(capsys, str(SCENES / "paper.toml"))
    assert code == 0
    assert out["pairs"] == 105 and out["targets"] == 15 and out["unit"] == "mm"
    assert [tuple(p) for p in out["blocked"]] == PAPER_BLOCKED
    assert out["margin"] == 0 and out["link_margin"] == pytest.approx(5.0)
    details = {tuple(d["pair"]): d for d in out["blocked_details"]}
    assert set(details[(1, 5)]["obstacles"]) == {"cylinder A", "cylinder B"}
    assert all(d["clearance"] <= 0 for d in details.values())
    # Target 2 (150, 150, 150) is 60 mm from cylinder A's axis: 40 mm clearance.
    t2 = out["target_clearance"][2]
    assert t2["obstacle"] == "cylinder A" and t2["clearance"] == pytest.approx(40.0, abs=1e-6)
    assert out["start"]["clear"] and out["start"]["clearance"] > 100 and out["problems"] == []


def test_paper_scene_table(capsys):
    assert main(["collide", str(SCENES / "paper.toml")]) == 0
    text = capsys.readouterr().out
    assert "18 of 105 target pairs blocked" in text
    assert re.search(r"1\s+5\s+cylinder A, cylinder B", text)
    assert "whole arm at start: clear" in text


def test_margin_from_the_scene(tmp_path, capsys):
    # One segment passing 30 mm beside a cylinder: blocked only with a 30+ mm margin.
    cyl = {"type": "cylinder", "name": "post", "center": [200, 50], "radius": 20, "z": [0, 300]}
    targets = [[100, 0, 100], [300, 0, 100]]
    for margin, blocked in [(0, []), (29.9, []), (30.5, [[0, 1]])]:
        path = write(tmp_path, scene_doc([cyl], targets, {"margin": margin}))
        code, out = run_json(capsys, path)
        assert code == 0 and out["blocked"] == blocked


def test_mesh_obstacle(tmp_path, capsys):
    # The STL box 40 x 60 x 80 mm at (200, -100, 40): x 180..220, y -130..-70, z 0..80.
    mesh = {"type": "mesh", "name": "crate", "file": str(DATA / "box_40x60x80mm.stl"),
            "position": [200, -100, 40]}  # fmt: skip
    targets = [[200, -100, 150], [200, 100, 60], [200, -100, 95]]
    code, out = run_json(capsys, write(tmp_path, scene_doc([mesh], targets)))
    assert code == 0 and out["blocked"] == []
    assert [t["clearance"] for t in out["target_clearance"]] == pytest.approx(
        [70.0, 170.0, 15.0], abs=1e-6
    )
    # Segment 1→2 passes the lid's edge (y = -70, z = 80) at 1950 / √41225 mm, in the yz plane.
    expected = 1950 / np.sqrt(200**2 + 35**2)
    path = write(tmp_path, scene_doc([mesh], targets, {"margin": 9.6}))
    scene = load_scene(path)
    dm = scene_distance_matrix(scene)
    assert dm.min_distance[1, 2] * 1e3 == pytest.approx(expected, abs=1e-6)
    assert dm.blocked == []
    path = write(tmp_path, scene_doc([mesh], targets, {"margin": 9.61}))
    assert run_json(capsys, path)[1]["blocked"] == [[1, 2]]


def one_line_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("swarmplan collide: error: ")
    return code, err


def test_file_that_is_not_a_mesh_exits_2(tmp_path, capsys):
    mesh = {"type": "mesh", "file": str(DATA / "not_a_mesh.stl")}
    cyl = {"type": "cylinder", "center": [0, 300], "radius": 20, "z": [0, 100]}
    code, err = one_line_error(capsys, ["collide", write(tmp_path, scene_doc([cyl, mesh]))])
    assert code == 2 and "obstacles[1].file" in err and "not_a_mesh.stl" in err


def test_missing_mesh_exits_2(tmp_path, capsys):
    mesh = {"type": "mesh", "file": "nowhere.stl"}
    code, err = one_line_error(capsys, ["collide", write(tmp_path, scene_doc([mesh]))])
    assert code == 2 and "obstacles[0]" in err and "nowhere.stl" in err


def test_zero_size_box_exits_2(tmp_path, capsys):
    box = {"type": "box", "center": [0, 300, 50], "size": [10, 0, 10]}
    code, err = one_line_error(capsys, ["collide", write(tmp_path, scene_doc([box]))])
    assert code == 2 and "obstacles[0]" in err and "size" in err


@pytest.mark.parametrize(
    ("target", "margin", "words"),
    [([150, 210, 100], 0, "inside"), ([175, 210, 100], 10, "within the collision margin")],
)
def test_target_in_obstacle_exits_2(tmp_path, capsys, target, margin, words):
    cyl = {"type": "cylinder", "name": "cylinder A", "center": [150, 210], "radius": 20,
           "z": [0, 250]}  # fmt: skip
    targets = [[400, 0, 60], target]
    path = write(tmp_path, scene_doc([cyl], targets, {"margin": margin}))
    code, err = one_line_error(capsys, ["collide", path])
    assert code == 2
    assert "target 1" in err and "'cylinder A'" in err and words in err
    assert "targets.points[1]" in err


@pytest.mark.slow
def test_as_a_script():
    out = subprocess.run(
        [sys.executable, "-m", "swarmplan.cli", "collide", str(SCENES / "paper.toml"), "--json"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert out.returncode == 0 and json.loads(out.stdout)["pairs"] == 105
