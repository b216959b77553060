"""Figures of the experiments (matplotlib, Agg backend, PNG files).

- :func:`force_plot`: internal force tracking f_I(t) of one or more methods (Fig. 14/15/22).
- :func:`radar_plot`: radar charts of the five metrics per method (Fig. 16/23), each axis on a
  log scale relative to the best method (:func:`radar_radii`).
- :func:`stiffness_plot`: the NNVSIC stiffness K(t) (Fig. 24).
- :func:`object_plot`: the object's trajectory against x_od under the pushes (Fig. 12/19).
- :func:`tools_plot`: the 3-D motion of both tools and of the object (Fig. 13/20).
- :func:`case_plots`: the four figures of one case.
- :func:`sweep_maps`: the sweep's `tracked.png` and one heat map per metric (:func:`heatmap`).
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
    from modelgen.sim.scenarios import Scenario
    from modelgen.sim.trace import Trace

__all__ = [
    "FAILURE_MARKS",
    "METHOD_LABELS",
    "RADAR_KEYS",
    "case_plots",
    "equal_limits",
    "force_plot",
    "heatmap",
    "object_plot",
    "radar_figure",
    "radar_plot",
    "radar_radii",
    "stiffness_plot",
    "tools_figure",
    "sweep_maps",
    "sweep_metric_names",
    "tools_plot",
    "tracked_map",
]

METHOD_LABELS = {"cic": "Method 1 (CIC)", "vdic": "Method 2 (VDIC)", "vsic": "Method 3 (VSIC)",
                 "nnvsic": "NNVSIC"}
"""Legend of each method, as in the paper."""

RADAR_KEYS = (("settling_time_s", "settling time (s)"),
              ("steady_state_error_N", "steady-state error (N)"),
              ("overshoot_pct", "overshoot (%)"), ("iae_Ns", "IAE (N s)"),
              ("rmse_N", "RMSE (N)"))
"""The five metrics of the radar charts."""

RADAR_FLOOR = {"settling_time_s": 0.01, "steady_state_error_N": 0.01, "overshoot_pct": 0.1,
               "iae_Ns": 0.1, "rmse_N": 0.01}
"""Smallest value of each radar metric (the resolution of the tables): a 0 overshoot counts
as 0.1 %, so that a ratio to the best stays finite."""

RADAR_DECADES = 2.0
"""The radar's rim: 10**RADAR_DECADES times the best value (100x); anything worse sits on it."""

RADAR_INNER = 0.5
"""Radius of the best value's ring (the centre stays free, so the best polygon is visible)."""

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
    fig, ax = plt.subplots(figsize=(9, 4), dpi=110)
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
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def radar_radii(metrics: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Radius of each method on each radar axis: r0 + log10(value / best value of the axis).

    The best method of an axis sits on the inner ring (radius r0 = :data:`RADAR_INNER`), one
    10 times worse one unit further out, 100 times worse (or more) on the rim,
    r0 + :data:`RADAR_DECADES`. Values
    are taken as absolute values, at least :data:`RADAR_FLOOR`; a run that did not settle
    counts its whole settling window as its settling time.

    Returns
    -------
    dict
        Method -> radii, ndarray of shape (len(RADAR_KEYS),).
    """
    vals = {}
    for method, m in metrics.items():
        row = []
        for key, _ in RADAR_KEYS:
            v = m.get(key)
            if v is None:  # not settled: the whole settling window
                v = m.get("settle_window_end_s", 0.0)
            row.append(max(abs(float(v)), RADAR_FLOOR[key]))
        vals[method] = np.array(row)
    best = np.min(np.stack(list(vals.values())), axis=0)
    return {method: RADAR_INNER + np.clip(np.log10(vec / best), 0.0, RADAR_DECADES)
            for method, vec in vals.items()}


def _radar_axes(ax: Any, metrics: Mapping[str, Mapping[str, Any]], title: str) -> None:
    n = len(RADAR_KEYS)
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    for method, r in radar_radii(metrics).items():
        ax.plot(np.append(ang, ang[0]), np.append(r, r[0]), lw=1.4, label=_label(method),
                color=_color(method), marker="o", ms=3)
        ax.fill(np.append(ang, ang[0]), np.append(r, r[0]), alpha=0.06, color=_color(method))
    ax.set_xticks(ang)
    ax.set_xticklabels([lab for _, lab in RADAR_KEYS], fontsize=7)
    ax.tick_params(axis="x", pad=9)  # the axis names clear of the rim
    rings = [RADAR_INNER + np.log10(x) for x in (1, 3, 10, 30, 100)
             if np.log10(x) <= RADAR_DECADES]
    ax.set_yticks(rings)
    ax.set_yticklabels(["best", "×3", "×10", "×30", "×100"][:len(rings)], fontsize=6,
                       color="0.35")
    ax.set_rlabel_position(90.0 - 360.0 / n / 2.0)  # between the first two axes
    ax.set_ylim(0, RADAR_INNER + RADAR_DECADES + 0.05)
    ax.set_title(title, fontsize=9, pad=14)


def radar_plot(panels: Sequence[tuple[str, Mapping[str, Mapping[str, Any]]]], path: Path
               ) -> Path:
    """Radar charts, one panel per (title, {method: metrics}); log axes relative to the best.

    The smaller the area, the better (as in the paper's Fig. 16 and 23). Each axis is scaled
    by :func:`radar_radii`: the best method of the panel on the inner ring, the rings at 3, 10,
    30 and 100 times its value, so that methods 20 % apart and methods 50 times apart can
    both be told apart. The legend sits below the panels, clear of them.
    """
    fig = radar_figure(panels)
    fig.savefig(path)
    plt.close(fig)
    return path


def radar_figure(panels: Sequence[tuple[str, Mapping[str, Mapping[str, Any]]]]) -> Any:
    """The figure of :func:`radar_plot` (matplotlib ``Figure``), not saved."""
    n = len(panels)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = plt.figure(figsize=(5 * cols, 4.4 * rows + 0.5), dpi=110)
    handles: list[Any] = []
    labels: list[str] = []
    for k, (title, metrics) in enumerate(panels):
        ax = fig.add_subplot(rows, cols, k + 1, projection="polar")
        _radar_axes(ax, metrics, title)
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    bottom = 0.5 / (4.4 * rows + 0.5)
    fig.legend(handles, labels, loc="lower center", ncol=max(1, len(labels)), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0))
    return fig


def stiffness_plot(traces: Mapping[str, Trace], path: Path, *, title: str = "") -> Path:
    """K(t) (mean of the two arms) of NNVSIC runs, one curve per label (Fig. 24)."""
    fig, ax = plt.subplots(figsize=(9, 4), dpi=110)
    for label, tr in traces.items():
        ax.plot(tr["t"], tr["K"], lw=0.9, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("stiffness K = F̂/e (N/m)")
    ax.set_title(title or "NNVSIC stiffness K(t)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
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
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8,
               frameon=False)
    axes[0].set_title(title or "object trajectory under disturbances")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout(rect=(0.0, 0.04, 1.0, 1.0))
    fig.savefig(path)
    plt.close(fig)
    return path


def equal_limits(points: Any) -> tuple[tuple[float, float], ...]:
    """Axis limits (x, y, z) of one span for all three axes, centred on ``points`` (k, 3)."""
    pts = np.asarray(points, dtype=float)
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    centre = 0.5 * (lo + hi)
    half = max(0.5 * float(np.max(hi - lo)), 1e-3) * 1.05
    return tuple((float(c - half), float(c + half)) for c in centre)


def tools_plot(trace: Trace, path: Path, *, title: str = "") -> Path:
    """3-D paths of both true tool points and of the object centre (Fig. 13/20).

    The three axes share one scale (a metre is as long along x, y and z), and the legend
    sits below the axes, clear of the paths.
    """
    fig = tools_figure(trace, title=title)
    fig.savefig(path)
    plt.close(fig)
    return path


def tools_figure(trace: Trace, *, title: str = "") -> Any:
    """The figure of :func:`tools_plot` (matplotlib ``Figure``), not saved."""
    fig = plt.figure(figsize=(6.5, 6.2), dpi=110)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    pts = []
    for name, color in (("tool1_", "tab:blue"), ("tool2_", "tab:green"),
                        ("obj_", "tab:red"), ("des_", "k")):
        label = {"tool1_": "tool 1", "tool2_": "tool 2", "obj_": "object",
                 "des_": "desired object"}[name]
        xyz = np.stack([trace[name + "x"], trace[name + "y"], trace[name + "z"]], axis=1)
        pts.append(xyz)
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], lw=0.9, color=color,
                label=label, ls="--" if name == "des_" else "-")
    lim = equal_limits(np.concatenate(pts))
    ax.set_xlim(*lim[0])
    ax.set_ylim(*lim[1])
    ax.set_zlim(*lim[2])
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title or "cooperative motion of both tools")
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
    return fig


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


SWEEP_SKIP = ("wall_time_s",)
"""Metrics without a heat map: the wall time depends on the machine, not on the control."""

FAILURE_MARKS = {"out of band": ("x", "not tracked"), "dropped": ("v", "dropped"),
                 "fault": ("*", "faulted")}
"""Marker of each failed verdict in the heat maps (:mod:`modelgen.experiments.tracking`)."""


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, int | float):
        return float(value)
    if value in ("inf", "-inf"):
        return float(value)
    return None


def sweep_metric_names(records: Sequence[Mapping[str, Any]]) -> list[str]:
    """The metrics that get a heat map: numeric, not constant over the grid, not skipped.

    Reads ``record["metrics"]`` and the verdict's ``hold_error_max_N`` and
    ``hold_error_max_pct`` of every record; in the order of the first record.
    """
    names: list[str] = []
    for r in records:
        for k in [*r["metrics"], "hold_error_max_N", "hold_error_max_pct"]:
            if k not in names and k not in SWEEP_SKIP:
                names.append(k)
    out = []
    for k in names:
        vals = [_sweep_value(r, k) for r in records]
        nums = [v for v in vals if v is not None]
        if not nums:
            continue
        if any(isinstance(r["metrics"].get(k), bool) for r in records):
            continue
        if len(set(nums)) > 1 or len(nums) != len(vals):
            out.append(k)
    return out


def _sweep_value(record: Mapping[str, Any], key: str) -> float | None:
    if key in record["metrics"]:
        return _number(record["metrics"][key])
    return _number(record["verdict"].get(key))


def _grid(records: Sequence[Mapping[str, Any]], label: str, stiffness: Sequence[float],
          width_errors: Sequence[float], key: str | None) -> tuple[np.ndarray, list[Any]]:
    """(values (n_k, n_w) with NaN where missing, [(i_k, i_w, failure)])."""
    vals = np.full((len(stiffness), len(width_errors)), np.nan)
    fails = []
    ks = {float(k): i for i, k in enumerate(stiffness)}
    ws = {float(w): j for j, w in enumerate(width_errors)}
    for r in records:
        c = r["case"]
        if c["method"] != label:
            continue
        i, j = ks[float(c["stiffness_N_per_m"])], ws[float(c["width_error_m"])]
        if key is not None:
            v = _sweep_value(r, key)
            vals[i, j] = np.nan if v is None else v
        f = r["verdict"]["failure"]
        if f:
            fails.append((i, j, f))
    return vals, fails


def _grid_axes(ax: Any, stiffness: Sequence[float], width_errors: Sequence[float],
               title: str, left: bool) -> None:
    nk, nw = len(stiffness), len(width_errors)
    step_w = max(1, nw // 8)
    step_k = max(1, nk // 8)
    ax.set_xticks(range(0, nw, step_w))
    ax.set_xticklabels([_mm(w) for w in width_errors][::step_w], fontsize=7)
    ax.set_yticks(range(0, nk, step_k))
    ax.set_yticklabels([f"{k:,.0f}" for k in stiffness][::step_k] if left else [], fontsize=7)
    ax.set_xlabel("width error (mm)", fontsize=8)
    if left:
        ax.set_ylabel("k_e (N/m)", fontsize=8)
    ax.set_title(title, fontsize=9)


def _mm(width_error: float) -> str:
    """A width error (m) as a tick label in mm: -30, 0, +10."""
    v = round(1000.0 * width_error, 1)
    text = f"{v:+.1f}".rstrip("0").rstrip(".")
    return "0" if v == 0 else text


def _marks(ax: Any, fails: Sequence[tuple[int, int, str]], size: float) -> None:
    for failure, (marker, _) in FAILURE_MARKS.items():
        pts = [(j, i) for i, j, f in fails if f == failure]
        if pts:
            xs, ys = zip(*pts, strict=True)
            ax.scatter(xs, ys, marker=marker, s=size, c="red", linewidths=1.2,
                       edgecolors="white" if marker != "x" else None)


def _panels(n: int) -> tuple[Any, Any]:
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.1 * cols + 1.4, 3.0 * rows + 0.9),
                             dpi=100, squeeze=False, layout="constrained")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes


def heatmap(records: Sequence[Mapping[str, Any]], key: str, labels: Sequence[str],
            stiffness: Sequence[float], width_errors: Sequence[float], path: Path) -> Path:
    """One metric over the sweep's grid, one panel per label, failed cells marked.

    x: width-estimate error (mm), y: object stiffness k_e (N/m); one colour scale for every
    panel (logarithmic when the values are positive and span more than 50x); grey: no value
    (for example not settled). Marks: x not tracked, v dropped, * faulted
    (:mod:`modelgen.experiments.tracking`).
    """
    from matplotlib.colors import LogNorm, Normalize

    grids = [_grid(records, lab, stiffness, width_errors, key) for lab in labels]
    finite = np.concatenate([g[np.isfinite(g)] for g, _ in grids]) if grids else np.zeros(0)
    if finite.size == 0:
        norm: Any = Normalize(0.0, 1.0)
    elif finite.min() > 0.0 and finite.max() / finite.min() > 50.0:
        norm = LogNorm(float(finite.min()), float(finite.max()))
    else:
        lo, hi = float(finite.min()), float(finite.max())
        norm = Normalize(lo, hi if hi > lo else lo + 1.0)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
    fig, axes = _panels(len(labels))
    size = 900.0 / max(len(stiffness), len(width_errors))
    im = None
    for k, (lab, (vals, fails)) in enumerate(zip(labels, grids, strict=True)):
        ax = axes.flat[k]
        im = ax.imshow(np.ma.masked_invalid(vals), origin="lower", cmap=cmap, norm=norm,
                       aspect="auto", interpolation="nearest")
        _marks(ax, fails, size)
        _grid_axes(ax, stiffness, width_errors, lab, left=k % axes.shape[1] == 0)
    if im is not None:
        fig.colorbar(im, ax=list(axes.flat[:len(labels)]), shrink=0.85, label=key)
    fig.suptitle(f"{key} over object stiffness x width-estimate error\n"
                 "x not tracked, ▼ dropped, * faulted; grey: no value", fontsize=10)
    fig.savefig(path)
    plt.close(fig)
    return path


TRACKED_COLORS = (("tracked", "tab:green"), ("out of band", "tab:orange"),
                  ("dropped", "tab:red"), ("fault", "tab:purple"))
"""Colours of the verdicts in ``tracked.png``."""


def tracked_map(records: Sequence[Mapping[str, Any]], labels: Sequence[str],
                stiffness: Sequence[float], width_errors: Sequence[float], path: Path) -> Path:
    """The verdict of every cell (tracked, out of band, dropped, faulted), one panel per label."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    code = {name: k for k, (name, _) in enumerate(TRACKED_COLORS)}
    cmap = ListedColormap([c for _, c in TRACKED_COLORS]).with_extremes(bad="0.85")
    norm = BoundaryNorm(np.arange(len(TRACKED_COLORS) + 1) - 0.5, cmap.N)
    fig, axes = _panels(len(labels))
    ks = {float(k): i for i, k in enumerate(stiffness)}
    ws = {float(w): j for j, w in enumerate(width_errors)}
    for k, lab in enumerate(labels):
        vals = np.full((len(stiffness), len(width_errors)), np.nan)
        n_ok = 0
        n_all = 0
        for r in records:
            c = r["case"]
            if c["method"] != lab:
                continue
            f = r["verdict"]["failure"] or "tracked"
            vals[ks[float(c["stiffness_N_per_m"])], ws[float(c["width_error_m"])]] = code[f]
            n_ok += f == "tracked"
            n_all += 1
        ax = axes.flat[k]
        ax.imshow(np.ma.masked_invalid(vals), origin="lower", cmap=cmap, norm=norm,
                  aspect="auto", interpolation="nearest")
        _grid_axes(ax, stiffness, width_errors, f"{lab}: {n_ok}/{n_all} tracked",
                   left=k % axes.shape[1] == 0)
    fig.legend(handles=[Patch(color=c, label=n) for n, c in TRACKED_COLORS],
               loc="outside lower center", ncol=len(TRACKED_COLORS), fontsize=8)
    fig.suptitle("tracked: true squeeze within ±10 % of f_d over the hold window,\n"
                 "no drop, no fault", fontsize=10)
    fig.savefig(path)
    plt.close(fig)
    return path


def sweep_maps(records: Sequence[Mapping[str, Any]], labels: Sequence[str],
               stiffness: Sequence[float], width_errors: Sequence[float], folder: Path
               ) -> list[Path]:
    """Write the sweep's maps into ``folder``.

    ``tracked.png`` and ``heatmap_<metric>.png`` for every metric of
    :func:`sweep_metric_names`.
    """
    paths = [tracked_map(records, labels, stiffness, width_errors, folder / "tracked.png")]
    for key in sweep_metric_names(records):
        paths.append(heatmap(records, key, labels, stiffness, width_errors,
                             folder / f"heatmap_{key}.png"))
    return paths
