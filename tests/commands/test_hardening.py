"""Issue 13: bad inputs are one line and exit 2 (or handled safely), outputs atomic, JSON strict.

Each test names the item of the issue it covers. Scenes are built from a small valid scene
(the Table-1 arm, three or four targets) with one field changed; fixture files that are not
scenes (URDFs, DH tables, study files) live in ``tests/data/bad/``.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from swarmplan.cli import main
from tests import toml_writer
from tests.commands.small_scene import BASE, plan_one_target, write_scene
from tests.helpers import DATA, SCENES

BAD = DATA / "bad"


def strict_loads(text: str):
    """json.loads that fails on NaN/Infinity (what other languages' parsers do)."""

    def refuse(constant: str):
        raise ValueError(f"non-standard JSON constant {constant}")

    return json.loads(text, parse_constant=refuse)


def run_cli(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line(err: str, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def set_path(doc: dict, dotted: str, value) -> None:
    keys = dotted.split(".")
    for key in keys[:-1]:
        doc = doc.setdefault(key, {})
    doc[keys[-1]] = value


# -- item 1: a solver's tour must be a permutation ---------------------------------------------
def test_item1_many_groups_still_give_a_tour(tmp_path, capsys):
    scene = write_scene(tmp_path, lambda d: d["targets"]["points"].append([250, 150, 80]))
    code, out, _ = run_cli(
        capsys,
        ["order", scene, "--groups", "3000", "--ants", "3000", "--iterations", "3", "--json"],
    )
    doc = strict_loads(out)
    assert code == 0 and sorted(doc["order"]) == [0, 1, 2, 3]
    assert doc["length"] == pytest.approx(doc["optimal_length"])


def test_item1_a_tour_that_skips_targets_is_never_used(tmp_path, capsys, monkeypatch):
    import swarmplan.planner.ordering as ordering

    real = ordering.solve_maco

    def broken(problem, *args, **kwargs):
        result = real(problem, *args, **kwargs)
        object.__setattr__(result, "order", np.zeros(problem.n, dtype=int))
        return result

    monkeypatch.setattr(ordering, "solve_maco", broken)
    code, out, err = run_cli(capsys, ["order", write_scene(tmp_path)])
    assert code == 1 and out == ""
    assert_one_line(err, "maco tour [0 0 0]", "not a visit of each of the 3 targets")


# -- item 2: locked values ---------------------------------------------------------------------
def test_item2_locked_value_outside_limits(tmp_path, capsys):
    scene = write_scene(tmp_path, lambda d: d["robot"].update(locked={"joint1": 1000}))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(
        err,
        "robot.locked.joint1",
        "1000 deg is outside the limits of joint 'joint1' [-180, 180] deg",
    )


def test_item2_check_json_prints_locked_values_in_file_units(capsys):
    code, out, _ = run_cli(capsys, ["check", SCENES / "panda_shelf.toml", "--json"])
    locked = strict_loads(out)["robot"]["locked"]
    assert code == 0 and locked["panda_finger_joint1"] == pytest.approx(20.0)  # mm, not 0.02 m


# -- item 3: URDF joints Pinocchio would load wrong --------------------------------------------
@pytest.mark.parametrize(
    ("urdf", "fragments"),
    [
        ("mimic.urdf", ["joint 'j2' mimics joint 'j1'", "lock it"]),
        ("zero_axis.urdf", ["joint 'j2' (revolute) has axis 0 0 0"]),
    ],
)
def test_item3_mimic_and_zero_axis_are_refused(tmp_path, capsys, urdf, fragments):
    def change(d):
        d["robot"] = {"urdf": str(BAD / urdf), "ee_frame": "tool", "start": [0, 0]}
        d["targets"]["points"] = [[0.1, 0, 0.1], [0, 0.1, 0.1]]

    code, _, err = run_cli(capsys, ["check", write_scene(tmp_path, change)])
    assert code == 2
    assert_one_line(err, urdf, *fragments)


# -- item 4: absurd coordinates -----------------------------------------------------------------
@pytest.mark.parametrize(
    ("units", "value", "fragment"),
    [("mm", 1e300, "1e+300 mm is beyond the 1000 m"), ("m", 1e308, "1e+308 m is beyond")],
)
def test_item4_coordinates_are_bounded(tmp_path, capsys, units, value, fragment):
    def change(d):
        d["units"] = units
        d["targets"]["points"][1] = [value, 0, 0]

    code, _, err = run_cli(capsys, ["check", write_scene(tmp_path, change)])
    assert code == 2
    assert_one_line(err, "targets.points[1][0]", fragment)


# -- items 5, 6, 10: one target, no obstacles, an evil name: strict JSON under out/ -------------
def test_items5_6_10_one_target_plan_is_strict_json_under_out(tmp_path, capsys, monkeypatch):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)

    def change(d):
        d["name"] = "../../escaped"
        d["targets"]["points"] = [[400, 0, 60]]

    scene = write_scene(tmp_path, change)
    code, out, err = run_cli(capsys, ["plan", scene, "--json"])
    assert code == 0 and err == ""
    doc = strict_loads(out)  # no Infinity: no obstacle means clearance null
    assert doc["targets"][0]["clearance"] is None and doc["tour"]["order"] == [0]
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert written == [
        "scene.toml",
        *(
            f"work/out/escaped/{f}"
            for f in sorted(
                [
                    "ik_convergence.png",
                    "joints.csv",
                    "order_convergence.png",
                    "plan.json",
                    "positions.csv",
                    "trajectory.csv",
                    "trajectory.png",
                ]
            )
        ),
    ]
    strict_loads((work / "out/escaped/plan.json").read_text())


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["view", "PLAN", "--fps", "inf"], "--fps: expected a finite number"),
        (["plan", "SCENE", "--link-margin", "inf"], "--link-margin: expected a finite number"),
        (["plan", "SCENE", "--link-margin", "nan"], "--link-margin: expected a finite number"),
        (["plan", "SCENE", "--no-wait"], "--no-wait only applies with --viz"),
    ],
)
def test_item5_20_non_finite_and_pointless_options(tmp_path, capsys, argv, fragment):
    scene = write_scene(tmp_path)
    argv = [scene if a == "SCENE" else tmp_path / "plan.json" if a == "PLAN" else a for a in argv]
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert_one_line(err, fragment)


def test_item6_default_folder_never_leaves_out():
    from swarmplan.commands.common import default_out_dir

    class Named:
        def __init__(self, name, path="s.toml"):
            self.name, self.path = name, path

    assert default_out_dir(Named("../../x")) == Path("out/x")
    assert default_out_dir(Named("/etc/passwd")) == Path("out/etc_passwd")
    assert default_out_dir(Named("..", "dir/my scene.toml")) == Path("out/my_scene")
    assert default_out_dir(Named("paper")) == Path("out/paper")


# -- item 7: atomic outputs --------------------------------------------------------------------
@pytest.fixture(scope="module")
def one_target_plan(tmp_path_factory):
    return plan_one_target(tmp_path_factory.mktemp("plan"))


def test_item7_failed_write_keeps_the_earlier_plan(tmp_path, one_target_plan, monkeypatch):
    import swarmplan.planner.report.plan_json as report

    out = tmp_path / "out"
    report.write_plan(one_target_plan, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def half_written(plan, path):  # writes part of the figure, then the file-size limit hits
        Path(path).write_bytes(b"\x89PNG partial")
        raise OSError(errno.EFBIG, "File too large")

    monkeypatch.setattr(report, "_plot_ik", half_written)
    with pytest.raises(OSError) as info:
        report.write_plan(one_target_plan, out)
    assert info.value.filename == str(out / "ik_convergence.png")  # names the file
    after = {p.name: p.read_bytes() for p in out.iterdir()}
    assert after == before  # nothing replaced, no temporary file left
    strict_loads(after["plan.json"].decode())


def test_item7_write_failure_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch):
    import swarmplan.io.files as files

    real = files.stage

    def full_disk(path, write):
        if path.name == "joints.csv":
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, write)

    monkeypatch.setattr(files, "stage", full_disk)
    scene = write_scene(tmp_path, lambda d: d["targets"].update(points=[[400, 0, 60]]))
    code, _, err = run_cli(capsys, ["plan", scene, "--out", tmp_path / "o"])
    assert code == 2
    assert_one_line(err, "joints.csv: No space left on device")
    assert not (tmp_path / "o" / "plan.json").exists()


# -- item 9: crashes on huge, deep or endless input ---------------------------------------------
@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            '[[obstacles]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 1' + "0" * 400,
            "obstacles[0].radius: expected a number of at most 19 digits",
        ),
        ("[tour]\nfirst = 1" + "0" * 400, "tour.first: expected a number of at most 19 digits"),
        ("x = " + "[" * 20000 + "]" * 20000, "nested too deeply"),
        ('name = "\xff"', None),
    ],
)
def test_item9_huge_integers_and_deep_nesting(tmp_path, capsys, text, fragment):
    base = toml_writer.dumps(BASE)
    if fragment is None:  # not UTF-8
        path = tmp_path / "scene.toml"
        path.write_bytes(base.encode() + b'\ncomment = "\xff"\n')
        fragment = "is not UTF-8 text"
    else:
        path = write_scene(tmp_path, text=base + "\n" + text + "\n")
    code, _, err = run_cli(capsys, ["check", path])
    assert code == 2
    assert_one_line(err, fragment)


def test_item9_non_regular_and_huge_files(tmp_path, capsys):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    big = tmp_path / "big.toml"
    with big.open("wb") as handle:
        handle.truncate(11 * 2**20)
    for path, fragment in [
        (fifo, "is not a regular file"),
        (Path("/dev/zero"), "is not a regular file"),
        (big, "more than the 10 MiB allowed"),
    ]:
        code, _, err = run_cli(capsys, ["check", path])
        assert code == 2
        assert_one_line(err, str(path), fragment)


# -- item 10: zero moving joints ---------------------------------------------------------------
@pytest.mark.parametrize(
    "robot",
    [
        {"ee_frame": "universe", "start": []},
        {"urdf": str(BAD / "fixed_only.urdf"), "ee_frame": "tool", "start": []},
        {"locked": {f"joint{i}": 0 for i in range(1, 6)}, "start": []},
    ],
)
def test_item10_no_moving_joint(tmp_path, capsys, robot):
    scene = write_scene(tmp_path, lambda d: d["robot"].update(robot))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "no joint moves the end-effector frame")


# -- item 11: size settings name their memory --------------------------------------------------
@pytest.mark.parametrize(
    ("dotted", "fragment"),
    [
        ("order.ants", "order.ants: 100000000 would take about"),
        ("ik.particles", "ik.particles: 100000000 would take about"),
        ("plan.free_iterations", "plan.free_iterations: 100000000 would take about"),
        ("order.iterations", "order.iterations: expected at most 10000000"),
    ],
)
def test_item11_sizes_are_bounded(tmp_path, capsys, dotted, fragment):
    scene = write_scene(tmp_path, lambda d: set_path(d, dotted, 100_000_000))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, fragment, "GB" if "take" in fragment else "")


def test_item11_command_line_sizes_are_bounded(tmp_path, capsys):
    code, _, err = run_cli(capsys, ["order", write_scene(tmp_path), "--ants", "100000000"])
    assert code == 2
    assert_one_line(err, "--ants: 100000000 would take about", "GB of memory")


# -- item 12: study resume ---------------------------------------------------------------------
def study_argv(scene, out):
    return ["study", scene, "--runs", "5", "--groups", "1", "--iterations", "5", "--ants", "4"]


def test_item12_invalid_records_are_dropped_and_redone(tmp_path, capsys):
    scene, out = write_scene(tmp_path), tmp_path / "study"
    out.mkdir()
    shutil.copy(BAD / "runs_bad.jsonl", out / "runs.jsonl")
    argv = [*study_argv(scene, out), "--workers", "1", "--out", out, "--json"]
    code, stdout, _ = run_cli(capsys, argv)
    summary = strict_loads(stdout)
    assert code == 0 and summary["runs_this_session"] == 4  # run 4 was valid and kept
    assert summary["groups"]["1"]["best"] == pytest.approx(458.43734299920504)  # the kept one
    lines = (out / "runs.jsonl").read_bytes().splitlines()
    records = [strict_loads(line.decode()) for line in lines]
    assert sorted(r["run"] for r in records) == [0, 1, 2, 3, 4]
    strict_loads((out / "summary.json").read_text())


@pytest.mark.parametrize("config", ["study_truncated.json", "study_list.json"])
def test_item12_broken_study_json_is_one_line(tmp_path, capsys, config):
    scene, out = write_scene(tmp_path), tmp_path / "study"
    out.mkdir()
    shutil.copy(BAD / config, out / "study.json")
    code, _, err = run_cli(capsys, [*study_argv(scene, out), "--out", out])
    assert code == 2
    assert_one_line(err, "study.json: not a study's settings", "use another --out")


# -- item 13: view on a malformed plan ---------------------------------------------------------
@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda d: d["robot"].update(joints=5), "robot.joints: expected a list of joint names"),
        (lambda d: d.update(motions=7), "motions: expected an array of tables"),
        (lambda d: d["tour"].update(order="x"), "tour.order: expected a list of numbers"),
    ],
)
def test_item13_view_malformed_plan(tmp_path, capsys, one_target_plan, change, fragment):
    from swarmplan.planner.report.plan_json import write_plan

    paths = write_plan(one_target_plan, tmp_path / "p")
    doc = strict_loads(paths["plan"].read_text())
    change(doc)
    paths["plan"].write_text(json.dumps(doc))
    code, _, err = run_cli(capsys, ["view", paths["plan"], "--no-wait"])
    assert code == 2
    assert_one_line(err, fragment)


# -- item 14: hangs ----------------------------------------------------------------------------
def test_item14_spacing_is_bounded(tmp_path, capsys):
    scene = write_scene(tmp_path, lambda d: d.update(plan={"spacing": 1e-9}))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "plan.spacing: expected at least 0.01 mm (1e-05 m)")


def twenty_targets(d):
    d["targets"]["points"] = [[300 + 5 * i, -50 + 5 * i, 100] for i in range(20)]


def test_item14_exact_refusal_comes_before_the_distance_matrix(tmp_path, capsys, monkeypatch):
    import swarmplan.commands.order as order

    def no_matrix(*_):
        raise AssertionError("the distance matrix was built")

    monkeypatch.setattr(order, "tour_problem", no_matrix)
    code, _, err = run_cli(
        capsys, ["order", write_scene(tmp_path, twenty_targets), "--solver", "exact"]
    )
    assert code == 2
    assert_one_line(err, "--solver: the exact solver handles at most 18 targets", "has 20")


def test_item14_15_scene_exact_refusal_names_file_and_field(tmp_path, capsys):
    def change(d):
        twenty_targets(d)
        d["order"] = {"solver": "exact"}

    code, _, err = run_cli(capsys, ["check", write_scene(tmp_path, change)])
    assert code == 2
    assert_one_line(err, "scene.toml: order.solver: the exact solver handles at most 18")


@pytest.mark.slow
def test_item14_order_on_500_targets_finishes(tmp_path, capsys):
    rng = np.random.default_rng(1)
    points = np.column_stack(
        [rng.uniform(150, 350, 500), rng.uniform(-150, 150, 500), rng.uniform(50, 250, 500)]
    ).round(3)
    scene = write_scene(tmp_path, lambda d: d["targets"].update(points=points.tolist()))
    code, out, _ = run_cli(capsys, ["order", scene, "--json"])
    doc = strict_loads(out)
    assert code == 0 and sorted(doc["order"]) == list(range(500)) and doc["time_s"] < 60


# -- item 15: unclear messages -----------------------------------------------------------------
@pytest.mark.parametrize(
    ("urdf", "fragment"),
    [
        ("empty.urdf", "the URDF file is empty"),
        ("garbage.urdf", "not a URDF: the file is not valid XML"),
        ("not_urdf.urdf", "the root element is <scene>"),
        ("no_limits.urdf", "Joint [j2] is of type REVOLUTE but it does not specify limits"),
    ],
)
def test_item15_bad_urdf_is_one_line_even_at_fd_level(tmp_path, capfd, urdf, fragment):
    def change(d):
        d["robot"] = {"urdf": str(BAD / urdf), "ee_frame": "tool", "start": [0, 0]}

    assert main(["check", str(write_scene(tmp_path, change))]) == 2
    _, err = capfd.readouterr()  # what urdfdom printed on file descriptor 2 would be here
    assert_one_line(err, urdf, fragment)
    assert "/project/urdfdom" not in err


@pytest.mark.parametrize(
    ("table", "fragment"),
    [
        ("arm_no_alpha.toml", "arm_no_alpha.toml: joints[0].alpha: missing required key"),
        ("arm_syntax.toml", "arm_syntax.toml: TOML syntax error"),
    ],
)
def test_item15_dh_errors_name_the_dh_file(tmp_path, capsys, table, fragment):
    def change(d):
        d["robot"].pop("urdf")
        d["robot"]["dh"] = str(BAD / table)

    scene = write_scene(tmp_path, change)
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, fragment)
    assert "scene.toml" not in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ([], "give a command: urdf, check"),
        (["plan"], "the following arguments are required: scene (see 'swarmplan plan --help')"),
        (["order", "SCENE", "--bogus"], "unrecognized arguments: --bogus (see 'swarmplan order"),
        (["ik", "SCENE", "--solver", "x"], "invalid choice: 'x'"),
        (["study", "SCENE", "--runs", "x", "--out", "o"], "--runs: expected an integer"),
    ],
)
def test_item15_usage_errors_are_one_line(tmp_path, capsys, argv, fragment):
    argv = [write_scene(tmp_path) if a == "SCENE" else a for a in argv]
    code, out, err = run_cli(capsys, argv)
    assert code == 2 and out == ""
    assert_one_line(err, fragment)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda d: d.pop("robot"), "missing required table [robot] (urdf = "),
        (lambda d: d.pop("targets"), "missing required table [targets]"),
        (lambda d: d.update(ik={"joint_weights": [1, 2]}), "ik.joint_weights: expected 5 weights"),
        (
            lambda d: d["targets"]["points"].append([400, 0, 60]),
            "targets.points[3]: the same point as points[0]",
        ),
    ],
)
def test_item15_16_scene_messages(tmp_path, capsys, change, fragment):
    code, _, err = run_cli(capsys, ["check", write_scene(tmp_path, change)])
    assert code == 2
    assert_one_line(err, "scene.toml: ", fragment)


# -- item 16: warnings -------------------------------------------------------------------------
def test_item16_many_groups_warn_no_more():
    import warnings

    from swarmplan.tour import MacoSettings, TourProblem, solve_maco

    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    problem = TourProblem.from_points(points)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow in Eq. 13's product used to warn
        result = solve_maco(problem, MacoSettings(ants=3000, groups=3000, iterations=3), seed=0)
    assert sorted(result.order.tolist()) == [0, 1, 2, 3] and result.length == pytest.approx(4.0)


def test_item16_cli_shows_no_library_warning(tmp_path, capsys, monkeypatch):
    import warnings

    def noisy(_args):
        warnings.warn("a library's warning", RuntimeWarning, stacklevel=1)
        return 0

    monkeypatch.setattr("swarmplan.commands.check.run", noisy)
    code, _, err = run_cli(capsys, ["check", write_scene(tmp_path)])
    assert code == 0 and err == ""


# -- item 17: fix advice -----------------------------------------------------------------------
class _Check:
    def __init__(self, distance, self_collision=False):
        self.min_distance, self.self_collision = distance, self_collision
        self.link, self.obstacle, self.clear = "link3", "cylinder A", False


@pytest.mark.parametrize(
    ("distance", "wanted", "unwanted"),
    [
        (-0.0222, "penetrates cylinder A by 22.2 mm; move the target or the obstacle", "lower"),
        (0.002, "keeps 2 mm (link3 vs cylinder A), less than link_margin 5 mm", "pene"),
    ],
)
def test_item17_advice_depends_on_the_sign(paper_scene, distance, wanted, unwanted):
    from swarmplan.planner.report.problems import _not_clear

    text = _not_clear(paper_scene, _Check(distance), 0.005, clearest=True)
    assert wanted in text and unwanted not in text


def test_item17_colliding_start_is_named_as_such(tmp_path, capsys):
    def change(d):
        d["robot"]["start"] = [0, 30, -30, -45, -80]
        d["obstacles"] = [{"type": "sphere", "center": [100, 0, 120], "radius": 40}]
        d["collision"] = {"link_margin": 1}

    code, _, err = run_cli(capsys, ["plan", write_scene(tmp_path, change), "--out", tmp_path / "o"])
    assert code == 1
    assert_one_line(err, "the start configuration is not clear: link link2 penetrates", "start")
    assert "target 0" not in err


# -- item 20: help and wording -----------------------------------------------------------------
def test_item20_help_texts(capsys):
    from swarmplan.tour import MAX_EXACT_NODES

    for argv, fragment in [
        (["order", "--help"], f"Up to {MAX_EXACT_NODES} targets"),
        (["plan", "--help"], "(default 0)"),
        (["ik", "--help"], "default: the scene's [ik] seed"),
    ]:
        with pytest.raises(SystemExit):
            main(argv)
        assert fragment in " ".join(capsys.readouterr().out.split())


def test_item20_lengths_keep_micrometres_in_every_unit(paper_scene):
    from dataclasses import replace

    from swarmplan.planner.report.plan_json import length_text

    metres = replace(paper_scene, units="m", scale=1.0)
    assert length_text(metres, 0.0099) == "0.009900"  # not "0.01" beside a 0.01 m margin
    assert length_text(paper_scene, 0.0020312) == "2.031"


def test_item8_12_study_ctrl_c_is_one_line_saying_what_was_kept(tmp_path, capsys, monkeypatch):
    import swarmplan.commands.study as study

    def interrupted(problem, pending, executor, on_record):
        raise KeyboardInterrupt

    monkeypatch.setattr(study, "run_study", interrupted)
    scene, out = write_scene(tmp_path), tmp_path / "study"
    code, _, err = run_cli(capsys, [*study_argv(scene, out), "--workers", "1", "--out", out])
    assert code == 130
    assert_one_line(err, "swarmplan study: interrupted; kept 0 finished runs", "to resume")
