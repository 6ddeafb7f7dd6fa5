"""Paths of the repository for the tests: ``from tests.helpers import SCENES``."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
ROBOTS = ROOT / "robots"
DATA = ROOT / "tests" / "data"


def scene_subset(name: str, keep: list[int], out: Path, points: dict | None = None) -> Path:
    """Write the repository scene ``name`` cut to the targets ``keep`` (in that order) to ``out``.

    Args:
        name: A scene of ``scenes/`` (without ``.toml``).
        keep: Indices of its targets to keep.
        out: The file to write (the robot's relative path is made absolute).
        points: New coordinates of some kept targets, by their index in ``keep``.
    """
    import tomllib

    from tests import toml_writer

    doc = tomllib.loads((SCENES / f"{name}.toml").read_text())
    every = doc["targets"]["points"]
    doc["targets"]["points"] = [every[k] for k in keep]
    for k, p in (points or {}).items():
        doc["targets"]["points"][k] = p
    robot = doc["robot"]
    if "urdf" in robot:
        robot["urdf"] = str((SCENES / robot["urdf"]).resolve())
    out.write_text(toml_writer.dumps(doc), encoding="utf-8")
    return out
