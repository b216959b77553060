"""The campaign's acceptance checks (issue 5): one NNVSIC set tracks all objects; backends agree.

One NNVSIC parameter set tracks all four objects, and the Python and C backends give the same
metrics on a whole case. Slow-ish: four 90 s closed loops with the C backend (about 10 s each)
and one 20 s case on both backends.
"""

from __future__ import annotations

import math

import pytest

from modelgen.cycle_layout import METHODS
from modelgen.experiments.case import run_case
from modelgen.sim.scenarios import OBJECTS
from tests.tolerances import BACKEND_METRICS_REL


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_nnvsic_steady_state_error_within_10_percent(obj: str) -> None:
    res = run_case(obj, "circle", "nnvsic", backend="c")
    m = res.metrics
    assert not m["dropped"]
    assert m["steady_state_error_N"] < 0.1 * res.scenario.f_d
    assert m["settling_time_s"] is not None


def test_python_and_c_backends_give_the_same_metrics() -> None:
    runs = [run_case("plastic", "circle", "nnvsic", backend=b, duration=20.0, seed=3)
            for b in ("c", "python")]
    c, py = (r.metrics for r in runs)
    keys = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N")
    for key in keys:
        a, b = c[key], py[key]
        assert (a is None) == (b is None), key
        if a is not None:
            assert math.isfinite(a)
            assert abs(a - b) <= BACKEND_METRICS_REL * max(1.0, abs(b)), (key, a, b)


def test_campaign_rows_include_the_ablations_on_every_trajectory() -> None:
    """The ablations and the fair comparators are rows of every object and trajectory."""
    from modelgen.cli import sim as cli
    from modelgen.experiments.campaign import ROW_LABELS, campaign_cases

    assert cli.ROW_LABELS == ROW_LABELS
    cases = campaign_cases()
    for obj in OBJECTS:
        for tr in ("circle", "rectangle"):
            labels = {c.label for c in cases if c.obj == obj and c.trajectory == tr}
            assert {"nnvsic-frozen", "nnvsic-trained", "cic-matched", "nnvsic-paper",
                    *METHODS} <= labels, (obj, tr)
    assert len(cases) == 4 * 2 * 8 + 4 * 4  # and the four baseline variants on the circle
    assert not any(c.label == "vsic-printed" for c in campaign_cases(variants=False))


def test_the_frozen_ablation_freezes_every_wnn_block() -> None:
    from modelgen.experiments.ablations import ablation_params
    from modelgen.sim.loop import make_controller

    ctrl = make_controller("c", "nnvsic")
    got = ablation_params(ctrl, "nnvsic-frozen")
    assert set(got) == {"nnvsic_rate_c", "nnvsic_rate_b", "nnvsic_rate_w"}
    assert all(float(v[0]) == 0.0 for v in got.values())


def test_table_prints_only_comparable_columns_beside_the_paper() -> None:
    """Tables 3-4 carry the paper's value only where ours measures the same thing."""
    from modelgen.experiments.campaign import (
        COMPARABLE_KEYS,
        CONTROL_COLUMNS,
        Case,
        CaseSummary,
        table_markdown,
    )
    from modelgen.sim.scenarios import make_scenario

    scen = make_scenario("plastic", "circle")
    metrics = {"settling_time_s": 1.5, "steady_state_error_N": 0.114, "overshoot_pct": 2.5,
               "iae_Ns": 60.0, "rmse_N": 4.3, "steady_state_error_true_N": 0.0123,
               "noise_floor_N": 0.113, "band_entry_s": 1.4, "iae_approach_Ns": 50.0,
               "iae_hold_Ns": 3.0, "rmse_hold_N": 0.2, "push1_peak_deviation_N": 0.05,
               "push1_recovery_time_s": 0.0, "push2_peak_deviation_N": 0.06,
               "push2_recovery_time_s": None}
    sums = [CaseSummary(Case("plastic", "circle", lab),
                        dict(metrics, dropped=lab == "nnvsic-paper"), None,  # type: ignore[arg-type]
                        scen, {"tracked": lab != "nnvsic-paper",
                               "failure": "" if lab != "nnvsic-paper" else "dropped"})
            for lab in ("cic", "nnvsic", "nnvsic-frozen", "nnvsic-paper")]
    text = table_markdown(sums, "c")
    main = text.split("### Table 3")[0]
    head = next(line for line in main.splitlines() if line.startswith("| Material"))
    assert head.count("|") == 3 + len(COMPARABLE_KEYS) + 1
    assert "Steady-state error" not in head and "0.11 (51.00)" not in main
    assert "| Plastic box | Circle | Method 1 (CIC) | 1.50 (9.96) | 2.50 (146.91) |" in main
    assert "| Plastic box | Circle | NNVSIC, WNN frozen at θ₀ | 1.50 (—) |" in main
    assert "noise floor (0.11-0.11 N in these cases)" in main
    ctl = text.split("### Table 3")[1]
    chead = next(line for line in ctl.splitlines() if line.startswith("| Material"))
    for h in ("tracked", "settling, true (s)", "overshoot, true (%)", "overshoot floor (%)",
              "IAE, true (N s)", "IAE floor (N s)", "SSE, true (N)", "SSE floor (N)",
              "band entry (s)", "RMSE in motion, true (N)", "push peak, true (N)",
              "push recovery (s)"):
        assert f"| {h} |" in chead, h
    assert len(CONTROL_COLUMNS) == 11
    # a dropped object is a failure: the cell says so and no metric of the run is shown
    assert ("| Plastic box | Circle | NNVSIC, printed law | no, dropped | failed: dropped | — |"
            in ctl)
    assert "| Plastic box | Circle | NNVSIC, printed law | failed: dropped (" in main


ACCEPT_BAND_ENTRY_S = {"plastic": 2.5, "cardboard": 2.5, "sponge": 8.0, "balloon": 8.0}
"""Acceptance: the true squeeze enters f_d +- 10 % within this time (s) of the start of the
squeeze (the lifecycle's SQUEEZE phase, 0.6 s after the grasp: the tare at rest and the
closing of the 2 cm stand-off, the same for every method, come before; 1 cm of gap per side
and the f_d ramp are included). Measured with the default parameter set since the lifecycle:
NNVSIC 1.9, 1.8, 4.2, 5.8 s; the WNN frozen at theta0: 3.8, 3.8, 15.4, 22.3 s (before it,
from the start: 1.6, 1.6, 3.9, 5.5 and 3.5, 3.5, 15.1, 22.3 s). The thresholds, kept from
then, sit between: this is where adaptation matters (the hold is tracked either way, see
test below)."""


def _accepted(obj: str, metrics: dict[str, object], tracked_ok: bool) -> bool:
    entry, start = metrics["band_entry_s"], metrics["squeeze_phase_s"]
    return (tracked_ok and entry is not None and start is not None
            and float(entry) - float(start) <= ACCEPT_BAND_ENTRY_S[obj])  # type: ignore[arg-type]


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_adaptation_is_what_passes_the_acceptance(obj: str) -> None:
    """NNVSIC passes; the same controller with its WNN frozen at theta0 fails, on every object.

    Both track the hold (the true squeeze stays in the band from 40 s on): the frozen WNN is a
    fixed stiffness-free impedance that integrates the force error too. What the adaptation
    buys is the approach: it brings the squeeze into the band 2-4x sooner.
    """
    from modelgen.experiments.ablations import ablation_params
    from modelgen.experiments.tracking import tracked
    from modelgen.sim.loop import make_controller

    results = {}
    for label in ("nnvsic", "nnvsic-frozen"):
        ctrl = make_controller("c", "nnvsic")
        res = run_case(obj, "circle", "nnvsic", backend="c", controller=ctrl,
                       params=ablation_params(ctrl, label))
        verdict = tracked(res.trace, res.scenario, res.metrics)
        assert verdict.tracked, (label, verdict)  # both hold the squeeze
        results[label] = res.metrics
    assert _accepted(obj, results["nnvsic"], True)
    assert not _accepted(obj, results["nnvsic-frozen"], True)
    a, f = results["nnvsic"], results["nnvsic-frozen"]
    assert float(f["iae_approach_Ns"]) > 1.4 * float(a["iae_approach_Ns"])


@pytest.mark.parametrize("obj", ["plastic", "sponge"])
def test_the_centres_and_widths_carry_the_adaptation(obj: str) -> None:
    """Adapting only c and b passes the acceptance; adapting only W does not (README).

    Measured band entries: c and b only 1.65 s (plastic), 4.1 s (sponge); W only 2.6 s and
    12.1 s; all three 1.6 s and 3.9 s.
    """
    from modelgen.experiments.tracking import tracked
    from modelgen.sim.loop import make_controller

    for rates, ok in (({"nnvsic_rate_w": 0.0}, True),
                      ({"nnvsic_rate_c": 0.0, "nnvsic_rate_b": 0.0}, False)):
        ctrl = make_controller("c", "nnvsic")
        res = run_case(obj, "circle", "nnvsic", backend="c", controller=ctrl, params=rates)
        verdict = tracked(res.trace, res.scenario, res.metrics)
        assert _accepted(obj, res.metrics, verdict.tracked) is ok, (rates, res.metrics)


SWEEP_CELLS = [
    # (k_e N/m, width error m, nnvsic tracks, frozen WNN tracks): README, "The sweep"
    (5000.0, 0.02, True, False),   # a gap to close: adaptation wins
    (1581.13883008, 0.03, True, False),
    (1581.13883008, -0.02, False, True),  # estimate too narrow: the frozen WNN wins
]


@pytest.mark.parametrize(("k_e", "w_err", "nn_ok", "frozen_ok"), SWEEP_CELLS)
def test_where_the_sweep_says_adaptation_matters(k_e: float, w_err: float, nn_ok: bool,
                                                 frozen_ok: bool) -> None:
    """The sweep's verdicts of NNVSIC and the frozen WNN in three cells of the default grid."""
    from modelgen.experiments.sweep import SweepCase, make_settings, run_sweep_case

    settings = make_settings(methods=["nnvsic", "nnvsic-frozen"],
                             stiffness=f"{k_e}:{k_e}:1", width_error=f"{w_err}:{w_err}:1")
    got = {label: run_sweep_case((settings, SweepCase(label, 0, 0, k_e, w_err)))["verdict"]
           for label in ("nnvsic", "nnvsic-frozen")}
    assert got["nnvsic"]["tracked"] is nn_ok, got
    assert got["nnvsic-frozen"]["tracked"] is frozen_ok, got
