"""One case of an experiment: run a scenario, measure it, write its files.

:func:`run_case` builds the controller, runs :func:`modelgen.sim.loop.simulate` and
measures the trace (:func:`case_metrics`: the force metrics of Tables 3-4, the control
metrics, the warnings); :func:`write_case` writes ``metrics.json``, ``trace.csv`` and the
figures of one case.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from modelgen.contract import FLAGS as FLAG_BITS
from modelgen.contract import PHASE, ControllerLike
from modelgen.experiments.metrics import (
    NO_MARGIN,
    control_metrics,
    force_metrics,
    stability_margin,
)
from modelgen.sim.draws import drawn
from modelgen.sim.loop import check_plant, make_controller, resolve_engine, simulate
from modelgen.sim.scenarios import T_START, Scenario, make_scenario
from modelgen.sim.trace import AX, Trace
from modelgen.sim.trajectories import PathTrajectory, UserPath, scene_path

Array = npt.NDArray[np.float64]


def _first_time(t: Array, mask: npt.NDArray[np.bool_]) -> float | None:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


DROP_DISTANCE_M = 0.05
"""How far the object's centre may move from the midpoint of the two tools (m) before the
grasp counts as lost (``dropped``): the stated slip distance, a quarter of the narrowest
preset object (the cardboard box, 0.1 m by 0.21 m by 0.15 m) and far beyond the millimetres a
held object moves against the tools."""


LAW_PHASES = ("APPROACH", "SQUEEZE", "HOLD", "RELEASE")
"""The lifecycle's phases in which the law's state advances (the stability margin's cycles)."""


def case_metrics(trace: Trace, scenario: Scenario, *, method: str) -> dict[str, Any]:
    """The metrics of a run (``modelgen.experiments.metrics``) plus what else went on.

    The force metrics of Tables 3-4 are taken from the start of the squeeze (the lifecycle's
    SQUEEZE phase: the paper's t = 0); the tare at rest and the approach come before it.

    Keys beyond the force metrics: ``contact_time_s`` (first instant the controller sees both
    tools in contact), ``squeeze_phase_s`` and ``hold_phase_s`` (first instant of the
    lifecycle's SQUEEZE and HOLD phases: the tare at rest and the approach come before),
    ``release_time_s`` (the support's), ``dropped`` (the grasp lost: the object's centre
    more than :data:`DROP_DISTANCE_M` = 5 cm from the midpoint of the two tools while the
    controller holds it, after the support's release and before a commanded RELEASE),
    ``dropped_at_s`` (the first such instant, None when kept), ``object_error_max_m`` and
    ``object_error_rms_m`` (true object position against x_od, from the release on),
    ``rmse_true_N`` (RMSE of the true squeeze), ``status_min``, ``n_warnings``,
    ``n_faults``, ``first_fault_s``, and the control metrics of
    :func:`modelgen.experiments.metrics.control_metrics` (noise floor, true-squeeze error, push
    response, approach/hold split);
    per runtime warning (docs/runtime.md, "Warnings") the cycles it held
    (``warn_cmd_limited_cycles``, ``warn_joint_limit_cycles``, ``warn_tracking_cycles``), when
    it first held (``first_joint_limit_s``, ``first_tracking_s``), ``track_err_max_m`` (the
    largest distance of a measured tool point from its commanded point) and ``sat_joints``
    (per arm, the joints that sat at a limit); the stability margin of
    :func:`modelgen.experiments.metrics.stability_margin` (``lyap_margin_min``,
    ``lyap_violated_share``, ``lyap_first_violation_s``) over the cycles of
    :data:`LAW_PHASES`, for ``method`` NNVSIC (None for the others, which have no WNN).
    """
    t = trace["t"]
    squeeze = _first_time(t, trace["phase"] == PHASE["SQUEEZE"])
    # the metrics of Tables 3-4 start with the squeeze (the paper's t = 0, its force command);
    # the tare at rest and the approach before it are the same for every method
    fm = force_metrics(t, trace["f_I"], scenario.f_d, t0=squeeze or 0.0,
                       t_dist=scenario.first_push,
                       band=scenario.band, steady_window=scenario.steady_window).as_dict()
    rel = trace["released"] > 0.5
    held = rel & np.isin(trace["phase"], (PHASE["SQUEEZE"], PHASE["HOLD"]))
    obj = trace.columns("obj_", AX)
    des = trace.columns("des_", AX)
    mid = 0.5 * (trace.columns("tool1_", AX) + trace.columns("tool2_", AX))
    err = np.linalg.norm(obj - des, axis=1)
    status = trace["status"]
    both = (trace["contact1"] > 0.5) & (trace["contact2"] > 0.5)
    f_true = trace["f_true"]
    lost = held & (np.linalg.norm(obj - mid, axis=1) > DROP_DISTANCE_M)
    out: dict[str, Any] = dict(fm)
    out.update({
        "contact_time_s": _first_time(t, both),
        "squeeze_phase_s": squeeze,
        "hold_phase_s": _first_time(t, trace["phase"] == PHASE["HOLD"]),
        "release_time_s": _first_time(t, rel),
        "dropped": bool(np.any(lost)),
        "dropped_at_s": _first_time(t, lost),
        "object_error_max_m": float(err[rel].max()) if np.any(rel) else None,
        "object_error_rms_m": float(np.sqrt(np.mean(err[rel] ** 2))) if np.any(rel) else None,
        "rmse_true_N": float(np.sqrt(np.mean((scenario.f_d - f_true) ** 2))),
        "status_min": int(status.min()),
        "n_warnings": int(np.count_nonzero(status > 0)),
        "n_faults": int(np.count_nonzero(status < 0)),
        "first_fault_s": _first_time(t, status < 0),
        "final_f_I_N": float(trace["f_I"][-1]),
    })
    pushes = tuple((p.t0, p.force) for p in scenario.plant.pushes
                   if p.t0 < scenario.duration and p.force != 0.0)
    out.update(control_metrics(t, trace["f_I"], f_true, scenario.f_d, pushes=pushes,
                               band=scenario.band,
                               steady_window=scenario.steady_window).as_dict())
    out.update(true_metrics(trace, scenario, t0=squeeze or 0.0))
    law = np.isin(trace["phase"], [PHASE[name] for name in LAW_PHASES])
    margin = (stability_margin(t, trace["lyap"], law) if method == "nnvsic" else NO_MARGIN)
    out.update(margin.as_dict())
    out.update(warning_summary(trace))
    return out


def true_metrics(trace: Trace, scenario: Scenario, *, t0: float) -> dict[str, Any]:
    """The metrics of Tables 3-4 on the true squeeze, the floors of the measured ones, the motion.

    - ``settling_time_true_s``, ``overshoot_true_pct``, ``iae_true_Ns``: the definitions of
      :func:`modelgen.experiments.metrics.force_metrics` (same windows, from ``t0``, the
      squeeze) on the plant's true squeeze f_true instead of the measured f_I.
    - The **noise floor** of each measured metric (``settling_time_floor_s``,
      ``overshoot_floor_pct``, ``iae_floor_Ns``, ``rmse_floor_N``): what a perfect controller,
      whose true squeeze is f_d at every sample from ``t0`` on, would show on the measured
      force f_d + (f_I - f_true) of this run's sensor. A measured value at its floor says
      nothing of the controller.
    - The **motion phase** (``motion_start_s``: the path starts at ``T_START`` = 10 s; to the
      first push or the end): ``rmse_motion_true_N`` and ``rmse_motion_N`` (RMSE of f_d -
      f_true and of f_d - f_I) and ``peak_motion_true_N`` (max |f_true - f_d|); None when the
      window is empty.
    - The **push response** on equal windows of :data:`PUSH_WINDOW_S` = 5 s: from each push's
      onset, the worst over the pushes of the largest |f_true - f_d|
      (``push_peak_true_N``), of the largest |f_I - f_d| (``push_peak_measured_N``) and of the
      largest change of the reported stiffness K(t) (mean of both arms) from its value at the
      onset (``push_k_change_Npm``); each beside its **floor**, the same statistic over the
      :data:`PUSH_WINDOW_S` just before the first push (``push_floor_true_N``,
      ``push_floor_measured_N``, ``push_k_floor_Npm``): what the path and the sensor give
      without a push. None without a push inside the run.
    """
    t, f_i, f_true = trace["t"], trace["f_I"], trace["f_true"]
    f_d = scenario.f_d
    kw: dict[str, Any] = {"t0": t0, "t_dist": scenario.first_push, "band": scenario.band,
                          "steady_window": scenario.steady_window}
    tm = force_metrics(t, f_true, f_d, **kw)
    fl = force_metrics(t, f_d + (f_i - f_true), f_d, **kw)
    end = scenario.first_push if scenario.first_push is not None else math.inf
    mot = (t >= T_START) & (t < end)
    out: dict[str, Any] = {
        "settling_time_true_s": tm.settling_time_s,
        "overshoot_true_pct": tm.overshoot_pct,
        "iae_true_Ns": tm.iae_Ns,
        "settling_time_floor_s": fl.settling_time_s,
        "overshoot_floor_pct": fl.overshoot_pct,
        "iae_floor_Ns": fl.iae_Ns,
        "rmse_floor_N": fl.rmse_N,
        "motion_start_s": T_START,
        "rmse_motion_true_N": None,
        "rmse_motion_N": None,
        "peak_motion_true_N": None,
    }
    if np.any(mot):
        out["rmse_motion_true_N"] = float(np.sqrt(np.mean((f_d - f_true[mot]) ** 2)))
        out["rmse_motion_N"] = float(np.sqrt(np.mean((f_d - f_i[mot]) ** 2)))
        out["peak_motion_true_N"] = float(np.max(np.abs(f_true[mot] - f_d)))
    out.update(push_window_metrics(t, f_i, f_true, trace["K"], f_d,
                                   [p.t0 for p in scenario.plant.pushes
                                    if p.force != 0.0 and p.t0 < t[-1]]))
    return out


PUSH_WINDOW_S = 5.0
"""Length of the windows after each push, and before the first, of the push metrics (s)."""


def push_window_metrics(t: Array, f_i: Array, f_true: Array, k: Array, f_d: float,
                        onsets: list[float]) -> dict[str, float | None]:
    """The push response and its floors (keys of :func:`true_metrics`).

    ``t`` (s), ``f_i`` and ``f_true`` (N), ``k`` (N/m) are the trace's columns, ``onsets`` the
    pushes' start times (s).
    """
    keys = ("push_peak_true_N", "push_peak_measured_N", "push_k_change_Npm",
            "push_floor_true_N", "push_floor_measured_N", "push_k_floor_Npm")
    out: dict[str, float | None] = dict.fromkeys(keys)
    if not onsets:
        return out

    def stats(a: float, b: float) -> tuple[float, float, float] | None:
        sel = np.flatnonzero((t >= a) & (t < b))
        if sel.size == 0:
            return None
        return (float(np.max(np.abs(f_true[sel] - f_d))), float(np.max(np.abs(f_i[sel] - f_d))),
                float(np.max(np.abs(k[sel] - k[sel[0]]))))

    after = [s for s in (stats(t0, t0 + PUSH_WINDOW_S) for t0 in onsets) if s is not None]
    if after:
        for j, key in enumerate(keys[:3]):
            out[key] = max(s[j] for s in after)
    first = min(onsets)
    before = stats(first - PUSH_WINDOW_S, first)
    if before is not None and first - PUSH_WINDOW_S >= T_START:
        for j, key in enumerate(keys[3:]):
            out[key] = before[j]
    return out


def warning_summary(trace: Trace) -> dict[str, Any]:
    """The runtime warnings of a run, from the ``flags``, ``track_err`` and ``sat_joint`` columns.

    Keys as in :func:`case_metrics`.
    """
    t = trace["t"]
    flags = trace["flags"].astype(np.int64)
    lim = (flags & (FLAG_BITS["JOINT_LIMIT1"] | FLAG_BITS["JOINT_LIMIT2"])) != 0
    trk = (flags & (FLAG_BITS["TRACKING1"] | FLAG_BITS["TRACKING2"])) != 0
    sat = [sorted({int(j) for j in trace[f"sat_joint{i}"] if j >= 0}) for i in (1, 2)]
    return {
        "warn_cmd_limited_cycles": int(np.count_nonzero(flags & FLAG_BITS["CMD_LIMITED"])),
        "warn_joint_limit_cycles": int(np.count_nonzero(lim)),
        "warn_tracking_cycles": int(np.count_nonzero(trk)),
        "first_joint_limit_s": _first_time(t, lim),
        "first_tracking_s": _first_time(t, trk),
        "track_err_max_m": float(np.max(np.maximum(trace["track_err1"], trace["track_err2"]))),
        "sat_joints": {"arm1": sat[0], "arm2": sat[1]},
    }


def warning_lines(metrics: Mapping[str, Any]) -> list[str]:
    """One line per runtime warning that held in a run (what the CLI prints), else none."""
    out = []
    n = metrics.get("warn_joint_limit_cycles") or 0
    if n:
        joints = metrics.get("sat_joints", {})
        which = "; ".join(f"{arm} joint{'s' if len(js) > 1 else ''} "
                          f"{', '.join(str(j) for j in js)}"
                          for arm, js in joints.items() if js)
        out.append(f"NNVSIC_W_JOINT_LIMIT in {n} cycles from t = "
                   f"{metrics['first_joint_limit_s']:.3g} s ({which} at a command limit): "
                   "the arm cannot follow its command there")
    n = metrics.get("warn_tracking_cycles") or 0
    if n:
        out.append(f"NNVSIC_W_TRACKING in {n} cycles from t = "
                   f"{metrics['first_tracking_s']:.3g} s: a tool point was up to "
                   f"{100 * metrics['track_err_max_m']:.3g} cm off its command")
    return out


@dataclass
class CaseResult:
    """One case: what ran, its trace and its metrics.

    Attributes
    ----------
    scenario : Scenario
    method : str
    backend : str
    trace : Trace
    plant : str
        ``analytic`` or ``mujoco``.
    metrics : dict
        :func:`case_metrics`, with ``wall_time_s``.
    engine : str
        The loop that ran it, ``c`` or ``python`` (:func:`resolve_engine`).
    """

    scenario: Scenario
    method: str
    backend: str
    trace: Trace
    metrics: dict[str, Any]
    engine: str = "python"
    plant: str = "analytic"


def run_case(
    obj: str,
    trajectory: str | UserPath,
    method: str,
    *,
    backend: str = "c",
    config: str | Path | None = None,
    params: Mapping[str, float | Sequence[float]] | None = None,
    progress: Callable[[float], None] | None = None,
    controller: ControllerLike | None = None,
    engine: str = "auto",
    plant: str = "analytic",
    observer: Callable[[Any, int], None] | None = None,
    **choices: Any,
) -> CaseResult:
    """Build the controller and the scenario, simulate, and compute the metrics.

    Parameters
    ----------
    obj, trajectory, method
        The case (``modelgen.sim.scenarios.OBJECTS`` or a user object; ``circle``/
        ``rectangle`` or a path file, checked against the scene's command limits
        (:func:`modelgen.sim.trajectories.scene_path`); ``modelgen.cycle_layout.METHODS``).
    backend
        ``c`` or ``python``.
    config
        Scene config (default: the 9-DOF scene).
    **choices
        The scenario's other choices, by the field names of
        :class:`modelgen.sim.scenarios.ScenarioChoice` (``duration``, ``seed``, ``stiffness``,
        ``overrides``, ``objects``...), passed to :func:`make_scenario`. With ``objects``
        (user objects by name), ``obj`` may name one; the scene's ``[object]`` estimate and
        ``[force] f_d`` stand unless the object or a flag overrides them
        (``Scenario.note`` says which).
    params
        Extra controller params by name (:func:`configure_controller`).
    progress
        Called with the fraction done.
    controller
        Use this controller instead of building one (its method should be ``method``).
    engine
        ``auto`` (default), ``c`` or ``python`` (:data:`ENGINES`, :func:`resolve_engine`).
    plant
        ``analytic`` or ``mujoco`` (:data:`PLANTS`).
    observer
        See :func:`simulate`.

    Raises
    ------
    NnvsicError
        For any bad argument.
    """
    check_plant(plant)
    ctrl = controller if controller is not None else make_controller(backend, method, config)
    traj = scene_path(trajectory, ctrl.cfg.safety)
    scen = make_scenario(obj, traj, pose0=tuple(ctrl.cfg.object.pose0),
                         scene=ctrl.cfg.object, scene_f_d=ctrl.cfg.force.f_d, **choices)
    scen = drawn(scen, (ctrl.arms[0].n, ctrl.arms[1].n))
    used = resolve_engine(engine, ctrl, scen, plant)
    t0 = time.perf_counter()
    trace = simulate(ctrl, scen, params=params, progress=progress, engine=used, plant=plant,
                     observer=observer)
    wall = time.perf_counter() - t0
    metrics = case_metrics(trace, scen, method=method)
    metrics["wall_time_s"] = wall
    return CaseResult(scenario=scen, method=method, backend=backend, trace=trace,
                      metrics=metrics, engine=used, plant=plant)


def jsonable(x: Any) -> Any:
    """``x`` with dataclasses, tuples, numpy scalars and non-finite floats made JSON-ready."""
    if isinstance(x, UserPath):  # the file's name and content digest, not its samples
        return jsonable(x.record())
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: jsonable(getattr(x, f.name)) for f in dataclasses.fields(x)}
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, np.generic):
        return jsonable(x.item())
    return x


def scenario_dict(scenario: Scenario) -> dict[str, Any]:
    """The scenario as JSON-ready nested dicts."""
    return dict(jsonable(scenario))


def trajectory_record(scenario: Scenario) -> dict[str, Any]:
    """How a result names its trajectory: ``{"trajectory": kind}``.

    For a user's path: the file's name and ``trajectory_sha256``, the digest of its content.
    """
    tr = scenario.trajectory
    if isinstance(tr, PathTrajectory):
        return {"trajectory": tr.path.name, "trajectory_sha256": tr.path.digest}
    return {"trajectory": tr.kind}


def write_case(result: CaseResult, out: Path, *, plots: bool = True) -> list[Path]:
    """Write ``metrics.json``, ``trace.csv`` and the plots of one case into ``out``.

    Returns
    -------
    list of Path
        The files written.
    """
    out.mkdir(parents=True, exist_ok=True)
    doc = {"object": result.scenario.name, **trajectory_record(result.scenario),
           "method": result.method, "backend": result.backend, "engine": result.engine,
           "plant": result.plant,
           **result.metrics,
           "scenario": scenario_dict(result.scenario)}
    paths = [out / "metrics.json", out / "trace.csv"]
    paths[0].write_text(json.dumps(jsonable(doc), indent=2) + "\n")
    result.trace.to_csv(paths[1])
    if plots:
        from modelgen.experiments import plots as pl

        paths += pl.case_plots(result.trace, result.scenario, result.method, out)
    return paths
