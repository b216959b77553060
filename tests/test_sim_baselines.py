"""Closed-loop checks of the baselines' readings of docs/paper.md.

VSIC's stiffness varies and settles where the object needs it; VDIC is stable, its
per-sample reading is not.

Each case is one 90 s circle on the compiled loop (about 0.5 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from modelgen.config import load_config
from modelgen.experiments.ablations import ablation_params
from modelgen.experiments.case import run_case
from modelgen.experiments.tracking import tracked
from modelgen.sim.loop import make_controller
from modelgen.sim.scenarios import OBJECTS


def _run(obj: str, label: str, method: str):  # type: ignore[no-untyped-def]
    ctrl = make_controller("c", method)
    res = run_case(obj, "circle", method, backend="c", controller=ctrl,
                   params=ablation_params(ctrl, label))
    return res, tracked(res.trace, res.scenario, res.metrics)


@pytest.mark.parametrize("obj", ["plastic", "sponge"])
def test_vsic_stiffness_settles_where_the_object_needs_it(obj: str) -> None:
    """Law target: at rest K (d - e) = f_d per arm, so K = f_d / (d - e), e the offset held.

    K starts at Table 2's 0, grows while the squeeze is short, and ends at a value that
    depends on the object (about 480 N/m on the plastic box, 200 N/m on the sponge).
    """
    cfg = load_config()
    res, verdict = _run(obj, "vsic", "vsic")
    assert verdict.tracked, verdict
    tr, t = res.trace, res.trace["t"]
    hold = t > 40.0
    assert tr["K"][0] == 0.0
    k_end = float(np.mean(tr["K1"][hold]))
    e_end = float(np.mean(tr["e1_y"][hold]))
    f_end = float(np.mean(tr["N1"][hold]))
    assert k_end > 100.0  # it varies: not the near-zero K of the descent reading
    assert k_end == pytest.approx(f_end / (cfg.vsic.depth - e_end), rel=0.02)


def test_vsic_stiffness_differs_between_objects() -> None:
    ks = {o: float(np.mean(_run(o, "vsic", "vsic")[0].trace["K"][-2000:]))
          for o in ("plastic", "sponge")}
    assert ks["plastic"] > 1.8 * ks["sponge"]


def test_vsic_descent_reading_keeps_k_near_zero() -> None:
    res, _ = _run("plastic", "vsic-descent", "vsic")
    assert float(np.max(res.trace["K"])) < 10.0


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_vdic_with_sigma_per_impedance_time_constant_tracks(obj: str) -> None:
    res, verdict = _run(obj, "vdic", "vdic")
    assert verdict.tracked, verdict
    assert res.metrics["steady_state_error_true_N"] < 0.05 * res.scenario.f_d


def test_vdic_per_sample_reading_limit_cycles() -> None:
    """Sigma per 5 ms sample: sigma M / (B t_ref) = 0.91, and the servo lag makes it cycle."""
    res, verdict = _run("plastic", "vdic-sample", "vdic")
    # since the grasp lifecycle the cycling squeeze lets the box slip out by 40 s: dropped
    assert not verdict.tracked and verdict.failure in ("out of band", "dropped")
    t, f = res.trace["t"], res.trace["f_true"]
    swing = f[(t > 5.0) & (t < 20.0)]
    assert np.ptp(swing) > 0.5 * res.scenario.f_d  # it cycles, while held
    assert res.metrics["steady_state_error_true_N"] > 0.2 * res.scenario.f_d
