"""Metrics of modelgen.experiments.metrics on synthetic signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modelgen.experiments import metrics as mt
from modelgen.experiments.paper_tables import METRIC_KEYS, PAPER_TABLES, paper_row

DT = 1e-3


def _t(end: float) -> np.ndarray:
    return np.arange(0.0, end, DT)


def test_first_order_step_settling_time() -> None:
    """A first-order step f_d (1 - exp(-t/tau)) settles into the 10 % band at tau ln 10."""
    t = _t(20.0)
    tau, f_d = 1.5, 40.0
    f = f_d * (1.0 - np.exp(-t / tau))
    ts = mt.settling_time(t, f, f_d)
    assert ts == pytest.approx(tau * math.log(10.0), abs=2 * DT)
    over, reached = mt.overshoot_pct(t, f, f_d)
    assert over == 0.0 and not reached


def test_second_order_overshoot() -> None:
    """An underdamped step overshoots by exp(-zeta pi / sqrt(1 - zeta^2))."""
    t = _t(30.0)
    zeta, wn, f_d = 0.3, 2.0, 15.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    f = f_d * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2)
                                             * np.sin(wd * t)))
    over, reached = mt.overshoot_pct(t, f, f_d)
    assert reached
    assert over == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)),
                                 rel=1e-4)
    # settling into +-10 %: the last time the envelope-bounded response leaves the band
    ts = mt.settling_time(t, f, f_d)
    out = np.flatnonzero(np.abs(f - f_d) > 0.1 * f_d)
    assert ts == pytest.approx(t[out[-1] + 1])


def test_iae_rmse_sse_of_constants() -> None:
    t = _t(10.0 + DT / 2)  # 0 .. 10 s inclusive
    f_d = 40.0
    f = np.full_like(t, f_d - 2.0)
    assert mt.iae(t, f, f_d) == pytest.approx(2.0 * 10.0, rel=1e-9)
    assert mt.rmse(t, f, f_d) == pytest.approx(2.0)
    sse, peak = mt.steady_state_error(t, f, f_d, window=2.0)
    assert sse == pytest.approx(2.0) and peak == pytest.approx(2.0)
    alt = f_d + 3.0 * np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    assert mt.rmse(t, alt, f_d) == pytest.approx(3.0)


def test_not_settled_and_windows() -> None:
    t = _t(10.0)
    f_d = 10.0
    f = np.where(t < 5.0, f_d, 0.0)  # in the band, then lost
    assert mt.settling_time(t, f, f_d) is None
    # with the settling window cut at a disturbance at 5 s it settled at once
    m = mt.force_metrics(t, f, f_d, t_dist=5.0)
    assert m.settled and m.settling_time_s == 0.0
    assert m.settle_window_end_s == pytest.approx(5.0)
    # a stay in the band shorter than min_hold does not count
    g = np.where(t > 9.5, f_d, 0.0)
    assert mt.settling_time(t, g, f_d) is None
    d = mt.force_metrics(t, g, f_d).as_dict()
    assert d["settling_time_s"] is None and d["settled"] is False
    assert set(METRIC_KEYS) <= set(d)


def test_steady_window_short_run() -> None:
    """A run shorter than twice the window uses its second half."""
    t = _t(10.0)
    f = np.where(t < 5.0, 0.0, 1.0)
    sse, _ = mt.steady_state_error(t, f, 1.0, window=20.0)
    assert sse == pytest.approx(0.0, abs=1e-3)


def test_paper_tables_transcribed() -> None:
    assert len(PAPER_TABLES) == 32
    row = paper_row("cardboard", "circle", "nnvsic")
    assert row is not None and row.iae_Ns == pytest.approx(106.40)
    assert paper_row("plastic", "circle", "nnvsic").settling_time_s is None  # type: ignore[union-attr]
    assert paper_row("balloon", "circle", "vsic").rmse_N == pytest.approx(5.13)  # type: ignore[union-attr]
    assert paper_row("plastic", "circle", "nnvsic-paper") is None


def test_control_metrics_noise_floor_and_true_error() -> None:
    """The noise floor is mean |f_I - f_true|; the true error ignores the sensor's noise."""
    t = _t(40.0)
    f_d = 10.0
    rng = np.random.default_rng(1)
    f_true = np.full_like(t, f_d - 0.5)
    noise = 0.2 * rng.standard_normal(t.size)
    m = mt.control_metrics(t, f_true + noise, f_true, f_d, steady_window=10.0)
    st = t >= t[-1] - 10.0
    assert m.noise_floor_N == pytest.approx(float(np.mean(np.abs(noise[st]))))
    assert m.noise_floor_N == pytest.approx(0.2 * math.sqrt(2 / math.pi), rel=0.05)
    assert m.noise_sd_N == pytest.approx(0.2, rel=0.05)
    assert m.steady_state_error_true_N == pytest.approx(0.5)
    assert m.steady_state_error_measured_N == pytest.approx(
        float(np.mean(np.abs(f_d - f_true[st] - noise[st]))))


def test_control_metrics_approach_hold_split() -> None:
    """A ramp to f_d at 2 s: the approach holds its error, the hold holds the rest."""
    t = _t(10.0 + DT / 2)
    f_d = 20.0
    f_true = np.minimum(f_d, f_d * t / 2.0)
    f_true[t >= 6.0] = f_d - 1.0  # a constant 1 N short from 6 s on: inside the band
    m = mt.control_metrics(t, f_true, f_true, f_d)
    # band entry at f_true = 0.9 f_d: t = 1.8 s
    assert m.band_entry_s == pytest.approx(1.8, abs=2 * DT)
    # approach: the integral of f_d (1 - t/2) over [0, 1.8)
    assert m.iae_approach_Ns == pytest.approx(f_d * (1.8 - 1.8 ** 2 / 4), rel=2e-3)
    # hold: the rest of the ramp (1.8..2 s) plus 1 N over 6..10 s
    assert m.iae_hold_Ns == pytest.approx(f_d * 0.2 ** 2 / 4 + 4.0, rel=2e-3)
    sel = t >= 1.8 - DT / 2
    assert m.rmse_hold_N == pytest.approx(math.sqrt(np.mean((f_d - f_true[sel]) ** 2)),
                                          rel=1e-3)
    never = mt.control_metrics(t, np.zeros_like(t), np.zeros_like(t), f_d)
    assert never.band_entry_s is None and never.iae_hold_Ns is None
    assert never.rmse_hold_N is None and never.rmse_approach_N == pytest.approx(f_d)


def test_push_response_peak_and_recovery() -> None:
    """A dip of 5 N at 10 s that decays with tau = 1 s: back into +-10 % at tau ln(5/1)."""
    t = _t(40.0)
    f_d = 10.0
    f_true = np.full_like(t, f_d)
    after = t >= 10.0
    f_true[after] -= 5.0 * np.exp(-(t[after] - 10.0) / 1.0)
    # a second push at 20 s that never recovers before the end
    f_true[t >= 20.0] = f_d + 3.0
    m = mt.control_metrics(t, f_true, f_true, f_d, pushes=((20.0, 2.0), (10.0, -1.0),
                                                           (50.0, 1.0)))
    assert len(m.pushes) == 2  # the push after the end is left out; sorted by onset
    p1, p2 = m.pushes
    assert p1.t0_s == 10.0 and p1.force_N == -1.0
    assert p1.peak_deviation_N == pytest.approx(5.0)
    assert p1.recovery_time_s == pytest.approx(math.log(5.0), abs=2 * DT)
    assert p2.peak_deviation_N == pytest.approx(3.0) and p2.recovery_time_s is None
    d = m.as_dict()
    assert d["push1_recovery_time_s"] == p1.recovery_time_s
    assert d["push_recovery_time_max_s"] is None
    assert d["push_peak_deviation_max_N"] == pytest.approx(5.0)
    calm = mt.push_response(t, np.full_like(t, f_d), f_d, 5.0, None)
    assert calm.recovery_time_s == 0.0 and calm.peak_deviation_N == 0.0


def test_push_window_metrics_compare_equal_windows_after_and_before() -> None:
    """A 2 N bump on f_true after the push shows as its peak; the 5 s before is the floor."""
    from modelgen.experiments.case import PUSH_WINDOW_S, push_window_metrics

    t = np.arange(0.0, 60.0, 0.01)
    rng = np.random.default_rng(3)
    f_true = 40.0 + 0.05 * np.sin(t)
    bump = (t >= 35.0) & (t < 36.0)
    f_true[bump] += 2.0 * np.sin(np.pi * (t[bump] - 35.0)) ** 2
    f_i = f_true + rng.normal(0.0, 0.1, t.size)
    k = np.where(t >= 35.5, 1200.0, 1000.0)
    m = push_window_metrics(t, f_i, f_true, k, 40.0, [35.0])
    assert m["push_peak_true_N"] == pytest.approx(2.0 + 0.05 * np.sin(35.5), abs=0.01)
    assert m["push_floor_true_N"] == pytest.approx(
        np.max(np.abs(0.05 * np.sin(t[(t >= 30.0) & (t < 35.0)]))))
    measured, true = m["push_floor_measured_N"], m["push_floor_true_N"]
    assert measured is not None and true is not None
    assert measured > true  # the sensor's noise
    assert m["push_k_change_Npm"] == 200.0 and m["push_k_floor_Npm"] == 0.0
    assert PUSH_WINDOW_S == 5.0
    none = push_window_metrics(t, f_i, f_true, k, 40.0, [])
    assert set(none.values()) == {None}
    # a push too close to the path's start has no floor window of its own
    early = push_window_metrics(t, f_i, f_true, k, 40.0, [12.0])
    assert early["push_floor_true_N"] is None and early["push_peak_true_N"] is not None
