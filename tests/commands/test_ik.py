"""The ``swarmplan ik`` command and the scene's ``[ik]`` section."""

from __future__ import annotations

import copy
import json
import tomllib

import numpy as np
import pytest

from swarmplan.cli import main
from swarmplan.errors import SceneError
from swarmplan.ik import DLSSettings, PSOSettings, QPSOSettings
from swarmplan.scene import load_scene
from swarmplan.scene.solver_sections import IKSettings
from tests.helpers import ROBOTS, SCENES
from tests.toml_writer import dumps

PAPER = tomllib.loads((SCENES / "paper.toml").read_text())
PAPER["robot"]["urdf"] = str(ROBOTS / "table1_arm.urdf")


def _scene(tmp_path, edit=None):
    doc = copy.deepcopy(PAPER)
    if edit:
        edit(doc)
    path = tmp_path / "scene.toml"
    path.write_text(dumps(doc))
    return path


def _run(capsys, *argv):
    code = main(["ik", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_lists_every_target_in_the_given_order(capsys):
    code, out, err = _run(capsys, SCENES / "paper.toml", "--order", "3,0,7", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["unit"] == "mm" and doc["order"] == [3, 0, 7]
    assert [t["index"] for t in doc["targets"]] == [3, 0, 7]
    first = doc["targets"][0]
    assert set(first) >= {
        "index",
        "position",
        "q_deg",
        "reached",
        "error",
        "movement_deg",
        "unreachable",
    }
    assert first["position"] == [67.0, 87.0, 181.0]
    assert np.allclose(first["reached"], first["position"], atol=1e-6)
    assert all(t["error"] <= 1e-6 and not t["unreachable"] for t in doc["targets"])
    total = sum(t["movement_deg"] for t in doc["targets"])
    assert doc["total_movement_deg"] == pytest.approx(total)
    # q_deg is the configuration: FK of it is the reached position
    scene = load_scene(SCENES / "paper.toml")
    q = np.deg2rad(first["q_deg"])
    assert np.allclose(scene.robot.fk(q) * 1e3, first["reached"], atol=1e-9)


def test_file_order_text_output_and_csv(capsys, tmp_path):
    code, out, err = _run(
        capsys, SCENES / "paper.toml", "--preset", "fast", "--solver", "pso", "--csv", tmp_path
    )
    assert code == 0, err
    assert "Initial" in out and "total movement" in out and "solver pso" in out
    assert (tmp_path / "table2.csv").read_text().startswith("No.,target,θ1 (deg)")
    assert len((tmp_path / "table3.csv").read_text().splitlines()) == 16


def test_unreachable_target_exits_1_and_json_lists_every_target(capsys, tmp_path):
    def edit(doc):
        doc["targets"]["points"].insert(1, [2000, 0, 60])
        doc["ik"] = {"preset": "fast", "restarts": 3}

    path = _scene(tmp_path, edit)
    code, out, err = _run(capsys, path, "--order", "0,1,2", "--json")
    assert code == 1
    doc = json.loads(out)
    assert [t["unreachable"] for t in doc["targets"]] == [False, True, False]
    assert doc["targets"][1]["error"] == pytest.approx(1570.0, abs=1e-3)
    assert "target 1" in err and "unreachable" in err


def test_tour_order_runs_the_ordering_first(capsys):
    code, out, err = _run(
        capsys, SCENES / "paper.toml", "--order", "tour", "--preset", "fast", "--json"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert sorted(doc["order"]) == list(range(15)) and doc["order"][0] == 0
    assert all(t["error"] <= 1e-6 for t in doc["targets"])


@pytest.mark.parametrize(
    ("order", "message"),
    [
        ("0,15", "target index 15 out of range: the scene has 15 targets"),
        ("0,1,1", "target index 1 appears twice"),
        ("a,b", "'a' is not a target index"),
        (",", "expected 'file', 'tour' or target indices"),
    ],
)
def test_bad_order_exits_2_with_one_line(capsys, order, message):
    code, out, err = _run(capsys, SCENES / "paper.toml", "--order", order, "--json")
    assert code == 2 and out == ""
    assert message in err and len(err.strip().splitlines()) == 1


def test_ik_section_sets_the_defaults(tmp_path):
    def edit(doc):
        doc["ik"] = {
            "solver": "pso",
            "preset": "fast",
            "particles": 12,
            "movement_norm": "l2",
            "joint_weights": [1, 2, 3, 4, 5],
            "tolerance": 1e-5,
            "seed": 4,
        }

    settings = load_scene(_scene(tmp_path, edit)).ik
    assert isinstance(settings, IKSettings)
    assert settings.solver == "pso" and settings.movement_norm == "l2" and settings.seed == 4
    assert settings.tolerance == pytest.approx(1e-8)  # 1e-5 mm in metres
    assert settings.joint_weights == (1, 2, 3, 4, 5)
    solver = settings.solver_settings()
    assert isinstance(solver, PSOSettings) and solver.particles == 12
    assert solver.iterations == PSOSettings.fast().iterations
    default = load_scene(SCENES / "paper.toml").ik
    assert default.tolerance == pytest.approx(1e-9)
    assert isinstance(default.solver_settings(), QPSOSettings)
    assert default.solver_settings().particles == 100
    assert isinstance(IKSettings(solver="dls").solver_settings(), DLSSettings)


@pytest.mark.parametrize(
    ("section", "message"),
    [
        ({"solver": "ga"}, "ik.solver: unknown value 'ga'"),
        ({"particles": 0}, "ik.particles"),
        ({"joint_weights": [1, -1, 1, 1, 1]}, "ik.joint_weights[1]: expected a number >= 0"),
        ({"tolerence": 1e-6}, "ik.tolerence: unknown key; did you mean 'tolerance'?"),
    ],
)
def test_bad_ik_section_is_one_scene_error(tmp_path, section, message):
    path = _scene(tmp_path, lambda d: d.update(ik=section))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert message in str(info.value)


def test_joint_weights_of_the_wrong_length_exit_2(capsys, tmp_path):
    path = _scene(tmp_path, lambda d: d.update(ik={"joint_weights": [1, 2]}))
    code, _, err = _run(capsys, path)
    assert code == 2 and "joint_weights" in err
