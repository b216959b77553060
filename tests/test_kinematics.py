"""Symbolic (CasADi) tool kinematics against Pinocchio's numerics, on every robot of the zoo."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from modelgen.config import DATA_DIR, load_config
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import build_scene
from modelgen.symbolic.kinematics import build_fk_function
from tests.tolerances import FK_ABS

N_SAMPLES = 200


def _compare_symbolic(config: Path, seed: int) -> float:
    cfg = load_config(config)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for arm in build_scene(cfg):
        fk = build_fk_function(arm, "fk")
        ref = ToolKinematics(arm)
        for _ in range(N_SAMPLES):
            q = arm.random_q(rng)
            p, r, jac = (np.array(x) for x in fk(q))
            p_ref, r_ref, j_ref = ref(q)
            assert jac.shape == (6, arm.n)
            worst = max(worst, float(np.abs(p.ravel() - p_ref).max()),
                        float(np.abs(r - r_ref).max()), float(np.abs(jac - j_ref).max()))
    return worst


def test_zoo_symbolic_equals_pinocchio(zoo_config: Path) -> None:
    assert _compare_symbolic(zoo_config, seed=1) <= FK_ABS


@pytest.mark.parametrize("name", ["default.toml", "panda.toml"])
def test_shipped_scenes_symbolic_equals_pinocchio(name: str) -> None:
    assert _compare_symbolic(DATA_DIR / "configs" / name, seed=2) <= FK_ABS


def test_jacobian_is_derivative_of_position(zoo_config: Path) -> None:
    """The analytic linear rows equal CasADi's AD of p; the angular rows give dR = skew(w) R."""
    cfg = load_config(zoo_config)
    arm = build_scene(cfg)[0]
    fk = build_fk_function(arm, "fk")
    q = ca.SX.sym("q", arm.n)
    p, r, jac = fk(q)
    lin = ca.Function("lin", [q], [ca.jacobian(p, q) - jac[0:3, :]])
    rng = np.random.default_rng(3)
    for _ in range(20):
        qv = arm.random_q(rng)
        assert np.abs(np.array(lin(qv))).max() <= FK_ABS
        # angular: dR/dq_k = skew(w_k) R
        rv = np.array(ca.Function("r", [q], [r])(qv))
        jv = np.array(ca.Function("j", [q], [jac])(qv))
        dr = ca.Function("dr", [q], [ca.jacobian(ca.vec(r), q)])
        drv = np.array(dr(qv))
        for k in range(arm.n):
            w = jv[3:6, k]
            skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
            assert np.abs(drv[:, k].reshape(3, 3, order="F") - skew @ rv).max() <= FK_ABS


def test_base_placement_and_tool_offset_are_applied() -> None:
    """At q_rest the default scene puts both tools near their initial grasp points."""
    cfg = load_config()
    for arm in build_scene(cfg):
        p, r, _ = ToolKinematics(arm)(arm.q_rest)
        assert np.isfinite(p).all()
        # the approach axis of each tool points at the other arm (along +-y of {W})
        sign = 1.0 if arm.name == "arm1" else -1.0
        assert sign * r[1, 2] > 0.9
