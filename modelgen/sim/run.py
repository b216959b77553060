"""One closed-loop case: a controller (C or Python backend) driving the simulated plant.

Each control period dt (the config's, 5 ms): the plant's encoders and F/T sensors are read,
the desired object pose of the trajectory is evaluated, the controller steps once with the raw
sensor wrenches, its joint commands go to the servos, and the plant advances by dt in its
sub-steps. Every sample of the trace is taken at the control instant t_k = k dt, before the
plant advances: f_I(t_k) is what the controller computed from the readings at t_k.

Two engines run the same loop (``engine``): ``python`` steps :class:`modelgen.sim.plant.Plant`
from Python, one ``ctrl.step`` per period (the reference, any backend); ``c`` runs the whole
case in compiled code (:mod:`modelgen.sim.cloop`: the C plant around ``nnvsic_step``), for the
C backend and the analytic plant. ``auto`` (the default) takes ``c`` when it can.

Public API: :func:`make_controller`, :func:`configure_controller`, :func:`simulate`,
:func:`run_case`, :func:`case_metrics`, :func:`write_case`, :func:`resolve_engine`,
:class:`Trace`, :class:`CaseResult`.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from modelgen.config import SceneConfig
from modelgen.contract import FLAGS as FLAG_BITS
from modelgen.cycle_layout import METHODS, CycleLayout
from modelgen.errors import NnvsicError
from modelgen.reference.sensor import SensorMount
from modelgen.robots import ArmModel
from modelgen.sim.metrics import control_metrics, force_metrics
from modelgen.sim.plant import push_force
from modelgen.sim.plants import PLANTS, make_plant
from modelgen.sim.scenarios import ObjectSpec, Scenario, make_scenario

__all__ = [
    "BACKENDS",
    "ENGINES",
    "PLANTS",
    "TRACE_COLUMNS",
    "CaseResult",
    "ControllerLike",
    "Trace",
    "case_metrics",
    "check_plant",
    "configure_controller",
    "jsonable",
    "make_controller",
    "resolve_engine",
    "run_case",
    "simulate",
    "write_case",
]

Array = npt.NDArray[np.float64]

BACKENDS = ("c", "python")
"""``c``: the compiled library (:class:`modelgen.runtime.Controller`); ``python``: the
reference (:class:`modelgen.reference.controller.ReferenceController`)."""

ENGINES = ("auto", "c", "python")
"""``python``: the Python loop over :class:`modelgen.sim.plant.Plant` (the reference);
``c``: the compiled loop of :mod:`modelgen.sim.cloop`; ``auto``: ``c`` for the C backend on
the analytic plant when the case fits the compiled loop, else ``python``."""


def check_plant(plant: str) -> None:
    """Refuse an unknown plant, or one whose engine is not installed, with one line.

    Raises
    ------
    NnvsicError
        ``plant`` is not in :data:`PLANTS`, or it is ``mujoco`` without the ``mujoco`` package.
    """
    if plant not in PLANTS:
        raise NnvsicError(f"unknown plant '{plant}' (known: {', '.join(PLANTS)})")
    if plant == "mujoco":
        from modelgen.sim.mujoco_plant import require_mujoco

        require_mujoco()

_AX = ("x", "y", "z")
_POSE = ("x", "y", "z", "roll", "pitch", "yaw")

TRACE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t", "s: time of the control instant"),
    ("f_I", "N: tracked internal force (controller diag f_I, from the sensors)"),
    ("f_d", "N: desired internal force"),
    ("K", "N/m: mean of K1 and K2"),
    ("K1", "N/m: reported stiffness of arm 1 on the squeeze axis"),
    ("K2", "N/m: reported stiffness of arm 2"),
    ("Fhat1", "N: WNN output of arm 1"),
    ("Fhat2", "N: WNN output of arm 2"),
    ("f_true", "N: true squeeze, mean of the two normal contact forces"),
    ("N1", "N: true normal force of tool 1"),
    ("N2", "N: true normal force of tool 2"),
    ("pen1", "m: penetration of tool 1"),
    ("pen2", "m: penetration of tool 2"),
    ("width", "m: true object width"),
    ("e1_y", "m: manipulator-level offset e_1 on the squeeze axis"),
    ("e2_y", "m: offset e_2 on the squeeze axis"),
    ("contact1", "1 when the controller sees tool 1 in contact"),
    ("contact2", "1 when the controller sees tool 2 in contact"),
    ("status", "controller status (0 ok, > 0 warning, < 0 fault)"),
    ("push_z", "N: disturbance force along +Z on the object"),
    ("released", "1 once the support has let the object go"),
    *((f"obj_{a}", "m|rad: true object pose") for a in _POSE),
    *((f"des_{a}", "m|rad: desired object pose x_od") for a in _POSE),
    *((f"cmd_{a}", "m|rad: commanded object pose x_om (HIC)") for a in _POSE),
    *((f"fe_{a}", "N|N m: external wrench estimate f_e") for a in ("fx", "fy", "fz", "tx", "ty",
                                                                     "tz")),
    *((f"tool1_{a}", "m: true tool point 1") for a in _AX),
    *((f"tool2_{a}", "m: true tool point 2") for a in _AX),
    *((f"cmdtool1_{a}", "m: commanded tool point 1") for a in _AX),
    *((f"cmdtool2_{a}", "m: commanded tool point 2") for a in _AX),
    ("flags", "NNVSIC_FLAG_* bits of the cycle (1 command limited, 2/4 joint limit arm 1/2, "
              "8/16 tracking arm 1/2, 32 taring)"),
    ("track_err1", "m: measured tool point 1 to its commanded point (the controller's)"),
    ("track_err2", "m: the same for tool 2"),
    ("sat_joint1", "first joint of arm 1 (0-based, q order) whose command sits at its limit, "
                   "-1 none"),
    ("sat_joint2", "the same for arm 2"),
)
"""The scene-independent columns of ``trace.csv``: name and "unit: meaning". The joint
columns of :func:`joint_columns` follow them."""


def joint_columns(n1: int, n2: int) -> tuple[tuple[str, str], ...]:
    """The joint columns of ``trace.csv`` after :data:`TRACE_COLUMNS`, for arms of n1, n2 joints.

    ``q1_j``, ``q2_j``: measured joints as the controller read them; ``qcmd1_j``, ``qcmd2_j``:
    the commands it returned (rad|m; j 0-based in Pinocchio's depth-first q order, the order
    of ``q_rest``).
    """
    return (*((f"q1_{j}", "rad|m: measured joint j of arm 1") for j in range(n1)),
            *((f"q2_{j}", "rad|m: measured joint j of arm 2") for j in range(n2)),
            *((f"qcmd1_{j}", "rad|m: joint command j of arm 1") for j in range(n1)),
            *((f"qcmd2_{j}", "rad|m: joint command j of arm 2") for j in range(n2)))

_COL = {name: k for k, (name, _) in enumerate(TRACE_COLUMNS)}


class StepResultLike(Protocol):
    """What ``Controller.step`` returns."""

    q_cmd1: Array
    q_cmd2: Array
    status: int
    diag: dict[str, Array]


class ControllerLike(Protocol):
    """The controller API that the simulator drives (both backends have it)."""

    cfg: SceneConfig
    arms: tuple[ArmModel, ArmModel]
    layout: CycleLayout
    params: Array

    def step(self, q1: npt.ArrayLike, q2: npt.ArrayLike, w1: npt.ArrayLike, w2: npt.ArrayLike,
             xod: npt.ArrayLike, dxod: npt.ArrayLike, ddxod: npt.ArrayLike,
             seq1: int | None = None, seq2: int | None = None) -> Any:
        """One control cycle."""
        ...

    def reset(self) -> None:
        """Back to the initial state."""
        ...

    def command(self, cmd: str | int) -> int:
        """A lifecycle command (``nnvsic_command``); returns the status."""
        ...


def make_controller(backend: str, method: str, config: str | Path | None = None
                    ) -> ControllerLike:
    """Build a controller of the given backend and method from a scene config.

    Raises
    ------
    NnvsicError
        Unknown backend or method, missing or bad config, backend not available.
    """
    if method not in METHODS:
        raise NnvsicError(f"unknown method '{method}' (known: {', '.join(METHODS)})")
    if config is not None and not Path(config).is_file():
        raise NnvsicError(f"config file not found: {config}")
    if backend == "c":
        try:
            from modelgen.runtime import Controller
        except ImportError as exc:  # pragma: no cover - depends on the build
            raise NnvsicError(f"backend 'c' is not available: {exc}") from exc
        return Controller.from_config(path=config, method=method)
    if backend == "python":
        from modelgen.reference.controller import ReferenceController

        return ReferenceController.from_config(path=config, method=method)
    raise NnvsicError(f"unknown backend '{backend}' (known: {', '.join(BACKENDS)})")


def configure_controller(ctrl: ControllerLike, scenario: Scenario,
                         params: Mapping[str, float | Sequence[float]] | None = None) -> None:
    """Tell the controller the scenario's f_d, width estimate and mass, then any ``params``.

    Only ``ctrl.params`` changes (no regeneration): ``f_d``, ``r1 = (0, -w/2, 0)``,
    ``r2 = (0, w/2, 0)`` and ``mass``, then each entry of ``params`` by field name.

    Raises
    ------
    NnvsicError
        For an unknown params field or a value of the wrong size.
    """
    lay = ctrl.layout.params
    vals = lay.unpack(ctrl.params)
    half = 0.5 * scenario.width_estimate
    vals["f_d"] = np.array([scenario.f_d])
    vals["r1"] = np.array([0.0, -half, 0.0])
    vals["r2"] = np.array([0.0, half, 0.0])
    vals["mass"] = np.array([scenario.mass_estimate])
    for name, value in (params or {}).items():
        if name not in vals:
            raise NnvsicError(f"unknown controller parameter '{name}'")
        v = np.asarray(value, dtype=float).reshape(-1)
        if v.size == 1 and vals[name].size > 1:
            v = np.full(vals[name].size, float(v[0]))
        if v.size != vals[name].size:
            raise NnvsicError(f"controller parameter '{name}' takes {vals[name].size} values, "
                              f"got {v.size}")
        vals[name] = v
    ctrl.params = lay.pack(vals)  # type: ignore[arg-type]


@dataclass
class Trace:
    """The sampled run: one row per control instant, columns :data:`TRACE_COLUMNS`.

    Attributes
    ----------
    data : ndarray, shape (n, len(TRACE_COLUMNS))
        The samples.
    joints : ndarray, shape (n, 2 (n1 + n2)), or None
        The joint columns (:func:`joint_columns`), when the run recorded them.
    n1 : int
        Joints of arm 1 (how ``joints`` splits; 0 without joints).
    """

    data: Array
    joints: Array | None = None
    n1: int = 0

    @classmethod
    def from_rows(cls, rows: Array, n1: int) -> Trace:
        """Split rows of the base columns, then the joint columns, as the compiled loop writes."""
        n_base = len(TRACE_COLUMNS)
        if rows.shape[1] == n_base:
            return cls(np.ascontiguousarray(rows))
        return cls(np.ascontiguousarray(rows[:, :n_base]),
                   np.ascontiguousarray(rows[:, n_base:]), n1)

    def joint_names(self) -> tuple[str, ...]:
        """Names of the joint columns (empty without them)."""
        if self.joints is None:
            return ()
        n2 = self.joints.shape[1] // 2 - self.n1
        return tuple(name for name, _ in joint_columns(self.n1, n2))

    def __getitem__(self, name: str) -> Array:
        """Column ``name`` (n,), a base column or a joint column."""
        if name in _COL:
            return self.data[:, _COL[name]]
        names = self.joint_names()
        if self.joints is None or name not in names:
            raise KeyError(name)
        return self.joints[:, names.index(name)]

    def columns(self, prefix: str, names: Sequence[str]) -> Array:
        """Columns ``prefix + name`` side by side, (n, len(names))."""
        return np.stack([self[prefix + n] for n in names], axis=1)

    def decimate(self, every: int) -> Trace:
        """Every ``every``-th sample (for light plots)."""
        step = max(1, every)
        return Trace(self.data[::step].copy(),
                     None if self.joints is None else self.joints[::step].copy(), self.n1)

    def to_csv(self, path: Path) -> None:
        """Write the trace as CSV with a header row of the column names (joints last)."""
        rows = self.data if self.joints is None else np.hstack([self.data, self.joints])
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([name for name, _ in TRACE_COLUMNS] + list(self.joint_names()))
            for row in rows:
                w.writerow([f"{x:.9g}" for x in row])


def _scalar(d: Mapping[str, Array], name: str) -> float:
    return float(np.asarray(d[name]).reshape(-1)[0])


def resolve_engine(engine: str, ctrl: ControllerLike, scenario: Scenario,
                   plant: str = "analytic") -> str:
    """The engine that runs a case: ``c`` or ``python`` (see :data:`ENGINES`).

    Raises
    ------
    NnvsicError
        Unknown engine or plant, or ``c`` asked for where it cannot run (the Python backend,
        another plant, a case beyond the compiled loop's sizes).
    """
    if engine not in ENGINES:
        raise NnvsicError(f"unknown engine '{engine}' (known: {', '.join(ENGINES)})")
    if plant not in PLANTS:
        raise NnvsicError(f"unknown plant '{plant}' (known: {', '.join(PLANTS)})")
    if engine == "python":
        return "python"
    from modelgen.runtime import Controller
    from modelgen.sim import cloop

    why = ""
    if not isinstance(ctrl, Controller):
        why = "it needs the C backend"
    elif plant != "analytic":
        why = f"it has no '{plant}' plant"
    elif not cloop.supports(scenario):
        why = cloop.unsupported(scenario)
    if not why:
        return "c"
    if engine == "c":
        raise NnvsicError(f"engine 'c' cannot run this case: {why}")
    return "python"


def simulate(ctrl: ControllerLike, scenario: Scenario, *,
             params: Mapping[str, float | Sequence[float]] | None = None,
             progress: Callable[[float], None] | None = None, engine: str = "auto",
             plant: str = "analytic",
             observer: Callable[[Any, int], None] | None = None) -> Trace:
    """Run one closed-loop case from the controller's reset state.

    Parameters
    ----------
    ctrl
        The controller (any backend); it is reset and configured for the scenario.
    scenario
        Plant, trajectory and what the controller is told.
    params
        Extra controller params by name (:func:`configure_controller`).
    progress
        Called now and then with the fraction done (0..1).
    engine
        ``auto``, ``c`` or ``python`` (:data:`ENGINES`). The two loops give the same trace
        (tests/test_sim_cloop.py). With ``c`` the compiled loop steps a context of its own
        with the controller's params, and the controller's context takes its final value
        (state, last command, counters), as after the Python loop.
    plant
        ``analytic`` (:class:`modelgen.sim.plant.Plant`) or ``mujoco``
        (:class:`modelgen.sim.mujoco_plant.MujocoPlant`), see :data:`PLANTS`.
    observer
        Called as ``observer(plant, k)`` after the plant has advanced past control period k
        (for example :class:`modelgen.sim.render.CaseRenderer`).

    Returns
    -------
    Trace
        One row per control period.
    """
    if observer is not None and engine == "auto":
        engine = "python"  # the compiled loop has no per-period hook
    use = resolve_engine(engine, ctrl, scenario, plant)
    if use == "c" and observer is not None:
        raise NnvsicError("engine 'c' cannot call an observer: use engine 'python'")
    ctrl.reset()
    configure_controller(ctrl, scenario, params)
    if use == "c":
        from modelgen.sim.cloop import simulate_c

        rows = simulate_c(ctrl, scenario, progress=progress)  # type: ignore[arg-type]
        return Trace.from_rows(rows, ctrl.arms[0].n)
    return _python_loop(ctrl, scenario, progress=progress, plant=plant, observer=observer)


def _python_loop(ctrl: ControllerLike, scenario: Scenario, *,
                 progress: Callable[[float], None] | None = None, plant: str = "analytic",
                 observer: Callable[[Any, int], None] | None = None) -> Trace:
    """The Python loop over a plant of :data:`PLANTS` (controller reset and configured).

    ``observer(world, k)`` is called after the plant advanced in period k (the renderer, the
    tests).
    """
    cfg = ctrl.cfg
    dt = float(cfg.scene.dt)
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    rng = np.random.default_rng(scenario.seed)
    arms = ctrl.arms
    world = make_plant(plant, cfg, arms, mounts, scenario.plant, dt,
                       (arms[0].q_rest, arms[1].q_rest), rng)
    n = max(1, int(round(scenario.duration / dt)))
    data = np.zeros((n, len(TRACE_COLUMNS)))
    joints = np.zeros((n, 2 * (arms[0].n + arms[1].n)))
    traj = scenario.trajectory
    f_d = scenario.f_d
    every = max(1, n // 100)
    for k in range(n):
        t = k * dt
        q1, q2 = world.read_joints()
        w1, w2 = world.read_sensors()
        xod, dxod, ddxod = traj(t)
        if k == 0:
            ctrl.command("grasp")  # the paper's timeline: grasp at t = 0 (docs/runtime.md)
        r = ctrl.step(q1, q2, w1, w2, xod, dxod, ddxod, seq1=k + 1, seq2=k + 1)
        d = r.diag
        k1, k2 = _scalar(d, "K1"), _scalar(d, "K2")
        row = [
            t, _scalar(d, "f_I"), f_d, 0.5 * (k1 + k2), k1, k2, _scalar(d, "Fhat1"),
            _scalar(d, "Fhat2"), world.squeeze(), world.normal[0], world.normal[1],
            world.penetration[0], world.penetration[1], world.width,
            float(d["e1"][1]), float(d["e2"][1]), _scalar(d, "contact1"),
            _scalar(d, "contact2"), float(r.status), push_force(scenario.plant.pushes, t),
            float(world.released),
        ]
        row += list(world.object_pose()) + list(xod) + list(np.asarray(d["x_om"]))
        row += list(np.asarray(d["f_e"])) + list(world.p_T[0]) + list(world.p_T[1])
        row += list(np.asarray(d["p_cmd1"])) + list(np.asarray(d["p_cmd2"]))
        row += [float(r.flags), float(r.track_err[0]), float(r.track_err[1]),
                float(r.sat_joint[0]), float(r.sat_joint[1])]
        data[k] = row
        joints[k] = np.concatenate([q1, q2, r.q_cmd1, r.q_cmd2])
        world.command(r.q_cmd1, r.q_cmd2)
        world.advance()
        if observer is not None:
            observer(world, k)
        if progress is not None and (k % every == 0 or k == n - 1):
            progress((k + 1) / n)
    return Trace(data, joints, arms[0].n)


def _first_time(t: Array, mask: npt.NDArray[np.bool_]) -> float | None:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def case_metrics(trace: Trace, scenario: Scenario) -> dict[str, Any]:
    """The metrics of a run (``modelgen.sim.metrics``) plus what else went on.

    Keys beyond the force metrics: ``contact_time_s`` (first instant the controller sees both
    tools in contact), ``release_time_s``, ``dropped`` (the object's centre ever more than
    5 cm from the midpoint of the two tools after the release), ``object_error_max_m`` and
    ``object_error_rms_m`` (true object position against x_od, from the release on),
    ``rmse_true_N`` (RMSE of the true squeeze), ``status_min``, ``n_warnings``,
    ``n_faults``, ``first_fault_s``, and the control metrics of
    :func:`modelgen.sim.metrics.control_metrics` (noise floor, true-squeeze error, push
    response, approach/hold split);
    per runtime warning (docs/runtime.md, "Warnings") the cycles it held
    (``warn_cmd_limited_cycles``, ``warn_joint_limit_cycles``, ``warn_tracking_cycles``), when
    it first held (``first_joint_limit_s``, ``first_tracking_s``), ``track_err_max_m`` (the
    largest distance of a measured tool point from its commanded point) and ``sat_joints``
    (per arm, the joints that sat at a limit).
    """
    t = trace["t"]
    fm = force_metrics(t, trace["f_I"], scenario.f_d, t0=0.0, t_dist=scenario.first_push,
                       band=scenario.band, steady_window=scenario.steady_window).as_dict()
    rel = trace["released"] > 0.5
    obj = trace.columns("obj_", _AX)
    des = trace.columns("des_", _AX)
    mid = 0.5 * (trace.columns("tool1_", _AX) + trace.columns("tool2_", _AX))
    err = np.linalg.norm(obj - des, axis=1)
    status = trace["status"]
    both = (trace["contact1"] > 0.5) & (trace["contact2"] > 0.5)
    f_true = trace["f_true"]
    out: dict[str, Any] = dict(fm)
    out.update({
        "contact_time_s": _first_time(t, both),
        "release_time_s": _first_time(t, rel),
        "dropped": bool(np.any(np.linalg.norm(obj - mid, axis=1)[rel] > 0.05)),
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
    out.update(warning_summary(trace))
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
    trajectory: str,
    method: str,
    *,
    backend: str = "c",
    config: str | Path | None = None,
    duration: float | None = None,
    seed: int = 0,
    stiffness: float | None = None,
    width: float | None = None,
    width_estimate: float | None = None,
    force: float | None = None,
    overrides: Mapping[str, str] | None = None,
    params: Mapping[str, float | Sequence[float]] | None = None,
    progress: Callable[[float], None] | None = None,
    controller: ControllerLike | None = None,
    engine: str = "auto",
    plant: str = "analytic",
    observer: Callable[[Any, int], None] | None = None,
    objects: Mapping[str, ObjectSpec] | None = None,
) -> CaseResult:
    """Build the controller and the scenario, simulate, and compute the metrics.

    Parameters
    ----------
    obj, trajectory, method
        The case (``modelgen.sim.scenarios.OBJECTS``, ``circle``/``rectangle``,
        ``modelgen.cycle_layout.METHODS``).
    backend
        ``c`` or ``python``.
    config
        Scene config (default: the 9-DOF scene).
    duration, seed, stiffness, width, width_estimate, force, overrides
        See :func:`modelgen.sim.scenarios.make_scenario`.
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
    objects
        User objects by name (:func:`modelgen.sim.scenarios.load_objects`); ``obj`` may name
        one. The scene's ``[object]`` estimate and ``[force] f_d`` stand unless the object or
        a flag overrides them (``Scenario.note`` says which).

    Raises
    ------
    NnvsicError
        For any bad argument.
    """
    check_plant(plant)
    ctrl = controller if controller is not None else make_controller(backend, method, config)
    scen = make_scenario(obj, trajectory, pose0=tuple(ctrl.cfg.object.pose0), duration=duration,
                         seed=seed, stiffness=stiffness, width=width,
                         width_estimate=width_estimate, force=force, overrides=overrides,
                         objects=objects, scene=ctrl.cfg.object, scene_f_d=ctrl.cfg.force.f_d)
    used = resolve_engine(engine, ctrl, scen, plant)
    t0 = time.perf_counter()
    trace = simulate(ctrl, scen, params=params, progress=progress, engine=used, plant=plant,
                     observer=observer)
    wall = time.perf_counter() - t0
    metrics = case_metrics(trace, scen)
    metrics["wall_time_s"] = wall
    return CaseResult(scenario=scen, method=method, backend=backend, trace=trace,
                      metrics=metrics, engine=used, plant=plant)


def jsonable(x: Any) -> Any:
    """``x`` with dataclasses, tuples, numpy scalars and non-finite floats made JSON-ready."""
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


def write_case(result: CaseResult, out: Path, *, plots: bool = True) -> list[Path]:
    """Write ``metrics.json``, ``trace.csv`` and the plots of one case into ``out``.

    Returns
    -------
    list of Path
        The files written.
    """
    out.mkdir(parents=True, exist_ok=True)
    doc = {"object": result.scenario.name, "trajectory": result.scenario.trajectory.kind,
           "method": result.method, "backend": result.backend, "engine": result.engine,
           "plant": result.plant,
           **result.metrics,
           "scenario": scenario_dict(result.scenario)}
    paths = [out / "metrics.json", out / "trace.csv"]
    paths[0].write_text(json.dumps(jsonable(doc), indent=2) + "\n")
    result.trace.to_csv(paths[1])
    if plots:
        from modelgen.sim import plots as pl

        paths += pl.case_plots(result.trace, result.scenario, result.method, out)
    return paths
