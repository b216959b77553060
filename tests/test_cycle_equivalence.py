"""The compiled cycle (C) against the independent reference, per method: random and closed loop."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from modelgen.binding.compiled import CompiledModel
from modelgen.config import SceneConfig, load_config
from modelgen.cycle_layout import METHODS, CycleLayout, default_params, initial_state, layout_of
from modelgen.reference.cycle import ReferenceCycle
from modelgen.robots import ArmModel, build_scene
from tests.tolerances import CYCLE_RANDOM_REL, CYCLE_ROLLOUT_REL

N_RANDOM = 1000
N_ROLLOUT = 2000
FLAGS = ("vdic_hold_without_contact", "vsic_hold_without_contact", "nnvsic_leak0",
         "nnvsic_project", "nnvsic_inv_mass", "nnvsic_hold_without_contact", "split_fe_accel",
         "vsic_target", "nnvsic_error_term", "nnvsic_output")

Scene = tuple[SceneConfig, tuple[ArmModel, ArmModel], CycleLayout, CompiledModel]


@pytest.fixture(scope="module")
def scene() -> Scene:
    cfg = load_config()
    arms = build_scene(cfg)
    lib = CompiledModel.load()
    lib.check_digest(cfg)
    return cfg, arms, layout_of(cfg, arms), lib


def _random_case(rng: np.random.Generator, cfg: SceneConfig, arms: tuple[ArmModel, ArmModel],
                 lay: CycleLayout) -> list[np.ndarray]:
    """Inputs, state and params drawn over the ranges the controller meets, flags included."""
    params = lay.params.unpack(default_params(cfg, arms))
    for flag in FLAGS:
        params[flag] = np.array([float(rng.integers(0, 2))])
    params["nnvsic_sign"] = np.array([rng.choice([-1.0, 1.0])])
    params["vsic_sign"] = np.array([rng.choice([-1.0, 1.0])])
    params["vdic_tau"] = np.array([rng.choice([cfg.scene.t_ref, cfg.vdic.M / cfg.vdic.B])])
    params["hic_mu_x"] = np.array([float(rng.integers(0, 2))])
    params["hic_mu_f"] = 1.0 - params["hic_mu_x"]
    params["hic_f_ed"] = rng.normal(0.0, 5.0, 6)
    params["ik_k_null"] = np.array([rng.uniform(0.0, 0.2)])
    state = lay.state.unpack(initial_state(cfg, arms))
    state["x_om"] = state["x_om"] + rng.normal(0.0, [0.05] * 3 + [0.1] * 3)
    state["dx_om"] = rng.normal(0.0, 0.05, 6)
    for i in (1, 2):
        state[f"e{i}"] = rng.uniform(-0.05, 0.05, 3)
        state[f"de{i}"] = rng.normal(0.0, 0.01, 3)
        theta = state[f"theta{i}"]
        m = lay.n_nodes * 2
        theta[:m] += rng.normal(0.0, 0.3, m)
        theta[m:2 * m] = rng.uniform(0.2, 3.0, m)
        theta[2 * m:] += rng.normal(0.0, 5.0, lay.n_nodes)
        state[f"phi{i}"] = rng.uniform(-0.02, 0.02, 1)
        state[f"k{i}"] = rng.uniform(0.0, 5000.0, 1)
    xod = np.array(cfg.object.pose0) + rng.normal(0.0, [0.05] * 3 + [0.1] * 3)
    return [arms[0].random_q(rng), arms[1].random_q(rng), rng.normal(0.0, 30.0, 6),
            rng.normal(0.0, 30.0, 6), xod, rng.normal(0.0, 0.05, 6), rng.normal(0.0, 0.05, 6),
            lay.state.pack(state), lay.params.pack(params)]  # type: ignore[arg-type]


def _rel_err(c: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(c - ref) / (1.0 + np.abs(ref))))


@pytest.mark.parametrize("method", METHODS)
def test_random_cases(scene: Scene, method: str) -> None:
    cfg, arms, lay, lib = scene
    ref = ReferenceCycle(cfg, arms, method)
    rng = np.random.default_rng(100 + METHODS.index(method))
    worst = 0.0
    for _ in range(N_RANDOM):
        case = _random_case(rng, cfg, arms, lay)
        out_c = lib.cycle(method, *case)
        out_ref = ref.step(*case)
        for c, r in zip(out_c, out_ref, strict=True):
            assert np.all(np.isfinite(r))
            worst = max(worst, _rel_err(c, r))
    assert worst <= CYCLE_RANDOM_REL


def _spring_contact(cfg: SceneConfig, width: float, stiffness: float
                    ) -> Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Wrenches of a box fixed at pose0 (true width ``width``) on the two tool points."""
    centre = np.array(cfg.object.pose0[:3])

    def wrenches(p1: np.ndarray, p2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pen1 = max(0.0, p1[1] - (centre[1] - 0.5 * width))
        pen2 = max(0.0, (centre[1] + 0.5 * width) - p2[1])
        f1 = np.array([0.0, stiffness * pen1, 0.0, 0.0, 0.0, 0.0])
        f2 = np.array([0.0, -stiffness * pen2, 0.0, 0.0, 0.0, 0.0])
        return f1, f2

    return wrenches


@pytest.mark.parametrize("method", METHODS)
def test_closed_loop_rollout(scene: Scene, method: str) -> None:
    """2,000 cycles on a spring box (0.20 m, 4500 N/m; estimate 0.22 m), C and reference.

    Each backend closes its own loop (joints follow the command with a first-order lag), so
    the comparison covers the accumulation of differences along a real trajectory.
    """
    cfg, arms, lay, lib = scene
    ref = ReferenceCycle(cfg, arms, method)
    contact = _spring_contact(cfg, 0.20, 4500.0)
    params = default_params(cfg, arms)
    xod = np.array(cfg.object.pose0)
    zero = np.zeros(6)
    alpha = 1.0 - np.exp(-cfg.scene.dt / 0.02)  # servo lag of 20 ms
    runs = []
    for backend in ("c", "ref"):
        q1, q2 = arms[0].q_rest.copy(), arms[1].q_rest.copy()
        state = initial_state(cfg, arms)
        f1 = f2 = zero
        trace = []
        for _ in range(N_ROLLOUT):
            args = (q1, q2, f1, f2, xod, zero, zero, state, params)
            out = lib.cycle(method, *args) if backend == "c" else ref.step(*args)
            q_cmd1, q_cmd2, state, diag = out
            q1 = q1 + alpha * (q_cmd1 - q1)
            q2 = q2 + alpha * (q_cmd2 - q2)
            d = lay.diag.unpack(diag)
            f1, f2 = contact(d["p_T1"], d["p_T2"])
            trace.append(np.concatenate([q1, q2, state, diag]))
        runs.append(np.array(trace))
    c_run, ref_run = runs
    assert np.all(np.isfinite(c_run))
    assert _rel_err(c_run, ref_run) <= CYCLE_ROLLOUT_REL
    f_track = c_run[:, -lay.diag.size + lay.diag.offsets["f_I"]]
    assert f_track[-1] > 0.0  # in contact at the end, not diverged
    assert np.max(np.abs(f_track)) < 10.0 * cfg.force.f_d


def _mixed_scene_text() -> str:
    """A scene of our 9-DOF arm (arm 1) and the 7-DOF xArm7 (arm 2): arms of two sizes."""
    from tests.conftest import ZOO, zoo_config_text

    by_name = {r.name: r for r in ZOO}
    first = zoo_config_text(by_name["arm9"])
    second = zoo_config_text(by_name["xarm7"])
    head, rest = first.split("[arm2]")
    arm2 = second.split("[arm2]")[1].split("[object]")[0]
    return head + "[arm2]" + arm2 + "[object]" + rest.split("[object]")[1]


@pytest.mark.parametrize("method", ["cic", "nnvsic"])
def test_arms_of_two_sizes(method: str, tmp_path: Path) -> None:
    """n1 != n2: arm 2 gets its own joint stage (nnvsic_joint_arm2); C equals the reference."""
    from modelgen.binding.compiled import build_library
    from modelgen.config import parse_config
    from modelgen.export.generate import render_tree, write_tree

    path = tmp_path / "mixed.toml"
    path.write_text(_mixed_scene_text())
    cfg = parse_config(path.read_text(), path)
    arms = build_scene(cfg)
    assert (arms[0].n, arms[1].n) == (9, 7)
    files = render_tree(cfg, arms, methods=[method])
    assert "#define NNVSIC_JOINT_ARM2_IS_ARM1 0" in files["nnvsic_model.h"]
    assert "int nnvsic_joint_arm2(" in files["nnvsic_casadi.h"]
    write_tree(files, tmp_path / "generated")
    lib = CompiledModel(build_library(tmp_path / "generated", tmp_path / "build"))
    lay = layout_of(cfg, arms)
    ref = ReferenceCycle(cfg, arms, method)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(200):
        case = _random_case(rng, cfg, arms, lay)
        for c, r in zip(lib.cycle(method, *case), ref.step(*case), strict=True):
            worst = max(worst, _rel_err(c, r))
    assert worst <= CYCLE_RANDOM_REL
