"""Figures of the experiments (matplotlib, Agg backend, PNG files).

- :func:`force_plot`: internal force tracking f_I(t) of one or more methods (Fig. 14/15/22).
- :func:`radar_plot`: radar charts of the five metrics per method (Fig. 16/23).
- :func:`stiffness_plot`: the NNVSIC stiffness K(t) (Fig. 24).
- :func:`object_plot`: the object's trajectory against x_od under the pushes (Fig. 12/19).
- :func:`tools_plot`: the 3-D motion of both tools and of the object (Fig. 13/20).
- :func:`case_plots`: the four figures of one case.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

if TYPE_CHECKING:
    from modelgen.sim.run import Trace
    from modelgen.sim.scenarios import Scenario

__all__ = [
    "METHOD_LABELS",
    "RADAR_KEYS",
    "case_plots",
    "force_plot",
    "object_plot",
    "radar_plot",
    "stiffness_plot",
    "tools_plot",
]

METHOD_LABELS = {"cic": "Method 1 (CIC)", "vdic": "Method 2 (VDIC)", "vsic": "Method 3 (VSIC)",
                 "nnvsic": "NNVSIC"}
"""Legend of each method, as in the paper."""

RADAR_KEYS = (("settling_time_s", "settling time (s)"),
              ("steady_state_error_N", "steady-state error (N)"),
              ("overshoot_pct", "overshoot (%)"), ("iae_Ns", "IAE (N s)"),
              ("rmse_N", "RMSE (N)"))
"""The five metrics of the radar charts."""

_COLORS = {"cic": "tab:gray", "vdic": "tab:orange", "vsic": "tab:green", "nnvsic": "tab:red"}


def _label(method: str) -> str:
    return METHOD_LABELS.get(method, method)


def _color(method: str) -> str | None:
    return _COLORS.get(method.split("-")[0])


def _push_spans(ax: Any, scenario: Scenario | None) -> None:
    if scenario is None:
        return
    for k, p in enumerate(scenario.plant.pushes):
        if p.t0 < scenario.duration:
            ax.axvspan(p.t0, p.t0 + p.duration, color="tab:blue", alpha=0.12,
                       label="push" if k == 0 else None)


def force_plot(traces: Mapping[str, Trace], f_d: float, path: Path, *, title: str = "",
               scenario: Scenario | None = None, band: float = 0.1) -> Path:
    """Internal force f_I(t) of each method (keys of ``traces``) with f_d and its band."""
    fig, ax = plt.subplots(figsize=(8, 4), dpi=110)
    for method, tr in traces.items():
        ax.plot(tr["t"], tr["f_I"], lw=0.9, label=_label(method), color=_color(method))
    t_end = max(float(tr["t"][-1]) for tr in traces.values())
    ax.axhline(f_d, color="k", ls="--", lw=0.9, label="f_d")
    ax.axhspan(f_d * (1 - band), f_d * (1 + band), color="k", alpha=0.06,
               label=f"±{band * 100:.0f} %")
    _push_spans(ax, scenario)
    ax.set_xlim(0, t_end)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("internal force f_I (N)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _radar_axes(ax: Any, metrics: Mapping[str, Mapping[str, Any]], title: str) -> None:
    n = len(RADAR_KEYS)
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    vals = {}
    for method, m in metrics.items():
        row = []
        for key, _ in RADAR_KEYS:
            v = m.get(key)
            if v is None:  # not settled: the whole settling window
                v = m.get("settle_window_end_s", 0.0)
            row.append(abs(float(v)))
        vals[method] = np.array(row)
    top = np.max(np.stack(list(vals.values())), axis=0)
    top[top == 0.0] = 1.0
    for method, vec in vals.items():
        r = vec / top
        ax.plot(np.append(ang, ang[0]), np.append(r, r[0]), lw=1.2, label=_label(method),
                color=_color(method))
        ax.fill(np.append(ang, ang[0]), np.append(r, r[0]), alpha=0.08, color=_color(method))
    ax.set_xticks(ang)
    ax.set_xticklabels([lab for _, lab in RADAR_KEYS], fontsize=7)
    ax.set_yticks([0.25, 0.5, 0.75, 1.0])
    ax.set_yticklabels([])
    ax.set_ylim(0, 1.05)
    ax.set_title(title, fontsize=9, pad=14)


def radar_plot(panels: Sequence[tuple[str, Mapping[str, Mapping[str, Any]]]], path: Path
               ) -> Path:
    """Radar charts, one panel per (title, {method: metrics}); each axis scaled by its max.

    The smaller the area, the better (as in the paper's Fig. 16 and 23). A run that did not
    settle counts its whole settling window as its settling time.
    """
    n = len(panels)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = plt.figure(figsize=(5 * cols, 4.4 * rows), dpi=110)
    for k, (title, metrics) in enumerate(panels):
        ax = fig.add_subplot(rows, cols, k + 1, projection="polar")
        _radar_axes(ax, metrics, title)
        if k == 0:
            ax.legend(loc="upper left", bbox_to_anchor=(-0.35, 1.15), fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def stiffness_plot(traces: Mapping[str, Trace], path: Path, *, title: str = "") -> Path:
    """K(t) (mean of the two arms) of NNVSIC runs, one curve per label (Fig. 24)."""
    fig, ax = plt.subplots(figsize=(8, 4), dpi=110)
    for label, tr in traces.items():
        ax.plot(tr["t"], tr["K"], lw=0.9, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("stiffness K = F̂/e (N/m)")
    ax.set_title(title or "NNVSIC stiffness K(t)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def object_plot(trace: Trace, path: Path, *, scenario: Scenario | None = None,
                title: str = "") -> Path:
    """The true object pose against x_od and the HIC's x_om (Fig. 12/19), x, y, z, roll."""
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), dpi=110, sharex=True)
    t = trace["t"]
    for ax, (name, unit) in zip(axes, (("x", "m"), ("y", "m"), ("z", "m"), ("roll", "rad")),
                                strict=True):
        ax.plot(t, trace["des_" + name], "k--", lw=0.9, label="desired x_od")
        ax.plot(t, trace["cmd_" + name], color="tab:orange", lw=0.9, label="HIC x_om")
        ax.plot(t, trace["obj_" + name], color="tab:red", lw=0.9, label="object (true)")
        _push_spans(ax, scenario)
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[0].set_title(title or "object trajectory under disturbances")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def tools_plot(trace: Trace, path: Path, *, title: str = "") -> Path:
    """3-D paths of both true tool points and of the object centre (Fig. 13/20)."""
    fig = plt.figure(figsize=(6.5, 5.5), dpi=110)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    for name, color in (("tool1_", "tab:blue"), ("tool2_", "tab:green"),
                        ("obj_", "tab:red"), ("des_", "k")):
        label = {"tool1_": "tool 1", "tool2_": "tool 2", "obj_": "object",
                 "des_": "desired object"}[name]
        ax.plot(trace[name + "x"], trace[name + "y"], trace[name + "z"], lw=0.9, color=color,
                label=label, ls="--" if name == "des_" else "-")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title or "cooperative motion of both tools")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def case_plots(trace: Trace, scenario: Scenario, method: str, out: Path) -> list[Path]:
    """force.png, stiffness.png, object.png and tools_3d.png of one case."""
    name = f"{scenario.name}, {scenario.trajectory.kind}, {_label(method)}"
    light = trace.decimate(2)
    return [
        force_plot({method: light}, scenario.f_d, out / "force.png", title=name,
                   scenario=scenario, band=scenario.band),
        stiffness_plot({_label(method): light}, out / "stiffness.png",
                       title=f"stiffness K(t): {name}"),
        object_plot(light, out / "object.png", scenario=scenario, title=name),
        tools_plot(light, out / "tools_3d.png", title=name),
    ]
