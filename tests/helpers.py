"""Paths of the repository for the tests: ``from tests.helpers import SCENES``."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
ROBOTS = ROOT / "robots"
DATA = ROOT / "tests" / "data"
