"""Metrics of modelgen.sim.metrics on synthetic signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modelgen.sim import metrics as mt
from modelgen.sim.paper_tables import METRIC_KEYS, PAPER_TABLES, paper_row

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
