"""The runtime's warnings and F/T front-end (docs/runtime.md) through the C binding and the twin.

Each behaviour is checked on ``modelgen.binding.Controller`` (the C library) and on
``modelgen.reference.controller.ReferenceController``; a scene with every front-end stage on
is also stepped by both along a loop and compared. The C-level tests of the same behaviours
are in runtime/tests/test_runtime.c.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from modelgen.binding import Controller
from modelgen.config import DEFAULT_CONFIG, load_config
from modelgen.contract import FLAGS
from modelgen.errors import ConfigError, NnvsicError
from modelgen.reference.controller import ReferenceController
from modelgen.reference.frontend import payload_wrench
from modelgen.reference.kinematics import ToolKinematics
from tests.lifecycle import to_hold
from tests.tolerances import RUNTIME_TWIN_REL

Ctrl = Controller | ReferenceController
BACKENDS: dict[str, Callable[..., Ctrl]] = {
    "c": Controller.from_config, "python": ReferenceController.from_config}
TRACKING = FLAGS["TRACKING1"] | FLAGS["TRACKING2"]
JOINT_LIMIT = FLAGS["JOINT_LIMIT1"] | FLAGS["JOINT_LIMIT2"]


@pytest.fixture(params=sorted(BACKENDS))
def backend(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def _rest(ctrl: Ctrl, squeeze: float = 30.0) -> dict[str, Any]:
    w = np.array([0.0, 0.0, squeeze, 0.0, 0.0, 0.0])
    return {"q1": ctrl.arms[0].q_rest.copy(), "q2": ctrl.arms[1].q_rest.copy(),
            "w1": w.copy(), "w2": w.copy(),
            "xod": np.array(ctrl.cfg.object.pose0), "dxod": np.zeros(6), "ddxod": np.zeros(6)}


def _set_param(ctrl: Ctrl, name: str, index: int, value: float) -> None:
    p = ctrl.params.copy()
    p[ctrl.layout.params.slice(name)][index] = value
    ctrl.params = p


def _set_safety(ctrl: Ctrl, name: str, value: float) -> None:
    """A field of ``nnvsic_safety``, through the checked path of each backend."""
    if isinstance(ctrl, Controller):
        setattr(ctrl.c_params.safety, name, value)
        ctrl.apply_params()
    else:
        rt = ctrl.runtime  # a copy
        rt.safety[name] = value
        ctrl.runtime = rt


def _set_ft(ctrl: Ctrl, **values: float) -> None:
    """Front-end settings (``nnvsic_ft_params``), then a reset so that tare_at_reset acts."""
    if isinstance(ctrl, Controller):
        for name, value in values.items():
            setattr(ctrl.c_params.ft, name, value)
        ctrl.apply_params()
    else:
        rt = ctrl.runtime
        rt.ft.update(values)
        ctrl.runtime = rt
    ctrl.reset()


def _set_sensor(ctrl: Ctrl, arm: int, mass: float, com: tuple[float, float, float],
                sign: float = 1.0) -> None:
    """Payload and sign of sensor ``arm`` (0 or 1)."""
    if isinstance(ctrl, Controller):
        ctrl.c_params.sensor[arm].payload_mass = mass
        ctrl.c_params.sensor[arm].payload_com[:] = list(com)
        ctrl.c_params.sensor[arm].sign = sign
        ctrl.apply_params()
    else:
        rt = ctrl.runtime
        loads = list(rt.payloads)
        loads[arm] = (mass, np.array(com))
        sensors = list(rt.sensors)
        sensors[arm] = (sensors[arm][0], sensors[arm][1], sign)
        ctrl.runtime = dataclasses.replace(rt, payloads=(loads[0], loads[1]),
                                           sensors=(sensors[0], sensors[1]))


# -- warnings ------------------------------------------------------------------------------


def test_joint_at_its_command_limit_warns(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_safety(ctrl, "track_warn", 0.0)
    to_hold(ctrl, lambda: _rest(ctrl))  # the warnings of the joint stage's command
    r = ctrl.step(**_rest(ctrl))
    assert r.flags & JOINT_LIMIT == 0 and r.sat_joint == (-1, -1)
    _set_param(ctrl, "ik_q_hi1", 3, float(ctrl.arms[0].q_rest[3]) - 0.1)
    r = ctrl.step(**_rest(ctrl))
    assert r.status_name == "NNVSIC_W_JOINT_LIMIT"
    assert r.flags & JOINT_LIMIT == FLAGS["JOINT_LIMIT1"] and r.sat_joint == (3, -1)
    _set_param(ctrl, "ik_q_lo2", 5, float(ctrl.arms[1].q_rest[5]) + 0.1)
    r = ctrl.step(**_rest(ctrl))
    assert r.flags & JOINT_LIMIT == JOINT_LIMIT and r.sat_joint == (3, 5)


def test_tool_off_its_command_warns(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_safety(ctrl, "track_time", 0.0)  # at once
    to_hold(ctrl, lambda: _rest(ctrl))
    r = ctrl.step(**_rest(ctrl))
    assert r.flags & TRACKING == 0
    assert 0.015 < r.track_err[0] < ctrl.cfg.safety.track_warn  # the rest pose's stand-off
    args = _rest(ctrl)
    args["q1"][0] += 0.3
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_W_TRACKING"
    assert r.flags & TRACKING == FLAGS["TRACKING1"]
    assert r.flags & FLAGS["CMD_LIMITED"]  # also limited: the status is the largest warning
    err = np.linalg.norm(r.diag["p_T1"] - r.diag["p_cmd1"])
    assert r.track_err[0] == pytest.approx(err, abs=1e-12) and err > ctrl.cfg.safety.track_warn
    _set_safety(ctrl, "track_warn", 0.0)  # off
    r = ctrl.step(**args)
    assert r.flags & TRACKING == 0 and r.status_name == "NNVSIC_W_CMD_LIMITED"


def test_tracking_warning_waits_for_track_time(backend: str) -> None:
    """Off by ~0.2 m: the warning comes once track_time has passed without a break."""
    ctrl = BACKENDS[backend](method="cic")
    _set_safety(ctrl, "track_time", 2.5 * ctrl.cfg.scene.dt)
    to_hold(ctrl, lambda: _rest(ctrl))
    seen = []
    for k in range(1, 9):
        args = _rest(ctrl)
        if k != 4:
            args["q1"][0] += 0.3
        seen.append(bool(ctrl.step(**args).flags & FLAGS["TRACKING1"]))
    assert seen == [k == 3 or k >= 7 for k in range(1, 9)]
    assert ctrl.cfg.safety.track_time == 0.5  # the default: longer than the approach


@pytest.mark.parametrize("dt", [0.005, 0.001])
def test_joint_speed_limit_is_per_second(backend: str, dt: float) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_param(ctrl, "scene_dt", 0, dt)
    _set_safety(ctrl, "qd_max", 0.02)
    _set_safety(ctrl, "track_warn", 0.0)
    to_hold(ctrl, lambda: _rest(ctrl))  # the trajectory inputs are followed in HOLD
    first = ctrl.step(**_rest(ctrl))
    args = _rest(ctrl)
    args["xod"][2] += 0.1
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_W_CMD_LIMITED"
    assert np.max(np.abs(r.q_cmd1 - first.q_cmd1)) == pytest.approx(0.02 * dt, abs=1e-12)


def test_fault_clears_the_flags(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    ctrl.step(**_rest(ctrl))
    args = _rest(ctrl)
    args["w1"][0] = np.nan
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_E_NONFINITE"
    assert r.flags == 0 and r.sat_joint == (-1, -1) and not np.any(r.track_err)


# -- F/T front-end -------------------------------------------------------------------------

BIAS = np.array([1.5, -2.0, 3.0, 0.1, -0.2, 0.3])


def test_tare_at_reset_takes_the_mean_bias(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_ft(ctrl, tare_cycles=10, tare_at_reset=1, cutoff_hz=0.0, tare_max=0.0)
    for k in range(10):
        args = _rest(ctrl)
        args["w1"] = BIAS + (0.5 if k % 2 else -0.5)
        r = ctrl.step(**args)
        assert r.flags & FLAGS["TARING"]
        if k < 9:
            np.testing.assert_allclose(r.ft[0], args["w1"], rtol=0, atol=1e-12)  # bias still 0
    np.testing.assert_allclose(ctrl.ft_bias(1), BIAS, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ctrl.ft_bias(2), [0, 0, 30, 0, 0, 0], rtol=0, atol=1e-12)
    args = _rest(ctrl)
    args["w1"] = BIAS + np.array([0.0, 0.0, 7.0, 0.0, 0.0, 0.0])
    r = ctrl.step(**args)
    assert not r.flags & FLAGS["TARING"]
    np.testing.assert_allclose(r.ft[0], [0, 0, 7, 0, 0, 0], rtol=0, atol=1e-12)


def test_tare_on_request(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_ft(ctrl, tare_cycles=4, tare_at_reset=0, cutoff_hz=0.0, tare_max=0.0)
    r = ctrl.step(**_rest(ctrl))
    assert not r.flags & FLAGS["TARING"]
    np.testing.assert_array_equal(r.ft[0], [0, 0, 30, 0, 0, 0])
    ctrl.tare()
    assert ctrl.phase_name == "NNVSIC_PHASE_TARE"
    for k in range(4):
        args = _rest(ctrl)
        args["w1"][1] = 4.0 + k  # mean 5.5
        args["w1"][2] = 28.5 + k  # mean 30
        r = ctrl.step(**args)
        assert r.flags & FLAGS["TARING"] and r.phase_name == "NNVSIC_PHASE_TARE"
    assert ctrl.phase_name == "NNVSIC_PHASE_IDLE"  # the window's end: back to IDLE
    np.testing.assert_allclose(ctrl.ft_bias(1), [0, 5.5, 30, 0, 0, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ctrl.ft_bias(2), [0, 0, 30, 0, 0, 0], rtol=0, atol=1e-12)
    args = _rest(ctrl)
    args["w1"][1] = 5.5
    r = ctrl.step(**args)
    np.testing.assert_allclose(r.ft[0], 0.0, rtol=0, atol=1e-12)
    # the controller sees the tared wrenches: no squeeze left, and IDLE commands none (the
    # force error of the cycle is 0, not f_d)
    assert r.diag["f_I"] == pytest.approx(0.0, abs=1e-12)
    assert r.diag["df1"][1] == pytest.approx(0.0, abs=1e-12)
    _set_ft(ctrl, tare_cycles=0, tare_at_reset=0)
    with pytest.raises((ValueError, NnvsicError), match="tare"):
        ctrl.tare()


def test_tare_waits_for_a_still_command(backend: str) -> None:
    """No tare window while the command moves (8 cycles from a posture off q_rest).

    The window (5 cycles) runs once the command stands; TARE then ends in APPROACH.
    """
    ctrl = BACKENDS[backend](method="cic")
    _set_safety(ctrl, "qd_max", 1.0)  # 5 mrad a cycle: 0.04 rad in 8 cycles
    _set_ft(ctrl, tare_cycles=5, tare_at_reset=1, cutoff_hz=0.0, tare_max=0.0)
    assert ctrl.command("grasp") == 0 and ctrl.phase_name == "NNVSIC_PHASE_TARE"
    moved, taring, phases = 0, 0, []
    last = None
    for _ in range(30):
        args = _rest(ctrl, squeeze=0.0)
        args["q1"][0] += 0.04  # the servo holds the arm there
        r = ctrl.step(**args)
        ref = args["q1"] if last is None else last
        if not np.array_equal(r.q_cmd1, ref):
            moved += r.phase_name == "NNVSIC_PHASE_TARE"
            assert not r.flags & FLAGS["TARING"]
        elif r.flags & FLAGS["TARING"]:
            taring += 1
        last = r.q_cmd1
        phases.append(r.phase_name[13:])
    assert moved == 8 and taring == 5
    assert phases[:moved + 5] == ["TARE"] * (moved + 5) and phases[moved + 5] == "APPROACH"


def test_tare_swap_does_not_step_the_filter(backend: str) -> None:
    """With the filter on, a reading equal to the bias is 0 right at the end of the window."""
    ctrl = BACKENDS[backend](method="cic")
    _set_ft(ctrl, tare_cycles=5, tare_at_reset=1, cutoff_hz=5.0)
    for k in range(6):
        args = _rest(ctrl)
        args["w1"] = BIAS.copy()
        r = ctrl.step(**args)
        np.testing.assert_allclose(r.ft[0], BIAS if k < 4 else 0.0, rtol=0, atol=1e-12)


def test_fault_leaves_the_front_end(backend: str) -> None:
    """The force-limit fault (after the front-end ran) commits none of its state."""
    ctrl = BACKENDS[backend](method="cic")
    _set_ft(ctrl, tare_cycles=3, tare_at_reset=1, cutoff_hz=0.0, tare_max=0.0)
    assert ctrl.step(**_rest(ctrl)).ft[0][2] == 30.0
    args = _rest(ctrl)
    args["w1"][2] = args["w2"][2] = 2.0 * ctrl.cfg.safety.f_internal_max
    r = ctrl.step(**args)
    assert r.status_name == "NNVSIC_E_FORCE_LIMIT"
    assert r.ft[0][2] == 30.0 and r.flags == 0


def test_tare_refuses_a_contact(backend: str) -> None:
    """A sample beyond tare_max ends the window: the bias stays 0, the flag says so once."""
    ctrl = BACKENDS[backend](method="cic")
    _set_ft(ctrl, tare_cycles=6, tare_at_reset=1, cutoff_hz=0.0, tare_max=5.0)
    for k in range(1, 9):
        args = _rest(ctrl, squeeze=1.0)
        if k >= 3:
            args["w1"][2] = 8.0  # contact
        r = ctrl.step(**args)
        assert bool(r.flags & FLAGS["TARE_ABORTED"]) == (k == 3), k
    np.testing.assert_array_equal(ctrl.ft_bias(1), np.zeros(6))
    np.testing.assert_allclose(ctrl.ft_bias(2), [0, 0, 1, 0, 0, 0], rtol=0, atol=1e-12)


def test_lowpass_follows_a_step_at_its_cutoff(backend: str) -> None:
    ctrl = BACKENDS[backend](method="cic")
    fc, dt = 5.0, ctrl.cfg.scene.dt
    a = 1.0 - math.exp(-2.0 * math.pi * fc * dt)
    _set_ft(ctrl, tare_at_reset=0, cutoff_hz=fc)
    args = _rest(ctrl, squeeze=0.0)
    assert ctrl.step(**args).ft[0][2] == 0.0
    args["w1"][2] = 10.0
    for n in range(1, 41):
        r = ctrl.step(**args)
        assert r.ft[0][2] == pytest.approx(10.0 * (1.0 - (1.0 - a) ** n), abs=1e-9)
    # 40 cycles = 0.2 s = one time constant 1/(2 pi fc) times 2 pi: 1 - exp(-2 pi) of the step
    assert r.ft[0][2] == pytest.approx(10.0 * (1.0 - math.exp(-2.0 * math.pi)), rel=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_payload_weight_is_taken_off_at_any_orientation(backend: str, sign: float) -> None:
    ctrl = BACKENDS[backend](method="cic")
    _set_sensor(ctrl, 0, 1.5, (0.1, 0.0, 0.05), sign)
    _set_ft(ctrl, tare_at_reset=0, cutoff_hz=0.0)
    _set_safety(ctrl, "track_warn", 0.0)
    kin = ToolKinematics(ctrl.arms[0])
    readings = []
    for turn in (0.0, 0.7):
        ctrl.reset()
        args = _rest(ctrl, squeeze=0.0)
        args["q1"][4] += turn
        rot_t = kin(args["q1"])[1]
        # the sensor model of the test: the payload's weight, a force m g up held by the robot
        f_up = rot_t.T @ np.array([0.0, 0.0, 1.5 * 9.81])
        w = sign * np.concatenate([f_up, np.cross([0.1, 0.0, 0.05], f_up)])
        np.testing.assert_allclose(w, payload_wrench(1.5, np.array([0.1, 0.0, 0.05]), sign,
                                                     rot_t, 9.81), rtol=0, atol=1e-12)
        args["w1"] = w
        r = ctrl.step(**args)
        np.testing.assert_allclose(r.ft[0], 0.0, rtol=0, atol=1e-12)
        readings.append(w)
    assert np.linalg.norm(readings[0][:3] - readings[1][:3]) > 1.0  # the tool did turn


# -- both backends with every stage on -----------------------------------------------------


@pytest.fixture(scope="module")
def frontend_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The default scene with a payload on each sensor, a 20 Hz filter and a 20-cycle tare."""
    text = DEFAULT_CONFIG.read_text()
    text = text.replace('tool_frame = "tool"\n',
                        'tool_frame = "tool"\nft_payload_mass = 0.8\n'
                        'ft_payload_com = [0.01, -0.02, 0.06]\n')
    text += "\n[ft]\ntare_cycles = 20\ntare_at_reset = true\ncutoff_hz = 20.0\n"
    path = tmp_path_factory.mktemp("frontend") / "frontend.toml"
    path.write_text(text)
    return path


def test_twins_agree_with_every_front_end_stage(frontend_scene: Path) -> None:
    """500 cycles of a lagged servo on a spring box, with sensor bias and the payload's weight.

    GRASP at 0: the tare at rest, then approach, squeeze and hold.
    """
    c = Controller.from_config(frontend_scene, method="nnvsic")
    py = ReferenceController.from_config(frontend_scene, method="nnvsic")
    assert c.cfg.ft.cutoff_hz == 20.0 and c.cfg.arms[0].ft_payload_mass == 0.8
    args = _rest(c)
    centre = np.array(c.cfg.object.pose0[:3])
    kin = (ToolKinematics(c.arms[0]), ToolKinematics(c.arms[1]))
    com = np.array([0.01, -0.02, 0.06])
    worst = squeeze = 0.0
    seen = set()

    def sense() -> None:
        """The test's sensor model: contact spring, the payload's weight and a bias."""
        for i, sign in ((0, 1.0), (1, -1.0)):
            p_t, r_t, _ = kin[i](args[f"q{i + 1}"])
            pen = max(0.0, sign * (p_t[1] - centre[1]) + 0.10)
            f_w = np.array([0.0, sign * 4500.0 * pen, 0.0])
            contact = np.concatenate([r_t.T @ f_w, np.zeros(3)])
            args[f"w{i + 1}"] = contact + payload_wrench(0.8, com, 1.0, r_t, 9.81) + BIAS

    assert c.command("grasp") == py.command("grasp") == 0
    for k in range(500):
        sense()
        rc = c.step(**args)
        rp = py.step(**args)
        assert ((rc.status, rc.flags, rc.sat_joint, rc.phase)
                == (rp.status, rp.flags, rp.sat_joint, rp.phase)), k
        seen.add(rc.flags & FLAGS["TARING"])
        squeeze = max(squeeze, float(rc.diag["f_I"]))
        for x, y in ((rc.q_cmd1, rp.q_cmd1), (rc.q_cmd2, rp.q_cmd2), (c.state, py.state),
                     (rc.ft[0], rp.ft[0]), (rc.ft[1], rp.ft[1]), (rc.track_err, rp.track_err)):
            worst = max(worst, float(np.max(np.abs(x - y) / (1.0 + np.abs(y)))))
        args["q1"] = args["q1"] + 0.22 * (rc.q_cmd1 - args["q1"])
        args["q2"] = args["q2"] + 0.22 * (rc.q_cmd2 - args["q2"])
    assert seen == {0, FLAGS["TARING"]}
    assert squeeze > 20.0  # the loop reached contact: the filtered, tared force drove it
    np.testing.assert_allclose(c.ft_bias(1), BIAS, rtol=0, atol=1e-9)  # out of contact at first
    np.testing.assert_allclose(py.ft_bias(2), BIAS, rtol=0, atol=1e-9)
    assert worst <= RUNTIME_TWIN_REL


# -- config ------------------------------------------------------------------------------


def test_per_cycle_dq_max_is_refused_with_one_line(tmp_path: Path) -> None:
    path = tmp_path / "old.toml"
    path.write_text(DEFAULT_CONFIG.read_text() + "\n[safety]\ndq_max = 0.02\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    msg = str(err.value)
    assert msg.startswith("old.toml [safety] dq_max:") and "qd_max" in msg and "\n" not in msg
    proc = subprocess.run([sys.executable, "-m", "modelgen.cli", "generate", "--config",
                           str(path), "--out", str(tmp_path / "gen")],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "qd_max" in proc.stderr and not (tmp_path / "gen").exists()


@pytest.mark.parametrize(("text", "expected"), [
    ("[ft]\ncutoff_hz = -1.0\n", "[ft] cutoff_hz: must be >= 0.0"),
    ("[ft]\ntare_cycles = 2.5\n", "[ft] tare_cycles: expected an integer"),
    ("[ft]\ntare = 3\n", "[ft]: unknown key 'tare'"),
    ("[safety]\ntrack_warn = -0.1\n", "[safety] track_warn: must be >= 0.0"),
])
def test_front_end_config_mistakes_name_the_field(tmp_path: Path, text: str,
                                                  expected: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(DEFAULT_CONFIG.read_text() + "\n" + text)
    with pytest.raises(ConfigError, match=expected.replace("[", r"\[").replace("]", r"\]")):
        load_config(path)


def test_tare_at_reset_without_cycles_is_refused(tmp_path: Path) -> None:
    """tare_at_reset = true with tare_cycles = 0 would never tare: the C check refuses it."""
    path = tmp_path / "bad.toml"
    path.write_text(DEFAULT_CONFIG.read_text() + "\n[ft]\ntare_cycles = 0\n")
    with pytest.raises(ConfigError, match=r"\[ft\] tare_at_reset: needs tare_cycles >= 1"):
        load_config(path)
