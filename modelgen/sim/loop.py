"""The closed loop: a controller (C or Python backend) driving a simulated plant, period by period.

Each control period dt (the config's, 5 ms): the plant's encoders and F/T sensors are read,
the desired object pose of the trajectory is evaluated, the controller steps once with the raw
sensor wrenches, its joint commands go to the servos, and the plant advances by dt in its
sub-steps. Every sample of the trace is taken at the control instant t_k = k dt, before the
plant advances: f_I(t_k) is what the controller computed from the readings at t_k.

Two engines run the same loop (``engine``): ``python`` steps
:class:`modelgen.sim.plants.analytic.Plant` from Python, one ``ctrl.step`` per period (the
reference, any backend); ``c`` runs the whole case in compiled code
(:mod:`modelgen.sim.plants.compiled`: the C plant around ``nnvsic_step``), for the C backend
and the analytic plant. ``auto`` (the default) takes ``c`` when it can.

Public API: :func:`make_controller`, :func:`configure_controller`, :func:`resolve_engine`,
:func:`simulate` (the trace is :class:`modelgen.sim.trace.Trace`; one measured case with its
files is :mod:`modelgen.experiments.case`).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from modelgen.contract import ControllerLike
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.param_names import PARAM_SOURCES, RENAMED, resolve
from modelgen.reference.sensor import SensorMount
from modelgen.sim.draws import drawn
from modelgen.sim.plants import PLANTS, make_plant
from modelgen.sim.scenarios import Scenario, release_period
from modelgen.sim.trace import TRACE_COLUMNS, Trace
from modelgen.sim.world import push_force

Array = npt.NDArray[np.float64]


BACKENDS = ("c", "python")
"""``c``: the compiled library (:class:`modelgen.binding.Controller`); ``python``: the
reference (:class:`modelgen.reference.controller.ReferenceController`)."""


ENGINES = ("auto", "c", "python")
"""``python``: the Python loop over :class:`modelgen.sim.plants.analytic.Plant` (the reference);
``c``: the compiled loop of :mod:`modelgen.sim.plants.compiled`; ``auto``: ``c`` for the C backend
on the analytic plant when the case fits the compiled loop, else ``python``."""


GRASP_PERIOD = 1
"""The control period before whose step the loop commands GRASP: the controller runs its
first cycle in IDLE (the trace starts ``idle``), then grasps; the C loop does the same."""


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
        from modelgen.sim.plants.mujoco import require_mujoco

        require_mujoco()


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
            from modelgen.binding import Controller
        except ImportError as exc:  # pragma: no cover - depends on the build
            raise NnvsicError(f"backend 'c' is not available: {exc}") from exc
        return Controller.from_config(path=config, method=method)
    if backend == "python":
        from modelgen.reference.controller import ReferenceController

        return ReferenceController.from_config(path=config, method=method)
    raise NnvsicError(f"unknown backend '{backend}' (known: {', '.join(BACKENDS)})")


def configure_controller(ctrl: ControllerLike, scenario: Scenario,
                         params: Mapping[str, Any] | None = None) -> None:
    """Tell the controller the scenario's f_d, width estimate and mass, then any ``params``.

    Only ``ctrl.params`` changes (no regeneration): ``force_f_d``, ``object_r1 = (0, -w/2, 0)``,
    ``object_r2 = (0, w/2, 0)`` and ``object_mass_estimate``, then each entry of ``params`` in
    order. An entry's name is

    - a TOML name ``section.field`` (``"nnvsic.B"``, ``"nnvsic.law"``): the value is checked
      and converted as the scene TOML's would be, and sets the blocks that field sets
      (:func:`modelgen.param_names.resolve`, as ``--param``);
    - a params block (``"nnvsic_B"``, ``"nnvsic_sign"``; docs/params.md): the block takes the
      value as it is (one number fills a block of several);
    - an old block name (``"nn_B"``, :data:`modelgen.param_names.RENAMED`): as the block it
      names, with a one-line ``DeprecationWarning``.

    Raises
    ------
    NnvsicError
        For an unknown name, a value the schema refuses or a value of the wrong size.
    """
    lay = ctrl.layout.params
    vals = lay.unpack(ctrl.params)
    half = 0.5 * scenario.width_estimate
    vals["force_f_d"] = np.array([scenario.f_d])
    vals["object_r1"] = np.array([0.0, -half, 0.0])
    vals["object_r2"] = np.array([0.0, half, 0.0])
    vals["object_mass_estimate"] = np.array([scenario.mass_estimate])
    for name, value in (params or {}).items():
        if name in PARAM_SOURCES:
            vals.update(resolve(ctrl.cfg, ctrl.arms, name, value, "controller parameter").blocks)
            continue
        block = name
        if name not in vals and name in RENAMED:
            block = RENAMED[name]
            warnings.warn(f"controller parameter {name} is deprecated: its name is {block} "
                          f"(docs/params.md)", DeprecationWarning, stacklevel=2)
        if block not in vals:
            raise NnvsicError(f"unknown controller parameter '{name}' (a TOML name such as "
                              f"nnvsic.B, or a params block of docs/params.md)")
        v = np.asarray(value, dtype=float).reshape(-1)
        if v.size == 1 and vals[block].size > 1:
            v = np.full(vals[block].size, float(v[0]))
        if v.size != vals[block].size:
            raise NnvsicError(f"controller parameter '{name}' takes {vals[block].size} values, "
                              f"got {v.size}")
        vals[block] = v
    ctrl.params = lay.pack(vals)  # type: ignore[arg-type]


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
    from modelgen.binding import Controller
    from modelgen.sim.plants import compiled as cloop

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
             params: Mapping[str, Any] | None = None,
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
        ``analytic`` (:class:`modelgen.sim.plants.analytic.Plant`) or ``mujoco``
        (:class:`modelgen.sim.plants.mujoco.MujocoPlant`), see :data:`PLANTS`.
    observer
        Called as ``observer(plant, k)`` after the plant has advanced past control period k
        (for example :class:`modelgen.sim.plants.render.CaseRenderer`).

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
    scenario = drawn(scenario, (ctrl.arms[0].n, ctrl.arms[1].n))
    configure_controller(ctrl, scenario, params)
    # reset after the params: the reset state takes theta0, x_o0, K0 from them (the compiled
    # loop's nnsim_init does the same), so a changed nnvsic_theta0 starts the run
    ctrl.reset()
    if use == "c":
        from modelgen.sim.plants.compiled import simulate_c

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
    arms = ctrl.arms
    mounts = (SensorMount(cfg.arms[0], arms[0].ft_frame),
              SensorMount(cfg.arms[1], arms[1].ft_frame))
    rng = np.random.default_rng(scenario.seed)
    world = make_plant(plant, cfg, arms, mounts, scenario.plant, dt,
                       (arms[0].q_rest, arms[1].q_rest), rng)
    n = max(1, int(round(scenario.duration / dt)))
    data = np.zeros((n, len(TRACE_COLUMNS)))
    joints = np.zeros((n, 2 * (arms[0].n + arms[1].n)))
    traj = scenario.trajectory
    f_d = scenario.f_d
    every = max(1, n // 100)
    release_k = release_period(scenario, dt)
    for k in range(n):
        t = k * dt
        q1, q2 = world.read_joints()
        w1, w2 = world.read_sensors()
        xod, dxod, ddxod = traj(t)
        if k == GRASP_PERIOD:  # one cycle in IDLE first, as a firmware starts
            ctrl.command("grasp")  # the paper's timeline: grasp at once (docs/runtime.md)
        if k == release_k:
            ctrl.command("release")  # --release-at: refused (E_PHASE) unless it may release
        r = ctrl.step(q1, q2, w1, w2, xod, dxod, ddxod, seq1=k + 1, seq2=k + 1)
        d = r.diag
        k1, k2 = _scalar(d, "K1"), _scalar(d, "K2")
        row = [
            t, _scalar(d, "f_I"), f_d, 0.5 * (k1 + k2), k1, k2, _scalar(d, "Fhat1"),
            _scalar(d, "Fhat2"), min(_scalar(d, "lyap1"), _scalar(d, "lyap2")),
            world.squeeze(), world.normal[0], world.normal[1],
            world.penetration[0], world.penetration[1], world.width,
            float(d["e1"][1]), float(d["e2"][1]), _scalar(d, "contact1"),
            _scalar(d, "contact2"), float(r.status), push_force(scenario.plant.pushes, t),
            float(world.released),
        ]
        row += list(world.object_pose()) + list(xod) + list(np.asarray(d["x_om"]))
        row += list(np.asarray(d["f_e"])) + list(world.p_T[0]) + list(world.p_T[1])
        row += list(np.asarray(d["p_cmd1"])) + list(np.asarray(d["p_cmd2"]))
        row += [float(r.flags), float(r.track_err[0]), float(r.track_err[1]),
                float(r.sat_joint[0]), float(r.sat_joint[1]), float(r.phase)]
        data[k] = row
        joints[k] = np.concatenate([q1, q2, r.q_cmd1, r.q_cmd2])
        world.command(r.q_cmd1, r.q_cmd2)
        world.advance()
        if observer is not None:
            observer(world, k)
        if progress is not None and (k % every == 0 or k == n - 1):
            progress((k + 1) / n)
    return Trace(data, joints, arms[0].n)
