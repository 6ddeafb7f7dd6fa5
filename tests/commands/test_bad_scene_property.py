"""Property (issue 13): a scene with any one field made bad is exit 2 with exactly one line.

Hypothesis takes the small valid scene of ``test_hardening``, replaces one field (or adds an
unknown one) with a value drawn from a pool of bad ones — wrong types, NaN and inf, huge and
negative numbers, huge integers, deep lists, strings with newlines and path tricks — and runs
``check`` and ``order`` in process. Either the value happens to be valid (exit 0) or the
command exits 2 with exactly one stderr line, no traceback, nothing on stdout; and it never
writes a file anywhere (the working directory is a fresh folder, checked empty afterwards).
"""

from __future__ import annotations

import copy
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmplan.cli import main
from tests import toml_writer
from tests.commands.small_scene import BASE

FIELDS = [
    "name",
    "units",
    "robot.urdf",
    "robot.ee_frame",
    "robot.start",
    "robot.locked",
    "targets.points",
    "tour.closed",
    "tour.first",
    "collision.margin",
    "collision.link_margin",
    "order.solver",
    "order.groups",
    "order.ants",
    "order.iterations",
    "order.seed",
    "ik.particles",
    "ik.alpha",
    "ik.movement_weight",
    "ik.joint_weights",
    "ik.tolerance",
    "plan.spacing",
    "plan.set_size",
    "plan.free_iterations",
    "obstacles",
    "unknown_key",
    "targets.unknown",
]

BAD_VALUES = st.one_of(
    st.sampled_from(
        [
            float("nan"),
            float("inf"),
            -float("inf"),
            -1,
            0,
            -1e300,
            1e300,
            10**400,
            -(10**30),
            2**63,
            True,
            "",
            "x\ny",
            "../../etc",
            "/dev/zero",
            [],
            [[]],
            [1, 2],
            [[1, 2, 3]] * 2,
            [[1e300, 0, 0]],
            {},
            {"a": 1},
            {"joint1": 10**400},
            [{"type": "sphere"}],
            [{"type": "box", "center": [0, 0, 0], "size": [0, 1, 1]}],
            [{"type": "mesh", "file": "/dev/zero"}],
        ]
    ),
    st.integers(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.lists(st.floats(allow_nan=True), max_size=6),
    st.recursive(st.integers(), lambda inner: st.lists(inner, max_size=3), max_leaves=8),
)


def mutate(doc: dict, dotted: str, value) -> dict:
    doc = copy.deepcopy(doc)
    keys = dotted.split(".")
    node = doc
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    return doc


@settings(
    max_examples=60,
    derandomize=True,  # the same examples every run (a seeded generator)
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(field=st.sampled_from(FIELDS), value=BAD_VALUES, command=st.sampled_from(["check", "order"]))
def test_one_bad_field_is_one_line_exit_2(capsys, field, value, command):
    text = toml_writer.dumps(mutate(BASE, field, value))
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        scene = work / "scene.toml"
        scene.write_text(text, encoding="utf-8")
        cwd = os.getcwd()
        os.chdir(work)
        try:
            code = main([command, str(scene)])
        finally:
            os.chdir(cwd)
        out, err = capsys.readouterr()
        assert sorted(p.name for p in work.iterdir()) == ["scene.toml"]  # nothing written
    assert code in (0, 2), (field, value, err)
    assert "Traceback" not in err
    if code == 2:
        assert len(err.splitlines()) == 1 and err.startswith(f"swarmplan {command}: error: ")
        assert out == ""


@pytest.mark.parametrize("name", ["../../x", "/abs/path", "..", "a/../../b", "\n", "é ü"])
def test_default_folder_of_any_name_stays_in_out(name):
    from swarmplan.commands.common import default_out_dir

    class Named:
        path = "scene.toml"

    Named.name = name
    folder = default_out_dir(Named())
    assert folder.parent == Path("out") and folder.name not in ("", ".", "..")
    assert "/" not in folder.name
