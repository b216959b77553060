"""The experiment campaign: 4 methods x 4 objects x 2 trajectories, and the paper's tables.

:func:`run_campaign` runs every case of :func:`campaign_cases` (optionally in parallel
processes), then writes into the output folder:

- ``results.json``: every case's metrics (:func:`modelgen.sim.run.case_metrics`), the
  paper's published row beside it, the settings and the metric definitions;
- ``table.md``: Tables 3 (hard objects) and 4 (soft objects) in the paper's layout, each
  cell "ours (paper)", then the printed-law variants;
- ``force_<object>_<trajectory>.png`` (Fig. 15/22), ``radar_hard.png`` and
  ``radar_soft.png`` (Fig. 16/23), ``stiffness_nnvsic.png`` (Fig. 24),
  ``object_<object>.png`` (Fig. 12/19) and ``tools_3d_<object>.png`` (Fig. 13/20), the last
  two of NNVSIC on the circle;
- ``traces/<object>_<trajectory>_<method>.csv``: a light trace of each case (40 Hz; t, f_I,
  f_d, K, K1, K2, f_true, status, obj_z, des_z).

User objects (``objects``, from an object file) get their own table, "Your objects", with our
values only, under their own labels, and ``radar_objects.png``: no paper column and no paper
object name is ever shown for them.

The printed-law variants (the design, docs/design.md: keep the printed law selectable and
show both in the campaign) run on the circle: ``nnvsic-paper`` (Eq. 28 as printed, ``[nnvsic] law =
"paper_exact"``), ``vsic-printed`` (``[vsic] law = "printed"``) and ``vdic-nohold``
(``[vdic] hold_without_contact = false``). Each changes only the controller's params.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from modelgen.cycle_layout import METHODS, default_params
from modelgen.errors import NnvsicError
from modelgen.sim import metrics as metric_defs
from modelgen.sim.paper_tables import METRIC_KEYS, paper_row
from modelgen.sim.run import (
    PLANTS,
    ControllerLike,
    Trace,
    jsonable,
    make_controller,
    resolve_engine,
    run_case,
)
from modelgen.sim.scenarios import HARD, OBJECTS, SOFT, ObjectSpec, Scenario, make_scenario
from modelgen.sim.trajectories import TRAJECTORIES

__all__ = ["VARIANTS", "Case", "CaseSummary", "campaign_cases", "run_campaign",
           "table_markdown"]

VARIANTS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "nnvsic-paper": ("nnvsic", "nnvsic", {"law": "paper_exact"}),
    "vsic-printed": ("vsic", "vsic", {"law": "printed"}),
    "vdic-nohold": ("vdic", "vdic", {"hold_without_contact": False}),
}
"""Variant label -> (method, config section, fields changed in that section)."""

LIGHT_COLUMNS = ("t", "f_I", "f_d", "K", "K1", "K2", "f_true", "status", "obj_z", "des_z")
"""Columns of the light per-case traces."""

DECIMATE = 5
"""Every 5th control sample (40 Hz at 5 ms) is kept for plots and light traces."""


@dataclass(frozen=True)
class Case:
    """One case of the campaign.

    Attributes
    ----------
    obj, trajectory : str
        The object and trajectory.
    label : str
        A method of :data:`modelgen.cycle_layout.METHODS` or a variant of :data:`VARIANTS`.
    """

    obj: str
    trajectory: str
    label: str

    @property
    def method(self) -> str:
        """The controller method that runs."""
        return VARIANTS[self.label][0] if self.label in VARIANTS else self.label

    @property
    def name(self) -> str:
        """``<object>_<trajectory>_<label>``."""
        return f"{self.obj}_{self.trajectory}_{self.label}"


@dataclass
class CaseSummary:
    """What a worker returns: the metrics and a decimated trace."""

    case: Case
    metrics: dict[str, Any]
    trace: Trace
    scenario: Scenario

    @property
    def f_d(self) -> float:
        """Desired internal force of the case (N)."""
        return self.scenario.f_d


def campaign_cases(objects: Sequence[str] = tuple(OBJECTS),
                   trajectories: Sequence[str] = TRAJECTORIES,
                   methods: Sequence[str] = METHODS, variants: bool = True) -> list[Case]:
    """The cases: every object x trajectory x method, then the variants on the circle."""
    cases = [Case(o, tr, m) for o in objects for tr in trajectories for m in methods]
    if variants:
        cases += [Case(o, "circle", v) for o in objects for v in VARIANTS
                  if "circle" in trajectories]
    return cases


def variant_params(ctrl: ControllerLike, label: str) -> dict[str, Any]:
    """The params fields that differ between the config and its variant ``label``."""
    if label not in VARIANTS:
        return {}
    _, section, changes = VARIANTS[label]
    cfg = ctrl.cfg
    new_sec = dataclasses.replace(getattr(cfg, section), **changes)
    cfg2 = dataclasses.replace(cfg, **{section: new_sec})
    lay = ctrl.layout.params
    base = lay.unpack(default_params(cfg, ctrl.arms))
    var = lay.unpack(default_params(cfg2, ctrl.arms))
    return {k: var[k] for k in base if not np.array_equal(base[k], var[k])}


_CONTROLLERS: dict[tuple[str, str, str], ControllerLike] = {}


def _run_one(case: Case, backend: str, config: str | None, duration: float | None, seed: int,
             overrides: Mapping[str, str] | None, engine: str = "auto",
             plant: str = "analytic",
             objects: Mapping[str, ObjectSpec] | None = None) -> CaseSummary:
    """Run one case (in a worker process or in this one)."""
    key = (backend, case.method, config or "")
    if key not in _CONTROLLERS:
        _CONTROLLERS[key] = make_controller(backend, case.method, config)
    ctrl = _CONTROLLERS[key]
    res = run_case(case.obj, case.trajectory, case.method, backend=backend, config=config,
                   duration=duration, seed=seed, overrides=overrides,
                   params=variant_params(ctrl, case.label), controller=ctrl, engine=engine,
                   plant=plant, objects=objects)
    return CaseSummary(case=case, metrics=res.metrics, trace=res.trace.decimate(DECIMATE),
                       scenario=res.scenario)


class _Progress:
    """A text progress bar on stderr."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.done = 0
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()

    def update(self, what: str) -> None:
        self.done += 1
        if not self.enabled:
            return
        width = 30
        fill = int(width * self.done / max(self.total, 1))
        bar = "#" * fill + "-" * (width - fill)
        el = time.perf_counter() - self.t0
        msg = f"[{bar}] {self.done}/{self.total} {what} ({el:.0f} s)"
        if self.tty:
            end = "\n" if self.done == self.total else ""
            sys.stderr.write(f"\r{msg:<100}{end}")
        else:
            sys.stderr.write(msg + "\n")
        sys.stderr.flush()


def _fmt(x: Any, digits: int = 2) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{float(x):.{digits}f}"


_LABELS = {"cic": "Method 1 (CIC)", "vdic": "Method 2 (VDIC)", "vsic": "Method 3 (VSIC)",
           "nnvsic": "NNVSIC"}
_MATERIAL = {"plastic": "Plastic box", "cardboard": "Cardboard box", "sponge": "Sponge",
             "balloon": "Balloon"}


def _name(s: CaseSummary) -> str:
    """The object's name in tables and figures (a preset's as in the paper)."""
    if s.scenario.preset:
        return _MATERIAL.get(s.case.obj, s.case.obj)
    return s.scenario.label or s.case.obj


def table_markdown(summaries: Sequence[CaseSummary], backend: str,
                   plant: str = "analytic") -> str:
    """Tables 3 and 4 in the paper's layout, each cell "ours (paper)", and the variants.

    User objects get a table of their own with our values only.
    """
    presets = [s for s in summaries if s.scenario.preset]
    users = [s for s in summaries if not s.scenario.preset and s.case.label not in VARIANTS]
    by = {(s.case.obj, s.case.trajectory, s.case.label): s.metrics for s in presets}
    head = ("| Material | Trajectory | Method | Settling time (s) | Steady-state error (N) | "
            "Overshoot (%) | IAE (N s) | RMSE (N) |")
    rule = "| --- | --- | --- | --- | --- | --- | --- | --- |"
    if presets:
        out = ["# Internal force tracking: ours (paper)", "",
               f"Simulated with the `{backend}` backend on the `{plant}` plant. Each cell is our "
               "value, then the "
               "paper's published one in parentheses (— : not settled, or lost in the paper's "
               "OCR). Metric definitions: `docs/simulation.md` and `modelgen/sim/metrics.py`.",
               ""]
    else:
        out = ["# Internal force tracking", "",
               f"Simulated with the `{backend}` backend on the `{plant}` plant (— : not settled). "
               "Metric definitions: "
               "`docs/simulation.md` and `modelgen/sim/metrics.py`.", ""]
    for title, objs, f_d in (("Table 3: hard objects (f_d = 40 N)", HARD, 40),
                             ("Table 4: soft objects (f_d = 15 N)", SOFT, 15)):
        del f_d
        if not any(s.case.obj in objs for s in presets):
            continue
        out += [f"## {title}", "", head, rule]
        for o in objs:
            for tr in TRAJECTORIES:
                for m in METHODS:
                    if (o, tr, m) not in by:
                        continue
                    ours = by[(o, tr, m)]
                    pap = paper_row(o, tr, m)
                    cells = []
                    for k in METRIC_KEYS:
                        p = getattr(pap, k) if pap is not None else None
                        cells.append(f"{_fmt(ours.get(k))} ({_fmt(p)})")
                    out.append(f"| {_MATERIAL.get(o, o)} | {tr.capitalize()} | "
                               f"{_LABELS.get(m, m)} | " + " | ".join(cells) + " |")
        out.append("")
    if users:
        out += ["## Your objects (no paper values)", "", head, rule]
        for s in users:
            out.append(f"| {_name(s)} (f_d = {s.f_d:g} N) | {s.case.trajectory.capitalize()} | "
                       f"{_LABELS.get(s.case.label, s.case.label)} | "
                       + " | ".join(_fmt(s.metrics.get(k)) for k in METRIC_KEYS) + " |")
        out.append("")
    var = [s for s in summaries if s.case.label in VARIANTS]
    if var:
        out += ["## Printed laws (circle; no paper values)", "",
                "| Material | Variant | Settling time (s) | Steady-state error (N) | "
                "Overshoot (%) | IAE (N s) | RMSE (N) | contact at (s) | dropped |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for s in var:
            vm = s.metrics
            out.append(f"| {_name(s)} | {s.case.label} | "
                       + " | ".join(_fmt(vm.get(k)) for k in METRIC_KEYS)
                       + f" | {_fmt(vm.get('contact_time_s'))} | {_fmt(vm.get('dropped'))} |")
        out.append("")
    return "\n".join(out)


def _write_light(summary: CaseSummary, folder: Path) -> None:
    tr = summary.trace
    rows = np.stack([tr[c] for c in LIGHT_COLUMNS], axis=1)
    path = folder / f"{summary.case.name}.csv"
    with path.open("w") as fh:
        fh.write(",".join(LIGHT_COLUMNS) + "\n")
        for row in rows:
            fh.write(",".join(f"{x:.7g}" for x in row) + "\n")


def _plots(summaries: Sequence[CaseSummary], out: Path) -> list[Path]:
    from modelgen.sim import plots as pl

    by = {(s.case.obj, s.case.trajectory, s.case.label): s for s in summaries}
    names = {s.case.obj: _name(s) for s in summaries}
    order = [o for o in OBJECTS if o in names] + [o for o in names if o not in OBJECTS]
    users = tuple(o for o in order if o not in OBJECTS)
    paths: list[Path] = []
    for o in order:
        for tr in TRAJECTORIES:
            traces = {m: by[(o, tr, m)].trace for m in METHODS if (o, tr, m) in by}
            if not traces:
                continue
            first = next(by[(o, tr, m)] for m in METHODS if (o, tr, m) in by)
            paths.append(pl.force_plot(traces, first.f_d, out / f"force_{o}_{tr}.png",
                                       title=f"{names[o]}, {tr}",
                                       scenario=first.scenario))
    for name, objs in (("hard", HARD), ("soft", SOFT), ("objects", users)):
        panels = []
        for o in objs:
            for tr in TRAJECTORIES:
                ms = {m: by[(o, tr, m)].metrics for m in METHODS if (o, tr, m) in by}
                if ms:
                    panels.append((f"{names[o]}, {tr}", ms))
        if panels:
            paths.append(pl.radar_plot(panels, out / f"radar_{name}.png"))
    stiff = {names[o]: by[(o, "circle", "nnvsic")].trace for o in order
             if (o, "circle", "nnvsic") in by}
    if stiff:
        paths.append(pl.stiffness_plot(stiff, out / "stiffness_nnvsic.png",
                                       title="NNVSIC stiffness K(t), circle"))
    for o in order:
        s = by.get((o, "circle", "nnvsic"))
        if s is None:
            continue
        paths.append(pl.object_plot(s.trace, out / f"object_{o}.png", scenario=s.scenario,
                                    title=f"{names[o]}: object under pushes (NNVSIC)"))
        paths.append(pl.tools_plot(s.trace, out / f"tools_3d_{o}.png",
                                   title=f"{names[o]}: both tools (NNVSIC, circle)"))
    return paths


def run_campaign(
    out: Path,
    *,
    backend: str = "c",
    config: str | None = None,
    duration: float | None = None,
    seed: int = 0,
    jobs: int = 1,
    cases: Sequence[Case] | None = None,
    overrides: Mapping[str, str] | None = None,
    progress: bool = True,
    engine: str = "auto",
    plant: str = "analytic",
    objects: Mapping[str, ObjectSpec] | None = None,
) -> list[CaseSummary]:
    """Run the campaign and write its files into ``out`` (see the module docstring).

    Parameters
    ----------
    out
        Output folder (created).
    backend
        ``c`` or ``python``.
    config
        Scene config (default: the 9-DOF scene).
    duration
        Simulated time per case (s); default 90.
    seed
        Seed of the sensor noise (the same for every case).
    jobs
        Worker processes (1: in this process).
    cases
        The cases (default: :func:`campaign_cases`).
    overrides
        Scenario overrides for every case (:func:`modelgen.sim.scenarios.apply_overrides`).
    progress
        Show a progress bar on stderr.
    engine
        The loop of every case: ``auto``, ``c`` or ``python``
        (:func:`modelgen.sim.run.resolve_engine`).
    plant
        ``analytic`` or ``mujoco`` (:data:`modelgen.sim.run.PLANTS`).
    objects
        User objects by name (:func:`modelgen.sim.scenarios.load_objects`) that cases may
        name.

    Returns
    -------
    list of CaseSummary
        In the order of ``cases``.

    Raises
    ------
    NnvsicError
        For a bad argument (checked before any case runs).
    """
    if jobs < 1:
        raise NnvsicError(f"--jobs must be >= 1, got {jobs}")
    todo = list(cases) if cases is not None else campaign_cases()
    # fail early on a bad argument, in this process
    if plant not in PLANTS:
        raise NnvsicError(f"unknown plant '{plant}' (known: {', '.join(PLANTS)})")
    if plant == "mujoco":
        from modelgen.sim.mujoco_plant import require_mujoco

        require_mujoco()
    first = make_controller(backend, todo[0].method if todo else "nnvsic", config)
    scen = None
    for obj in dict.fromkeys(c.obj for c in todo):
        scen = make_scenario(obj, duration=duration, overrides=overrides, objects=objects)
    if scen is None:
        scen = make_scenario("plastic", duration=duration, overrides=overrides)
    if resolve_engine(engine, first, scen, plant) == "c":
        from modelgen.sim.cloop import loop_library

        loop_library(first)  # type: ignore[arg-type]  # compile once, before the workers
    out.mkdir(parents=True, exist_ok=True)
    bar = _Progress(len(todo), progress)
    t0 = time.perf_counter()
    results: dict[Case, CaseSummary] = {}
    if jobs == 1:
        for c in todo:
            results[c] = _run_one(c, backend, config, duration, seed, overrides, engine,
                                  plant, objects)
            bar.update(f"{c.name} {results[c].metrics['wall_time_s']:.1f} s")
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(jobs, os.cpu_count() or 1, len(todo)),
                                 mp_context=ctx) as pool:
            futs: dict[Future[CaseSummary], Case] = {
                pool.submit(_run_one, c, backend, config, duration, seed, overrides, engine,
                            plant, objects): c
                for c in todo}
            for fut in as_completed(futs):
                c = futs[fut]
                results[c] = fut.result()
                bar.update(f"{c.name} {results[c].metrics['wall_time_s']:.1f} s")
    summaries = [results[c] for c in todo]
    wall = time.perf_counter() - t0

    traces = out / "traces"
    traces.mkdir(exist_ok=True)
    for s in summaries:
        _write_light(s, traces)
    doc = {
        "backend": backend, "engine": engine, "plant": plant, "config": config,
        "duration_s": duration, "seed": seed,
        "jobs": jobs, "wall_time_s": wall,
        "metric_definitions": (metric_defs.__doc__ or "").strip(),
        "cases": [{
            "object": s.case.obj, "object_label": _name(s), "trajectory": s.case.trajectory,
            "label": s.case.label, "method": s.case.method, "metrics": s.metrics,
            "paper": (dataclasses.asdict(p) if s.scenario.preset and (
                p := paper_row(s.case.obj, s.case.trajectory, s.case.label)) else None),
        } for s in summaries],
    }
    (out / "results.json").write_text(json.dumps(jsonable(doc), indent=2) + "\n")
    (out / "table.md").write_text(table_markdown(summaries, backend, plant) + "\n")
    _plots(summaries, out)
    return summaries
