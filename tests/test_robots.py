"""Robot models of public robots: locked joints, tool frames, the reach bound and the q order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from modelgen.cli import main
from modelgen.config import DATA_DIR, load_config, resolve_urdf
from modelgen.errors import ConfigError
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import ArmModel, build_scene, first_joint_origin
from tests.conftest import TESTS_DIR

SO100 = "example-robot-data:so_arm_description/urdf/so100.urdf"
SO101 = "example-robot-data:so_arm_description/urdf/so101.urdf"
PR2 = "example-robot-data:pr2_description/urdf/pr2.urdf"
RP_ARM = str(TESTS_DIR / "data" / "rp_arm.urdf")
TREE = str(TESTS_DIR / "data" / "tree_order.urdf")
N_REACH_SAMPLES = 2000
"""Random postures, then hill-climbing steps, of the search for the farthest tool point."""


def _scene(urdf: str, tool: str, *, locked: str = "{}", q_rest: str = "", y: float = 0.3,
           z: float = 0.6, pose0: str = "[0.0, 0.0, 0.7, 0.0, 0.0, 0.0]",
           width: float = 0.1) -> str:
    """A two-arm scene of one URDF, bases at y = -+y facing each other."""
    out = []
    for k, sign, yaw in ((1, -1.0, 1.5707963267948966), (2, 1.0, -1.5707963267948966)):
        out += [f"[arm{k}]", f'urdf = "{urdf}"', f'tool_frame = "{tool}"',
                f"base = {{ xyz = [0.0, {sign * y}, {z}], rpy = [0.0, 0.0, {yaw}] }}",
                f"locked_joints = {locked}"]
        if q_rest:
            out.append(f"q_rest = {q_rest}")
        out.append("")
    out += ["[object]", f"pose0 = {pose0}", f"width_estimate = {width}", ""]
    return "\n".join(out)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _old_bound(arm: ArmModel) -> float:
    """The reach bound before prismatic travel was counted: segment lengths only."""
    model = arm.model
    tool = model.frames[arm.tool_frame_id]
    chain = [j for j in model.supports[tool.parentJoint] if j != 0]
    return float(sum(np.linalg.norm(model.jointPlacements[j].translation) for j in chain[1:])
                 + np.linalg.norm(tool.placement.translation))


def _farthest(arm: ArmModel, seed: int) -> tuple[np.ndarray, float]:
    """The posture farthest from the first joint's origin that a search finds, and its distance.

    Random postures with every prismatic joint at its far end, then a random hill climb from
    the best of them: an estimate of the true reach from below (m).
    """
    kin = ToolKinematics(arm)
    rng = np.random.default_rng(seed)
    origin = first_joint_origin(arm)
    prism = np.array([j.kind == "prismatic" for j in arm.joints])
    far = np.where(np.abs(arm.upper) >= np.abs(arm.lower), arm.upper, arm.lower)
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi)

    def dist(q: np.ndarray) -> float:
        return float(np.linalg.norm(kin(q)[0] - origin))

    best_q, best = arm.q_rest, -1.0
    for _ in range(N_REACH_SAMPLES):
        q = np.where(prism, far, arm.random_q(rng))
        d = dist(q)
        if d > best:
            best_q, best = q, d
    for _ in range(N_REACH_SAMPLES):
        q = np.where(prism, far, np.clip(best_q + rng.normal(0.0, 0.05, arm.n), lo, hi))
        d = dist(q)
        if d > best:
            best_q, best = q, d
    return best_q, best


def test_locking_a_joint_that_shares_its_name_with_a_link(tmp_path: Path) -> None:
    """SO-100's joint 'gripper' and link 'gripper': locked, generate works (no traceback)."""
    cfg_path = _write(tmp_path, "so100.toml", _scene(
        SO100, "gripper", locked="{ gripper = 0.3 }", q_rest="[0.0, 0.0, 0.0, 0.0, 0.0]",
        y=0.25, pose0="[0.0, 0.0, 0.75, 0.0, 0.0, 0.0]"))
    arms = build_scene(load_config(cfg_path))
    assert arms[0].joint_names == ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex",
                                   "wrist_roll")
    tool = arms[0].model.frames[arms[0].tool_frame_id]
    body = arms[0].model.frames[tool.parentFrame]
    assert body.name == "gripper" and body.type == pin.FrameType.BODY  # the link, not the joint
    assert main(["generate", "--config", str(cfg_path), "--out", str(tmp_path / "gen")]) == 0
    assert (tmp_path / "gen" / "nnvsic_casadi.c").is_file()


def test_locking_a_continuous_joint(tmp_path: Path) -> None:
    """A continuous joint locked at 0.7 rad: the reduced arm moves as the full one with j4 = 0.7.

    (PR2's forearm and wrist rolls are continuous: locking the other arm needs this.)
    """
    mixed = str(TESTS_DIR / "data" / "mixed_joints.urdf")
    cfg = load_config(_write(tmp_path, "m.toml", _scene(
        mixed, "flange", locked="{ j4 = 0.7 }", q_rest="[0.1, 0.2, 0.05, 0.03, 0.4]", y=0.5,
        z=0.3)))
    arm = build_scene(cfg)[0]
    assert arm.joint_names == ("j1", "j2", "j3", "j5", "j6")
    free = load_config(_write(tmp_path, "f.toml", _scene(
        mixed, "flange", q_rest="[0.1, 0.2, 0.05, 0.7, 0.03, 0.4]", y=0.5, z=0.3)))
    full = build_scene(free)[0]
    p, rot, _ = ToolKinematics(arm)(arm.q_rest)
    p_full, rot_full, _ = ToolKinematics(full)(full.q_rest)
    assert np.allclose(p, p_full, atol=1e-12) and np.allclose(rot, rot_full, atol=1e-12)
    pr2 = build_scene(load_config(_write(tmp_path, "pr2.toml", _pr2_scene(0.1))))[0]
    assert "l_forearm_roll_joint" not in pr2.joint_names


def test_tool_frame_on_the_root_is_refused(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    """A tool frame that no joint moves is one line and exit 2, not an IndexError."""
    cfg_path = _write(tmp_path, "root.toml", _scene(
        SO100, "base", locked="{ gripper = 0.0 }", q_rest="[0.0, 0.0, 0.0, 0.0, 0.0]", y=0.25))
    with pytest.raises(ConfigError, match=r"\[arm1\] tool_frame: 'base' is fixed to the root"):
        build_scene(load_config(cfg_path))
    assert main(["generate", "--config", str(cfg_path), "--out", str(tmp_path / "gen")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nnvsic: error: root.toml [arm1] tool_frame")
    assert not (tmp_path / "gen").exists()


def _pr2_scene(torso: float, pose0: str = "[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]") -> str:
    """PR2 as one arm: the torso lift and the right arm; every other joint locked."""
    path = resolve_urdf(PR2, DATA_DIR, "pr2")
    full = pin.buildModelFromUrdf(str(path))
    keep = {"torso_lift_joint", "r_shoulder_pan_joint", "r_shoulder_lift_joint",
            "r_upper_arm_roll_joint", "r_elbow_flex_joint", "r_forearm_roll_joint",
            "r_wrist_flex_joint", "r_wrist_roll_joint"}
    locked = "{ " + ", ".join(f"{n} = 0.0" for n in full.names[1:] if n not in keep) + " }"
    q_rest = f"[{torso}, 0.0, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0]"
    return _scene(PR2, "r_gripper_tool_frame", locked=locked, q_rest=q_rest, y=1.0, z=0.0,
                  pose0=pose0, width=0.2)


@pytest.mark.parametrize("robot", ["pr2", "rp_arm", "mixed"])
def test_reach_bound_counts_prismatic_travel(robot: str, tmp_path: Path) -> None:
    """A grasp point reached only with the prismatic joints extended is accepted.

    The point is the tool point of the farthest posture a search finds (so it is reachable),
    with every prismatic joint at its far end: farther from the first joint than the old bound
    (segment lengths only) and, as the bound must be, no farther than the new one.
    """
    if robot == "pr2":
        text = _pr2_scene(0.0)
    elif robot == "rp_arm":
        text = _scene(RP_ARM, "flange", q_rest="[0.0, 0.0, 0.0]", y=0.6, z=0.3)
    else:
        text = _scene(str(TESTS_DIR / "data" / "mixed_joints.urdf"), "flange",
                      q_rest="[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]", y=0.5, z=0.3)
    cfg = load_config(_write(tmp_path, "a.toml", text))
    arm = build_scene(cfg)[0]
    q_far, dist = _farthest(arm, seed=3)
    assert _old_bound(arm) < dist <= arm.reach, (_old_bound(arm), dist, arm.reach)
    p_far = ToolKinematics(arm)(q_far)[0]
    # The scene whose initial grasp point of arm 1 is p_far (arm 2: a copy of arm 1 moved
    # by the object's width, so that its grasp point is as far): refused before, accepted now.
    half = 0.5 * cfg.object.width_estimate
    pose0 = f"[{p_far[0]}, {p_far[1] + half}, {p_far[2]}, 0.0, 0.0, 0.0]"
    if robot == "pr2":
        moved = _pr2_scene(0.0, pose0)
    else:
        moved = text.replace("pose0 = [0.0, 0.0, 0.7, 0.0, 0.0, 0.0]", f"pose0 = {pose0}")
    b1 = cfg.arms[0].base
    twin = (f"base = {{ xyz = [{b1.xyz[0]}, {b1.xyz[1] + 2 * half}, {b1.xyz[2]}], "
            f"rpy = [{b1.rpy[0]}, {b1.rpy[1]}, {b1.rpy[2]}] }}")
    head, tail = moved.split("[arm2]")
    tail = "\n".join(twin if ln.startswith("base =") else ln for ln in tail.split("\n"))
    arms = build_scene(load_config(_write(tmp_path, "far.toml", head + "[arm2]" + tail)))
    assert arms[0].reach == pytest.approx(arm.reach)


def test_q_is_in_depth_first_order(tmp_path: Path) -> None:
    """Q follows Pinocchio's depth-first order, not the file's (wrist, side, elbow, shoulder)."""
    cfg_path = _write(tmp_path, "tree.toml", _scene(TREE, "tip", q_rest="[0.1, 0.2, 0.3, 0.4]",
                                                     y=0.4, z=0.5))
    arm = build_scene(load_config(cfg_path))[0]
    assert arm.joint_names == ("shoulder", "elbow", "wrist", "side")
    qp = arm.pin_q(arm.q_rest)
    for name, value in zip(arm.joint_names, arm.q_rest, strict=True):
        assert qp[arm.model.joints[arm.model.getJointId(name)].idx_q] == value
    bad = _write(tmp_path, "bad.toml", _scene(TREE, "tip", q_rest="[0.1, 0.2]", y=0.4, z=0.5))
    with pytest.raises(ConfigError, match="joints in this order: shoulder, elbow, wrist, side"):
        build_scene(load_config(bad))
    doc = (Path(__file__).resolve().parents[1] / "docs" / "config.md").read_text()
    assert "depth-first order" in doc


def test_poses_of_a_custom_config(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`nnvsic poses --config` builds the scene's library and names q's order (SO-101).

    SO-101's URDF lists its joints from the gripper down to the shoulder; q starts at the
    shoulder.
    """
    cfg_path = _write(tmp_path, "so101.toml", _scene(
        SO101, "gripper_frame_link", locked="{ gripper = 0.0 }",
        q_rest="[0.1, -0.2, 0.3, -0.4, 0.5]", y=0.25, pose0="[0.0, 0.0, 0.75, 0.0, 0.0, 0.0]"))
    assert main(["poses", "--config", str(cfg_path)]) == 0
    out = capsys.readouterr().out
    order = "shoulder_pan, shoulder_lift, elbow_flex, wrist_flex, wrist_roll"
    assert out.count(f"q in Pinocchio's depth-first order: {order}") == 2
    assert "|C - Pinocchio|" in out and "make generate build" not in out


# --- the F/T sensor placed by a URDF frame's name ----------------------------------------------

TIAGO_ARM = ("[arm{k}]\n"
             'urdf = "example-robot-data:tiago_description/robots/tiago_no_hand.urdf"\n'
             'tool_frame = "arm_tool_link"\n'
             "base = {{ xyz = [0.3, {y}, 0.0], rpy = [0.0, 0.0, {yaw}] }}\n"
             "tool_offset = {{ xyz = [0.01, 0.0, 0.05], rpy = [0.0, 0.0, 0.3] }}\n"
             "locked_joints = {{ head_1_joint = 0.0, head_2_joint = 0.0, "
             "wheel_left_joint = 0.0, wheel_right_joint = 0.0 }}\n"
             "{ft}\n")


def _tiago(tmp_path: Path, ft1: str, ft2: str = "") -> Path:
    text = (TIAGO_ARM.format(k=1, y=-0.6, yaw=1.5707963267948966, ft=ft1)
            + TIAGO_ARM.format(k=2, y=0.6, yaw=-1.5707963267948966, ft=ft2)
            + "[object]\npose0 = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]\nwidth_estimate = 0.2\n")
    path = tmp_path / "tiago.toml"
    path.write_text(text)
    return path


def test_ft_frame_names_a_urdf_frame(tmp_path: Path) -> None:
    """``ft_frame = "wrist_ft_link"`` is that frame's placement in T_i (tool offset included).

    A table with ``frame`` places S_i by xyz and rpy in the named frame.
    """
    from modelgen.cycle_layout import runtime_params
    from modelgen.reference.sensor import SensorMount

    offset = "{ frame = \"wrist_ft_link\", xyz = [0.0, 0.0, 0.02], rpy = [0.0, 0.0, 1.0] }"
    cfg = load_config(_tiago(tmp_path, 'ft_frame = "wrist_ft_link"', f"ft_frame = {offset}"))
    arms = build_scene(cfg, require_rest=False)
    rng = np.random.default_rng(4)
    for arm, extra in zip(arms, (pin.SE3.Identity(),
                                 pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 1.0),
                                         np.array([0.0, 0.0, 0.02]))), strict=True):
        data = arm.model.createData()
        q = np.clip(arm.random_q(rng), arm.lower, arm.upper)
        pin.framesForwardKinematics(arm.model, data, q)
        o_t = data.oMf[arm.tool_frame_id]
        o_f = data.oMf[arm.model.getFrameId("wrist_ft_link")]
        want = o_t.inverse() * o_f * extra
        ft = arm.ft_frame
        assert ft.frame == ""
        np.testing.assert_allclose(ft.xyz, want.translation, atol=1e-12)
        np.testing.assert_allclose(pin.rpy.rpyToMatrix(*ft.rpy), want.rotation, atol=1e-12)
        assert np.linalg.norm(want.translation) > 0.05  # not the identity: the offset counts
    rp = runtime_params(cfg, arms)
    for i, arm in enumerate(arms):
        rot, p_ts, _ = rp.sensors[i]
        np.testing.assert_allclose(p_ts, arm.ft_frame.xyz, atol=0.0)
        np.testing.assert_allclose(rot.reshape(3, 3, order="F"),
                                   pin.rpy.rpyToMatrix(*arm.ft_frame.rpy), atol=0.0)
        mount = SensorMount(cfg.arms[i], arm.ft_frame)
        np.testing.assert_allclose(mount.p_ts, arm.ft_frame.xyz, atol=0.0)
    with pytest.raises(ValueError, match="resolved placement"):
        SensorMount(cfg.arms[0])


@pytest.mark.parametrize(("ft", "msg"), [
    ('ft_frame = "no_such_link"', "'no_such_link' is not a frame of tiago_no_hand.urdf"),
    ('ft_frame = "arm_3_link"', "does not move with the tool frame 'arm_tool_link'"),
    ('ft_frame = { frame = "" }', "expected the name of a frame"),
    ("ft_frame = 3", "or a URDF frame's name"),
    ('tool_offset = { frame = "wrist_ft_link" }', "'frame' is only for ft_frame"),
])
def test_bad_ft_frame_is_one_line(tmp_path: Path, ft: str, msg: str) -> None:
    text = _tiago(tmp_path, ft).read_text()
    if ft.startswith("tool_offset"):  # replace the arm's own tool_offset
        text = text.replace("tool_offset = { xyz = [0.01, 0.0, 0.05], rpy = [0.0, 0.0, 0.3] }\n",
                            "", 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        build_scene(load_config(path), require_rest=False)
    assert msg in str(err.value) and "\n" not in str(err.value), str(err.value)
