"""The MuJoCo plant: its model against ours, the ideal-settings cross-check, collisions, CLI.

Durations: the cross-check runs 20 s per case (the 10 s approach and release, then 10 s of
the circle: every method settles by then except VDIC, which never does), 16 cases on both
plants; every other MuJoCo run here is 0.3-3 s. About 80 s in all on an idle 2-core machine.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from modelgen.cli import main
from modelgen.config import DATA_DIR
from modelgen.contract import ControllerLike
from modelgen.cycle_layout import METHODS
from modelgen.errors import NnvsicError
from modelgen.experiments.campaign import Case, run_campaign
from modelgen.experiments.case import run_case
from modelgen.reference.sensor import SensorMount
from modelgen.sim.loop import configure_controller, make_controller
from modelgen.sim.plants.analytic import TrueArm
from modelgen.sim.plants.mujoco import MujocoPlant, require_mujoco
from modelgen.sim.scenarios import OBJECTS, T_START, Scenario, make_scenario
from modelgen.sim.trajectories import TRAJECTORIES
from modelgen.sim.world import ArmMismatch
from tests import tolerances as tol

IDEAL = {"plant.pushes": "[]", "plant.sensor.noise_force": "0",
         "plant.sensor.noise_torque": "0", "plant.sensor.bias1": "[0,0,0,0,0,0]",
         "plant.sensor.bias2": "[0,0,0,0,0,0]"}
"""The ideal settings of the cross-check: no pushes, no noise, no bias."""

CROSS_DURATION = 20.0


SQUEEZED_BY = 2.6
"""s: a GRASP at t = 0 has tared (0.2 s), closed the 2 cm stand-off (0.4 s) and ramped f_d
(0.5 s) well before this, on the plastic box (docs/runtime.md, "Lifecycle")."""


def _plant(ctrl: ControllerLike, scen: Scenario) -> MujocoPlant:
    cfg = ctrl.cfg
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    arms = ctrl.arms
    return MujocoPlant(cfg, arms, mounts, scen.plant, float(cfg.scene.dt),
                       (arms[0].q_rest, arms[1].q_rest), np.random.default_rng(0))


@pytest.fixture(scope="module")
def ctrl() -> ControllerLike:
    return make_controller("python", "nnvsic")


# -- the model -------------------------------------------------------------------------------
def test_tool_sites_match_the_true_kinematics(ctrl: ControllerLike) -> None:
    """MuJoCo's tool sites equal the analytic plant's true FK, mismatch included."""
    mis1 = ArmMismatch(base_xyz=(0.01, -0.02, 0.005), base_rpy=(0.01, 0.0, -0.02),
                       link_scale=1.02, joint_bias=(0.01,))
    mis2 = ArmMismatch(joint_bias=tuple(0.002 * k for k in range(9)))
    scen = make_scenario("plastic", overrides={})
    import dataclasses

    scen = dataclasses.replace(scen, plant=dataclasses.replace(scen.plant, mismatch1=mis1,
                                                               mismatch2=mis2))
    pl = _plant(ctrl, scen)
    import mujoco

    true = (TrueArm(ctrl.arms[0], mis1), TrueArm(ctrl.arms[1], mis2))
    rng = np.random.default_rng(3)
    for _ in range(5):
        qs = [arm.random_q(rng) for arm in ctrl.arms]
        for i in range(2):
            pl.data.qpos[pl._qadr[i]] = qs[i] + pl._bias[i]
        mujoco.mj_kinematics(pl.model, pl.data)
        enc = (np.array(pl.data.qpos[pl._qadr[0]]) - pl._bias[0],
               np.array(pl.data.qpos[pl._qadr[1]]) - pl._bias[1])
        for i in range(2):
            p, rot = true[i].tool_pose(enc[i])
            site = pl._site[i]
            assert np.max(np.abs(pl.data.site_xpos[site] - p)) < tol.MUJOCO_FK_ABS
            assert np.max(np.abs(pl.data.site_xmat[site].reshape(3, 3) - rot)) \
                < tol.MUJOCO_FK_ABS


def test_panda_scene_builds_with_its_meshes() -> None:
    """The Panda scene (STL collision meshes, locked fingers) compiles; its tool sites agree."""
    ctrl = make_controller("python", "nnvsic", DATA_DIR / "configs" / "panda.toml")
    pl = _plant(ctrl, make_scenario("plastic", pose0=tuple(ctrl.cfg.object.pose0)))
    assert pl.model.nmesh > 0
    for i, arm in enumerate(ctrl.arms):
        p, _ = TrueArm(arm, ArmMismatch()).tool_pose(arm.q_rest)
        assert np.max(np.abs(pl.p_T[i] - p)) < tol.MUJOCO_FK_ABS


def test_a_kinova_arm_with_collada_meshes_builds(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """Kinova's URDF has only .dae meshes, which MuJoCo cannot decode.

    Each collision becomes its mesh's bounding box, one warning line per link names it, and
    the tool sites still agree with the true kinematics.
    """
    from tests.conftest import ZOO, zoo_config_text

    kinova = next(r for r in ZOO if r.name == "kinova")
    cfg_path = tmp_path / "kinova.toml"
    cfg_path.write_text(zoo_config_text(kinova))
    ctrl = make_controller("python", "nnvsic", cfg_path)
    pl = _plant(ctrl, make_scenario("plastic", pose0=tuple(ctrl.cfg.object.pose0)))
    warned = [ln for ln in capsys.readouterr().err.splitlines() if "no MuJoCo decoder" in ln]
    assert warned and all(ln.startswith("nnvsic: warning: MuJoCo plant: link ") for ln in warned)
    assert all(".dae" in ln and "bounding box" in ln for ln in warned)
    import mujoco

    boxes = [g for g in range(pl.model.ngeom) if pl.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
             and pl.model.geom_size[g].max() > 0.01]
    assert len(boxes) >= len(warned) and pl.model.nmesh == 0
    for i, arm in enumerate(ctrl.arms):
        p, _ = TrueArm(arm, ArmMismatch()).tool_pose(arm.q_rest)
        assert np.max(np.abs(pl.p_T[i] - p)) < tol.MUJOCO_FK_ABS


def test_collada_bounds_follow_the_unit_and_the_node_matrix(tmp_path: Path) -> None:
    from modelgen.sim.plants.mujoco import _collada_box, readable_meshes

    dae = tmp_path / "m.dae"
    dae.write_text(
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema"><asset>'
        '<unit meter="0.001"/></asset><library_geometries><geometry id="g"><mesh>'
        '<source id="p"><float_array>0 0 0 100 200 300 -100 0 50</float_array></source>'
        '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices></mesh>'
        '</geometry></library_geometries><library_visual_scenes><visual_scene><node>'
        '<matrix>1 0 0 10 0 1 0 0 0 0 1 0 0 0 0 1</matrix><instance_geometry url="#g"/>'
        '</node></visual_scene></library_visual_scenes></COLLADA>')
    box = _collada_box(dae)
    assert box is not None
    assert np.allclose(box[0], [-0.09, 0.0, 0.0]) and np.allclose(box[1], [0.11, 0.2, 0.3])
    urdf = (f'<robot name="r"><link name="a"><collision><origin xyz="1 0 0" rpy="0 0 0"/>'
            f'<geometry><mesh filename="{dae}" scale="2 1 1"/></geometry></collision>'
            f'<visual><geometry><mesh filename="{dae}"/></geometry></visual></link></robot>')
    text, notes = readable_meshes(urdf)
    assert "<visual" not in text and 'size="0.4 0.2 0.3"' in text and 'xyz="1.02 0.1 0.15"' in text
    assert len(notes) == 1 and "link a" in notes[0]
    bad = urdf.replace(str(dae), str(tmp_path / "missing.dae"))
    text, notes = readable_meshes(bad)
    assert "<collision" not in text and "dropped" in notes[0]


def test_sensor_is_the_contact_wrench(ctrl: ControllerLike) -> None:
    """The load-compensated F/T reading equals the contact wrenches on the end effector."""
    scen = make_scenario("plastic", duration=SQUEEZED_BY, overrides=IDEAL)
    ctrl.reset()
    configure_controller(ctrl, scen)
    ctrl.command("grasp")  # tare at rest, approach, ramp: squeezing well before SQUEEZED_BY
    pl = _plant(ctrl, scen)
    peak = 0.0
    for k in range(int(round(SQUEEZED_BY / 0.005))):
        q1, q2 = pl.read_joints()
        w1, w2 = pl.read_sensors()
        r = ctrl.step(q1, q2, w1, w2, *scen.trajectory(k * 0.005), seq1=k + 1, seq2=k + 1)
        pl.command(r.q_cmd1, r.q_cmd2)
        pl.advance()
        for i in range(2):
            diff = pl.tool_wrench_world(i) - pl.contact_wrench_world(i)
            assert np.max(np.abs(diff)) < tol.MUJOCO_SENSOR_ABS
            peak = max(peak, float(np.linalg.norm(pl.contact_wrench_world(i)[:3])))
    assert peak > 30.0  # the check saw a squeeze, not only free motion


@pytest.mark.parametrize("obj", ["plastic", "balloon"])
def test_object_stiffness_is_k_e(obj: str) -> None:
    """At the end of the squeeze, normal force over the tool's depth into the face is k_e.

    The depth is geometric (w/2 + sigma_i (p_T - p_o) . y_O, the analytic plant's delta), so
    the contact's own compliance, in series with the plate's spring, is in it.
    """
    import pinocchio as pin

    res = run_case(obj, "circle", "nnvsic", duration=3.0 if obj == "plastic" else 8.0,
                   overrides={**IDEAL, "plant.obj.width_amplitude": "0"}, plant="mujoco")
    tr = res.trace
    k = len(tr["t"]) - 1
    rot = pin.rpy.rpyToMatrix(tr["obj_roll"][k], tr["obj_pitch"][k], tr["obj_yaw"][k])
    p_o = tr.columns("obj_", ("x", "y", "z"))[k]
    for i, sig in ((1, 1.0), (2, -1.0)):
        p_t = tr.columns(f"tool{i}_", ("x", "y", "z"))[k]
        depth = 0.5 * res.scenario.plant.obj.size[1] + sig * float((p_t - p_o) @ rot[:, 1])
        normal = tr[f"N{i}"][k]
        assert normal > 0.5 * res.scenario.f_d
        assert normal / depth == pytest.approx(res.scenario.plant.obj.stiffness,
                                               rel=tol.MUJOCO_STIFFNESS_REL)


def test_balloon_plates_breathe_with_the_width(ctrl: ControllerLike) -> None:
    """Away from the tools the plates' outer faces are w(t) apart."""
    scen = make_scenario("balloon")
    pl = _plant(ctrl, scen)
    m, d = pl.model, pl.data
    seen = []
    for _ in range(int(round(6.0 / 0.005))):  # the tools stay 5 mm short at rest
        pl.command(*pl.read_joints())
        pl.advance()
        if abs(pl.t % 1.0) < 1e-9 or abs(pl.t % 1.0 - 1.0) < 1e-9:
            geom = [m.geom(f"plate{i + 1}_geom").id for i in range(2)]
            y_o = np.array(d.xmat[pl._object_body]).reshape(3, 3)[:, 1]
            gap = float((d.geom_xpos[geom[1]] - d.geom_xpos[geom[0]]) @ y_o)
            gap += 2.0 * 0.5 * pl.settings.plate_thickness
            seen.append(gap - pl.width)
    assert len(seen) >= 5
    assert np.max(np.abs(seen)) < 2e-4  # the springs' static sag under 0.02 kg is 0.1 mm
    assert np.ptp([scen.plant.obj.width(t) for t in np.linspace(0, 20, 41)]) > 0.005


def test_servo_is_the_first_order_lag(ctrl: ControllerLike) -> None:
    """A 1 mrad step on the elbow follows 1 - exp(-t/tau) like the analytic servo.

    (Under the effort limit: a larger step saturates the torque and starts slower.)
    """
    scen = make_scenario("plastic", overrides={"plant.support.t_release": "inf"})
    pl = _plant(ctrl, scen)
    q1, q2 = pl.read_joints()
    target = q1.copy()
    target[3] += 0.001
    tau = scen.plant.servo.tau
    err = []
    for k in range(1, 21):
        pl.command(target, q2)
        pl.advance()
        moved = pl.read_joints()[0][3] - q1[3]
        err.append(moved / 0.001 - (1.0 - np.exp(-k * 0.005 / tau)))
    assert np.max(np.abs(err)) < tol.MUJOCO_SERVO_ABS
    assert np.max(np.abs(err[4:])) < tol.MUJOCO_SERVO_TAIL_ABS  # from 25 ms on


def test_servo_factor_slows_one_arm(ctrl: ControllerLike) -> None:
    """plant.servo.tau_scale2 = 2: arm 2's elbow follows a 1 mrad step with 2 tau.

    Arm 1's follows with tau: the factors reach MuJoCo's servos as in the analytic plant.
    """
    scen = make_scenario("plastic", overrides={"plant.support.t_release": "inf",
                                               "plant.servo.tau_scale2": "[2]"})
    pl = _plant(ctrl, scen)
    q1, q2 = pl.read_joints()
    t1, t2 = q1.copy(), q2.copy()
    t1[3] += 0.001
    t2[3] += 0.001
    tau = scen.plant.servo.tau
    err = []
    for k in range(1, 21):
        pl.command(t1, t2)
        pl.advance()
        now = pl.read_joints()
        for moved, tau_i in ((now[0][3] - q1[3], tau), (now[1][3] - q2[3], 2.0 * tau)):
            err.append(moved / 0.001 - (1.0 - np.exp(-k * 0.005 / tau_i)))
    assert np.max(np.abs(err)) < tol.MUJOCO_SERVO_ABS
    assert np.max(np.abs(err[8:])) < tol.MUJOCO_SERVO_TAIL_ABS


# -- the cross-check on the ideal settings ---------------------------------------------------
def _hold_rmse(res: object) -> float:
    tr = res.trace  # type: ignore[attr-defined]
    sel = tr["t"] >= T_START
    return float(np.sqrt(np.mean((res.scenario.f_d - tr["f_I"][sel]) ** 2)))  # type: ignore


def _close(a: float | None, b: float | None, floor: float = 0.0) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if max(abs(a), abs(b)) < floor:
        return True
    return abs(a - b) <= tol.MUJOCO_METRIC_REL * abs(a)


@pytest.mark.parametrize("obj", list(OBJECTS))
def test_cross_check_ideal_settings(obj: str) -> None:
    """Both plants agree on settling, overshoot, hold RMSE and the true squeeze, every method.

    Below 1 % of f_d a metric is under the resolution that matters (tests/tolerances.py): both
    plants must then be under it. A case that does not settle (VDIC's per-sample reading
    rode a limit cycle, docs/paper.md) has its true squeeze compared by its RMS error over the
    hold, not point by point, since two plants' cycles drift out of phase.
    """
    for method in METHODS:
        a, m = (run_case(obj, "circle", method, duration=CROSS_DURATION, overrides=IDEAL,
                         plant=p) for p in ("analytic", "mujoco"))
        f_d = a.scenario.f_d
        floor_pct = 100.0 * tol.MUJOCO_RESOLUTION_FRAC
        floor_n = tol.MUJOCO_RESOLUTION_FRAC * f_d
        where = f"{obj}/{method}"
        assert _close(a.metrics["settling_time_s"], m.metrics["settling_time_s"]), where
        assert _close(a.metrics["overshoot_pct"], m.metrics["overshoot_pct"], floor_pct), where
        assert _close(_hold_rmse(a), _hold_rmse(m), floor_n), where
        assert not a.metrics["dropped"] and not m.metrics["dropped"], where
        ta, tm = a.trace["f_true"], m.trace["f_true"]
        hold = a.trace["t"] >= T_START
        if a.metrics["settling_time_s"] is not None:
            after = a.trace["t"] >= a.metrics["settling_time_s"] + 1.0
            assert np.max(np.abs(ta - tm)[after]) < tol.MUJOCO_SQUEEZE_ABS, where
        else:
            ra = float(np.sqrt(np.mean((f_d - ta[hold]) ** 2)))
            rm = float(np.sqrt(np.mean((f_d - tm[hold]) ** 2)))
            assert _close(ra, rm), where


# -- collisions -----------------------------------------------------------------------------
def test_a_rest_pose_inside_the_object_collides() -> None:
    """Tools that start 4 cm inside a 0.34 m box pass through it in our plant, not in MuJoCo."""
    over = {**IDEAL}
    a = run_case("plastic", "circle", "nnvsic", duration=1.0, width=0.34, overrides=over)
    assert np.max(a.trace["f_true"]) == 0.0  # analytic: no contact, the tools are inside
    assert np.max(np.abs(a.trace["f_I"])) < 1e-6
    forces = []

    def watch(plant: object, k: int) -> None:
        forces.append(plant.object_contact_force())  # type: ignore[attr-defined]

    m = run_case("plastic", "circle", "nnvsic", duration=1.0, width=0.34, overrides=over,
                 plant="mujoco", observer=watch)
    assert max(forces) > 10.0  # MuJoCo: the arms hit the object's core
    assert np.max(np.abs(m.trace["f_I"])) > 1.0  # and the F/T sensors feel it


def test_arms_collide_with_each_other(ctrl: ControllerLike) -> None:
    """Tools driven through each other (the object out of the way) meet in MuJoCo."""
    import pinocchio as pin

    from modelgen.sim.plants.analytic import Plant

    scen = make_scenario("plastic", overrides={"plant.pose0": "[0.0, 0.0, 0.3, 0, 0, 0]"})
    pl = _plant(ctrl, scen)
    cfg, arms = ctrl.cfg, ctrl.arms
    ours = Plant(arms, (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1])), scen.plant,
                 0.005, (arms[0].q_rest, arms[1].q_rest), np.random.default_rng(0))
    # joint targets that move tool 1 by +0.25 m along y and tool 2 by -0.25 m: crossed
    targets = []
    for arm, sign in ((arms[0], 1.0), (arms[1], -1.0)):
        jac = np.asarray(pin.computeFrameJacobian(
            arm.model, arm.model.createData(), arm.pin_q(arm.q_rest), arm.tool_frame_id,
            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))[:3]
        targets.append(arm.q_rest + np.linalg.pinv(jac) @ np.array([0.0, sign * 0.25, 0.0]))
    hit = 0.0
    for _ in range(200):
        for plant in (pl, ours):
            plant.command(*targets)
            plant.advance()
        hit = max(hit, pl.arm_contact_force)
    assert hit > 10.0  # MuJoCo: the tools meet
    assert ours.p_T[1][1] < ours.p_T[0][1] - 0.15  # ours: they pass through each other
    apart = [float(np.linalg.norm(pl.p_T[i] - ours.p_T[i])) for i in range(2)]
    assert max(apart) > 0.02  # MuJoCo: a tool is held off from where ours went


# -- the closed loop, the command line -------------------------------------------------------
@pytest.mark.parametrize("trajectory", TRAJECTORIES)
def test_every_object_and_method_runs(trajectory: str) -> None:
    ctrls = {m: make_controller("c", m) for m in METHODS}
    for obj in OBJECTS:
        for method in METHODS:
            res = run_case(obj, trajectory, method, duration=0.3, plant="mujoco",
                           controller=ctrls[method])
            assert np.all(np.isfinite(res.trace.data)), (obj, method)
            assert res.plant == "mujoco"


def test_pushes_move_the_object() -> None:
    """A push is an applied force on the object: it sinks more than without."""
    base = {**IDEAL, "plant.support.t_release": "2.7"}  # squeezed by then (the grasp's timeline)
    runs = [run_case("plastic", "circle", "nnvsic", duration=4.2, plant="mujoco",
                     overrides={**base, "plant.pushes": p})
            for p in ("[]", "[[3.2, 0.6, -40.0]]")]
    dz = [float(np.min(r.trace["obj_z"][r.trace["t"] > 3.2])) for r in runs]
    assert dz[1] < dz[0] - 5e-4


def test_squeeze_and_twist_pushes_mean_the_same_on_both_plants() -> None:
    """Squeeze and twist pushes: the same on both plants.

    A push along y_O loads arm 2's face and unloads arm 1's by its value; a torque about y_O
    reaches the controller's external-wrench estimate f_e (its y torque) alike on both
    plants, and leaves the normal forces alone.

    At 3.3 s, 0.5 s into a 2 s push of 20 N (its value then 10 N) or 1 N m.
    """
    base = {**IDEAL, "plant.support.t_release": "2.7"}
    twist = {}
    for plant in ("analytic", "mujoco"):
        runs = {kind: run_case("plastic", "circle", "nnvsic", duration=3.4, plant=plant,
                               overrides={**base, "plant.pushes": pushes}).trace
                for kind, pushes in (("none", "[]"),
                                     ("squeeze", '[[2.8, 2.0, 20.0, "squeeze"]]'),
                                     ("twist", '[[2.8, 2.0, 1.0, "twist"]]'))}
        k = int(np.searchsorted(runs["none"]["t"], 3.3))
        change = {(kind, col): float(runs[kind][col][k] - runs["none"][col][k])
                  for kind in ("squeeze", "twist") for col in ("N1", "N2", "fe_ty")}
        assert change["squeeze", "N2"] - change["squeeze", "N1"] == pytest.approx(10.0,
                                                                                rel=0.15)
        assert abs(change["twist", "N2"] - change["twist", "N1"]) < 0.5
        twist[plant] = change["twist", "fe_ty"]
    assert twist["analytic"] > 0.2
    assert twist["mujoco"] == pytest.approx(twist["analytic"], rel=0.05)


def test_object_centre_of_mass_is_its_centre(ctrl: ControllerLike) -> None:
    """The core's and each plate's centre of mass sit at their body's origin.

    (MuJoCo 4.0.1 gives an explicit inertial without ipos the body's pos: the core's centre
    of mass was 0.885 m above the object's centre, an inverted pendulum on the grips.)
    """
    pl = _plant(ctrl, make_scenario("plastic", overrides={}))
    m, d = pl.model, pl.data
    for name in ("object", "plate1", "plate2"):
        b = m.body(name).id
        np.testing.assert_allclose(d.xipos[b], d.xpos[b], atol=1e-12)
    b = m.body("object").id
    np.testing.assert_allclose(d.subtree_com[b], d.xpos[b], atol=1e-9)


def test_squeeze_push_changes_the_true_squeeze_as_on_the_analytic_plant() -> None:
    """A 20 N push along y_O on the held plastic box barely moves the true squeeze.

    Under 0.5 N on both plants (bench/push_coupling.py: 0.004 N analytic, 0.008 N MuJoCo),
    and the box does not roll. With the core's centre of mass 0.885 m too high the box
    rolled by 0.29 rad in the grips and the squeeze rose by 79 N on MuJoCo.
    """
    for plant in ("analytic", "mujoco"):
        runs = [run_case("plastic", "circle", "nnvsic", duration=8.5, seed=1, plant=plant,
                         overrides={"plant.pushes": pushes}).trace
                for pushes in ("[]", '[[6.0, 2.0, 20.0, "squeeze"]]')]
        window = runs[0]["t"] >= 6.0
        change = runs[1]["f_true"][window] - runs[0]["f_true"][window]
        assert np.max(np.abs(change)) < 0.5, plant
        assert np.max(np.abs(runs[1]["obj_roll"] - runs[0]["obj_roll"])) < 0.01, plant


def test_release_at_t_release_drops_an_unsqueezed_object() -> None:
    res = run_case("plastic", "circle", "nnvsic", duration=1.5, force=0.0, plant="mujoco",
                   overrides={**IDEAL, "plant.support.t_release": "0.5",
                              "plant.support.release_force": "1e9"})
    assert res.metrics["release_time_s"] == pytest.approx(0.5, abs=0.01)
    z = res.trace["obj_z"]
    assert z[-1] < z[0] - 0.3  # about g t^2 / 2 = 1.2 m of fall, stopped by the floor


def test_cli_simulate_mujoco_and_render(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "case"
    rc = main(["simulate", "--object", "sponge", "--trajectory", "circle", "--method",
               "nnvsic", "--plant", "mujoco", "--duration", "0.3", "--render",
               "--render-every", "0.1", "--no-plots", "--out", str(out)])
    assert rc == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["plant"] == "mujoco" and "settling_time_s" in doc
    frames = sorted((out / "frames").glob("frame_*.png"))
    assert len(frames) == 4  # t = 0.005 s (the first period), 0.1, 0.2, 0.3 s
    from PIL import Image

    img = np.asarray(Image.open(frames[-1]).convert("RGB"), dtype=float)
    assert img.shape == (480, 640, 3)
    assert img.std() > 20.0  # a scene, not a blank frame
    gif = Image.open(out / "case.gif")
    assert getattr(gif, "n_frames", 1) == 4
    assert "mujoco plant" in capsys.readouterr().out


def _error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = int(exc.code or 0)
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("nnvsic: error:")
    return lines[0]


def test_cli_user_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                         monkeypatch: pytest.MonkeyPatch) -> None:
    base = ["simulate", "--object", "plastic", "--trajectory", "circle", "--method", "cic",
            "--duration", "0.05", "--out", str(tmp_path / "x")]
    assert "--render needs --plant mujoco" in _error_line(capsys, [*base, "--render"])
    assert "--render-every" in _error_line(capsys, [*base, "--plant", "mujoco", "--render",
                                                    "--render-every", "0"])
    monkeypatch.setitem(sys.modules, "mujoco", None)  # as if not installed
    with pytest.raises(NnvsicError, match="optional dependency"):
        require_mujoco()
    line = _error_line(capsys, [*base, "--plant", "mujoco"])
    assert "pip install 'modelgen[mujoco]'" in line
    line = _error_line(capsys, ["campaign", "--out", str(tmp_path / "c"), "--plant", "mujoco",
                                "--objects", "plastic", "--methods", "cic"])
    assert "optional dependency" in line
    assert not (tmp_path / "x").exists() and not (tmp_path / "c").exists()


def test_campaign_on_mujoco(tmp_path: Path) -> None:
    out = tmp_path / "camp"
    run_campaign(out, duration=0.5, jobs=1, plant="mujoco", progress=False,
                 cases=[Case("cardboard", "circle", "nnvsic")])
    doc = json.loads((out / "results.json").read_text())
    assert doc["plant"] == "mujoco"
    assert "`mujoco` plant" in (out / "table.md").read_text()



def test_plant_compare_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from modelgen.experiments import plant_compare

    def doc(plant: str, settle: float | None, wall: float) -> dict[str, object]:
        m = {"settling_time_s": settle, "steady_state_error_N": 0.1, "overshoot_pct": 2.0,
             "iae_Ns": 50.0, "rmse_N": 4.0, "rmse_true_N": 4.1, "dropped": False}
        return {"plant": plant, "backend": "c", "jobs": 2, "wall_time_s": wall,
                "cases": [{"object": "plastic", "trajectory": "circle", "label": "cic",
                           "metrics": m}]}

    text = plant_compare.compare_markdown(doc("analytic", 1.5, 600.0), doc("mujoco", None, 300))
    assert "| plastic | circle | cic | 1.50 / — |" in text
    assert "600 s (`analytic`, 2 jobs), 300 s (`mujoco`, 2 jobs)" in text
    assert plant_compare.main([str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 2
    assert capsys.readouterr().err.startswith("nnvsic: error: cannot read")


def test_sensor_reading_is_the_analytic_plants(ctrl: ControllerLike) -> None:
    """Bias, noise and conversion into a turned, offset, sign -1 sensor: our plant's reading.

    The same wrench, tool orientation and random stream give the same bits.
    """
    import dataclasses

    from modelgen.config import Placement
    from modelgen.sim.plants.analytic import Plant

    cfg, arms = ctrl.cfg, ctrl.arms
    sec = dataclasses.replace(cfg.arms[0], ft_frame=Placement(xyz=(0.01, -0.02, 0.03),
                                                              rpy=(0.3, -0.2, 1.1)),
                              ft_sign=-1.0)
    mounts = (SensorMount(sec), SensorMount(cfg.arms[1]))
    scen = make_scenario("plastic")  # the campaign's noise and bias
    q0 = (arms[0].q_rest, arms[1].q_rest)
    mj_plant = MujocoPlant(cfg, arms, mounts, scen.plant, 0.005, q0, np.random.default_rng(7))
    ours = Plant(arms, mounts, scen.plant, 0.005, q0, np.random.default_rng(7))
    rng = np.random.default_rng(1)
    for _ in range(3):
        for i in range(2):
            w = rng.normal(size=6) * 10.0
            rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
            rot *= np.sign(np.linalg.det(rot))
            mj_plant.wrench[i], ours.wrench[i] = w.copy(), w.copy()
            mj_plant.R_T[i], ours.R_T[i] = rot.copy(), rot.copy()
        for a, b in zip(mj_plant.read_sensors(), ours.read_sensors(), strict=True):
            assert np.array_equal(a, b)
    noiseless = dataclasses.replace(scen.plant, sensor=dataclasses.replace(
        scen.plant.sensor, noise_force=0.0, noise_torque=0.0))
    clean = MujocoPlant(cfg, arms, mounts, noiseless, 0.005, q0, np.random.default_rng(7))
    clean.wrench[0] = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    back = mounts[0].to_world(clean.read_sensors()[0] - np.array(scen.plant.sensor.bias1),
                              clean.R_T[0])
    assert np.max(np.abs(back - clean.wrench[0])) < 1e-12


# -- the effects of real hardware on MuJoCo (docs/simulation.md, "The effects on MuJoCo") ----
def _replay(ctrl: ControllerLike, overrides: dict[str, str],
            commands: Sequence[tuple[npt.ArrayLike, npt.ArrayLike]]
            ) -> tuple[list[np.ndarray], list[np.ndarray], MujocoPlant]:
    """Drive a MuJoCo plant with given commands; its readings and joints per period."""
    scen = make_scenario("plastic", overrides=overrides)
    pl = _plant(ctrl, scen)
    readings, joints = [], []
    for q1, q2 in commands:
        w1, w2 = pl.read_sensors()
        readings.append(np.concatenate([w1, w2]))
        joints.append(np.concatenate(pl.read_joints()))
        pl.command(q1, q2)
        pl.advance()
    return readings, joints, pl


_SQUEEZE: list[tuple[np.ndarray, np.ndarray]] = []


def _squeeze_commands(ctrl: ControllerLike) -> list[tuple[np.ndarray, np.ndarray]]:
    """The controller's commands of the first SQUEEZED_BY s of a plastic-box case on MuJoCo.

    The grasp (tare at rest, approach, ramp) and the squeeze, recorded once, to replay open
    loop.
    """
    if not _SQUEEZE:
        scen = make_scenario("plastic", duration=SQUEEZED_BY, overrides=IDEAL)
        ctrl.reset()
        configure_controller(ctrl, scen)
        ctrl.command("grasp")
        pl = _plant(ctrl, scen)
        for k in range(int(round(SQUEEZED_BY / 0.005))):
            q1, q2 = pl.read_joints()
            w1, w2 = pl.read_sensors()
            r = ctrl.step(q1, q2, w1, w2, *scen.trajectory(k * 0.005), seq1=k + 1, seq2=k + 1)
            _SQUEEZE.append((np.array(r.q_cmd1), np.array(r.q_cmd2)))
            pl.command(r.q_cmd1, r.q_cmd2)
            pl.advance()
    return list(_SQUEEZE)


def test_mujoco_delays_readings_and_commands_as_the_links_say(ctrl: ControllerLike) -> None:
    """A sensor delay of 2 periods shifts the readings by 2; a command delay of 1, the joints.

    The servos hold the rest posture until the first command arrives.
    """
    cmds = _squeeze_commands(ctrl)
    quiet = {"plant.sensor.noise_force": "0", "plant.sensor.noise_torque": "0"}
    r0, j0, _ = _replay(ctrl, quiet, cmds)
    r2, _, _ = _replay(ctrl, {**quiet, "plant.delay.sensor_cycles": "2"}, cmds)
    _, j1, _ = _replay(ctrl, {**quiet, "plant.delay.cycles": "1"}, cmds)
    q0 = (np.array(ctrl.arms[0].q_rest, float), np.array(ctrl.arms[1].q_rest, float))
    _, jref, _ = _replay(ctrl, quiet, [q0, *cmds[:-1]])
    assert np.abs(np.array(r0)[:, :3]).max() > 10.0  # the replay squeezes the object
    np.testing.assert_array_equal(np.array(r2[2:]), np.array(r0[:-2]))
    np.testing.assert_allclose(np.array(j1), np.array(jref), rtol=0, atol=1e-12)
    assert np.abs(np.array(j1) - np.array(j0)).max() > 1e-6  # the delay changed something


def test_mujoco_jitter_is_the_analytic_plants(ctrl: ControllerLike) -> None:
    """With jitter, both plants draw it from the same child of the seed's Generator."""
    from modelgen.sim.plants.analytic import Plant

    scen = make_scenario("plastic", overrides={"plant.delay.jitter": "2",
                                                "plant.delay.sensor_jitter": "2"})
    pl = _plant(ctrl, scen)
    cfg = ctrl.cfg
    mounts = (SensorMount(cfg.arms[0]), SensorMount(cfg.arms[1]))
    ref = Plant(ctrl.arms, mounts, scen.plant, float(cfg.scene.dt),
                (ctrl.arms[0].q_rest, ctrl.arms[1].q_rest), np.random.default_rng(0))
    for q1, q2 in _squeeze_commands(ctrl)[:20]:
        pl.read_sensors()
        ref.read_sensors()
        pl.command(q1, q2)
        ref.command(q1, q2)
    a, b = pl._links.snapshot(), ref._links.snapshot()
    for name in ("cmd_link1_jit", "cmd_link2_jit", "sensor_link1_jit", "sensor_link2_jit"):
        np.testing.assert_array_equal(a[name], b[name])
    assert any(np.any(a[n] > 0) for n in a if n.endswith("_jit"))


def test_mujoco_sensor_filter_runs_at_the_physics_step(ctrl: ControllerLike,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """With a 5 Hz sensor filter each reading is the filter, stepped every 1 ms, of the wrench.

    The wrench in the sensor frame that the unfiltered plant reads: the filter does not touch
    the physics, so the two replays see the same wrenches.
    """
    from modelgen.sim.plants import effects

    cmds = _squeeze_commands(ctrl)
    quiet = {"plant.sensor.noise_force": "0", "plant.sensor.noise_torque": "0",
             "plant.sensor.bias1": "[0,0,0,0,0,0]", "plant.sensor.bias2": "[0,0,0,0,0,0]"}
    raw, _, _ = _replay(ctrl, quiet, cmds)
    inputs: list[np.ndarray] = []
    update = effects.SensorFilter.update

    def logged(self: effects.SensorFilter, x: npt.ArrayLike) -> np.ndarray:
        inputs.append(np.array(x, dtype=float))
        return update(self, x)

    monkeypatch.setattr(effects.SensorFilter, "update", logged)
    filt, _, pl = _replay(ctrl, {**quiet, "plant.ft_filter.cutoff": "5"}, cmds)
    n_sub = pl.n_sub
    per = np.array(inputs).reshape(len(cmds), n_sub, 2, 6)  # period, step, sensor, wrench
    # the last physics step of period k is what the unfiltered plant reads at period k + 1
    np.testing.assert_allclose(per[:-1, -1].reshape(-1, 12), np.array(raw[1:]), rtol=0,
                               atol=1e-9)
    beta = effects.lag_factor(5.0, pl.settings.timestep)
    y = np.array(raw[0]).reshape(2, 6)
    for k in range(1, len(cmds)):
        for step in range(n_sub):
            y = y + beta * (per[k - 1, step] - y)
        np.testing.assert_allclose(np.array(filt[k]), y.reshape(-1), rtol=0, atol=1e-9)
    f_raw = np.linalg.norm(np.array(raw)[:, :3], axis=1).max()
    assert f_raw > 10.0  # the replay squeezed: the filter had something to lag
    assert np.abs(np.array(filt) - np.array(raw)).max() > 1.0


def test_mujoco_contact_varies_along_the_path(ctrl: ControllerLike) -> None:
    """k_e(t) and the face variation reach the plates' springs."""
    scen = make_scenario("plastic", overrides={"plant.obj.stiffness_amplitude": "0.2",
                                                "plant.obj.stiffness_period": "2",
                                                "plant.obj.face_amplitude": "0.002",
                                                "plant.obj.face_period": "2"})
    pl = _plant(ctrl, scen)
    ob = scen.plant.obj
    for _ in range(100):  # 0.5 s: a quarter period, sin = 1
        pl.command(*pl.read_joints())
        pl.advance()
    jid = pl._plate_jid
    np.testing.assert_allclose(pl.model.jnt_stiffness[jid], ob.stiffness_at(pl.t), rtol=1e-12)
    assert ob.stiffness_at(pl.t) > 1.19 * ob.stiffness
    rest = pl.model.qpos_spring[pl._plate_qadr]
    np.testing.assert_allclose(pl._spring0 - rest, 0.5 * (ob.width(pl.t) - ob.size[1]),
                               rtol=0, atol=1e-15)


def test_mujoco_refuses_elastic_joints(ctrl: ControllerLike) -> None:
    scen = make_scenario("plastic", overrides={"plant.elastic.stiffness": "[1e4]"})
    with pytest.raises(NnvsicError, match="analytic plant only"):
        _plant(ctrl, scen)
