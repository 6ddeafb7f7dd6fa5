"""Property (issue 17): hostile scenes keep the command line's contract.

Hypothesis changes one to three fields of the small valid scene of ``test_hardening`` at once,
to values a hostile user would try — NaN and inf anywhere, huge and tiny numbers (subnormals,
``-0.0``), wrong types, lists nested 40 deep, strings of 100 000 characters, control and
bidirectional characters — and runs ``check``, ``order`` or ``collide`` with ``--json`` in
process. The contract: exit 0, 1 or 2; on 1 and 2 exactly one stderr line that begins with the
command's name and ``error:`` and nothing on stdout; on 0 strict JSON on stdout (no ``NaN``);
never a traceback; nothing written; and bounded memory (the Python heap's peak during the command,
numpy arrays included, under :data:`PEAK_BYTES`). 400 examples passed when it was written
(9 exit 0, 391 exit 2); 60 run in the suite.
"""

from __future__ import annotations

import copy
import itertools
import json
import os
import tempfile
import tracemalloc
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmplan.cli import main
from tests import toml_writer
from tests.commands.small_scene import BASE
from tests.commands.test_bad_scene_property import BAD_VALUES, FIELDS

PEAK_BYTES = 512 * 2**20
"""Most Python heap a command may take on the three-target scene, whatever the values [bytes]."""

MORE_FIELDS = [
    "robot.max_velocity",
    "robot.max_acceleration",
    "collision.link_margin",
    "plan.dwell",
    "plan.rate_hz",
    "plan.line_tolerance",
    "plan.set_samples",
    "plan.timing_deviation",
    "targets.points",
    "targets.points.1",
    "tour.first",
]


def _nested(depth: int, leaf: object) -> object:
    for _ in range(depth):
        leaf = [leaf]
    return leaf


HOSTILE_VALUES = st.one_of(
    BAD_VALUES,
    st.sampled_from(
        [
            5e-324,
            1e-300,
            1e-9,
            -0.0,
            1e-6,
            "x" * 100_000,
            "a\x00b",
            "\x1b[31mred",
            "\u202eevil",
            "line\rfeed",
            _nested(40, 1.0),
            _nested(40, "x"),
            [[float("nan"), 0, 0]] * 3,
            [[1e-300, 1e-300, 1e-300]] * 3,
            {"deep": _nested(30, {"x": 1})},
        ]
    ),
    st.floats(min_value=-1e-200, max_value=1e-200),
    st.text(alphabet=st.characters(max_codepoint=0x20), min_size=1, max_size=8),
)


def _set(doc: dict, dotted: str, value) -> None:
    """Set ``doc[dotted]`` (a number in the path indexes a list); what stands in the way (a
    value an earlier change put there) becomes a table or a list."""
    keys = dotted.split(".")
    node = doc
    for key, then in itertools.pairwise(keys):
        if isinstance(node, list):
            node = node[min(int(key), len(node) - 1)] if node else node
        else:
            if not isinstance(node.get(key), (dict, list)):
                node[key] = [None, None] if then.isdigit() else {}
            node = node[key]
    last = keys[-1]
    if isinstance(node, list):
        node[min(int(last), len(node) - 1) if node else slice(None)] = value if node else [value]
    elif isinstance(node, dict):
        node[last] = value


def _strict(constant: str) -> None:
    raise ValueError(f"not strict JSON: {constant}")


@settings(
    max_examples=60,
    derandomize=True,  # the same examples every run (a seeded generator)
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    changes=st.lists(
        st.tuples(st.sampled_from(FIELDS + MORE_FIELDS), HOSTILE_VALUES), min_size=1, max_size=3
    ),
    command=st.sampled_from(["check", "order", "collide"]),
)
def test_hostile_scenes_keep_the_contract(capsys, changes, command):
    doc = copy.deepcopy(BASE)
    for field, value in changes:
        _set(doc, field, value)
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        scene = work / "scene.toml"
        scene.write_text(toml_writer.dumps(doc), encoding="utf-8")
        cwd = os.getcwd()
        os.chdir(work)
        tracemalloc.start()
        try:
            code = main([command, str(scene), "--json"])
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
            os.chdir(cwd)
        out, err = capsys.readouterr()
        assert sorted(p.name for p in work.iterdir()) == ["scene.toml"]  # nothing written
    assert code in (0, 1, 2), (changes, err)
    assert "Traceback" not in err and "internal error" not in err, (changes, err)
    assert peak < PEAK_BYTES, (changes, peak)
    if code == 0:
        json.loads(out, parse_constant=_strict)
    else:
        assert len(err.splitlines()) == 1, (changes, err)
        assert err.startswith(f"swarmplan {command}: error: ") and out == "", (changes, err)
