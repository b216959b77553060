"""The distribution's metadata: named nnvsic, ranges with a lock beside them, the version."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

import modelgen
from modelgen.cli.main import build_parser

REPO = Path(__file__).resolve().parents[1]


def _requirements() -> list[str]:
    doc = tomllib.loads((REPO / "pyproject.toml").read_text())
    project = doc["project"]
    assert project["name"] == "nnvsic"
    return [*project["dependencies"],
            *(r for extra in project["optional-dependencies"].values() for r in extra)]


def test_every_dependency_is_a_range_and_the_lock_pins_it() -> None:
    """Ranges in pyproject.toml, pins in requirements.lock.

    No == in pyproject.toml (a pin would refuse a neighbour's numpy); each requirement has a
    lower and an upper bound; requirements.lock pins each to a version inside its range, and
    the venv runs the lock's versions (make venv installs with -c requirements.lock).
    """
    lock = {}
    for line in (REPO / "requirements.lock").read_text().splitlines():
        if line and not line.startswith("#"):
            name, _, ver = line.partition("==")
            assert ver, f"requirements.lock: not a pin: {line}"
            lock[name.lower().replace("_", "-")] = ver
    for req in _requirements():
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)(\[[a-z,]+\])?>=([0-9.]+),<([0-9.]+)", req)
        assert m, f"not a range with both bounds: {req}"
        name, lower, upper = m.group(1).lower(), m.group(3), m.group(4)
        pinned = lock[name]
        as_tuple = [tuple(int(x) for x in v.split(".")) for v in (lower, pinned, upper)]
        assert as_tuple[0] <= as_tuple[1] < as_tuple[2], (req, pinned)
        assert metadata.version(name) == pinned, name


def test_version_is_one_and_printed() -> None:
    assert metadata.version("nnvsic") == modelgen.__version__
    text = build_parser().format_help()
    assert "--version" in text
