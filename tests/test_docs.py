"""The README stays short and its commands stay CI's; every link in the docs leads somewhere."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").glob("*.md"))]


def code_blocks(text: str) -> list[tuple[str, str]]:
    """``(language, body)`` of every fenced block."""
    return re.findall(r"^```(\w*)\n(.*?)^```", text, flags=re.S | re.M)


def test_the_readme_is_short():
    assert len((ROOT / "README.md").read_text(encoding="utf-8").splitlines()) <= 150


def test_ci_runs_the_readmes_test_command_word_for_word():
    blocks = code_blocks((ROOT / "README.md").read_text(encoding="utf-8"))
    assert [language for language, _ in blocks[:2]] == ["bash", "bash"]
    assert "swarmplan plan scenes/paper.toml --link-margin 1" in blocks[0][1]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    for line in blocks[1][1].strip().splitlines():
        assert line in ci, line


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves(page):
    text = page.read_text(encoding="utf-8")
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name}: {target}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_example_and_scene_named_exists(page):
    text = page.read_text(encoding="utf-8")
    for name in re.findall(r"\b((?:examples|scenes|robots)/[\w.]+\.(?:py|toml|urdf))\b", text):
        assert (ROOT / name).is_file(), f"{page.name}: {name}"
