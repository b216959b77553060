"""Figures a reader can read: radar axes relative to the best, equal 3-D axes, clear legends."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pytest

from modelgen.experiments import plots as pl
from modelgen.sim.trace import TRACE_COLUMNS, Trace

KEYS = [k for k, _ in pl.RADAR_KEYS]


def _metrics(*values: float | None) -> dict[str, Any]:
    return dict(zip(KEYS, values, strict=True)) | {"settle_window_end_s": 35.0}


# Plastic box, circle (README): three methods within 10 % of each other, VDIC 10-100x worse.
PANEL = {"cic": _metrics(1.78, 0.11, 1.5, 60.0, 4.3),
         "vdic": _metrics(None, 15.5, 62.0, 1426.0, 17.7),
         "vsic": _metrics(1.97, 0.11, 1.4, 65.0, 4.5),
         "nnvsic": _metrics(1.62, 0.11, 3.1, 62.0, 4.5)}


def test_radar_radii_are_log_ratios_to_the_best() -> None:
    r = pl.radar_radii(PANEL)
    inner = pl.RADAR_INNER
    # the best of each axis on the inner ring
    best = np.min(np.stack(list(r.values())), axis=0)
    assert np.allclose(best, inner)
    # overshoot: NNVSIC 3.1 % against the best 1.4 %: log10(2.21) out
    assert r["nnvsic"][2] == pytest.approx(inner + np.log10(3.1 / 1.4))
    # VDIC's steady-state error is 141x the best: on the rim
    assert r["vdic"][1] == pytest.approx(inner + pl.RADAR_DECADES)
    # VDIC did not settle: its settling time is the whole settling window (35 s)
    assert r["vdic"][0] == pytest.approx(inner + np.log10(35.0 / 1.62))
    # the three close methods stay apart where they differ by 20 % or more
    assert abs(r["nnvsic"][2] - r["vsic"][2]) > 0.3
    # an exact zero counts as the floor, not as an infinite ratio
    z = pl.radar_radii({"a": _metrics(1.0, 0.0, 0.0, 1.0, 1.0),
                        "b": _metrics(1.0, 1.0, 10.0, 1.0, 1.0)})
    assert np.all(np.isfinite(z["b"])) and z["b"][1] == pytest.approx(inner + 2.0)
    assert np.all(np.isfinite(z["a"])) and z["a"][1] == pytest.approx(inner)


def _overlaps(a: Any, b: Any) -> bool:
    return bool(a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1)


def test_radar_legend_clear_of_the_panels() -> None:
    fig = pl.radar_figure([("Plastic box, circle", PANEL), ("Plastic box, rectangle", PANEL),
                           ("Cardboard box, circle", PANEL)])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = fig.legends[0].get_window_extent(renderer)
    for ax in fig.axes:
        assert not _overlaps(legend, ax.get_window_extent(renderer))
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "Method 1 (CIC)", "Method 2 (VDIC)", "Method 3 (VSIC)", "NNVSIC"]
    plt.close(fig)


def _trace() -> Trace:
    t = np.linspace(0.0, 80.0, 400)
    data = np.zeros((t.size, len(TRACE_COLUMNS)))
    names = [n for n, _ in TRACE_COLUMNS]
    w = 2 * np.pi * t / 80.0
    for prefix, dy in (("obj_", 0.0), ("des_", 0.0), ("tool1_", -0.1), ("tool2_", 0.1)):
        data[:, names.index(prefix + "x")] = 0.1 * np.sin(w)
        data[:, names.index(prefix + "y")] = 0.15 * np.sin(w) + dy
        data[:, names.index(prefix + "z")] = 0.735 + 0.15 * np.cos(w)
    return Trace(data)


def test_tools_plot_has_equal_axes_and_a_clear_legend() -> None:
    fig = pl.tools_figure(_trace(), title="t")
    ax = fig.axes[0]
    spans = [np.diff(lim)[0] for lim in (ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())]
    assert np.allclose(spans, spans[0])
    assert spans[0] >= 0.5  # y spans 0.5 m (0.3 of path, 0.2 between the tools)
    assert np.allclose(ax.get_box_aspect(), ax.get_box_aspect()[0])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = fig.legends[0].get_window_extent(renderer)
    assert legend.y1 <= ax.get_tightbbox(renderer).y0  # below the box and its labels
    plt.close(fig)


def test_equal_limits() -> None:
    lim = pl.equal_limits(np.array([[0.0, 0.0, 0.0], [1.0, 0.2, 0.1]]))
    assert [hi - lo for lo, hi in lim] == pytest.approx([1.05] * 3)
    assert [0.5 * (lo + hi) for lo, hi in lim] == pytest.approx([0.5, 0.1, 0.05])
