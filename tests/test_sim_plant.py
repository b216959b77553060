"""The simulated plant: support, grip, springs, sensors, servos and its own kinematics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from modelgen.config import SceneConfig, load_config
from modelgen.reference.kinematics import ToolKinematics
from modelgen.reference.sensor import SensorMount
from modelgen.robots import ArmModel, build_scene
from modelgen.sim.plant import (
    ArmMismatch,
    ObjectParams,
    Plant,
    PlantParams,
    Push,
    SensorParams,
    ServoParams,
    SupportParams,
    TrueArm,
    push_force,
)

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


def test_a_tool_deep_inside_has_passed_through(
        scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """A new contact starts only near the surface: 2 cm deep is no contact, unless allowed."""
    sup = SupportParams(t_release=math.inf, release_force=math.inf)
    deep = _plant(scene, PlantParams(obj=_box(0.30), sensor=QUIET, support=sup))
    assert deep.normal == [0.0, 0.0]
    allowed = _plant(scene, PlantParams(obj=_box(0.30, entry_depth=0.05), sensor=QUIET,
                                        support=sup))
    assert allowed.normal[0] == pytest.approx(4000.0 * 0.02, rel=1e-3)
