"""The experiment campaign: 4 methods x 4 objects x 2 trajectories, and the paper's tables.

:func:`run_campaign` runs every case of :func:`campaign_cases` through
:func:`modelgen.experiments.execute.run_tasks` (in this process, or on a local or existing Dask
cluster), keeps each finished case in ``cases/`` (:class:`modelgen.experiments.store.CaseStore`,
so that ``--resume`` reruns only what is missing), then writes into the output folder, through
a staging folder and renames:

- ``results.json``: every case's metrics (:func:`modelgen.experiments.case.case_metrics`), the
  paper's published row beside it, the settings and the metric definitions;
- ``table.md``: Tables 3 (hard objects) and 4 (soft objects) in the paper's layout with the
  columns comparable with the paper's (:data:`COMPARABLE_KEYS`), each cell "ours (paper)",
  rows for the four methods and the ablations ``nnvsic-frozen`` and ``nnvsic-paper``
  (:data:`ROW_LABELS`); under each, the control measures (:data:`CONTROL_COLUMNS`, ours
  only); then the other printed-law variants;
- ``force_<object>_<trajectory>.png`` (Fig. 15/22), ``radar_hard.png`` and
  ``radar_soft.png`` (Fig. 16/23), ``stiffness_nnvsic.png`` (Fig. 24),
  ``object_<object>.png`` (Fig. 12/19) and ``tools_3d_<object>.png`` (Fig. 13/20), the last
  two of NNVSIC on the circle;
- ``traces/<object>_<trajectory>_<method>.csv``: a light trace of each case (40 Hz; t, f_I,
  f_d, K, K1, K2, f_true, status, obj_z, des_z).

User objects (``objects``, from an object file) get their own table, "Your objects", with our
values only, under their own labels, and ``radar_objects.png``: no paper column and no paper
object name is ever shown for them.

The ablations are those of :data:`modelgen.experiments.ablations.ABLATIONS` (the registry the sweep
shares): ``nnvsic-frozen`` (WNN rates 0) and ``nnvsic-paper`` (Eq. 28 as printed) are rows
of the tables on every object and trajectory; the variants ``vsic-printed`` and
``vdic-nohold`` run on the circle. Each changes only the controller's params.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from modelgen.contract import ControllerLike
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.experiments import metrics as metric_defs
from modelgen.experiments.ablations import (
    ABLATIONS,
    ablation_params,
    method_of,
    trained_on,
    trained_theta,
)
from modelgen.experiments.case import jsonable, run_case, trajectory_record
from modelgen.experiments.execute import (
    NO_WORKER_TIMEOUT_S,
    Executor,
    SceneFiles,
    controller_for,
    worker_info,
)
from modelgen.experiments.paper_tables import paper_row
from modelgen.experiments.store import CaseStore, run_stored
from modelgen.experiments.tracking import tracked
from modelgen.files import OutputLock, Staging, check_out
from modelgen.sim.loop import check_plant, make_controller, resolve_engine
from modelgen.sim.scenarios import HARD, OBJECTS, SOFT, ObjectSpec, Scenario, make_scenario
from modelgen.sim.trace import TRACE_COLUMNS, Trace
from modelgen.sim.trajectories import TRAJECTORIES, UserPath, is_paper, scene_path, trajectory_label

__all__ = ["COMPARABLE_KEYS", "CONTROL_COLUMNS", "ROW_LABELS", "VARIANTS", "Case", "CaseSummary",
           "campaign_cases", "not_comparable", "run_campaign", "table_markdown"]

VARIANTS: dict[str, tuple[str, str, dict[str, Any]]] = {
    name: (a.method, a.section, dict(a.changes)) for name, a in ABLATIONS.items()}
"""Variant label -> (method, config section, fields changed in that section): a view of
:data:`modelgen.experiments.ablations.ABLATIONS`."""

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
        The object and trajectory (``circle``, ``rectangle`` or a path file's name).
    label : str
        A method of :data:`modelgen.cycle_layout.METHODS` or a variant of :data:`VARIANTS`.
    seed : int or None
        The case's own seed, with the per-seed draws of :mod:`modelgen.sim.draws` (F/T bias,
        calibration); None: the campaign's ``seed``, without draws.
    """

    obj: str
    trajectory: str
    label: str
    seed: int | None = None

    @property
    def method(self) -> str:
        """The controller method that runs."""
        return method_of(self.label)

    @property
    def name(self) -> str:
        """``<object>_<trajectory>_<label>`` (a path file by its stem), ``_s<seed>`` if seeded."""
        base = f"{self.obj}_{trajectory_label(self.trajectory)}_{self.label}"
        return base if self.seed is None else f"{base}_s{self.seed}"

    @property
    def key(self) -> tuple[str, str, str]:
        """(object, trajectory, label): what the seeds of one table cell share."""
        return (self.obj, self.trajectory, self.label)


@dataclass
class CaseSummary:
    """One finished case: its metrics, a decimated trace, its scenario and tracking verdict."""

    case: Case
    metrics: dict[str, Any]
    trace: Trace
    scenario: Scenario
    verdict: dict[str, Any] | None = None

    @property
    def f_d(self) -> float:
        """Desired internal force of the case (N)."""
        return self.scenario.f_d


def campaign_cases(objects: Sequence[str] = tuple(OBJECTS),
                   trajectories: Sequence[str] = TRAJECTORIES,
                   methods: Sequence[str] | None = None, variants: bool = True,
                   seeds: Sequence[int] | None = None) -> list[Case]:
    """The cases: every object x trajectory x row label, then the other variants on the circle.

    ``methods`` are the row labels (default :data:`ROW_LABELS`: the four methods and the
    ablations ``nnvsic-frozen``, ``nnvsic-paper``, ``cic-matched`` and ``nnvsic-trained``); with
    ``variants``, every ablation not among them runs on the circle too. With ``seeds``, each
    case once per seed (:attr:`Case.seed`), the seeds of a case next to each other.
    """
    rows = tuple(ROW_LABELS if methods is None else methods)
    cells = [(o, tr, m) for o in objects for tr in trajectories for m in rows]
    if variants:
        cells += [(o, "circle", v) for o in objects for v in VARIANTS
                  if "circle" in trajectories and v not in rows]
    if seeds is None:
        return [Case(*c) for c in cells]
    return [Case(*c, seed=int(k)) for c in cells for k in seeds]


def variant_params(ctrl: ControllerLike, label: str) -> dict[str, Any]:
    """The params fields that differ between the config and its variant ``label``.

    See :func:`modelgen.experiments.ablations.ablation_params`.
    """
    return ablation_params(ctrl, label)


@dataclass(frozen=True)
class CampaignSettings:
    """What decides the campaign's results (``--resume`` must match it).

    Attributes
    ----------
    backend, config, config_digest, duration, seed, plant, engine
        As :func:`run_campaign` takes them; ``config_digest`` is the config's and URDFs'.
    overrides : tuple of (str, str)
        Scenario overrides, sorted.
    cases : tuple of str
        Case names, in order.
    objects : tuple of (str, ObjectSpec)
        The user objects the cases may name, sorted by name.
    paths : tuple of (str, str)
        The path files the cases follow and the SHA-256 of their content (a changed file
        refuses a resume).
    files : SceneFiles or None
        The config's and URDFs' content, read where the command runs (what a worker uses;
        not part of :meth:`record`: ``config_digest`` stands for it).
    path_data : tuple of (str, UserPath)
        Each path file's content, read where the command runs, by the name the cases give
        (not part of :meth:`record`: ``paths`` holds the digests).
    """

    backend: str
    config: str | None
    config_digest: str
    duration: float | None
    seed: int
    plant: str
    overrides: tuple[tuple[str, str], ...]
    cases: tuple[str, ...]
    engine: str = "auto"
    objects: tuple[tuple[str, ObjectSpec], ...] = ()
    paths: tuple[tuple[str, str], ...] = ()
    files: SceneFiles | None = field(default=None, compare=False, repr=False)
    path_data: tuple[tuple[str, UserPath], ...] = field(default=(), compare=False, repr=False)

    def record(self) -> dict[str, Any]:
        """JSON-ready dict (the store's settings; without the carried content)."""
        doc = jsonable(dataclasses.asdict(dataclasses.replace(self, files=None, path_data=())))
        return {k: v for k, v in doc.items() if k not in ("files", "path_data")}


def case_params(ctrl: ControllerLike, case: Case, s: CampaignSettings) -> dict[str, Any]:
    """The params fields the case's label changes (:func:`ablation_params`).

    For ``nnvsic-trained`` this runs the training case first (NNVSIC on the object of
    :func:`modelgen.experiments.ablations.trained_on`, same trajectory, seed, draws and plant)
    and freezes the WNN at the θ it reached (``nnvsic_theta0``).
    """
    params = ablation_params(ctrl, case.label)
    if case.label in ABLATIONS and ABLATIONS[case.label].trained:
        objects = dict(s.objects) or None
        spec = OBJECTS.get(case.obj) or (objects or {}).get(case.obj)
        hard = bool(getattr(spec, "hard", True))
        seed = s.seed if case.seed is None else case.seed
        traj: str | UserPath = dict(s.path_data).get(case.trajectory, case.trajectory)
        run_case(trained_on(case.obj, hard), traj, "nnvsic", backend=s.backend,
                 config=s.config, duration=s.duration, seed=seed, overrides=dict(s.overrides),
                 controller=ctrl, plant=s.plant, engine=s.engine, objects=objects,
                 draws=case.seed is not None)
        params["nnvsic_theta0"] = trained_theta(ctrl)
    return params


def run_campaign_case(task: tuple[CampaignSettings, Case]) -> tuple[dict[str, Any], Any]:
    """Run one case (in a worker process or here): its record and its decimated trace.

    Returns
    -------
    (dict, ndarray)
        The JSON-ready record (``metrics``, ``verdict``, ``worker``) and the trace decimated
        by ``DECIMATE`` (rows x ``TRACE_COLUMNS``).
    """
    s, case = task
    # the carried content, never a file of the worker's (its folder does not matter)
    ctrl, reused = controller_for(s.backend, case.method,
                                  s.files if s.files is not None else s.config)
    cpu0 = time.process_time()
    seed = s.seed if case.seed is None else case.seed
    traj: str | UserPath = dict(s.path_data).get(case.trajectory, case.trajectory)
    res = run_case(case.obj, traj, case.method, backend=s.backend, config=s.config,
                   duration=s.duration, seed=seed, overrides=dict(s.overrides),
                   params=case_params(ctrl, case, s), controller=ctrl, plant=s.plant,
                   engine=s.engine, objects=dict(s.objects) or None,
                   draws=case.seed is not None)
    record = jsonable({"case": case.name, "metrics": res.metrics,
                       "verdict": tracked(res.trace, res.scenario, res.metrics).as_dict(),
                       "worker": worker_info(reused, time.process_time() - cpu0)})
    return record, res.trace.decimate(DECIMATE).data


def _fmt(x: Any, digits: int = 2) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{float(x):.{digits}f}"


_LABELS = {"cic": "Method 1 (CIC)", "vdic": "Method 2 (VDIC)", "vsic": "Method 3 (VSIC)",
           "nnvsic": "NNVSIC", "nnvsic-frozen": "NNVSIC, WNN frozen at θ₀",
           "nnvsic-paper": "NNVSIC, printed law",
           "nnvsic-trained": "NNVSIC, WNN trained on another object, frozen",
           "cic-matched": "CIC with NNVSIC's M and B"}
_MATERIAL = {"plastic": "Plastic box", "cardboard": "Cardboard box", "sponge": "Sponge",
             "balloon": "Balloon"}


def _traj_name(s: CaseSummary) -> str:
    """The trajectory's name in tables: Circle, Rectangle, or the path file's name."""
    tr = s.case.trajectory
    return tr.capitalize() if is_paper(tr) else trajectory_label(tr)


def _name(s: CaseSummary) -> str:
    """The object's name in tables and figures (a preset's as in the paper)."""
    if s.scenario.paper_object:
        return _MATERIAL.get(s.case.obj, s.case.obj)
    return s.scenario.label or s.case.obj


ROW_LABELS: tuple[str, ...] = (*METHODS, "nnvsic-frozen", "nnvsic-trained", "cic-matched",
                               "nnvsic-paper")
"""The rows of Tables 3-4 on every object and trajectory: the four methods, then the
ablations that say what the WNN's adaptation buys against a network frozen at θ₀ and one
trained on another object, against CIC with NNVSIC's own damping, and what our reading of
Eq. 28 buys."""

COMPARABLE_KEYS = ("settling_time_s", "overshoot_pct", "iae_Ns", "rmse_N")
"""The columns printed beside the paper's numbers: same signal (the measured f_I), same
window and same definition as the paper's Tables 3-4 (Eq. 64-65)."""

CONTROL_COLUMNS: tuple[tuple[str, str], ...] = (
    ("settling_time_true_s", "settling, true (s)"),
    ("overshoot_true_pct", "overshoot, true (%)"),
    ("overshoot_floor_pct", "overshoot floor (%)"),
    ("iae_true_Ns", "IAE, true (N s)"),
    ("iae_floor_Ns", "IAE floor (N s)"),
    ("steady_state_error_true_N", "SSE, true (N)"),
    ("noise_floor_N", "SSE floor (N)"),
    ("band_entry_s", "band entry (s)"),
    ("rmse_motion_true_N", "RMSE in motion, true (N)"),
    ("push_peak_true_N", "push peak, true (N)"),
    ("push_floor_true_N", "push floor, true (N)"),
    ("push_peak_measured_N", "push peak, measured (N)"),
    ("push_floor_measured_N", "push floor, measured (N)"),
    ("push_k_change_Npm", "K change at push (N/m)"),
    ("push_k_floor_Npm", "K change floor (N/m)"),
    ("push_recovery_time_max_s", "push recovery (s)"),
    ("lyap_margin_min", "Lyapunov margin min (1/s)"),
    ("lyap_violated_share", "Lyapunov violated (share)"),
)
"""The control measures (``modelgen.experiments.metrics.control_metrics``, and the margin of the
paper's Lyapunov condition of ``stability_margin``, NNVSIC only): key and column head."""

def not_comparable(summaries: Sequence[CaseSummary]) -> str:
    """What table.md says of the columns that it does not print beside the paper's."""
    floors = [float(s.metrics["noise_floor_N"]) for s in summaries
              if s.metrics.get("noise_floor_N") is not None]
    span = (f" ({min(floors):.2f}-{max(floors):.2f} N in these cases)" if floors else "")
    return ("Not beside the paper: the steady-state error. On the measured f_I it cannot fall "
            "below the sensor's noise floor" + span + ", which every method that tracks "
            "reaches, while the true squeeze is often closer to f_d by ten times; the paper's "
            "0.2-51 N come from its hardware. It is in the control table below, on the true "
            "squeeze, beside that floor. The IAE and RMSE beside the paper are whole-run "
            "values, as the paper's are: they mostly measure the approach (the RMSE in motion "
            "below is the part after the path starts).")




def _row_name(label: str) -> str:
    return _LABELS.get(label, label)


def _groups(summaries: Sequence[CaseSummary]) -> dict[tuple[str, str, str], list[CaseSummary]]:
    """The summaries by table cell (object, trajectory, label): the seeds of one case."""
    out: dict[tuple[str, str, str], list[CaseSummary]] = {}
    for s in summaries:
        out.setdefault(s.case.key, []).append(s)
    return out


def failed(group: Sequence[CaseSummary]) -> str:
    """Why a cell's runs failed ("" when none did): the object dropped or the runtime faulted.

    A failed run's metrics are not results: the cell shows only this.
    """
    n = len(group)
    drops = sum(bool(s.metrics.get("dropped")) for s in group)
    faults = sum(int(s.metrics.get("n_faults") or 0) > 0 for s in group)
    parts = []
    if drops:
        parts.append("dropped" + (f" {drops}/{n}" if n > 1 else ""))
    if faults:
        parts.append("faulted" + (f" {faults}/{n}" if n > 1 else ""))
    return "failed: " + ", ".join(parts) if parts else ""


def stat_cell(group: Sequence[CaseSummary], key: str, digits: int = 2) -> str:
    """A cell over the seeds of one case: the value (one seed) or "mean ± sd" (sample sd).

    Seeds whose value is None (not settled, no push) are left out and counted: "(k/n)".
    """
    values = [s.metrics.get(key) for s in group]
    if len(group) == 1:
        return _fmt(values[0], digits)
    nums = [float(v) for v in values if v is not None and not isinstance(v, bool)]
    if not nums:
        return "—"
    mean = float(np.mean(nums))
    sd = float(np.std(nums, ddof=1)) if len(nums) > 1 else 0.0
    cell = f"{mean:.{digits}f} ± {sd:.{digits}f}"
    return cell + (f" ({len(nums)}/{len(group)})" if len(nums) < len(group) else "")


def _seeds_note(groups: Mapping[tuple[str, str, str], Sequence[CaseSummary]]) -> str:
    counts = sorted({len(g) for g in groups.values()})
    if counts == [1]:
        return "One seed per case. "
    seeds = sorted({s.case.seed for g in groups.values() for s in g if s.case.seed is not None})
    span = f"{seeds[0]}-{seeds[-1]}" if seeds else ""
    return (f"Each cell is the mean ± the sample standard deviation over {counts[-1]} seeds "
            f"({span}): each seed draws its own sensor noise, F/T biases and arm calibration "
            "(`modelgen/sim/draws.py`); (k/n): only k of the n seeds have a value. ")


def table_markdown(summaries: Sequence[CaseSummary], backend: str,
                   plant: str = "analytic") -> str:
    """Tables 3 and 4 in the paper's layout, the control measures, and the variants.

    The paper's Tables 3-4 keep only :data:`COMPARABLE_KEYS`, each cell "ours (paper)", with
    a row for each label of :data:`ROW_LABELS` that ran (the ablations have no paper value);
    the control table gives :data:`CONTROL_COLUMNS` and the tracking verdict, ours only. User
    objects get tables of their own with our values only. Several seeds of a case make one
    row of "mean ± sd" cells (:func:`stat_cell`); a row whose runs dropped the object or
    faulted shows that instead of metrics (:func:`failed`).
    """
    rows = [s for s in summaries if s.case.label in ROW_LABELS]
    presets = [s for s in rows if s.scenario.paper_object]
    users = [s for s in rows if not s.scenario.paper_object]
    by = _groups(presets)
    heads = {"settling_time_s": "Settling time (s)", "overshoot_pct": "Overshoot (%)",
             "iae_Ns": "IAE (N s)", "rmse_N": "RMSE (N)"}
    head = ("| Material | Trajectory | Method | "
            + " | ".join(heads[k] for k in COMPARABLE_KEYS) + " |")
    rule = "| --- | --- | --- |" + " --- |" * len(COMPARABLE_KEYS)
    chead = ("| Material | Trajectory | Method | tracked | "
             + " | ".join(h for _, h in CONTROL_COLUMNS) + " |")
    crule = "| --- | --- | --- | --- |" + " --- |" * len(CONTROL_COLUMNS)

    def verdict_cell(group: Sequence[CaseSummary]) -> str:
        vs = [s.verdict or {} for s in group]
        if not any(vs):
            return "—"
        ok = sum(bool(v.get("tracked")) for v in vs)
        why = sorted({str(v["failure"]) for v in vs if not v.get("tracked") and v.get("failure")})
        cell = _fmt(ok == len(vs)) if len(vs) == 1 else f"{ok}/{len(vs)}"
        return cell + (f", {', '.join(why)}" if why else "")

    def control_row(material: str, group: Sequence[CaseSummary]) -> str:
        s = group[0]
        lead = (f"| {material} | {_traj_name(s)} | {_row_name(s.case.label)} | "
                f"{verdict_cell(group)} | ")
        bad = failed(group)
        if bad:
            return lead + " | ".join([bad] + ["—"] * (len(CONTROL_COLUMNS) - 1)) + " |"
        return lead + " | ".join(stat_cell(group, k, 3 if k.endswith("_N") else 2)
                                 for k, _ in CONTROL_COLUMNS) + " |"

    def paper_cells(group: Sequence[CaseSummary], pap: Any) -> list[str]:
        bad = failed(group)
        cells = []
        for n, k in enumerate(COMPARABLE_KEYS):
            p = getattr(pap, k) if pap is not None else None
            ours = (bad if n == 0 else "—") if bad else stat_cell(group, k)
            cells.append(f"{ours} ({_fmt(p)})")
        return cells

    groups_all = _groups(rows)
    if presets:
        out = ["# Internal force tracking: ours (paper)", "",
               f"Simulated with the `{backend}` backend on the `{plant}` plant. Each cell is our "
               "value, then the "
               "paper's published one in parentheses (— : not settled, lost in the paper's "
               "OCR, or a row the paper does not have). " + _seeds_note(groups_all)
               + "Only the columns that measure the same "
               "thing as the paper's stand beside it; they are on the measured force f_I, as "
               "the paper's, and the control measures below give each on the true squeeze "
               "beside the floor that the sensor alone puts under the measured one (what a "
               "perfect controller would show). " + not_comparable(presets) + " A run that "
               "dropped the object or faulted is a failure: its cell says so and none of its "
               "metrics is shown. Metric "
               "definitions: `docs/simulation.md` and `modelgen/experiments/metrics.py`.",
               ""]
    else:
        out = ["# Internal force tracking", "",
               f"Simulated with the `{backend}` backend on the `{plant}` plant (— : not settled). "
               + _seeds_note(groups_all) + "Metric definitions: "
               "`docs/simulation.md` and `modelgen/experiments/metrics.py`.", ""]
    # the paper's trajectories in their order, then the path files in the cases' order
    ran = list(dict.fromkeys(s.case.trajectory for s in presets))
    kinds = [t for t in TRAJECTORIES if t in ran] + [t for t in ran if not is_paper(t)]
    for title, objs in (("Table 3: hard objects (f_d = 40 N)", HARD),
                        ("Table 4: soft objects (f_d = 15 N)", SOFT)):
        if not any(s.case.obj in objs for s in presets):
            continue
        out += [f"## {title}", "", head, rule]
        ctl = [f"### {title.split(':')[0]}: control measures (ours; no paper values)", "",
               chead, crule]
        for o in objs:
            for tr in kinds:
                for m in ROW_LABELS:
                    if (o, tr, m) not in by:
                        continue
                    group = by[(o, tr, m)]
                    s = group[0]
                    cells = paper_cells(group, paper_row(o, tr, m))
                    out.append(f"| {_MATERIAL.get(o, o)} | {_traj_name(s)} | "
                               f"{_row_name(m)} | " + " | ".join(cells) + " |")
                    ctl.append(control_row(_MATERIAL.get(o, o), group))
        out += ["", *ctl, ""]
    if users:
        ub = _groups(users)
        out += ["## Your objects (no paper values)", "", head, rule]
        for group in ub.values():
            s = group[0]
            bad = failed(group)
            cells = ([bad] + ["—"] * (len(COMPARABLE_KEYS) - 1) if bad
                     else [stat_cell(group, k) for k in COMPARABLE_KEYS])
            out.append(f"| {_name(s)} (f_d = {s.f_d:g} N) | {_traj_name(s)} | "
                       f"{_row_name(s.case.label)} | " + " | ".join(cells) + " |")
        out += ["", "### Your objects: control measures", "", chead, crule]
        for group in ub.values():
            s = group[0]
            out.append(control_row(f"{_name(s)} (f_d = {s.f_d:g} N)", group))
        out.append("")
    var = [s for s in summaries if s.case.label in VARIANTS and s.case.label not in ROW_LABELS]
    if var:
        out += ["## Printed laws (circle; no paper values)", "",
                "| Material | Variant | tracked | SSE true (N) | Settling time (s) | "
                "Overshoot (%) | IAE (N s) | RMSE (N) | contact at (s) | dropped |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for group in _groups(var).values():
            s = group[0]
            drops = sum(bool(x.metrics.get("dropped")) for x in group)
            drop = _fmt(bool(drops)) if len(group) == 1 else f"{drops}/{len(group)}"
            out.append(f"| {_name(s)} | {s.case.label} | {verdict_cell(group)} | "
                       f"{stat_cell(group, 'steady_state_error_true_N', 3)} | "
                       + " | ".join(stat_cell(group, k) for k in COMPARABLE_KEYS)
                       + f" | {stat_cell(group, 'contact_time_s')} | {drop} |")
        out.append("")
    out += comparisons_markdown(groups_all)
    return "\n".join(out)


COMPARED = (("band_entry_s", "band entry (s)"), ("settling_time_true_s", "settling, true (s)"),
            ("iae_true_Ns", "IAE, true (N s)"), ("rmse_motion_true_N", "RMSE in motion, true (N)"))
"""The metrics of :func:`comparisons_markdown` (lower is better for each): key and name."""


def compare(a: Sequence[CaseSummary], b: Sequence[CaseSummary], key: str) -> str:
    """Whether the seeds of ``a`` beat those of ``b`` on ``key`` (lower is better).

    "beats" when mean(a) + sd(a) < mean(b) - sd(b), "loses" for the reverse, "within the spread"
    when the two means differ by less than the two sample sds together; "failed" when a group
    failed (:func:`failed`) and "—" when a seed has no value (not settled) or a group has
    fewer than 2 seeds (no spread to compare with).
    """
    if failed(a) or failed(b):
        return "failed"
    ra = [s.metrics.get(key) for s in a]
    rb = [s.metrics.get(key) for s in b]
    if len(ra) < 2 or len(rb) < 2 or any(v is None for v in (*ra, *rb)):
        return "—"
    va = [float(v) for v in ra if v is not None]
    vb = [float(v) for v in rb if v is not None]
    ma, sa = float(np.mean(va)), float(np.std(va, ddof=1))
    mb, sb = float(np.mean(vb)), float(np.std(vb, ddof=1))
    if ma + sa < mb - sb:
        return "beats"
    if mb + sb < ma - sa:
        return "loses"
    return "within the spread"


def comparisons_markdown(groups: Mapping[tuple[str, str, str], Sequence[CaseSummary]]) -> list[str]:
    """NNVSIC against every other row, per object and trajectory, on :data:`COMPARED`.

    Empty when NNVSIC did not run or a case has one seed (no spread to compare with).
    """
    order = [*HARD, *SOFT]  # the tables' order
    cases = sorted({(o, tr) for (o, tr, m) in groups if m == "nnvsic"},
                   key=lambda c: (order.index(c[0]) if c[0] in order else len(order), c[1]))
    if not cases or min(len(g) for g in groups.values()) < 2:
        return []
    out = ["## NNVSIC against each other row, over the seeds", "",
           "Each cell says whether NNVSIC's value is lower than the other row's (better, on each "
           "of these) by more than both spreads: \"beats\" when NNVSIC's mean plus its standard "
           "deviation stays below the other's mean minus its own, \"loses\" for the reverse, "
           "\"within the spread\" otherwise (no claim either way); \"failed\": one of the two "
           "rows dropped the object or faulted; —: a seed without a value (not settled).", "",
           "| Material | Trajectory | against | " + " | ".join(n for _, n in COMPARED) + " |",
           "| --- | --- | --- |" + " --- |" * len(COMPARED)]
    for o, tr in cases:
        mine = groups[(o, tr, "nnvsic")]
        for m in ROW_LABELS:
            if m == "nnvsic" or (o, tr, m) not in groups:
                continue
            other = groups[(o, tr, m)]
            s = mine[0]
            out.append(f"| {_MATERIAL.get(o, _name(s))} | {_traj_name(s)} | {_row_name(m)} | "
                       + " | ".join(compare(mine, other, k) for k, _ in COMPARED) + " |")
    return [*out, ""]


def _write_light(summary: CaseSummary, folder: Path) -> None:
    tr = summary.trace
    rows = np.stack([tr[c] for c in LIGHT_COLUMNS], axis=1)
    path = folder / f"{summary.case.name}.csv"
    with path.open("w") as fh:
        fh.write(",".join(LIGHT_COLUMNS) + "\n")
        for row in rows:
            fh.write(",".join(f"{x:.7g}" for x in row) + "\n")


def _plots(summaries: Sequence[CaseSummary], out: Path) -> list[Path]:
    from modelgen.experiments import plots as pl

    by: dict[tuple[str, str, str], CaseSummary] = {}
    for s in summaries:  # the first seed of each case
        by.setdefault(s.case.key, s)
    names = {s.case.obj: _name(s) for s in summaries}
    order = [o for o in OBJECTS if o in names] + [o for o in names if o not in OBJECTS]
    users = tuple(o for o in order if o not in OBJECTS)
    paths: list[Path] = []
    ran = list(dict.fromkeys(s.case.trajectory for s in summaries))
    kinds = [t for t in TRAJECTORIES if t in ran] + [t for t in ran if not is_paper(t)]
    for o in order:
        for tr in kinds:
            traces = {m: by[(o, tr, m)].trace for m in METHODS if (o, tr, m) in by}
            if not traces:
                continue
            first = next(by[(o, tr, m)] for m in METHODS if (o, tr, m) in by)
            tl = trajectory_label(tr)
            paths.append(pl.force_plot(traces, first.f_d, out / f"force_{o}_{tl}.png",
                                       title=f"{names[o]}, {tl}",
                                       scenario=first.scenario))
    for name, objs in (("hard", HARD), ("soft", SOFT), ("objects", users)):
        panels = []
        for o in objs:
            for tr in kinds:
                ms = {m: by[(o, tr, m)].metrics for m in METHODS if (o, tr, m) in by}
                if ms:
                    panels.append((f"{names[o]}, {trajectory_label(tr)}", ms))
        if panels:
            paths.append(pl.radar_plot(panels, out / f"radar_{name}.png"))
    stiff = {names[o]: by[(o, "circle", "nnvsic")].trace for o in order
             if (o, "circle", "nnvsic") in by}
    if stiff:
        paths.append(pl.stiffness_plot(stiff, out / "stiffness_nnvsic.png",
                                       title="NNVSIC stiffness K(t), circle"))
    for o in order:
        one = by.get((o, "circle", "nnvsic"))
        if one is None:
            continue
        paths.append(pl.object_plot(one.trace, out / f"object_{o}.png", scenario=one.scenario,
                                    title=f"{names[o]}: object under pushes (NNVSIC)"))
        paths.append(pl.tools_plot(one.trace, out / f"tools_3d_{o}.png",
                                   title=f"{names[o]}: both tools (NNVSIC, circle)"))
    return paths


MAX_SEEDS = 100
"""Largest ``--seeds``."""

CAMPAIGN_FILES = ("table.md", "results.json")
"""Files of the campaign whose names are known before it runs (the figures follow)."""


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
    scheduler: str | None = None,
    resume: bool = False,
    seeds: int | None = None,
    worker_timeout: float = NO_WORKER_TIMEOUT_S,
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
        Local Dask worker processes (1: in this process, one case after the other).
    cases
        The cases (default: :func:`campaign_cases`).
    overrides
        Scenario overrides for every case (:func:`modelgen.sim.scenarios.apply_overrides`).
    progress
        Show a progress bar on stderr.
    engine
        The loop of every case: ``auto``, ``c`` or ``python``
        (:func:`modelgen.sim.loop.resolve_engine`).
    plant
        ``analytic`` or ``mujoco`` (:data:`modelgen.sim.loop.PLANTS`).
    objects
        User objects by name (:func:`modelgen.sim.scenarios.load_objects`) that cases may
        name.
    scheduler
        Address of an existing Dask scheduler (then ``jobs`` is not used).
    resume
        Keep the valid results of an interrupted run with the same settings in ``out/cases``.
    seeds
        Run each case with the seeds ``seed`` ... ``seed + seeds - 1``, each with its own
        draws of F/T bias and calibration (:mod:`modelgen.sim.draws`); the tables give mean
        ± sd. None (default): one run per case with ``seed`` and the plant's fixed bias.
    worker_timeout
        With ``scheduler``: seconds without a live worker before the run stops
        (:class:`modelgen.experiments.execute.ClusterError`; ``cases/_run.json`` says
        ``failed``, the stored cases stay for ``--resume``).

    Returns
    -------
    list of CaseSummary
        In the order of ``cases``.

    Raises
    ------
    NnvsicError
        For a bad argument, a bad or locked output folder, or a resume with other settings
        (checked before any case runs).
    KeyboardInterrupt
        On SIGINT: ``out/cases`` keeps every finished case (state ``interrupted``); no final
        file is written or changed.
    """
    if jobs < 1:
        raise NnvsicError(f"--jobs must be >= 1, got {jobs}")
    if seeds is not None and not 1 <= seeds <= MAX_SEEDS:
        raise NnvsicError(f"--seeds must be in [1, {MAX_SEEDS}], got {seeds}")
    if seeds is not None and seed + seeds - 1 > 2**63 - 1:
        raise NnvsicError(f"--seed {seed} with --seeds {seeds} reaches seed {seed + seeds - 1}, "
                          "beyond the largest seed, 2**63 - 1")
    todo_all = list(cases) if cases is not None else campaign_cases()
    if seeds is not None:
        todo_all = [dataclasses.replace(c, seed=seed + k) for c in todo_all
                    if c.seed is None for k in range(seeds)] + [c for c in todo_all
                                                                if c.seed is not None]
    names = [c.name for c in todo_all]
    if len(set(names)) != len(names):
        raise NnvsicError("the campaign lists a case twice")
    check_plant(plant)
    # fail early on a bad argument, in this process
    ctrl = make_controller(backend, todo_all[0].method if todo_all else "nnvsic", config)
    pose0 = tuple(ctrl.cfg.object.pose0)
    # every trajectory once, a path file checked against the scene's command limits
    paths = {c.trajectory: scene_path(c.trajectory, ctrl.cfg.safety) for c in todo_all}
    digests = tuple(sorted((k, v.digest) for k, v in paths.items() if isinstance(v, UserPath)))

    def scenario(c: Case) -> Scenario:
        # as run_case builds it: the scene's object estimate stands unless the object says
        return make_scenario(c.obj, paths[c.trajectory], pose0=pose0, duration=duration,
                             seed=seed if c.seed is None else c.seed, draws=c.seed is not None,
                             overrides=overrides, objects=objects, scene=ctrl.cfg.object,
                             scene_f_d=ctrl.cfg.force.f_d)

    first: Scenario | None = None
    for c in todo_all:
        method_of(c.label)
        scen_c = scenario(c)  # every case's scenario is checked before any runs
        first = first or scen_c
    if first is not None and resolve_engine(engine, ctrl, first, plant) == "c":
        from modelgen.sim.plants.compiled import loop_library

        loop_library(ctrl)  # type: ignore[arg-type]  # compile once, before the workers
    check_out(out, CAMPAIGN_FILES)
    settings = CampaignSettings(backend=backend, config=config, config_digest=ctrl.cfg.digest,
                                duration=duration, seed=seed, plant=plant,
                                overrides=tuple(sorted((overrides or {}).items())),
                                cases=tuple(names), engine=engine,
                                objects=tuple(sorted((objects or {}).items())),
                                paths=digests, files=SceneFiles.read(config),
                                path_data=tuple((k, v) for k, v in paths.items()
                                                if isinstance(v, UserPath)))
    if settings.files is not None and settings.files.digest != ctrl.cfg.digest:
        raise NnvsicError(f"{ctrl.cfg.path.name}: the config or a URDF changed while read")
    t0 = time.perf_counter()
    with Executor(jobs, scheduler, no_worker_timeout=worker_timeout) as executor, \
            OutputLock(out, "campaign"):
        store = CaseStore(out, "campaign", settings.record())
        results, ran = run_stored(executor, store, settings, todo_all, run_campaign_case,
                                  resume=resume, progress=progress, with_array=True)
        summaries = []
        for c, (record, array) in zip(todo_all, results, strict=True):
            if array is None:  # pragma: no cover - every case was just stored with its trace
                raise NnvsicError(f"case {c.name} has no valid result in {store.folder}")
            if array.ndim != 2 or array.shape[1] != len(TRACE_COLUMNS):
                raise NnvsicError(f"{store.folder}/{c.name}.npy is not a trace")
            scen = scenario(c)
            summaries.append(CaseSummary(case=c, metrics=record["metrics"], trace=Trace(array),
                                         scenario=scen, verdict=record.get("verdict")))
        wall = time.perf_counter() - t0
        with Staging(out) as stage:
            _write_outputs(stage.path, summaries, backend=backend, config=config,
                           duration=duration, seed=seed, jobs=jobs, wall=wall,
                           ran=ran, plant=plant, engine=engine)
            stage.commit(last=("results.json",))
        store.set_state("complete")
        store.drop_arrays()
    return summaries


def _write_outputs(folder: Path, summaries: Sequence[CaseSummary], *, backend: str,
                   config: str | None, duration: float | None, seed: int, jobs: int,
                   wall: float, ran: int, plant: str, engine: str) -> None:
    """table.md, results.json, the figures and traces/ of the campaign, into ``folder``."""
    traces = folder / "traces"
    traces.mkdir()
    for s in summaries:
        _write_light(s, traces)
    doc = {
        "backend": backend, "engine": engine, "config": config, "duration_s": duration,
        "seed": seed, "plant": plant, "jobs": jobs, "wall_time_s": wall, "cases_run": ran,
        "cases_resumed": len(summaries) - ran,
        "metric_definitions": (metric_defs.__doc__ or "").strip(),
        "cases": [{
            "object": s.case.obj, "object_label": _name(s), **trajectory_record(s.scenario),
            "label": s.case.label, "method": s.case.method, "seed": s.case.seed,
            "metrics": s.metrics,
            "verdict": s.verdict,
            "paper": (dataclasses.asdict(p) if s.scenario.paper_object and (
                p := paper_row(s.case.obj, s.case.trajectory, s.case.label)) else None),
        } for s in summaries],
    }
    (folder / "results.json").write_text(json.dumps(jsonable(doc), indent=2) + "\n")
    (folder / "table.md").write_text(table_markdown(summaries, backend, plant) + "\n")
    _plots(summaries, folder)
