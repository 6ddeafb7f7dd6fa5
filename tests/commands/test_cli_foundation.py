"""The foundation commands urdf, check and fk, in-process through `main` and as a script."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from swarmplan.cli import main
from tests.helpers import ROBOTS, SCENES
from tests.paper_data import TABLE2_DEG, TABLE3_ACTUAL_MM


def test_fk_acceptance_command(capsys):
    code = main(
        [
            "fk",
            str(SCENES / "paper.toml"),
            "--deg",
            "0",
            "13.492",
            "-11.141",
            "-11.045",
            "-49.557",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["unit"] == "mm"
    assert np.max(np.abs(np.array(out["position"]) - [400.0, 0.0, 59.997])) < 0.005


@pytest.mark.parametrize("source", ["scene", "urdf", "dh"])
def test_fk_every_robot_source_agrees(source, capsys):
    spec = {
        "scene": SCENES / "paper.toml",
        "urdf": ROBOTS / "table1_arm.urdf",
        "dh": ROBOTS / "table1_arm.toml",
    }[source]
    row = TABLE2_DEG[6]
    assert main(["fk", str(spec), "--deg", *map(str, row), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert np.max(np.abs(np.array(out["position"]) - TABLE3_ACTUAL_MM[6])) < 0.005


def test_fk_example_robot_data_and_frame(capsys):
    assert (
        main(["fk", "ur5", "--deg", "0", "0", "0", "0", "0", "0", "--frame", "tool0", "--json"])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    from swarmplan.robot import Robot

    expected = Robot.load("ur5").fk(np.zeros(6), "tool0") * 1e3
    assert np.allclose(out["position"], expected, atol=1e-9)


def test_fk_wrong_number_of_values(capsys):
    assert main(["fk", "ur5", "--deg", "0", "0"]) == 2
    err = capsys.readouterr().err
    assert "expected 6 finite joint values" in err and "shoulder_pan_joint" in err


def test_fk_unknown_frame(capsys):
    assert main(["fk", "ur5", "--deg", *["0"] * 6, "--frame", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "unknown frame 'nope'" in err and "tool0" in err


def test_fk_unknown_robot(capsys):
    assert main(["fk", "ur9", "--deg", "0"]) == 2
    assert "unknown example-robot-data robot 'ur9'" in capsys.readouterr().err


def test_check_json_summary(capsys):
    assert main(["check", str(SCENES / "paper.toml"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert [j["name"] for j in info["joints"]] == [f"joint{i}" for i in range(1, 6)]
    assert info["joints"][1]["lower"] == pytest.approx(0.0)
    assert info["joints"][1]["upper"] == pytest.approx(150.0)
    assert len(info["targets"]) == 15 and len(info["obstacles"]) == 2


def test_check_text_summary(capsys):
    assert main(["check", str(SCENES / "paper.toml")]) == 0
    out = capsys.readouterr().out
    assert "15 targets" in out and "cylinder A" in out and "joint5" in out


def test_urdf_command_writes_the_committed_file(tmp_path, capsys):
    out = tmp_path / "arm.urdf"
    assert main(["urdf", str(ROBOTS / "table1_arm.toml"), "-o", str(out)]) == 0
    assert out.read_text() == (ROBOTS / "table1_arm.urdf").read_text()


@pytest.mark.slow
def test_console_script_runs_and_exits_2_on_bad_input(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 1\n")
    run = subprocess.run(
        [sys.executable, "-m", "swarmplan.cli", "check", str(bad)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for command in ("urdf", "check", "fk"):
        assert command in out


def test_unwritable_output_is_one_line_exit_2(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("not a folder")
    assert main(["urdf", str(ROBOTS / "table1_arm.toml"), "-o", str(target / "arm.urdf")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "arm.urdf" in err
    assert main(["plan", str(SCENES / "paper.toml"), "--out", str(target / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--out" in err


def test_negative_seed_is_bad_input(capsys):
    assert main(["plan", str(SCENES / "paper.toml"), "--seed", "-1"]) == 2
    assert "--seed" in capsys.readouterr().err
