"""The simulated plant: support, grip, springs, sensors, servos and its own kinematics."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from modelgen.config import SceneConfig, load_config
from modelgen.errors import NnvsicError
from modelgen.reference.kinematics import ToolKinematics
from modelgen.reference.sensor import SensorMount
from modelgen.robots import ArmModel, build_scene
from modelgen.sim.plants.analytic import Plant, TrueArm
from modelgen.sim.scenarios import PRESETS, make_scenario
from modelgen.sim.world import (
    ArmMismatch,
    DelayParams,
    ElasticParams,
    FilterParams,
    ObjectParams,
    PlantParams,
    Push,
    SensorParams,
    ServoParams,
    SupportParams,
    push_force,
    push_wrench,
)
from tests.tolerances import EFFECT_ELASTIC_REL, EFFECT_FILTER_LAG_REL

DT = 0.005
QUIET = SensorParams(noise_force=0.0, noise_torque=0.0, bias1=(0.0,) * 6, bias2=(0.0,) * 6)
"""Sensors without noise or bias."""


@pytest.fixture(scope="module")
def scene() -> tuple[SceneConfig, tuple[ArmModel, ArmModel]]:
    cfg = load_config()
    return cfg, build_scene(cfg)


def _plant(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]], params: PlantParams,
           seed: int = 0) -> Plant:
    cfg, arms = scene
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    return Plant(arms, mounts, params, DT, (arms[0].q_rest, arms[1].q_rest),
                 np.random.default_rng(seed))


def _run(plant: Plant, seconds: float) -> None:
    for _ in range(int(round(seconds / DT))):
        plant.command(*plant.read_joints())
        plant.advance()


def _box(width: float, **kw: float) -> ObjectParams:
    base = ObjectParams(name="box", stiffness=4000.0, mass=0.3, size=(0.1, width, 0.15))
    return dataclasses.replace(base, **kw)  # type: ignore[arg-type]


def test_object_at_rest_stays_on_its_support(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]
                                             ) -> None:
    """Tools 2 cm away from a 0.22 m box: no force, the support holds it, nothing moves."""
    p = _plant(scene, PlantParams(obj=_box(0.22), sensor=QUIET))
    pose0 = p.object_pose()
    _run(p, 2.0)
    assert not p.released
    assert p.normal == [0.0, 0.0]
    np.testing.assert_allclose(p.object_pose(), pose0, atol=1e-12)
    assert p.n_sub >= 5  # at least 1 kHz


def test_squeezed_object_is_held_against_gravity(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Tools 7.5 mm inside a 0.275 m box (30 N each): released, it sags a little and stays."""
    p = _plant(scene, PlantParams(obj=_box(0.275), sensor=QUIET,
                                  support=SupportParams(release_force=20.0, t_release=math.inf)))
    z0 = p.p_o[2]
    _run(p, 2.0)
    assert p.released
    sag = z0 - p.p_o[2]
    assert 0.0 < sag < 2e-3
    assert np.linalg.norm(p.v_o) < 1e-3
    assert p.squeeze() == pytest.approx(30.0, abs=0.5)


@pytest.mark.parametrize("case", ["no_friction", "no_squeeze"])
def test_object_without_grip_falls(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]],
                                   case: str) -> None:
    """With mu = 0, or with the tools off the object, the released object falls freely."""
    obj = _box(0.275, mu=0.0) if case == "no_friction" else _box(0.20)
    p = _plant(scene, PlantParams(obj=obj, sensor=QUIET, support=SupportParams(t_release=0.0)))
    z0 = p.p_o[2]
    _run(p, 0.3)
    assert p.released
    assert z0 - p.p_o[2] == pytest.approx(0.5 * 9.81 * 0.3 ** 2, rel=0.05)


def test_normal_force_is_stiffness_times_penetration(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    k, w = 1234.0, 0.275
    p = _plant(scene, PlantParams(obj=_box(w, stiffness=k), sensor=QUIET,
                                  support=SupportParams(t_release=math.inf,
                                                        release_force=math.inf)))
    _run(p, 0.1)
    for i, sign in enumerate((1.0, -1.0)):
        pen = 0.5 * w - abs(p.p_T[i][1] - p.p_o[1])
        assert p.penetration[i] == pytest.approx(pen, abs=1e-12)
        assert p.normal[i] == pytest.approx(k * pen, rel=1e-9)
        # the force of tool i on the object points inward along +-y
        np.testing.assert_allclose(p.wrench[i][:3], [0.0, sign * k * pen, 0.0], atol=1e-9)


def test_sensor_noise_statistics_and_bias(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]
                                          ) -> None:
    bias1 = (0.5, -0.3, 0.2, 0.01, 0.0, -0.02)
    sens = SensorParams(noise_force=0.2, noise_torque=0.01, bias1=bias1, bias2=(0.0,) * 6)
    params = PlantParams(obj=_box(0.22), sensor=sens)
    p = _plant(scene, params, seed=7)
    reads = np.array([p.read_sensors()[0] for _ in range(4000)])
    np.testing.assert_allclose(reads.mean(axis=0), bias1, atol=4 * 0.2 / math.sqrt(4000))
    np.testing.assert_allclose(reads.std(axis=0), [0.2] * 3 + [0.01] * 3, rtol=0.06)
    again = _plant(scene, params, seed=7)
    np.testing.assert_array_equal(again.read_sensors()[0], reads[0])
    other = _plant(scene, params, seed=8)
    assert not np.array_equal(other.read_sensors()[0], reads[0])
    # bias alone, no noise
    q = _plant(scene, PlantParams(obj=_box(0.22), sensor=dataclasses.replace(
        sens, noise_force=0.0, noise_torque=0.0)))
    np.testing.assert_array_equal(q.read_sensors()[0], bias1)


def test_sensor_reports_the_contact_wrench_in_its_frame(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    cfg, _ = scene
    p = _plant(scene, PlantParams(obj=_box(0.275), sensor=QUIET))
    _run(p, 0.5)
    for i, w in enumerate(p.read_sensors()):
        back = SensorMount(cfg.arms[i]).to_world(w, p.R_T[i])
        np.testing.assert_allclose(back, p.wrench[i], atol=1e-9)
        assert np.linalg.norm(p.wrench[i][:3]) > 10.0


def test_kinematics_are_pinocchio_and_mismatch_changes_them(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    _, arms = scene
    arm = arms[0]
    rng = np.random.default_rng(3)
    q = arm.random_q(rng)
    p_ref, r_ref, _ = ToolKinematics(arm)(q)
    p, r = TrueArm(arm, ArmMismatch()).tool_pose(q)
    np.testing.assert_allclose(p, p_ref, atol=1e-14)
    np.testing.assert_allclose(r, r_ref, atol=1e-14)
    # a base offset moves the tool by the offset
    off = TrueArm(arm, ArmMismatch(base_xyz=(0.01, -0.02, 0.005))).tool_pose(q)[0]
    np.testing.assert_allclose(off - p, [0.01, -0.02, 0.005], atol=1e-12)
    # longer links move it
    longer = TrueArm(arm, ArmMismatch(link_scale=1.01)).tool_pose(q)[0]
    assert 1e-3 < np.linalg.norm(longer - p) < 0.05
    # a joint bias b equals the nominal FK at q + b
    bias = np.zeros(arm.n)
    bias[2] = 0.03
    biased = TrueArm(arm, ArmMismatch(joint_bias=tuple(bias))).tool_pose(q)
    p_b, r_b, _ = ToolKinematics(arm)(q + bias)
    np.testing.assert_allclose(biased[0], p_b, atol=1e-12)
    np.testing.assert_allclose(biased[1], r_b, atol=1e-12)
    # the nominal model is untouched
    assert np.allclose(ToolKinematics(arm)(q)[0], p_ref)
    assert isinstance(TrueArm(arm, ArmMismatch()).model, pin.Model)


def test_servo_lag_and_delay(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    _, arms = scene
    for delay in (0, 2):
        p = _plant(scene, PlantParams(obj=_box(0.22), sensor=QUIET,
                                      servo=ServoParams(tau=0.02, delay_cycles=delay)))
        q0 = arms[0].q_rest.copy()
        step = q0 + 0.01
        moved = []
        for _ in range(delay + 4):
            p.command(step, arms[1].q_rest)
            p.advance()
            moved.append((p.q[0][0] - q0[0]) / 0.01)
        assert all(m == 0.0 for m in moved[:delay])
        # after 4 applied cycles (20 ms = tau): 1 - 1/e of the step
        assert moved[delay + 3] == pytest.approx(1 - math.exp(-1.0), rel=1e-9)


def test_push_profile() -> None:
    pushes = (Push(35.0, 2.0, -20.0),)
    assert push_force(pushes, 34.9) == 0.0
    assert push_force(pushes, 36.0) == pytest.approx(-20.0)
    t = np.linspace(34.0, 38.0, 40001)
    impulse = np.trapezoid([push_force(pushes, x) for x in t], t)
    assert impulse == pytest.approx(-20.0 * 2.0 / 2.0, rel=1e-6)


def test_push_moves_a_held_object(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """A 10 N push down on a gripped box (arms still) stretches the grips and moves it down."""
    p = _plant(scene, PlantParams(obj=_box(0.275), sensor=QUIET, pushes=(Push(0.5, 1.0, -10.0),),
                                  support=SupportParams(release_force=20.0, t_release=math.inf)))
    _run(p, 0.45)
    z_before = p.p_o[2]
    _run(p, 0.55)  # to the peak of the push
    assert z_before - p.p_o[2] > 2e-4
    total_fz = p.wrench[0][2] + p.wrench[1][2]
    assert total_fz == pytest.approx(10.0 + 0.3 * 9.81, rel=0.1)


def test_push_kinds_act_along_z_the_squeeze_axis_or_about_it() -> None:
    """z: force along +Z of {W}; squeeze: force along y_O; twist: torque about y_O."""
    rot = np.array(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5))
    for kind, force, torque in (("z", [0, 0, 1], [0, 0, 0]), ("squeeze", rot[:, 1], [0, 0, 0]),
                                ("twist", [0, 0, 0], rot[:, 1])):
        f, t = push_wrench((Push(1.0, 2.0, 5.0, kind),), 2.0, rot)
        np.testing.assert_allclose(f, 5.0 * np.asarray(force, float), atol=1e-12)
        np.testing.assert_allclose(t, 5.0 * np.asarray(torque, float), atol=1e-12)
        assert push_wrench((Push(1.0, 2.0, 5.0, kind),), 3.5, rot)[0].tolist() == [0.0] * 3
    # the trace's push_z holds the pushes along Z only
    assert push_force((Push(1.0, 2.0, 5.0, "squeeze"), Push(1.0, 2.0, 3.0)), 2.0) == 3.0
    with pytest.raises(ValueError, match="push kind must be one of z, squeeze, twist"):
        Push(1.0, 2.0, 5.0, "roll")


def _held_box(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]], *pushes: Push) -> Plant:
    """The plant on a gripped 0.275 m box of 4000 N/m (arms still), released by the squeeze."""
    return _plant(scene, PlantParams(obj=_box(0.275), sensor=QUIET, pushes=pushes,
                                     support=SupportParams(release_force=20.0,
                                                           t_release=math.inf)))


def test_squeeze_push_loads_one_face_and_unloads_the_other(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """A 10 N push along +y_O (arms still): N2 - N1 rises by 10 N, the mean barely moves.

    The object sits between two springs k_e (arms held): it moves F / (2 k_e) towards arm 2,
    so each normal force changes by F / 2, in opposite senses.
    """
    p = _held_box(scene, Push(0.5, 1.0, 10.0, "squeeze"))
    _run(p, 0.45)
    before = np.array(p.normal)
    y_before = float(p.R_o[:, 1] @ p.p_o)
    _run(p, 0.55)  # to the peak of the push
    change = np.array(p.normal) - before
    assert change[1] - change[0] == pytest.approx(10.0, rel=0.05)
    assert abs(change[0] + change[1]) < 0.2
    assert float(p.R_o[:, 1] @ p.p_o) - y_before == pytest.approx(10.0 / (2 * 4000.0), rel=0.1)


def test_twist_push_is_held_by_the_grip_torques(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """A 0.5 N m torque about +y_O (arms still) is held by the grips' torques about y_O.

    The object turns about y_O (on the grips' torsional springs) and the normal forces do not
    change.
    """
    p = _held_box(scene, Push(0.5, 1.0, 0.5, "twist"))
    _run(p, 0.45)
    before = np.array(p.normal)
    rot0 = p.R_o.copy()
    _run(p, 0.55)
    y_o = p.R_o[:, 1]
    grip = float((p.wrench[0][3:] + p.wrench[1][3:]) @ y_o)
    assert grip == pytest.approx(-0.5, rel=0.1)
    turned = pin.log3(p.R_o @ rot0.T)
    assert float(turned @ y_o) > 1e-3 and abs(float(turned @ y_o)) > 5 * np.linalg.norm(
        turned - float(turned @ y_o) * y_o)
    np.testing.assert_allclose(p.normal, before, atol=0.05)


def test_servo_factor_slows_one_arm(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]
                                    ) -> None:
    """tau_scale2 = 2: arm 2's joints lag with 40 ms; a per-joint factor of 0 follows at once."""
    _, arms = scene
    servo = ServoParams(tau=0.02, tau_scale1=(0.0,) + (1.0,) * (arms[0].n - 1),
                        tau_scale2=(2.0,))
    p = _plant(scene, PlantParams(obj=_box(0.22), sensor=QUIET, servo=servo))
    q0 = (arms[0].q_rest.copy(), arms[1].q_rest.copy())
    for _ in range(4):  # 20 ms
        p.command(q0[0] + 0.01, q0[1] + 0.01)
        p.advance()
    moved = [(p.q[i] - q0[i]) / 0.01 for i in range(2)]
    assert moved[0][0] == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(moved[0][1:], 1.0 - math.exp(-1.0), rtol=1e-9)
    np.testing.assert_allclose(moved[1], 1.0 - math.exp(-0.5), rtol=1e-9)
    for bad, match in (((1.0, 2.0), "tau_scale2: expected 1 or 9 values, got 2"),
                       ((-1.0,), "tau_scale2: every factor must be finite and >= 0")):
        with pytest.raises(NnvsicError, match=match):
            _plant(scene, PlantParams(obj=_box(0.22), servo=ServoParams(tau_scale2=bad)))


def _squeeze_deviation(kind: str, peak: float, **overrides: str) -> float:
    """Largest change of the true squeeze a push at 6 s makes (plastic box held, NNVSIC)."""
    from modelgen.experiments.case import run_case

    runs = [run_case("plastic", "circle", "nnvsic", duration=9.0, seed=1,
                     overrides={**overrides, "plant.pushes": pushes}).trace
            for pushes in ("[]", f'[[6.0, 2.0, {peak}, "{kind}"]]')]
    window = (runs[0]["t"] >= 6.0) & (runs[0]["t"] <= 9.0)
    return float(np.max(np.abs(runs[1]["f_true"][window] - runs[0]["f_true"][window])))


def test_squeeze_push_moves_the_true_squeeze_with_unequal_servos() -> None:
    """The paper's mechanism (Fig. 14) on the stiff plastic box, closed loop.

    A 20 N push along y_O moves both arms with the object: with equal servos each normal
    force takes half the push and the mean stays (under 0.1 N); with arm 2's servo three
    times slower the arms' tracking errors differ and the true squeeze moves by more than
    1 N (bench/push_coupling.py: 0.004 N and 1.6 N).
    """
    assert _squeeze_deviation("squeeze", 20.0) < 0.1
    assert _squeeze_deviation("squeeze", 20.0, **{"plant.servo.tau_scale2": "[3]"}) > 1.0


def test_a_tool_deep_inside_has_passed_through(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """A new contact starts only near the surface: 2 cm deep is no contact, unless allowed."""
    sup = SupportParams(t_release=math.inf, release_force=math.inf)
    deep = _plant(scene, PlantParams(obj=_box(0.30), sensor=QUIET, support=sup))
    assert deep.normal == [0.0, 0.0]
    allowed = _plant(scene, PlantParams(obj=_box(0.30, entry_depth=0.05), sensor=QUIET,
                                        support=sup))
    assert allowed.normal[0] == pytest.approx(4000.0 * 0.02, rel=1e-3)


# -- the effects (docs/simulation.md, "Effects") ---------------------------------------------

HELD = SupportParams(t_release=math.inf, release_force=math.inf)
"""The support never lets go: the object stays put, a still reference for the contacts."""


def _press(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]], params: PlantParams,
           seconds: float, speed: float = 0.02, seed: int = 0
           ) -> tuple[Plant, list[tuple[np.ndarray, np.ndarray]], list[float]]:
    """Drive tool 1 along +y of {W} at ``speed`` (m/s) into a held box; arm 2 stays.

    Returns the plant, the readings of every period and the true normal force of tool 1.
    """
    _, arms = scene
    p = _plant(scene, params, seed)
    kin = ToolKinematics(arms[0])
    q_cmd = arms[0].q_rest.copy()
    readings, normals = [], []
    for _ in range(int(round(seconds / DT))):
        readings.append(p.read_sensors())
        normals.append(p.normal[0])
        jac = kin(q_cmd)[2][:3]
        q_cmd = q_cmd + np.linalg.pinv(jac) @ np.array([0.0, speed * DT, 0.0])
        p.command(q_cmd, arms[1].q_rest)
        p.advance()
    return p, readings, normals


def test_command_delay_adds_to_the_servo_delay(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    _, arms = scene
    for cycles, servo in ((1, 0), (2, 1)):
        p = _plant(scene, PlantParams(obj=_box(0.22), sensor=QUIET,
                                      servo=ServoParams(tau=0.0, delay_cycles=servo),
                                      delay=DelayParams(cycles=cycles)))
        q0 = arms[0].q_rest.copy()
        moved = []
        for _ in range(cycles + servo + 3):
            p.command(q0 + 0.01, arms[1].q_rest)
            p.advance()
            moved.append(float(p.q[0][0] - q0[0]))
        late = cycles + servo
        assert moved[:late] == [0.0] * late and moved[late] == pytest.approx(0.01, rel=1e-12)


def test_sensor_delay_and_jitter_replay_the_plain_readings(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """The same seed with and without the links: late readings are earlier plain ones."""
    base = PlantParams(obj=_box(0.25), support=HELD)
    _, plain, _ = _press(scene, base, 0.6)
    assert max(float(np.linalg.norm(r[0][:3])) for r in plain) > 20.0  # they change
    _, late, _ = _press(scene, dataclasses.replace(base, delay=DelayParams(sensor_cycles=2)),
                        0.6)
    for k in range(2, len(plain)):
        for i in range(2):
            assert np.array_equal(late[k][i], plain[k - 2][i])
    jit = dataclasses.replace(base, delay=DelayParams(sensor_cycles=1, sensor_jitter=2))
    runs = [_press(scene, jit, 0.6, seed=seed)[1] for seed in (0, 0, 1)]
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(runs[0], runs[1], strict=True))
    lags = []
    for k in range(3, len(plain)):
        match = [k - s for s in range(k - 3, k) if np.array_equal(runs[0][k][0], plain[s][0])]
        assert len(match) == 1
        lags.append(match[0])
    assert set(lags) == {1, 2, 3}  # jitter: 1 + {0, 1, 2} periods
    assert sorted(lags) != lags  # not one after the other
    same_seed_1 = [np.array_equal(a[0], b[0]) for a, b in zip(runs[0], runs[2], strict=True)]
    assert not all(same_seed_1)  # another seed draws another jitter


def test_sensor_filter_lags_a_force_ramp_by_its_time_constant(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Pressing at constant speed, the force ramps; the 20 Hz filter reads it 8 ms late."""
    cutoff = 20.0
    quiet = PlantParams(obj=_box(0.25, normal_damping_ratio=0.0), support=HELD, sensor=QUIET)
    _, raw, normals = _press(scene, quiet, 0.8)
    _, filt, _ = _press(scene, dataclasses.replace(quiet, ft_filter=FilterParams(cutoff)), 0.8)
    t = np.arange(len(raw)) * DT
    f_raw = np.array([np.linalg.norm(r[0][:3]) for r in raw])
    f_flt = np.array([np.linalg.norm(r[0][:3]) for r in filt])
    ramp = (f_raw > 5.0) & (t < t[-1] - 0.05)
    assert np.count_nonzero(ramp) > 40 and np.ptp(f_raw[ramp]) > 20.0
    # the time at which the unfiltered reading had the filtered value: t - lag
    back = np.interp(f_flt[ramp], f_raw, t)
    lag = float(np.median(t[ramp] - back))
    assert lag == pytest.approx(1.0 / (2.0 * math.pi * cutoff), rel=EFFECT_FILTER_LAG_REL)
    assert np.max(np.abs(np.array(normals) - 0.0)) > 20.0


def test_elastic_joints_deflect_by_the_contact_torque_over_k(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Held still against a box, each link sits at theta - (J^T F)/k; encoders show theta."""
    _, arms = scene
    k = 2e3
    params = PlantParams(obj=_box(0.25), support=HELD, sensor=QUIET,
                         elastic=ElasticParams(stiffness=(k,), damping_ratio=0.7))
    p, _, _ = _press(scene, params, 0.7)
    q_cmd = p._queue[-1][0].copy()
    for _ in range(int(round(1.5 / DT))):  # hold still: the links settle
        p.command(q_cmd, arms[1].q_rest)
        p.advance()
    assert p.normal[0] > 20.0
    tau = -(p.true_arms[0].jacobian(p.q_link[0]).T @ p.wrench[0])
    assert np.max(np.abs(tau)) > 1.0
    assert p.q_link[0] - p.q[0] == pytest.approx(tau / k, rel=EFFECT_ELASTIC_REL, abs=1e-7)
    assert np.array_equal(p.read_joints()[0], p.q[0])  # motor side
    # the tool gave way: a rigid arm at the same motor posture penetrates deeper
    rigid = dataclasses.replace(params, elastic=ElasticParams())
    r, _, _ = _press(scene, rigid, 0.7)
    for _ in range(int(round(1.5 / DT))):
        r.command(q_cmd, arms[1].q_rest)
        r.advance()
    assert r.penetration[0] > p.penetration[0] + 1e-4
    assert np.array_equal(r.q_link[0], r.q[0]) and not np.any(r.dq_link[0])
    # the links' inertia: the URDF's, by CRBA at the rest posture
    diag = np.diag(pin.crba(p.true_arms[0].model, p.true_arms[0].data,
                            arms[0].pin_q(arms[0].q_rest)))
    assert p.constants.link_inertia[0] == pytest.approx(diag[[j.idx_v for j in arms[0].joints]])
    # very light links on the contact and grip springs need finer sub-steps
    light = _plant(scene, dataclasses.replace(
        params, elastic=ElasticParams(stiffness=(k,), inertia=(1e-5,))))
    assert light.n_sub > 3 * r.n_sub
    # ... for their stiffness alone, too (no damping anywhere)
    undamped = dataclasses.replace(params.obj, normal_damping_ratio=0.0, grip_damping_ratio=0.0)
    light = _plant(scene, dataclasses.replace(
        params, obj=undamped, elastic=ElasticParams(stiffness=(k,), inertia=(1e-5,))))
    assert light.n_sub > 3 * r.n_sub


def test_elastic_joints_oscillate_at_sqrt_k_over_i(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Out of contact, a step of the motors rings the links at sqrt(k/I) of each joint."""
    _, arms = scene
    k, inertia = 500.0, 0.05
    p = _plant(scene, PlantParams(obj=_box(0.1), sensor=QUIET, servo=ServoParams(tau=0.0),
                                  elastic=ElasticParams(stiffness=(k,), inertia=(inertia,),
                                                        damping_ratio=0.0)))
    step = arms[0].q_rest + 0.001
    t, x = [], []
    for n in range(200):
        p.command(step, arms[1].q_rest)
        p.advance()
        t.append((n + 1) * DT)
        x.append(float(p.q_link[0][3] - step[3]))
    x_arr = np.array(x)
    crossings = np.flatnonzero(np.diff(np.sign(x_arr)) != 0)
    period = 2.0 * float(np.mean(np.diff(np.array(t)[crossings])))
    assert period == pytest.approx(2.0 * math.pi * math.sqrt(inertia / k), rel=0.02)
    assert np.max(np.abs(x_arr)) == pytest.approx(0.001, rel=0.05)  # undamped: full swing


def test_elastic_parameters_are_checked(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]
                                        ) -> None:
    with pytest.raises(NnvsicError, match="expected 1 or 9 values"):
        _plant(scene, PlantParams(elastic=ElasticParams(stiffness=(1e4, 2e4))))
    with pytest.raises(NnvsicError, match="must be > 0"):
        _plant(scene, PlantParams(elastic=ElasticParams(stiffness=(1e4,), inertia=(0.0,))))


def test_contact_stiffness_and_width_vary_along_the_path(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Tools held still in a held box: N / delta follows k_e(t); the width moves delta."""
    ob = _box(0.27, normal_damping_ratio=0.0, stiffness_amplitude=0.3,
              stiffness_period=0.4)
    p = _plant(scene, PlantParams(obj=ob, support=HELD, sensor=QUIET))
    ratios, want = [], []
    for _ in range(100):
        p.command(*p.read_joints())
        p.advance()
        ratios.append(p.normal[0] / p.penetration[0])
        want.append(ob.stiffness_at(p.t))
    assert ratios == pytest.approx(want, rel=1e-12)
    assert max(want) == pytest.approx(4000.0 * 1.3, rel=1e-3)
    assert min(want) == pytest.approx(4000.0 * 0.7, rel=1e-3)
    face = dataclasses.replace(ob, stiffness_amplitude=0.0, face_amplitude=0.002,
                               face_period=0.4)
    f = _plant(scene, PlantParams(obj=face, support=HELD, sensor=QUIET))
    pen = []
    for _ in range(80):
        f.command(*f.read_joints())
        f.advance()
        pen.append(f.penetration[0] - 0.5 * (face.width(f.t) - 0.27))
    assert np.ptp(pen) < 1e-12  # delta = w(t)/2 + const
    assert face.width(0.1) == pytest.approx(0.27 + 0.002)
    assert face.width_rate(0.0) == pytest.approx(0.002 * 2.0 * math.pi / 0.4)


def test_hardware_preset_turns_every_effect_on() -> None:
    plain = make_scenario("plastic")
    hw = make_scenario("plastic", overrides={"plant.delay.cycles": "2", "preset": "hardware"})
    assert hw.preset == "hardware" and plain.preset == ""
    pp = hw.plant
    assert pp.delay.cycles == 2  # an explicit override wins over the preset, in any order
    assert pp.delay.jitter >= 1 and pp.delay.sensor_jitter >= 1
    assert pp.elastic.enabled and pp.ft_filter.enabled
    assert pp.obj.stiffness_amplitude > 0.0 and pp.obj.face_amplitude > 0.0
    changed = {key.split(".")[1] for key in PRESETS["hardware"]}
    assert changed == {"delay", "elastic", "ft_filter", "obj"}
    assert make_scenario("plastic", overrides={"preset": "none"}).plant == plain.plant
    with pytest.raises(NnvsicError, match="unknown preset 'lab'"):
        make_scenario("plastic", overrides={"preset": "lab"})


@pytest.mark.parametrize(("key", "value", "match"), [
    ("plant.delay.jitter", "-1", "plant.delay"),
    ("plant.delay.sensor_cycles", "-2", "plant.delay"),
    ("plant.elastic.stiffness", "[1e4, -1]", "stiffness must be > 0"),
    ("plant.elastic.damping_ratio", "-0.1", "damping_ratio"),
    ("plant.ft_filter.cutoff", "-5", "cutoff"),
    ("plant.ft_filter.cutoff", "nan", "cutoff"),
    ("plant.obj.stiffness_amplitude", "1", "stiffness_amplitude"),
    ("plant.obj.face_amplitude", "0.2", "amplitudes"),
    ("plant.obj.face_period", "0", "periods"),
    ("plant.servo.tau_scale2", "[1, -1]", "tau_scale2: every factor must be finite and >= 0"),
    ("plant.servo.tau_scale1", "nan", "tau_scale1: every factor must be finite"),
])
def test_effect_overrides_are_checked(key: str, value: str, match: str) -> None:
    with pytest.raises(NnvsicError, match=match):
        make_scenario("plastic", overrides={key: value})


@pytest.mark.parametrize(("setting", "message"), [
    ("preset=lab", "nnvsic: error: unknown preset 'lab' (known: none, hardware)"),
    ("plant.delay.jitter=-1",
     "nnvsic: error: plant.delay: cycles and jitters must be whole control periods from 0 "
     "to 3600"),
    ("plant.elastic.stiffness=[1e4,2e4]",
     "nnvsic: error: plant.elastic.stiffness: expected 1 or 9 values, got 2"),
    ("plant.servo.tau_scale1=[1,2]",
     "nnvsic: error: plant.servo.tau_scale1: expected 1 or 9 values, got 2"),
    ('plant.pushes=[[1,2,3,"roll"]]',
     "nnvsic: error: plant.pushes: push kind must be one of z, squeeze, twist, got 'roll'"),
])
def test_cli_refuses_a_bad_effect_in_one_line(setting: str, message: str,
                                              capsys: pytest.CaptureFixture[str],
                                              tmp_path: Path) -> None:
    from modelgen.cli import main

    out = tmp_path / "x"
    rc = main(["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
               "--duration", "0.1", "--no-plots", "--set", setting, "--out", str(out)])
    assert rc == 2
    assert capsys.readouterr().err.strip().splitlines() == [message]
    assert not out.exists()
