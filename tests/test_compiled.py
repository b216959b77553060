"""The compiled C library against the reference (Pinocchio numerics), for every robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from modelgen.binding.compiled import CompiledModel, build_library
from modelgen.config import load_config
from modelgen.errors import NnvsicError
from modelgen.export.generate import render_tree, write_tree
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import build_scene
from tests.tolerances import FK_C_ABS

N_SAMPLES = 300
REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_LIBRARY = REPO_ROOT / "build" / "libnnvsic.so"
"""The checkout's library of the default scene (``make build``)."""


def _worst_error(lib: CompiledModel, config: Path | None, seed: int) -> float:
    cfg = load_config(config)
    lib.check_digest(cfg)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for k, arm in enumerate(build_scene(cfg), start=1):
        assert lib.nq[k - 1] == arm.n
        ref = ToolKinematics(arm)
        for _ in range(N_SAMPLES):
            q = arm.random_q(rng)
            p, r, jac = lib.tool_pose(k, q)
            p_ref, r_ref, j_ref = ref(q)
            worst = max(worst, float(np.abs(p - p_ref).max()), float(np.abs(r - r_ref).max()),
                        float(np.abs(jac - j_ref).max()))
    return worst


def test_default_library_equals_reference() -> None:
    """build/libnnvsic.so (make build, from generated/) against Pinocchio on the 9-DOF scene."""
    lib = CompiledModel(DEFAULT_LIBRARY)
    assert lib.nq == (9, 9)
    assert _worst_error(lib, None, seed=11) <= FK_C_ABS


def test_zoo_compiled_equals_reference(zoo_config: Path, tmp_path: Path) -> None:
    """Generate and compile each robot's scene, then compare the C code with Pinocchio."""
    gen = tmp_path / "generated"
    write_tree(render_tree(load_config(zoo_config)), gen)
    lib = CompiledModel(build_library(gen, tmp_path / "build"))
    assert _worst_error(lib, zoo_config, seed=12) <= FK_C_ABS


def test_library_of_another_scene_is_refused() -> None:
    lib = CompiledModel(DEFAULT_LIBRARY)
    with pytest.raises(NnvsicError, match="generated from another scene"):
        lib.check_digest(load_config(REPO_ROOT / "modelgen/data/configs/panda.toml"))


def test_bad_arguments_raise() -> None:
    lib = CompiledModel(DEFAULT_LIBRARY)
    with pytest.raises(ValueError, match="arm must be 1 or 2"):
        lib.tool_pose(3, np.zeros(9))
    with pytest.raises(ValueError, match="q must have shape"):
        lib.tool_pose(1, np.zeros(7))
    with pytest.raises(NnvsicError, match="not found"):
        CompiledModel(Path("/nonexistent/libnnvsic.so"))
