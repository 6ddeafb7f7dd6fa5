"""Docstrings cite what exists: every ``swarmplan.`` cross-reference resolves, every path exists.

Two checks over every docstring in ``src/swarmplan`` (module, class, function and attribute
docstrings: every string statement):

* A Sphinx reference (``:mod:``, ``:func:``, ``:class:``, ``:meth:``, ``:data:``, ``:attr:``,
  ``:exc:``) to a dotted name starting with ``swarmplan.`` imports its longest module prefix and
  finds the rest by ``getattr`` (a dataclass field or annotated attribute counts). A reference
  wrapped over two lines is broken too: Sphinx does not join it.
* A path such as ``planner/pipeline.py``, ``scripts/bench_plan.py``, ``scenes/paper.toml`` or
  ``docs/ik.md`` exists, relative to the repository, to ``src/`` or to ``src/swarmplan/``
  (placeholders such as ``commands/<name>.py`` are skipped).

:data:`KNOWN_BAD` lists the broken ones left for the planner rewrite to fix: they are reported
(a warning), not failed on, and only files under ``src/swarmplan/planner/`` may appear there.
"""

from __future__ import annotations

import ast
import importlib
import re
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = SRC / "swarmplan"

ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc):`([^`]*)`")
"""A Sphinx cross-reference; group 1 is its text (``~`` and a title are handled below)."""

PATH = re.compile(r"(?<![\w/.<>-])((?:\.\./)*(?:[\w.<>-]+/)+[\w.<>-]+\.(?:py|toml|md))(?![\w/])")
"""A relative path with at least one folder, to a Python, TOML or Markdown file."""

KNOWN_BAD: frozenset[tuple[str, str]] = frozenset()
"""``(file relative to src/, reference or path)`` broken today under ``swarmplan/planner/``."""


def docstrings(path: Path) -> list[tuple[int, str]]:
    """Every string statement of a module (its docstrings) with its line number."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [
        (node.lineno, node.value.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr)
        and isinstance(node.value, ast.Constant)
        and isinstance(node.value.value, str)
    ]


def resolves(name: str) -> bool:
    """Whether a dotted ``swarmplan.`` name is a module or an attribute reachable from one."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for k, attr in enumerate(parts[cut:], start=cut):
            if hasattr(obj, attr):
                obj = getattr(obj, attr)
                continue
            fields = getattr(obj, "__dataclass_fields__", {})
            annotated = getattr(obj, "__annotations__", {}) if isinstance(obj, type) else {}
            return k == len(parts) - 1 and (attr in fields or attr in annotated)
        return True
    return False


def reference_target(text: str) -> str:
    """The target of a reference's text: ``Title <target>`` → target, ``~`` dropped."""
    match = re.fullmatch(r"(?s).*<([^<>]+)>", text)
    target = match.group(1) if match else text
    return target.lstrip("~!")


def path_exists(path: str) -> bool:
    """Whether a path from a docstring exists under the repository, ``src/`` or the package."""
    return any((base / path).exists() for base in (ROOT, SRC, PACKAGE))


def broken_entries() -> list[tuple[str, int, str, str]]:
    """``(file, line, reference or path, why)`` for every broken one in ``src/swarmplan``."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        for line, text in docstrings(path):
            for match in ROLE.finditer(text):
                target = reference_target(match.group(1))
                if not target.startswith("swarmplan."):
                    continue
                at = line + text[: match.start()].count("\n")
                if re.search(r"\s", target):
                    found.append((rel, at, target.split()[0], "wrapped over two lines"))
                elif not resolves(target):
                    found.append((rel, at, target, "does not resolve"))
            for match in PATH.finditer(text):
                cited = match.group(1)
                if "<" in cited or path_exists(cited):
                    continue
                at = line + text[: match.start()].count("\n")
                found.append((rel, at, cited, "no such file"))
    return found


def test_known_bad_entries_are_in_the_planner_only():
    outside = sorted(e for e in KNOWN_BAD if not e[0].startswith("swarmplan/planner/"))
    assert not outside, f"only planner/ docstrings may be listed as known bad: {outside}"


def test_docstring_references_and_paths_exist():
    broken = broken_entries()
    new = [b for b in broken if (b[0], b[2]) not in KNOWN_BAD]
    known = [b for b in broken if (b[0], b[2]) in KNOWN_BAD]
    fixed = sorted(KNOWN_BAD - {(b[0], b[2]) for b in broken})
    if known:
        lines = "\n".join(f"  {f}:{n}: {what} ({why})" for f, n, what, why in known)
        warnings.warn(f"{len(known)} known broken docstring references:\n{lines}", stacklevel=1)
    if fixed:
        warnings.warn(f"KNOWN_BAD entries now fixed (remove them): {fixed}", stacklevel=1)
    assert not new, "broken docstring references:\n" + "\n".join(
        f"  {f}:{n}: {what} ({why})" for f, n, what, why in new
    )


@pytest.mark.parametrize(
    ("name", "ok"),
    [
        ("swarmplan.geometry", True),
        ("swarmplan.geometry.basis_with_z", True),
        ("swarmplan.scene.plan_section.PlanSettings.timing", True),
        ("swarmplan.geometry.no_such_function", False),
        ("swarmplan.no_such_module", False),
    ],
)
def test_the_resolver_itself(name, ok):
    assert resolves(name) is ok
