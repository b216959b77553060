"""The margin of the paper's Lyapunov condition: the twin's, the C cycle's, the metric's.

The condition (docs/paper.md, "The stability condition"): the proof of Section 4 needs
0 < rho <= min(alpha_1, alpha_2), alpha_1 = (B - 1/2)/M, alpha_2 = beta_1/2 - beta_2*,
beta_2* = (2 beta_2 + 1/(2M)) Gamma^T Gamma. The diagnostics ``lyap1``/``lyap2`` carry
min(alpha_1, alpha_2) of each arm. These tests write the formula out once more, hold the
twin to it on the twin's own Gamma (itself held to finite differences in test_wnn.py), hold
the compiled cycle to the twin, and check the metric of a run.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from modelgen.binding import Controller
from modelgen.binding.compiled import CompiledModel
from modelgen.config import SceneConfig, load_config
from modelgen.cycle_layout import (
    METHODS,
    N_INPUTS,
    CycleLayout,
    default_params,
    initial_state,
    layout_of,
)
from modelgen.experiments.case import run_case
from modelgen.experiments.metrics import NO_MARGIN, stability_margin
from modelgen.reference.cycle import ReferenceCycle
from modelgen.reference.wnn import wnn_eval
from modelgen.robots import ArmModel, build_scene
from modelgen.sim.loop import _python_loop, configure_controller, make_controller
from modelgen.sim.scenarios import make_scenario
from tests.tolerances import CYCLE_RANDOM_REL

Scene = tuple[SceneConfig, tuple[ArmModel, ArmModel], CycleLayout]
N_CASES = 200


@pytest.fixture(scope="module")
def scene() -> Scene:
    cfg = load_config()
    arms = build_scene(cfg)
    return cfg, arms, layout_of(cfg, arms)


def _paper_margin(gamma: np.ndarray, M: float, B: float, beta1: float, beta2: float) -> float:
    """min(alpha_1, alpha_2) as Section 4 of the paper defines them (after Eq. 50 and 51)."""
    alpha1 = (B - 0.5) / M
    beta2_star = (2.0 * beta2 + 1.0 / (2.0 * M)) * float(gamma @ gamma)
    return min(alpha1, beta1 / 2.0 - beta2_star)


def _cases(scene: Scene, seed: int) -> list[list[np.ndarray]]:
    """Cycle inputs whose WNN parameters give margins of both signs, alpha_1 binding in some.

    W spans 1e-4 ... 10 (theta0 has W = 10), centres up to several widths off the inputs;
    one case in four has B = 20.5 N s/m, so that alpha_1 = 0.1 < beta_1/2 = 0.125, and its
    nodes far from the inputs with small weights, so that alpha_2 is near beta_1/2.
    """
    cfg, arms, lay = scene
    rng = np.random.default_rng(seed)
    out = []
    m = lay.n_nodes * N_INPUTS
    for k in range(N_CASES):
        params = lay.params.unpack(default_params(cfg, arms))
        if k % 4 == 3:
            params["nnvsic_B"] = np.array([20.5])
        state = lay.state.unpack(initial_state(cfg, arms))
        for i in (1, 2):
            state[f"e{i}"] = rng.uniform(-0.02, 0.02, 3)
            state[f"de{i}"] = rng.normal(0.0, 0.01, 3)
            theta = state[f"theta{i}"]
            theta[m:2 * m] = rng.uniform(0.2, 3.0, m)
            sign = rng.choice([-1.0, 1.0], lay.n_nodes)
            if k % 4 == 3:  # nodes far from the inputs and small weights: Gamma near 0
                theta[:m] = rng.choice([-1.0, 1.0], m) * rng.uniform(10.0, 20.0, m)
                theta[2 * m:] = sign * 10.0 ** rng.uniform(-4, -2)
            else:
                theta[:m] = rng.normal(0.0, 2.0, m)
                theta[2 * m:] = sign * 10.0 ** rng.uniform(-4, 1)
        q = [arms[0].q_rest + rng.normal(0.0, 0.02, arms[0].n),
             arms[1].q_rest + rng.normal(0.0, 0.02, arms[1].n)]
        out.append([q[0], q[1], rng.normal(0.0, 20.0, 6), rng.normal(0.0, 20.0, 6),
                    np.array(cfg.object.pose0), np.zeros(6), np.zeros(6),
                    lay.state.pack(state), lay.params.pack(params)])  # type: ignore[arg-type]
    return out


def test_twin_margin_is_the_papers_condition(scene: Scene) -> None:
    cfg, arms, lay = scene
    ref = ReferenceCycle(cfg, arms, "nnvsic")
    signs = set()
    alpha1_bound = 0
    for case in _cases(scene, 7):
        diag = lay.diag.unpack(ref.step(*case)[3])
        s = lay.state.unpack(case[7])
        p = lay.params.unpack(case[8])
        M, B = float(p["nnvsic_M"][0]), float(p["nnvsic_B"][0])
        for i in (1, 2):
            x = np.array([s[f"e{i}"][1] / p["nnvsic_e_scale"][0],
                          diag[f"df{i}"][1] / p["nnvsic_f_scale"][0]])
            _, gamma = wnn_eval(x, s[f"theta{i}"], lay.n_nodes, N_INPUTS, cfg.nnvsic.wavelet)
            want = _paper_margin(gamma, M, B, float(p["nnvsic_beta1"][0]),
                                 float(p["nnvsic_beta2"][0]))
            got = float(diag[f"lyap{i}"][0])
            assert abs(got - want) <= 1e-12 * (1.0 + abs(want)), (i, got, want)
            signs.add(want > 0)
            alpha1_bound += want == (B - 0.5) / M
    assert signs == {True, False}  # the cases hold and break the condition
    assert alpha1_bound > 0  # and some are bound by alpha_1


@pytest.mark.parametrize("method", METHODS)
def test_c_margin_equals_the_twins(scene: Scene, method: str) -> None:
    cfg, arms, lay = scene
    lib = CompiledModel.load()
    lib.check_digest(cfg)
    ref = ReferenceCycle(cfg, arms, method)
    worst = 0.0
    values = []
    for case in _cases(scene, 11):
        d_c = lay.diag.unpack(lib.cycle(method, *case)[3])
        d_r = lay.diag.unpack(ref.step(*case)[3])
        for i in (1, 2):
            c, r = float(d_c[f"lyap{i}"][0]), float(d_r[f"lyap{i}"][0])
            worst = max(worst, abs(c - r) / (1.0 + abs(r)))
            values.append(r)
    assert worst <= CYCLE_RANDOM_REL
    if method == "nnvsic":
        assert min(values) < 0.0 < max(values)
    else:
        assert values == [0.0] * len(values)  # no WNN, no condition


def test_margin_at_theta0_breaks_the_condition(scene: Scene) -> None:
    """W(0) = 10 (Table 2): ||Gamma||^2 is far above beta_1 / (2 (2 beta_2 + 1/(2M)))."""
    cfg, arms, lay = scene
    ref = ReferenceCycle(cfg, arms, "nnvsic")
    case = _cases(scene, 3)[0]
    case[7] = initial_state(cfg, arms)
    case[8] = default_params(cfg, arms)
    d = lay.diag.unpack(ref.step(*case)[3])
    bound = cfg.nnvsic.beta1 / (2.0 * (2.0 * cfg.nnvsic.beta2 + 0.5 / cfg.nnvsic.M))
    assert bound == pytest.approx(0.052, abs=5e-4)  # the audit's ||Gamma||^2 < 0.052
    assert d["lyap1"][0] < -100.0 and d["lyap2"][0] < -100.0


def test_stability_margin_metric() -> None:
    t = np.arange(8) * 0.5
    margin = np.array([0.3, 0.1, 0.0, -0.2, 0.05, -1.0, 0.2, 0.4])
    m = stability_margin(t, margin)
    assert m.lyap_margin_min == -1.0
    assert m.lyap_violated_share == pytest.approx(3 / 8)  # 0 counts as violated (rho > 0)
    assert m.lyap_first_violation_s == 1.0
    active = np.array([1, 1, 0, 0, 1, 0, 1, 1], dtype=bool)
    m = stability_margin(t, margin, active)
    assert m.lyap_margin_min == 0.05
    assert m.lyap_violated_share == 0.0
    assert m.lyap_first_violation_s is None
    assert stability_margin(t, margin, np.zeros(8, dtype=bool)) == NO_MARGIN
    with pytest.raises(ValueError):
        stability_margin(t, margin, np.ones(3, dtype=bool))


def test_case_reports_the_margin_for_nnvsic_only() -> None:
    res = run_case("plastic", "circle", "nnvsic", duration=3.0)
    lyap = res.trace["lyap"]
    phase_ok = np.isin(res.trace["phase"], [2, 3, 4, 5])  # approach ... release
    assert res.metrics["lyap_margin_min"] == pytest.approx(float(lyap[phase_ok].min()))
    assert res.metrics["lyap_violated_share"] == pytest.approx(
        float(np.mean(lyap[phase_ok] <= 0.0)))
    # the printed gains and W(0) = 10 break the condition from the first cycle on
    assert res.metrics["lyap_violated_share"] == 1.0
    cic = run_case("plastic", "circle", "cic", duration=3.0)
    assert np.all(cic.trace["lyap"] == 0.0)
    assert cic.metrics["lyap_margin_min"] is None
    assert cic.metrics["lyap_violated_share"] is None


def test_trace_column_is_the_smaller_arm() -> None:
    """The trace's ``lyap`` is min(lyap1, lyap2) of each cycle, on a run whose arms differ.

    In closed loop the two arms see the same e and df, so their margins are equal; here arm
    2's centres start far from the inputs (Gamma = 0, margin beta_1/2) and arm 1 at theta0
    (margin < 0), so min and max differ (until the projection brings arm 2's centres back).
    """
    ctrl = make_controller("c", "nnvsic")
    assert isinstance(ctrl, Controller)
    scen = make_scenario("plastic", "circle", seed=3, duration=0.5)
    lay = ctrl.layout
    m = lay.n_nodes * N_INPUTS
    diags: list[tuple[float, float]] = []
    step = ctrl.step

    def recorded(*args: Any, **kwargs: Any) -> Any:
        r = step(*args, **kwargs)
        diags.append((float(r.diag["lyap1"]), float(r.diag["lyap2"])))
        return r

    ctrl.reset()
    configure_controller(ctrl, scen)
    state = lay.state.unpack(ctrl.state)
    state["theta2"][:m] = 1000.0
    ctrl.state = lay.state.pack(state)  # type: ignore[arg-type]
    ctrl.step = recorded  # type: ignore[method-assign]
    trace = _python_loop(ctrl, scen)
    arms = np.array(diags)
    assert arms[0, 0] < 0.0 < arms[0, 1]
    assert np.all(arms[:, 0] < 0.0)
    np.testing.assert_array_equal(trace["lyap"], arms.min(axis=1))
