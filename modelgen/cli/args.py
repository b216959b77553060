"""Argument checks shared by the commands: pairs, numbers, seeds, configs, objects.

Each refuses a bad value with one line (:class:`modelgen.errors.NnvsicError`: exit 2).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path
from typing import Any

from modelgen.config import MAX_MAGNITUDE, ObjectSection
from modelgen.errors import NnvsicError
from modelgen.sim.scenarios import OBJECTS, ObjectSpec, load_objects


def parse_pairs(items: list[str] | None, flag: str) -> dict[str, str]:
    """``NAME=VALUE`` items of a repeated flag as a dict (a bad item: one line)."""
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise NnvsicError(f"{flag} expects NAME=VALUE, got '{item}'")
        out[key.strip()] = value.strip()
    return out


def parse_params(items: list[str] | None, config: str | None) -> dict[str, Any]:
    """The params blocks of every ``--param section.field=VALUE`` (modelgen.param_names).

    Prints one line per deprecated name used.
    """
    pairs = parse_pairs(items, "--param")
    if not pairs:
        return {}
    from modelgen.config import load_config
    from modelgen.param_names import resolve_all
    from modelgen.robots import build_scene

    cfg = load_config(config)
    blocks, notes = resolve_all(cfg, build_scene(cfg), pairs.items())
    for note in notes:
        print(f"nnvsic: warning: {note}", file=sys.stderr)
    return dict(blocks)


def check_positive(name: str, value: float | None, strict: bool = True,
              most: float = MAX_MAGNITUDE) -> None:
    """Refuse a flag's value unless it is finite, > 0 (>= 0 unless ``strict``) and <= ``most``.

    ``most`` defaults to the bound of every number of a config (MAX_MAGNITUDE, 1e9).
    """
    if value is None:
        return
    bad = not math.isfinite(value) or (value <= 0.0 if strict else value < 0.0)
    if bad:
        raise NnvsicError(f"{name} must be {'> 0' if strict else '>= 0'}, got {value:g}")
    if value > most:
        raise NnvsicError(f"{name} must be <= {most:g}, got {value:g}")


def check_seed(value: int) -> None:
    """Refuse a seed outside [0, :data:`MAX_SEED`]."""
    if not 0 <= value <= MAX_SEED:
        raise NnvsicError(f"--seed must be >= 0 and <= {MAX_SEED}, got {value}")


def check_config_file(path: str | None) -> None:
    """Refuse a ``--config`` that is not a file (None: the default scene)."""
    if path is not None and not Path(path).is_file():
        raise NnvsicError(f"config file not found: {path}")


def user_objects(path: str | None) -> dict[str, ObjectSpec]:
    """The objects of ``--object-file`` (empty without one)."""
    return load_objects(path) if path else {}


def chosen_object(name: str | None, objects: dict[str, ObjectSpec]) -> str:
    """``--object``, or the one object of ``--object-file`` when ``--object`` is left out."""
    if name is not None:
        return name
    if len(objects) == 1:
        return next(iter(objects))
    if objects:
        raise NnvsicError(f"--object: the object file holds {len(objects)} objects "
                          f"({', '.join(objects)}); name one")
    raise NnvsicError(f"--object is required (one of {', '.join(OBJECTS)}, or an object of "
                      "--object-file)")


def warn_rest_pose(config: str | None) -> None:
    """One line on stderr per arm whose ``q_rest`` is off its approach pose."""
    from modelgen.config import load_config
    from modelgen.robots import build_scene
    from modelgen.scene.targets import rest_pose_warnings

    cfg = load_config(config)
    for line in rest_pose_warnings(cfg, build_scene(cfg)):
        print(f"nnvsic: warning: {line}", file=sys.stderr)


TRAJECTORY_HELP = ("circle, rectangle, or a path file: CSV with the header "
                   "t,x,y,z,roll,pitch,yaw (object pose relative to [object] pose0; s, m, rad; "
                   "docs/simulation.md)")
"""Help of every ``--trajectory``."""


def check_trajectory(spec: str, config: str | None) -> Any:
    """``--trajectory``: a paper kind as it is, a path file loaded and checked.

    The file is checked against the scene's command limits
    (:func:`modelgen.sim.trajectories.scene_path`); a bad one is one line.
    """
    from modelgen.config import load_config
    from modelgen.sim.trajectories import scene_path

    return scene_path(spec, load_config(config).safety)


MAX_SEED = 2**63 - 1
"""Largest ``--seed`` (a 64-bit signed integer, as JSON readers and numpy take it)."""


MAX_WIDTH = float(next(f for f in dataclasses.fields(ObjectSection)
                       if f.name == "width_estimate").metadata["max"])
"""Largest ``--width`` and ``--width-estimate`` (m): the config's bound of width_estimate."""


MAX_DURATION = 3600.0
"""Largest ``--duration`` (s), as the scenario checks it."""
