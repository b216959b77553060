"""The campaign's acceptance checks (issue 5): one NNVSIC set tracks all objects; backends agree.

One NNVSIC parameter set tracks all four objects, and the Python and C backends give the same
metrics on a whole case. Slow-ish: four 90 s closed loops with the C backend (about 10 s each)
and one 20 s case on both backends.
"""

from __future__ import annotations

import math
from typing import Any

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
              "push floor, true (N)", "push peak, measured (N)", "push floor, measured (N)",
              "K change at push (N/m)", "K change floor (N/m)", "push recovery (s)",
              "Lyapunov margin min (1/s)", "Lyapunov violated (share)"):
        assert f"| {h} |" in chead, h
    assert len(CONTROL_COLUMNS) == 18
    # a dropped object is a failure: the cell says so and no metric of the run is shown
    assert ("| Plastic box | Circle | NNVSIC, printed law | no, dropped | failed: dropped | — |"
            in ctl)
    assert "| Plastic box | Circle | NNVSIC, printed law | failed: dropped (" in main


ACCEPT_SEEDS = (0, 1, 2)
"""Seeds of the acceptance runs, each with its own draws (sensor noise, F/T biases, arm
calibration: ``modelgen.sim.draws``)."""


def _seeded(obj: str, label: str, params: dict[str, float] | None = None) -> list[Any]:
    """The runs of ``label`` on ``obj`` (circle) over :data:`ACCEPT_SEEDS`, as summaries.

    ``params``: fields changed beyond the label's own.
    """
    from modelgen.experiments.ablations import ablation_params, method_of
    from modelgen.experiments.campaign import Case, CaseSummary
    from modelgen.experiments.tracking import tracked
    from modelgen.sim.loop import make_controller

    out = []
    for seed in ACCEPT_SEEDS:
        ctrl = make_controller("c", method_of(label))
        res = run_case(obj, "circle", method_of(label), backend="c", controller=ctrl,
                       params={**ablation_params(ctrl, label), **(params or {})}, seed=seed,
                       draws=True)
        verdict = tracked(res.trace, res.scenario, res.metrics)
        out.append(CaseSummary(Case(obj, "circle", label, seed=seed), res.metrics, res.trace,
                               res.scenario, {"tracked": verdict.tracked,
                                              "failure": verdict.failure}))
    return out


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_adaptation_beats_freezing_and_a_matched_damper_beyond_the_spread(obj: str) -> None:
    """NNVSIC beats the frozen WNN and the matched CIC beyond the seeds' spread.

    It enters the band and settles sooner than the WNN frozen at theta0 and than CIC with
    NNVSIC's own M and B, on every object, by more than the seeds' spread (compare(): mean +
    sd below the other's mean - sd; no threshold fitted between two numbers).

    All three hold the squeeze (tracked on every seed): what the adaptation buys is the
    approach, and not merely because the frozen WNN starts at a bad theta0 (the matched CIC,
    a plain damper with the same M and B, loses too).
    """
    from modelgen.experiments.campaign import compare

    mine = _seeded(obj, "nnvsic")
    assert all(s.verdict["tracked"] for s in mine)
    for other in ("nnvsic-frozen", "cic-matched"):
        theirs = _seeded(obj, other)
        assert all(s.verdict["tracked"] for s in theirs), other
        for key in ("band_entry_s", "settling_time_true_s", "iae_true_Ns"):
            assert compare(mine, theirs, key) == "beats", (other, key)


@pytest.mark.parametrize("obj", ["plastic", "sponge"])
def test_the_centres_and_widths_carry_the_adaptation(obj: str) -> None:
    """Adapting only c and b enters the band sooner than adapting only W (README).

    Beyond the seeds' spread.
    """
    from modelgen.experiments.campaign import compare

    cb = _seeded(obj, "nnvsic", {"nnvsic_rate_w": 0.0})
    w = _seeded(obj, "nnvsic", {"nnvsic_rate_c": 0.0, "nnvsic_rate_b": 0.0})
    assert compare(cb, w, "band_entry_s") == "beats"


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
