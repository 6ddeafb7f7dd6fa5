"""``swarmplan order`` and the scene's ``[order]`` section."""

from __future__ import annotations

import json

import pytest

from swarmplan.cli import main
from swarmplan.errors import SceneError
from swarmplan.scene import load_scene
from swarmplan.scene.solver_sections import OrderSettings
from tests.helpers import ROBOTS, SCENES

OPTIMUM_MM = 1931.7726


def scene_with(tmp_path, extra: str = "", replace: tuple[str, str] | None = None):
    text = (SCENES / "paper.toml").read_text()
    text = text.replace("../robots/table1_arm.urdf", str(ROBOTS / "table1_arm.urdf"))
    if replace:
        text = text.replace(*replace)
    path = tmp_path / "scene.toml"
    path.write_text(text + "\n" + extra)
    return path


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_exact_json_gives_the_proven_optimum(capsys):
    out = run_json(capsys, "order", str(SCENES / "paper.toml"), "--solver", "exact", "--json")
    assert out["order"][0] == 0 and sorted(out["order"]) == list(range(15))
    assert out["length"] == pytest.approx(OPTIMUM_MM, abs=1e-4)
    assert out["optimal_length"] == out["length"] and out["gap"] == 0.0
    assert out["unit"] == "mm" and out["closed"] is True and out["blocked_pairs"] == 18
    assert out["length"] <= 2122.6391  # the paper's best


def test_maco_json_reports_history_and_gap(capsys):
    out = run_json(
        capsys,
        "order",
        str(SCENES / "paper.toml"),
        "--preset",
        "paper",
        "--groups",
        "3",
        "--iterations",
        "40",
        "--seed",
        "2",
        "--json",
    )
    assert len(out["history"]) == 40 and out["history"][-1] == pytest.approx(out["length"])
    assert out["optimal_length"] == pytest.approx(OPTIMUM_MM, abs=1e-4)
    assert out["gap"] == pytest.approx(out["length"] / out["optimal_length"] - 1)
    assert out["settings"]["groups"] == 3 and out["seed"] == 2


def test_text_output_and_two_opt(capsys):
    assert main(["order", str(SCENES / "paper.toml"), "--solver", "two-opt"]) == 0
    text = capsys.readouterr().out
    assert "18 of 105 pairs blocked" in text and "optimum: 1931.7726 mm" in text


def test_exact_beyond_its_limit_is_exit_2(capsys):
    assert main(["order", str(SCENES / "forest30.toml"), "--solver", "exact"]) == 2
    err = capsys.readouterr().err
    assert "at most 18 targets" in err and err.count("\n") == 1


def test_blocked_scene_is_exit_1_naming_the_target(tmp_path, capsys):
    # A cylinder between target 0 (400, 0, 60) and every other target.
    wall = '[[obstacles]]\nname = "wall"\ntype = "cylinder"\ncenter = [345, 50]\nradius = 40\n'
    wall += "z = [0, 400]\n"
    path = scene_with(tmp_path, replace=("[targets]", wall + "\n[targets]"))
    assert main(["order", str(path)]) == 1
    err = capsys.readouterr().err
    assert "no collision-free tour" in err and "target 0" in err


def test_order_section_sets_the_solver(tmp_path, capsys):
    path = scene_with(tmp_path, '[order]\nsolver = "two-opt"\n')
    assert load_scene(path).order == OrderSettings(solver="two-opt")
    out = run_json(capsys, "order", str(path), "--json")
    assert out["solver"] == "two-opt"
    out = run_json(capsys, "order", str(path), "--solver", "exact", "--json")
    assert out["solver"] == "exact"


def test_order_section_full(tmp_path):
    path = scene_with(
        tmp_path,
        '[order]\nsolver = "maco"\npreset = "paper"\ngroups = 3\nants = 60\n'
        "iterations = 50\nseed = 4\n",
    )
    settings = load_scene(path).order
    maco = settings.maco()
    assert (maco.groups, maco.ants, maco.iterations, settings.seed) == (3, 60, 50, 4)


@pytest.mark.parametrize(
    ("section", "words"),
    [
        ('solver = "genetic"', "order.solver: unknown value 'genetic'"),
        ("groups = 0", "order.groups"),
        ("ants = 10\ngroups = 3", "split evenly"),
        ("iterashuns = 5", "did you mean 'iterations'"),
    ],
)
def test_bad_order_section(tmp_path, section, words):
    path = scene_with(tmp_path, f"[order]\n{section}\n")
    with pytest.raises(SceneError, match=words.replace("(", r"\(")):
        load_scene(path)


@pytest.mark.parametrize("flag", ["--groups", "--ants", "--iterations", "--seed"])
def test_bad_numbers_on_the_command_line(flag, capsys):
    assert main(["order", str(SCENES / "paper.toml"), flag, "-1"]) == 2
    assert flag in capsys.readouterr().err
