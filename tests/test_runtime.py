"""The runtime's safety layer (docs/runtime.md) through the C binding and the Python twin.

Each behaviour is checked on ``modelgen.binding.Controller`` (the C library) and on
``modelgen.reference.controller.ReferenceController``; the two are also compared along a
closed loop that visits the faults and warnings. The C-level tests of the same behaviours
are runtime/tests/test_runtime.c (``make runtime-tests``).
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from modelgen.binding import Controller
from modelgen.contract import STATUS
from modelgen.reference.controller import ReferenceController
from modelgen.reference.kinematics import ToolKinematics
from tests.lifecycle import to_hold
from tests.tolerances import FLOAT32_DQ_ABS, FLOAT32_FI_ABS, RUNTIME_TWIN_REL

REPO = Path(__file__).resolve().parents[1]
STATUS_METHOD = -11
"""NNVSIC_E_METHOD (runtime/include/nnvsic_types.h): a method the build does not hold."""
Ctrl = Controller | ReferenceController
BACKENDS: dict[str, Callable[..., Ctrl]] = {
    "c": Controller.from_config, "python": ReferenceController.from_config}


@pytest.fixture(params=sorted(BACKENDS))
def backend(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def _rest(ctrl: Ctrl) -> dict[str, Any]:
    squeeze = np.array([0.0, 0.0, 30.0, 0.0, 0.0, 0.0])
    return {"q1": ctrl.arms[0].q_rest.copy(), "q2": ctrl.arms[1].q_rest.copy(),
            "w1": squeeze.copy(), "w2": squeeze.copy(),
            "xod": np.array(ctrl.cfg.object.pose0), "dxod": np.zeros(6), "ddxod": np.zeros(6)}


def _good_steps(ctrl: Ctrl, n: int = 5) -> object:
    r = None
    for _ in range(n):
        r = ctrl.step(**_rest(ctrl))
        assert r.status >= 0
    return r


SPOILERS: dict[str, tuple[Callable[[Ctrl, dict[str, Any]], None], str]] = {
    "nan joint": (lambda c, a: a["q2"].__setitem__(3, np.nan), "NNVSIC_E_NONFINITE"),
    "inf wrench": (lambda c, a: a["w1"].__setitem__(4, np.inf), "NNVSIC_E_NONFINITE"),
    "nan trajectory": (lambda c, a: a["ddxod"].__setitem__(5, np.nan), "NNVSIC_E_NONFINITE"),
    "joint beyond limit": (lambda c, a: a["q1"].__setitem__(1, c.arms[0].upper[1] + 0.1),
                           "NNVSIC_E_JOINT_RANGE"),
    "force beyond range": (lambda c, a: a["w2"].__setitem__(0, 1e4), "NNVSIC_E_WRENCH_RANGE"),
    "torque beyond range": (lambda c, a: a["w1"].__setitem__(5, -1e3), "NNVSIC_E_WRENCH_RANGE"),
}


@pytest.mark.parametrize("case", sorted(SPOILERS))
def test_bad_input_faults_and_holds(backend: str, case: str) -> None:
    ctrl = BACKENDS[backend](method="nnvsic")
    good = _good_steps(ctrl)
    state = ctrl.state.copy()
    args = _rest(ctrl)
    spoil, expected = SPOILERS[case]
    spoil(ctrl, args)
    r = ctrl.step(**args)
    assert r.status_name == expected and r.status == STATUS[expected]
    np.testing.assert_array_equal(ctrl.state, state)
    np.testing.assert_array_equal(r.q_cmd1, good.q_cmd1)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(r.diag["f_I"], good.diag["f_I"])  # type: ignore[attr-defined]
    assert ctrl.step(**_rest(ctrl)).status >= 0  # and it goes on


def test_stale_sensor_watchdog(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    stale = ctrl.cfg.safety.stale_cycles
    for _ in range(stale):
        assert ctrl.step(**_rest(ctrl), seq1=7, seq2=7).status >= 0
    assert ctrl.step(**_rest(ctrl), seq1=7, seq2=7).status_name == "NNVSIC_E_STALE_SENSOR"
    assert ctrl.step(**_rest(ctrl), seq1=8, seq2=7).status_name == "NNVSIC_E_STALE_SENSOR"
    assert ctrl.step(**_rest(ctrl), seq1=9, seq2=9).status >= 0


SEQUENCES = {
    "toggle 7, 8": [7, 8] * 8,
    "backwards": list(range(100, 80, -1)),
    "repeat then advance": [5] * 12 + [6, 7],
    "wrap through 2^32": [2**32 - 3 + k for k in range(14)],
    "half way round": [0] + [2**31] * 12,  # 2^31 ahead is not ahead (nor behind): stale
    "half way and back": [0, 2**31, 2**31 + 1, 1] * 4,  # advances every other number
}


@pytest.mark.parametrize("case", sorted(SEQUENCES))
def test_watchdog_counts_numbers_that_do_not_advance_alike(case: str) -> None:
    """Issue 9: backwards and toggling numbers are stale, a wrap advances, in C and the twin."""
    c, py = Controller.from_config(method="cic"), ReferenceController.from_config(method="cic")
    got = []
    for seq in SEQUENCES[case]:
        rc = c.step(**_rest(c), seq1=seq % 2**32, seq2=seq % 2**32)
        rp = py.step(**_rest(py), seq1=seq % 2**32, seq2=seq % 2**32)
        assert rc.status_name == rp.status_name, (case, seq)
        got.append(rc.status_name)
    stale = "NNVSIC_E_STALE_SENSOR" in got
    assert stale == (case in ("toggle 7, 8", "backwards", "repeat then advance",
                              "half way round")), got


def test_twin_watchdog_saturates() -> None:
    """The twin's stale counter stops at INT32_MAX, as the C one (int32_t)."""
    from modelgen.reference.controller import INT32_MAX

    py = ReferenceController.from_config(method="cic")
    py.step(**_rest(py), seq1=3, seq2=3)
    py._stale = [INT32_MAX - 1, INT32_MAX - 1]
    for _ in range(3):
        assert py.step(**_rest(py), seq1=3, seq2=3).status_name == "NNVSIC_E_STALE_SENSOR"
    assert py._stale == [INT32_MAX, INT32_MAX]


def test_force_limit_in_tension(backend: str) -> None:
    """Issue 9: |f_I| is limited, so pulling the object apart latches as squeezing does."""
    ctrl = BACKENDS[backend](method="cic")
    args = _rest(ctrl)
    ctrl.step(**args)
    args["w1"][2] = args["w2"][2] = -2.0 * ctrl.cfg.safety.f_internal_max
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_E_FORCE_LIMIT"
    assert r.diag["f_I"] < -ctrl.cfg.safety.f_internal_max


def test_one_element_diagnostics_are_floats(backend: str) -> None:
    """diag["f_I"], K1, K2, contact1 are Python floats; blocks of several stay arrays."""
    ctrl = BACKENDS[backend](method="nnvsic")
    r = ctrl.step(**_rest(ctrl))
    sizes = {f.name: f.size for f in ctrl.layout.diag.fields}
    for name, value in r.diag.items():
        if sizes[name] == 1:
            assert type(value) is float, name
        else:
            assert isinstance(value, np.ndarray) and value.shape == (sizes[name],), name
    assert {"f_I", "K1", "K2", "contact1"} <= {n for n, k in sizes.items() if k == 1}


def test_force_limit_latches_and_retreats_until_reset(backend: str) -> None:
    ctrl = BACKENDS[backend](method="nnvsic")
    kin = ToolKinematics(ctrl.arms[0])
    p0 = kin(ctrl.arms[0].q_rest)[0]
    args = _rest(ctrl)
    ctrl.step(**args)
    args["w1"][2] = args["w2"][2] = 2.0 * ctrl.cfg.safety.f_internal_max
    state = ctrl.state.copy()
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_E_FORCE_LIMIT"
    args["w1"][2] = args["w2"][2] = 0.0  # the force is gone: the latch holds all the same
    for _ in range(700):
        args["q1"], args["q2"] = r.q_cmd1, r.q_cmd2
        r = ctrl.step(**args)
        assert r.status_name == "NNVSIC_E_FORCE_LIMIT"
    retreat = p0[1] - kin(r.q_cmd1)[0][1]  # arm 1 backs away along -y_O
    assert retreat == pytest.approx(ctrl.cfg.safety.retreat_distance, rel=0.1)
    np.testing.assert_array_equal(ctrl.state, state)
    ctrl.reset()
    assert ctrl.step(**_rest(ctrl)).status >= 0


def test_command_step_is_limited(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    to_hold(ctrl, lambda: _rest(ctrl))  # the trajectory inputs are followed in HOLD
    first = ctrl.step(**_rest(ctrl))
    args = _rest(ctrl)
    args["xod"][2] += 0.2
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_W_CMD_LIMITED"
    step = ctrl.cfg.safety.qd_max * ctrl.cfg.scene.dt
    assert np.max(np.abs(r.q_cmd1 - first.q_cmd1)) <= step + 1e-12
    kin = ToolKinematics(ctrl.arms[0])
    moved = np.linalg.norm(kin(r.q_cmd1)[0] - kin(first.q_cmd1)[0])
    assert moved <= 1.01 * ctrl.cfg.safety.v_tool_max * ctrl.cfg.scene.dt


def test_two_controllers_do_not_interfere() -> None:
    a = Controller.from_config(method="nnvsic")
    b = Controller.from_config(method="nnvsic")
    c = Controller.from_config(method="nnvsic")
    for ctrl in (a, b, c):
        to_hold(ctrl, lambda ctrl=ctrl: _rest(ctrl))  # type: ignore[misc]
    for _ in range(30):
        ra = a.step(**_rest(a))
        args = _rest(b)
        args["w1"][2] = 80.0
        b.step(**args)
    for _ in range(30):
        rc = c.step(**_rest(c))
    np.testing.assert_array_equal(ra.q_cmd1, rc.q_cmd1)
    np.testing.assert_array_equal(a.state, c.state)
    assert not np.array_equal(a.state, b.state)


def test_binding_changes_params_only_through_set_params() -> None:
    """Issue 9: the context runs on its checked copy, changed only by nnvsic_set_params.

    An edit of ``c_params`` does nothing until ``apply_params``; a refused set (NaN force
    limit, dt = 0) raises one line and keeps the params in force, in the context and in
    ``c_params``.
    """
    from modelgen.errors import NnvsicError

    c = Controller.from_config(method="cic")
    before = c.params
    c.step(**_rest(c))
    c.c_params.safety.f_internal_max = 20.0  # below the 30 N squeeze, not applied yet
    assert c.step(**_rest(c)).status >= 0
    c.apply_params()
    assert c.step(**_rest(c)).status_name == "NNVSIC_E_FORCE_LIMIT"
    c.reset()
    c.c_params.safety.f_internal_max = float("nan")
    with pytest.raises(NnvsicError, match="safety.f_internal_max must be finite") as err:
        c.apply_params()
    assert "\n" not in str(err.value)
    assert c.c_params.safety.f_internal_max == 20.0  # put back to the params in force
    bad = before.copy()
    bad[c.layout.params.offsets["scene_dt"]] = 0.0
    with pytest.raises(NnvsicError, match="parameter scene_dt must be >= 1e-05"):
        c.params = bad
    np.testing.assert_array_equal(c.params, before)
    assert c.step(**_rest(c)).status_name == "NNVSIC_E_FORCE_LIMIT"  # still 20 N


def test_params_change_takes_effect_without_regeneration() -> None:
    ctrl = Controller.from_config(method="cic")
    to_hold(ctrl, lambda: _rest(ctrl))  # full f_d
    lay = ctrl.layout.params
    p = lay.unpack(ctrl.params)
    p["force_f_d"] = np.array([15.0])
    ctrl.params = lay.pack(p)  # type: ignore[arg-type]
    r = ctrl.step(**_rest(ctrl))
    assert r.diag["df1"][1] == pytest.approx(15.0 - 30.0)


def test_c_and_python_twins_agree_along_a_loop_with_faults() -> None:
    """800 cycles of a lagged servo on a spring box, with a NaN, a stale sensor and a push.

    The lifecycle runs along: GRASP at 0 (tare, approach, squeeze, hold), RELEASE at 600
    (ramp down, back off, idle); the phases agree cycle by cycle.
    """
    c = Controller.from_config(method="nnvsic")
    py = ReferenceController.from_config(method="nnvsic")
    args = _rest(c)
    centre = np.array(c.cfg.object.pose0[:3])
    kin = (ToolKinematics(c.arms[0]), ToolKinematics(c.arms[1]))
    seen = set()
    phases: list[str] = []
    worst = 0.0
    seq = 0
    assert c.command("grasp") == py.command("grasp") == 0
    for k in range(800):
        seq += 0 if 200 <= k < 215 else 1  # a stale stretch
        step = dict(args)
        if k == 100:
            step["q1"] = args["q1"].copy()
            step["q1"][0] = np.nan
        if k == 600:
            assert c.command("release") == py.command("release") == 0
        rc = c.step(**step, seq1=seq, seq2=seq)
        rp = py.step(**step, seq1=seq, seq2=seq)
        assert rc.status == rp.status, (k, rc.status_name, rp.status_name)
        assert rc.phase == rp.phase, (k, rc.phase_name, rp.phase_name)
        seen.add(rc.status_name)
        phases.append(rc.phase_name[13:])
        for x, y in ((rc.q_cmd1, rp.q_cmd1), (rc.q_cmd2, rp.q_cmd2), (c.state, py.state)):
            worst = max(worst, float(np.max(np.abs(x - y) / (1.0 + np.abs(y)))))
        alpha = 0.22
        args["q1"] = args["q1"] + alpha * (rc.q_cmd1 - args["q1"])
        args["q2"] = args["q2"] + alpha * (rc.q_cmd2 - args["q2"])
        for i, sign in ((0, 1.0), (1, -1.0)):
            p_t, r_t, _ = kin[i](args[f"q{i + 1}"])
            pen = max(0.0, sign * (p_t[1] - centre[1]) + 0.10)
            f_w = np.array([0.0, sign * 4500.0 * pen, 5.0 if 500 <= k < 520 else 0.0])
            args[f"w{i + 1}"] = np.concatenate([r_t.T @ f_w, np.zeros(3)])
    assert {"NNVSIC_OK", "NNVSIC_E_NONFINITE", "NNVSIC_E_STALE_SENSOR"} <= seen
    runs = [p for i, p in enumerate(phases) if i == 0 or phases[i - 1] != p]
    assert runs == ["TARE", "APPROACH", "SQUEEZE", "HOLD", "RELEASE", "IDLE"], runs
    assert worst <= RUNTIME_TWIN_REL


def _sim_loop(name: str) -> Path:
    subprocess.run(["make", "-s", "-f", str(REPO / "runtime/tests/Makefile"),
                    f"GEN_DIR={REPO / 'generated'}", f"OUT={REPO / 'build/rt-tests'}",
                    str(REPO / "build/rt-tests" / name)], check=True, cwd=REPO)
    return REPO / "build/rt-tests" / name


def _summary(text: str) -> dict[str, float]:
    line = [x for x in text.splitlines() if x.startswith("summary")][-1]
    return {k: float(v) for k, v in re.findall(r"(\w+)=([-\d.e+]+)", line)}


def test_24_hours_in_simulated_time_stay_finite_and_bounded() -> None:
    """17,280,000 cycles at 200 Hz (24 h) of the NNVSIC on the moving spring box, in C."""
    exe = _sim_loop("sim_loop")
    out = subprocess.run([str(exe), "17280000", "0", "3"], check=True, capture_output=True,
                         text=True, timeout=900).stdout
    s = _summary(out)
    nn = Controller.from_config().cfg.nnvsic
    assert s["cycles"] == 17280000 and s["nonfinite"] == 0 and s["faults"] == 0
    assert s["theta_max"] <= max(nn.c_max, nn.w_max) + 1e-9  # the projection holds
    assert abs(s["f_I_last"] - 40.0) < 4.0  # and it still tracks after a day


def test_float32_build_stays_within_budget_of_double() -> None:
    """The float32 library on the same 80 s closed loop as the double one."""
    runs = []
    for name in ("sim_loop", "sim_loop_f32"):
        out = subprocess.run([str(_sim_loop(name)), "16000", "10", "3"], check=True,
                             capture_output=True, text=True).stdout
        rows = [line.split() for line in out.splitlines() if not line.startswith("summary")]
        runs.append(np.array(rows, dtype=float))
    d, f = runs
    assert np.max(np.abs(d[:, 1] - f[:, 1])) <= FLOAT32_FI_ABS
    assert np.max(np.abs(d[:, 2:4] - f[:, 2:4])) <= FLOAT32_DQ_ABS


def test_sensor_mount_and_sign_are_applied_alike() -> None:
    """A turned, offset, sign -1 sensor on arm 1: C and Python convert the raw wrench alike.

    The mount lives in the runtime params (no regeneration): ``c_params.sensor`` in C,
    ``runtime.sensors`` in the twin. The net wrench of the diagnostics is checked against
    SensorMount's conversion of the same reading.
    """
    import dataclasses

    import pinocchio as pin

    from modelgen.config import Placement
    from modelgen.reference.sensor import SensorMount

    c = Controller.from_config(method="cic")
    py = ReferenceController.from_config(method="cic")
    rpy, xyz = (0.3, -0.2, 1.1), (0.01, -0.02, 0.05)
    rot = np.array(pin.rpy.rpyToMatrix(*rpy)).reshape(-1, order="F")
    c.c_params.sensor[0].R_ts[:] = rot.tolist()
    c.c_params.sensor[0].p_ts[:] = list(xyz)
    c.c_params.sensor[0].sign = -1.0
    c.apply_params()
    sensors = list(py.runtime.sensors)
    sensors[0] = (rot, np.array(xyz), -1.0)
    py.runtime = dataclasses.replace(py.runtime, sensors=(sensors[0], sensors[1]))
    args = _rest(c)
    args["w1"] = np.array([3.0, -30.0, 12.0, 0.4, -0.2, 0.1])
    rc, rp = c.step(**args), py.step(**args)
    assert rc.status == rp.status
    np.testing.assert_allclose(rc.q_cmd1, rp.q_cmd1, rtol=0, atol=1e-12)
    section = dataclasses.replace(c.cfg.arms[0], ft_sign=-1.0,
                                  ft_frame=Placement(xyz=xyz, rpy=rpy))
    rot_t = ToolKinematics(c.arms[0])(args["q1"])[1]
    f1 = SensorMount(section).to_world(args["w1"], rot_t)
    f2 = SensorMount(c.cfg.arms[1]).to_world(args["w2"], ToolKinematics(c.arms[1])(args["q2"])[1])
    np.testing.assert_allclose(rc.diag["Fnet"][:3], f1[:3] + f2[:3], rtol=0, atol=1e-9)


@pytest.fixture(scope="module")
def one_method_library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The default scene built with ``--methods nnvsic`` (render_tree(cfg, methods=...))."""
    from modelgen.binding.compiled import build_library
    from modelgen.config import load_config
    from modelgen.export.generate import render_tree, write_tree

    root = tmp_path_factory.mktemp("one_method")
    write_tree(render_tree(load_config(), methods="nnvsic"), root / "generated")
    return build_library(root / "generated", root / "build")


def test_one_method_library_refuses_the_others(one_method_library: Path) -> None:
    """nnvsic_init and nnvsic_cycle_eval give NNVSIC_E_METHOD for a method not in the build."""
    import ctypes

    from modelgen.binding.compiled import METHOD_INDEX, CompiledModel, _CycleIn, _CycleOut
    from modelgen.errors import NnvsicError

    lib = CompiledModel(one_method_library)
    assert lib.methods == ("nnvsic",)
    assert CompiledModel.load().methods == ("cic", "vdic", "vsic", "nnvsic")
    ctrl = Controller.from_config()  # for its params struct
    sizes = [ctypes.c_int32() for _ in range(4)]
    lib.lib.nnvsic_struct_sizes(*(ctypes.byref(x) for x in sizes))
    ctx = (ctypes.c_double * (sizes[0].value // 8 + 1))()
    init = lib.lib.nnvsic_init
    init.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
    init.restype = ctypes.c_int
    for method, index in METHOD_INDEX.items():
        expected = 0 if method == "nnvsic" else STATUS_METHOD
        assert init(ctx, ctypes.addressof(ctrl.c_params), index) == expected, method
    assert init(ctx, ctypes.addressof(ctrl.c_params), 4) == STATUS["NNVSIC_E_ARG"]
    assert lib.status_name(STATUS_METHOD) == "NNVSIC_E_METHOD"
    buf = [np.zeros(400) for _ in range(13)]
    c_in = _CycleIn(*(b.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for b in buf[:9]))
    c_out = _CycleOut(*(b.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for b in buf[9:]))
    assert lib.lib.nnvsic_cycle_eval(METHOD_INDEX["cic"], ctypes.byref(c_in),
                                     ctypes.byref(c_out)) == STATUS_METHOD
    assert not np.any(buf[9]) and not np.any(buf[12])  # outputs untouched
    with pytest.raises(NnvsicError, match="holds the methods nnvsic only, not 'cic'"):
        Controller(ctrl.cfg, ctrl.arms, "cic", lib_path=one_method_library)


def test_one_method_library_steps_as_the_full_one(one_method_library: Path) -> None:
    """The same stages run: a one-method build equals the four-method one bit for bit."""
    full = Controller.from_config(method="nnvsic")
    one = Controller(full.cfg, full.arms, "nnvsic", lib_path=one_method_library)
    args = _rest(full)
    for k in range(40):
        args["w1"][2] = args["w2"][2] = 2.0 * k
        ra, rb = full.step(**args), one.step(**args)
        assert ra.status == rb.status
        np.testing.assert_array_equal(ra.q_cmd1, rb.q_cmd1)
        np.testing.assert_array_equal(ra.q_cmd2, rb.q_cmd2)
        np.testing.assert_array_equal(full.state, one.state)


def test_both_controllers_refuse_a_bad_start_alike() -> None:
    """One constructor check (cycle_layout.controller_start) behind the binding and the twin."""
    import dataclasses

    from modelgen.config import load_config
    from modelgen.errors import NnvsicError
    from modelgen.robots import build_scene

    cfg = load_config()
    arms = build_scene(cfg)
    for cls in (Controller, ReferenceController):
        with pytest.raises(ValueError, match=r"^method must be one of cic, vdic, vsic, nnvsic, "
                                             r"got 'pid'$"):
            cls(cfg, arms, "pid")
    bad = dataclasses.replace(cfg, safety=dataclasses.replace(cfg.safety, qd_max=-1.0))
    whys = []
    for cls, prefix in ((Controller, "nnvsic_init failed: NNVSIC_E_PARAMS: "),
                        (ReferenceController, "nnvsic_init: ")):
        with pytest.raises(NnvsicError) as exc:
            cls(bad, arms)
        assert str(exc.value).startswith(prefix), str(exc.value)
        whys.append(str(exc.value)[len(prefix):])
    assert whys[0] == whys[1] and "qd_max" in whys[0], whys
