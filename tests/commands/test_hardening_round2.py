"""Issue 17 (hardening, round 2): the cases of the campaign fixed so far, each one line, exit 2.

Each test names the case it covers; the scenes are the small valid scene of the round-1 tests
(tests/commands/small_scene.py) with one thing changed.
"""

from __future__ import annotations

import json
import os

import pytest

from tests.commands.small_scene import plan_one_target, write_scene
from tests.commands.test_hardening import assert_one_line, run_cli, strict_loads
from tests.helpers import ROBOTS


@pytest.mark.parametrize(
    ("literal", "fragment"),
    [
        ("1" * 5000, "TOML value error: Exceeds the limit (4300 digits)"),  # Python refuses it
        ("0x" + "f" * 5000, "link_margin: expected a number of at most 19 digits, got one of"),
    ],
)
def test_an_integer_of_5000_digits_is_one_line(tmp_path, capsys, literal, fragment):
    text = write_scene(tmp_path).read_text() + f"\n[collision]\nlink_margin = {literal}\n"
    scene = write_scene(tmp_path, text=text)
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "scene.toml", fragment, "digits")


def test_a_nul_byte_in_a_dh_robot_name_is_one_line(tmp_path, capsys):
    table = (ROBOTS / "table1_arm.toml").read_text()
    table = table.replace('name = "table1_arm"', 'name = "arm\\u0000x"', 1)
    assert "\\u0000" in table
    (tmp_path / "arm.toml").write_text(table)
    robot = {"dh": str(tmp_path / "arm.toml"), "ee_frame": "tool", "start": [0, 30, -30, -45, 0]}
    scene = write_scene(tmp_path, lambda d: d.update(robot=robot))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "arm.toml", "name", "control character (U+0000 at 3)")


def test_a_control_character_in_any_scene_string_is_one_line(tmp_path, capsys):
    text = write_scene(tmp_path).read_text()
    assert 'name = "three"' in text
    scene = write_scene(tmp_path, text=text.replace('name = "three"', 'name = "cell\\u0007"'))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "scene.toml", "name: contains a control character (U+0007 at 4)")


def test_a_nonsense_dask_scheduler_is_one_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    scene = write_scene(tmp_path)
    argv = ["study", scene, "--runs", "2", "--iterations", "2", "--ants", "2"]
    code, _, err = run_cli(capsys, [*argv, "--out", tmp_path / "s", "--scheduler", "nonsense"])
    assert code == 2
    assert_one_line(err, "--scheduler", "not a Dask scheduler address", "tcp://host:8786")


@pytest.mark.parametrize("origin", ['xyz="nan 0 0"', 'rpy="0 inf 0"', 'xyz="0 0"'])
def test_a_urdf_collision_origin_that_is_not_finite_is_one_line(tmp_path, capsys, origin):
    urdf = (ROBOTS / "table1_arm.urdf").read_text()
    start = urdf.index("<collision")
    at = urdf.index("<origin ", start) + len("<origin ")
    end = urdf.index("/>", at)
    broken = urdf[:at] + origin + " " + urdf[end:]
    (tmp_path / "arm.urdf").write_text(broken)
    scene = write_scene(tmp_path, lambda d: d["robot"].update(urdf=str(tmp_path / "arm.urdf")))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "arm.urdf", "link '", "<origin", "finite number")


@pytest.fixture(scope="module")
def one_target_plan_files(tmp_path_factory):
    from swarmplan.planner.report.plan_json import write_plan

    folder = tmp_path_factory.mktemp("plan")
    return write_plan(plan_one_target(folder), folder / "out")


def _copy_beside(files: dict, name: str):
    """A folder beside the plan's own (its scene_file, ../scene.toml, still resolves)."""
    out = files["plan"].parent.parent / name
    out.mkdir()
    return out


def test_view_refuses_a_trajectory_with_nan_joint_values(capsys, one_target_plan_files):
    out = _copy_beside(one_target_plan_files, "nan")
    lines = one_target_plan_files["trajectory"].read_text().splitlines()
    assert len(lines) > 3
    column = lines[0].split(",").index("q_joint2_deg")
    cells = lines[2].split(",")
    cells[column] = "nan"  # joint2 in the second row
    lines[2] = ",".join(cells)
    (out / "trajectory.csv").write_text("\n".join(lines) + "\n")
    doc = strict_loads(one_target_plan_files["plan"].read_text())
    (out / "plan.json").write_text(json.dumps(doc))
    code, _, err = run_cli(capsys, ["view", out / "plan.json", "--no-wait"])
    assert code == 2
    assert_one_line(err, "trajectory.csv: row 2 has nan in column q_joint2_deg")


def test_view_refuses_a_trajectory_file_over_its_size_bound(
    capsys, one_target_plan_files, monkeypatch
):
    import swarmplan.viz.replay as replay

    out = _copy_beside(one_target_plan_files, "big")
    text = one_target_plan_files["trajectory"].read_text()
    (out / "trajectory.csv").write_text(text)
    (out / "plan.json").write_text(one_target_plan_files["plan"].read_text())
    monkeypatch.setattr(replay, "MAX_TRAJECTORY_BYTES", len(text) - 1)
    code, _, err = run_cli(capsys, ["view", out / "plan.json", "--no-wait"])
    assert code == 2
    assert_one_line(err, "trajectory.csv is", "more than the viewer reads")


def test_a_flat_link_mesh_is_checked_as_a_mesh_not_a_crash(tmp_path, capsys):
    """A URDF link whose collision mesh is one flat plate: qhull cannot build its hull (coal
    died with signal 11); the plate is checked as the mesh itself."""
    import trimesh

    plate = trimesh.Trimesh(
        vertices=[[0, 0, 0], [0.05, 0, 0], [0.05, 0.05, 0], [0, 0.05, 0]],
        faces=[[0, 1, 2], [0, 2, 3]],
    )
    plate.export(tmp_path / "plate.stl")
    urdf = (ROBOTS / "table1_arm.urdf").read_text()
    start = urdf.index("<cylinder", urdf.index('<collision name="base">'))
    end = urdf.index("/>", start) + 2
    (tmp_path / "arm.urdf").write_text(urdf[:start] + '<mesh filename="plate.stl"/>' + urdf[end:])
    scene = write_scene(tmp_path, lambda d: d["robot"].update(urdf=str(tmp_path / "arm.urdf")))
    code, out, err = run_cli(capsys, ["collide", scene, "--json"])
    assert code in (0, 1), err
    assert strict_loads(out)


def test_a_forged_study_record_is_dropped_and_counted(tmp_path, capsys):
    """A record whose length its own order does not have (here: below the exact optimum of
    the three targets) is run again, not taken as the study's best; stderr counts it."""
    from tests.commands.test_hardening import study_argv

    scene, out = write_scene(tmp_path), tmp_path / "study"
    out.mkdir()
    forged = {"groups": 1, "run": 0, "seed": 1, "length": 1.0, "order": [0, 2, 1]}
    forged |= {"history": [2.0, 1.0], "best_iteration": 1, "time_s": 0.1, "rho": 0.4}
    (out / "runs.jsonl").write_text(json.dumps({**forged, "zeta": None}) + "\n")
    code, _, err = run_cli(capsys, [*study_argv(scene, out), "--workers", "1", "--out", out])
    assert code == 0
    assert "dropped 1 invalid record" in err
    summary = strict_loads((out / "summary.json").read_text())
    assert summary["groups"]["1"]["best"] == pytest.approx(458.43734299920504)  # the perimeter


@pytest.mark.parametrize("kind", ["fifo", "folder"])
def test_an_output_that_is_not_a_regular_file_is_refused_not_replaced(tmp_path, capsys, kind):
    import os
    import stat

    target = tmp_path / "target"
    os.mkfifo(target) if kind == "fifo" else target.mkdir()
    code, _, err = run_cli(capsys, ["urdf", ROBOTS / "table1_arm.toml", "-o", target])
    assert code == 2
    assert_one_line(err, str(target), "give the path of a file to write")
    mode = os.lstat(target).st_mode
    assert stat.S_ISFIFO(mode) if kind == "fifo" else stat.S_ISDIR(mode)
    assert [p.name for p in tmp_path.iterdir()] == ["target"]  # no temporary file left


def test_plan_never_writes_through_a_link_planted_in_the_out_folder(tmp_path, capsys):
    """Dangling links named like the write probe and the old fixed-name temporary figure,
    pointing outside the out folder: the plan writes its files, and nothing appears outside."""
    scene = write_scene(tmp_path, lambda d: d["targets"].update(points=[[400, 0, 60]]))
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    for name in (".write_test", ".trajectory.tmp.png", "plan.json"):
        (out / name).symlink_to(outside / name)
    code, _, err = run_cli(capsys, ["plan", scene, "--out", out])
    assert code == 0, err
    assert list(outside.iterdir()) == []
    assert (out / "plan.json").is_file() and not (out / "plan.json").is_symlink()
    assert strict_loads((out / "plan.json").read_text())["ok"] is True


# -- resources: sizes estimated before allocation -----------------------------------------------
ONE_TARGET = [[400, 0, 60]]


@pytest.mark.parametrize(
    ("section", "values", "rows"),
    [
        ("robot", {"max_acceleration": 1e-6}, "rows (a "),  # 35 GB of samples, 20 GB RSS before
        ("robot", {"max_velocity": 1e-6}, "rows (a "),  # 44 TB
        ("plan", {"dwell": 3600, "rate_hz": 1000}, "rows (a 3600"),  # 2.5 GB for one target
    ],
    ids=["max_acceleration", "max_velocity", "dwell_and_rate"],
)
def test_a_trajectory_over_the_memory_budget_is_refused_before_it_is_made(
    tmp_path, capsys, section, values, rows
):
    def change(d):
        d["targets"]["points"] = ONE_TARGET
        d.setdefault(section, {}).update(values)

    scene = write_scene(tmp_path, change)
    code, _, err = run_cli(capsys, ["plan", scene, "--out", tmp_path / "out"])
    assert code == 2
    assert_one_line(err, f"{scene}: plan.rate_hz: trajectory.csv would hold", rows)
    assert "of memory; at most" in err and "max_acceleration" in err
    assert not (tmp_path / "out" / "plan.json").exists()


def test_a_tiny_link_margin_samples_at_the_smallest_step(tmp_path, capsys):
    # link_margin 1e-9 mm asked for 1.9e12 samples (13.8 TiB) on one motion: generic "out of
    # memory"; the step is now at least MIN_STEP and the plan is made, every motion clear
    from swarmplan.collision.motion import MIN_STEP, motion_step

    assert motion_step(2e-12) == MIN_STEP and motion_step(0.004) == 0.002
    scene = write_scene(tmp_path, lambda d: d.update(collision={"link_margin": 1e-9}))
    code, out, err = run_cli(capsys, ["plan", scene, "--out", tmp_path / "out", "--json"])
    assert code == 0, err
    plan = json.loads(out)
    assert plan["ok"] and all(m["clear"] for m in plan["motions"])


def _chain_urdf(n: int) -> str:
    links = ['<link name="base"/>']
    joints = []
    for i in range(n):
        links.append(
            f'<link name="l{i}"><collision><origin xyz="0 0 0.05"/><geometry>'
            '<cylinder radius="0.01" length="0.1"/></geometry></collision></link>'
        )
        parent = f"l{i - 1}" if i else "base"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    return f'<robot name="chain">{"".join(links + joints)}</robot>'


def test_a_300_joint_chain_is_refused_before_pinocchio_allocates_for_it(tmp_path, capsys):
    # pin.Model.createData of 300 joints is 1.7 GB; `check` took 3.6 GB
    (tmp_path / "chain.urdf").write_text(_chain_urdf(300))

    def change(d):
        d["robot"].update(urdf="chain.urdf", ee_frame="l299", start=[0] * 300)

    scene = write_scene(tmp_path, change)
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, f"{scene}: robot.urdf:", "has 300 joints", "at most 64")
    (tmp_path / "chain.urdf").write_text(_chain_urdf(64))  # the most it takes: loads
    argv = ["fk", tmp_path / "chain.urdf", "--frame", "l63", "--json", "--deg", *["0"] * 64]
    code, out, err = run_cli(capsys, argv)
    assert code == 0, err
    assert json.loads(out)["position"][2] == pytest.approx(64 * 100.0)  # mm: 64 links of 0.1 m


def test_max_memory_sets_the_budget_of_every_estimate(tmp_path, capsys):
    def change(d, iterations=1000):
        d["targets"]["points"] = ONE_TARGET
        d["plan"] = {"free_iterations": iterations, "rate_hz": 1000, "dwell": 2}

    # 1 MiB: 10000 free-motion tree nodes (4 MB) no longer fit, nor the one-target plan's
    # trajectory.csv at 1 kHz with a 2 s dwell (about 3000 rows of 680 bytes)
    scene = write_scene(tmp_path, lambda d: change(d, 10000))
    argv = ["plan", scene, "--out", tmp_path / "out", "--max-memory", "0.001"]
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert_one_line(err, "plan.free_iterations: 10000 would take about 4 MB")
    scene = write_scene(tmp_path, change)
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert_one_line(err, "plan.rate_hz: trajectory.csv would hold", "(about 1.07 MB)")
    three = write_scene(
        tmp_path, lambda d: d.update(plan={"free_iterations": 100, "set_samples": 16}), "three.toml"
    )
    argv = ["order", three, "--ants", "3000", "--max-memory", "0.0001"]  # 107 kB
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert_one_line(err, "--ants: 3000 would take about", "(about 107 kB)")
    for bad in ("0", "-1", "nan", "inf", "2000", "lots"):
        code, _, err = run_cli(capsys, ["check", scene, "--max-memory", bad])
        assert code == 2
        assert_one_line(err, "swarmplan check: error: --max-memory: expected")
    from swarmplan.io import memory

    assert run_cli(capsys, ["check", scene])[0] == 0  # and the default is back
    assert memory.budget_bytes() == 2 * 2**30


@pytest.mark.parametrize("kind", ["fifo", "huge"])
def test_a_mesh_obstacle_file_is_read_only_if_regular_and_bounded(tmp_path, capsys, kind):
    # trimesh blocked forever on a FIFO and read any size
    from swarmplan.scene.shapes import MAX_MESH_BYTES

    mesh = tmp_path / "part.stl"
    if kind == "fifo":
        os.mkfifo(mesh)
    else:
        with open(mesh, "wb") as handle:
            handle.truncate(MAX_MESH_BYTES + 1)  # sparse: no disk used

    def change(d):
        d["obstacles"] = [{"type": "mesh", "file": "part.stl", "position": [600, 0, 0]}]

    scene = write_scene(tmp_path, change)
    code, _, err = run_cli(capsys, ["collide", scene])
    assert code == 2
    why = "is not a regular file" if kind == "fifo" else "more than the 64 MiB allowed"
    assert_one_line(err, f"{scene}: obstacles[0].file: mesh {mesh} ", why)


def test_set_samples_are_sized_before_the_sets_are_sampled(tmp_path, capsys):
    # 1 000 000 samples took 1.83 GB and 141 s for one target; now over the 2 GiB budget
    scene = write_scene(tmp_path, lambda d: d.update(plan={"set_samples": 1_000_000}))
    code, _, err = run_cli(capsys, ["check", scene])
    assert code == 2
    assert_one_line(err, "plan.set_samples: 1000000 would take about 2.5 GB", "at most 858993")
