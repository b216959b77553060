"""The runtime's warnings and F/T front-end in closed loop: trace columns, metrics, CLI lines."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from modelgen.binding import Controller
from modelgen.cli import main
from modelgen.contract import FLAGS
from modelgen.experiments.case import run_case, write_case
from modelgen.sim.loop import make_controller
from modelgen.sim.trace import TRACE_COLUMNS, joint_columns
from modelgen.sim.world import SensorParams


@pytest.mark.parametrize("backend", ["c", "python"])
def test_trace_has_joint_positions_and_commands(backend: str, tmp_path: Path) -> None:
    res = run_case("plastic", "circle", "cic", backend=backend, duration=0.5, seed=3)
    ctrl = make_controller(backend, "cic")
    n1, n2 = ctrl.arms[0].n, ctrl.arms[1].n
    tr = res.trace
    assert tr.joints is not None and tr.joints.shape == (100, 2 * (n1 + n2))
    np.testing.assert_array_equal(tr["q1_0"][:1], ctrl.arms[0].q_rest[:1])  # starts at rest
    # the command of period k is what the servo follows: period k + 1 moved towards it
    k = 10
    q, cmd = tr["q2_3"], tr["qcmd2_3"]
    assert abs(cmd[k] - q[k + 1]) < abs(cmd[k] - q[k]) or cmd[k] == q[k]
    write_case(res, tmp_path, plots=False)
    with (tmp_path / "trace.csv").open() as fh:
        header = next(csv.reader(fh))
    base = [name for name, _ in TRACE_COLUMNS]
    assert header[:4] == ["t", "f_I", "f_d", "K"]  # the fixed columns of DESIGN.md stay first
    assert header == base + [name for name, _ in joint_columns(n1, n2)]


def test_default_run_has_no_joint_or_tracking_warning() -> None:
    res = run_case("plastic", "circle", "nnvsic", backend="c", duration=6.0, seed=1)
    m = res.metrics
    assert m["warn_joint_limit_cycles"] == 0 and m["warn_tracking_cycles"] == 0
    assert m["first_joint_limit_s"] is None and m["sat_joints"] == {"arm1": [], "arm2": []}
    # the lifecycle's approach closes the stand-off at 0.05 m/s: the tools follow their
    # commands within a few mm (IDLE and TARE command a posture, and do not count)
    assert 0.0 < m["track_err_max_m"] < 0.005


@pytest.mark.parametrize("backend", ["c", "python"])
def test_a_pinned_joint_is_reported(backend: str) -> None:
    """Joint 1 of arm 1 held just past its rest value: the warning, its cycles and its joint."""
    ctrl = make_controller(backend, "nnvsic")
    hi = ctrl.params[ctrl.layout.params.slice("ik_q_hi1")].copy()
    hi[1] = float(ctrl.arms[0].q_rest[1]) - 0.05
    res = run_case("plastic", "circle", "nnvsic", backend=backend, duration=2.0, seed=1,
                   params={"ik_q_hi1": hi.tolist()}, controller=ctrl)
    m = res.metrics
    assert m["warn_joint_limit_cycles"] > 100 and m["sat_joints"]["arm1"] == [1]
    # from the approach on (GRASP at 0: the tare first); IDLE and TARE command q_rest clamped
    # into the command range, without the warning
    assert 0.2 <= m["first_joint_limit_s"] <= 0.3
    flags = res.trace["flags"].astype(int)
    assert np.all(flags[res.trace["sat_joint1"] >= 0] & FLAGS["JOINT_LIMIT1"])
    assert np.any(res.trace["status"] == 2)


def test_simulate_prints_one_line_per_warning(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """A tracking threshold of 0.1 mm (the approach lags more): one line on stderr."""
    text = Path(Controller.from_config().cfg.path).read_text()
    cfg = tmp_path / "tight.toml"
    cfg.write_text(text + "\n[safety]\ntrack_warn = 0.0001\ntrack_time = 0.0\n")
    rc = main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
               "--duration", "1", "--no-plots", "--config", str(cfg), "--out",
               str(tmp_path / "out")])
    assert rc == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(err) == 1 and "NNVSIC_W_TRACKING in" in err[0] and "cm off its command" in err[0]


def test_tare_takes_the_simulated_sensor_bias() -> None:
    """The plant's sensors read with a bias; the tare at reset finds it (noise averaged)."""
    ctrl = make_controller("c", "nnvsic")
    run_case("plastic", "circle", "nnvsic", backend="c", duration=1.0, seed=4, controller=ctrl)
    assert isinstance(ctrl, Controller)
    sp = SensorParams()
    n = ctrl.cfg.ft.tare_cycles
    for arm, bias in ((1, sp.bias1), (2, sp.bias2)):
        got = ctrl.ft_bias(arm)
        # the mean of n readings of noise sd 0.2 N / 0.01 N m: 5 sd of the mean
        np.testing.assert_allclose(got[:3], bias[:3], rtol=0, atol=5 * 0.2 / np.sqrt(n))
        np.testing.assert_allclose(got[3:], bias[3:], rtol=0, atol=5 * 0.01 / np.sqrt(n))


def _scene(tmp_path: Path, name: str, extra: str, arm_extra: str = "") -> Path:
    text = Path(Controller.from_config().cfg.path).read_text()
    if arm_extra:
        text = text.replace('tool_frame = "tool"\n', 'tool_frame = "tool"\n' + arm_extra)
    path = tmp_path / f"{name}.toml"
    path.write_text(text + extra)
    return path


def test_payload_weight_is_compensated_in_closed_loop(tmp_path: Path) -> None:
    """0.8 kg tools on both sensors of the plant: compensated, shown, or tared.

    Without tare: told to the front-end, the run is the payload-free one; not told, the
    weights show as a 2 m g lift in f_e. With the tare at reset (the default) the untold
    weights come off after its window.
    """
    payload = {"plant.sensor.payload_mass1": "0.8", "plant.sensor.payload_mass2": "0.8",
               "plant.sensor.payload_com1": "[0.0, 0.0, 0.05]",
               "plant.sensor.payload_com2": "[0.0, 0.0, 0.05]"}
    no_tare = "\n[ft]\ntare_at_reset = false\n"
    told = _scene(tmp_path, "told", no_tare,
                  "ft_payload_mass = 0.8\nft_payload_com = [0.0, 0.0, 0.05]\n")
    untold = _scene(tmp_path, "untold", no_tare)

    def fe_z(config: Path | None, overrides: dict[str, str]) -> np.ndarray:
        r = run_case("plastic", "circle", "cic", backend="python", duration=2.0, seed=5,
                     config=config, overrides=overrides)
        return r.trace["fe_fz"]

    base = fe_z(untold, {})
    np.testing.assert_allclose(fe_z(told, payload), base, rtol=0, atol=1e-6)
    lift = fe_z(untold, payload) - base
    assert np.median(lift) < -10.0  # most of 2 m g = 15.7 N (less f_e's dead band)
    # 2 x 0.8 kg read as 7.8 N each: above the default tare_max (5 N), a contact for the tare,
    # which then keeps the bias 0 (the flag says so); with tare_max = 20 N it takes them
    aborted = run_case("plastic", "circle", "cic", backend="python", duration=0.5, seed=5,
                       overrides=payload).trace["flags"].astype(int)
    # two windows end so: the reset's (in the idle cycle) and the grasp's (the next)
    assert np.count_nonzero(aborted & FLAGS["TARE_ABORTED"]) == 2
    wide = _scene(tmp_path, "wide", "\n[ft]\ntare_max = 20.0\n")
    tared = fe_z(wide, payload) - fe_z(wide, {})
    n = Controller.from_config().cfg.ft.tare_cycles
    assert np.median(tared[:n]) < -10.0  # the window keeps the old bias, 0
    # then the weight at the rest orientation is off, until the contact turns the tools
    # (about 1 s; after it f_e's dead band of 2 N flips at other instants)
    assert np.max(np.abs(tared[n:180])) < 0.05
