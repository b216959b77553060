"""``nnvsic rest-pose``: rest postures at the approach pose, the TOML editor, the whole way.

The whole way: from a scene without ``q_rest`` through ``check`` to ``simulate``, for two
Pandas 1.0 m apart and two UR5s.
"""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from modelgen.cli import main
from modelgen.config import DATA_DIR, DEFAULT_CONFIG, load_config
from modelgen.errors import NnvsicError
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import build_scene
from modelgen.scene.ik import IkSettings, PoseSolver
from modelgen.scene.targets import approach_offset, grasp_rotation, grasp_target, object_se3
from modelgen.scene.toml_edit import set_values
from tests.conftest import TESTS_DIR
from tests.tolerances import REST_POSE_ABS

CONFIGS = DATA_DIR / "configs"


def _without_q_rest(text: str) -> str:
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith("q_rest")) + "\n"


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = int(exc.code or 0)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


# --- the TOML editor -------------------------------------------------------------------------

EDIT_TEXT = """# head comment
[arm1]  # the first arm
urdf = "a.urdf"
q_rest = [  # a multi-line array
  1.0,
  2.0,  # inner comment
]  # trailing comment
note = \"\"\"q_rest = [3.0]
[arm2]\"\"\"

# between the tables
[arm2]
urdf = "b.urdf"
"""


def test_set_values_keeps_comments_and_layout() -> None:
    """Replaced in place, added at the end of its table, or a new table at the end."""
    out = set_values(EDIT_TEXT, {("arm1", "q_rest"): "[0.5, 0.25]",
                                 ("arm2", "q_rest"): "[7.0]",
                                 ("object", "grasp1_rpy"): "[1.0, 2.0, 3.0]"}, "t.toml")
    for keep in ("# head comment", "[arm1]  # the first arm", "]  # trailing comment",
                 "# between the tables", 'note = """q_rest = [3.0]\n[arm2]"""'):
        assert keep in out, keep
    assert "q_rest = [0.5, 0.25]  # trailing comment" in out
    assert 'urdf = "b.urdf"\nq_rest = [7.0]\n' in out
    assert out.endswith("[object]\ngrasp1_rpy = [1.0, 2.0, 3.0]\n")
    data = tomllib.loads(out)
    assert data["arm1"]["q_rest"] == [0.5, 0.25] and data["arm1"]["note"].startswith("q_rest")
    assert data["arm2"] == {"urdf": "b.urdf", "q_rest": [7.0]}


def test_set_values_refuses_what_it_cannot_edit() -> None:
    """A dotted key or an inline table is refused with one line, not written wrong."""
    with pytest.raises(NnvsicError, match=r"t.toml: cannot set \[arm1\] q_rest in place"):
        set_values('arm1.urdf = "a.urdf"\n', {("arm1", "q_rest"): "[1.0]"}, "t.toml")
    with pytest.raises(NnvsicError, match="cannot set"):
        set_values('arm1 = { urdf = "a.urdf" }\n', {("arm1", "q_rest"): "[1.0]"}, "t.toml")


def test_set_values_refuses_a_wrong_edit(monkeypatch: pytest.MonkeyPatch) -> None:
    """Should the scanner point at the wrong value, the re-parse catches it: nothing written."""
    import modelgen.scene.toml_edit as te

    real = te._scan

    def shifted(text: str) -> tuple[list[te._Entry], dict[str, tuple[int, int]]]:
        entries, headers = real(text)
        urdf = next(e for e in entries if e.key == "urdf")
        return [te._Entry(e.table, e.key, urdf.value_start, urdf.value_end, e.line_end)
                if e.key == "q_rest" else e for e in entries], headers

    monkeypatch.setattr(te, "_scan", shifted)
    with pytest.raises(NnvsicError, match=r"cannot set \[arm1\] q_rest in place"):
        set_values(EDIT_TEXT, {("arm1", "q_rest"): "[0.5]"}, "t.toml")


# --- pose IK and rest postures ---------------------------------------------------------------


def test_free_yaw_ik_aligns_the_approach_axis() -> None:
    """With the yaw free, the tool reaches the point and the axis, at a yaw of its own."""
    cfg = load_config()
    arm = build_scene(cfg)[0]
    o_m_obj = object_se3(cfg.object.pose0)
    turned = grasp_rotation(cfg, 0) @ pin.rpy.rpyToMatrix(0.0, 0.0, 1.0)
    target = grasp_target(o_m_obj, turned, 0, 0.13)
    solver = PoseSolver(arm)
    start = arm.mid_q()  # the arm straight up: the tool axis points up, not along y
    assert solver.result(start, target, free_yaw=True).rot_err > 1.0
    res = solver.solve(target, start, posture=start, free_yaw=True)
    assert res.pos_err < REST_POSE_ABS and res.rot_err < REST_POSE_ABS
    rot = ToolKinematics(arm)(res.q)[1]
    assert np.allclose(rot[:, 2], target.rotation[:, 2], atol=REST_POSE_ABS)
    # from q_rest, whose tool has the right axis at yaw 0, the arm barely moves: the yaw is free
    still = solver.solve(target, arm.q_rest, free_yaw=True)
    assert np.allclose(still.q, arm.q_rest, atol=1e-4)
    assert solver.result(still.q, target).rot_err == pytest.approx(1.0, abs=1e-3)
    # the yaw is in the null space: the posture pull turns the tool to a posture at yaw 1
    q1 = solver.solve(target, arm.q_rest).q  # the full pose, yaw 1
    pulled = PoseSolver(arm, IkSettings(stop=0.0, max_iter=400)).solve(
        target, arm.q_rest, posture=q1, free_yaw=True)
    assert solver.result(pulled.q, target).rot_err < 1e-3




def test_rest_pose_of_the_default_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                        ) -> None:
    """The 9-DOF scene without q_rest: each tool on its approach pose, inside the limits.

    The written file is the input with two q_rest lines and two grasp orientations set: every
    comment and every other line kept.
    """
    src = tmp_path / "scene.toml"
    src.write_text(_without_q_rest(DEFAULT_CONFIG.read_text()))
    out = tmp_path / "rest.toml"
    rc, stdout, _ = _run(["rest-pose", "--config", str(src), "--out", str(out),
                          "--standoff", "0.03"], capsys)
    assert rc == 0
    assert stdout.count("q in Pinocchio's depth-first order: joint1, joint2") == 2
    assert "smallest joint-limit margin" in stdout and "every grasp pose reached" in stdout
    before, after = src.read_text().splitlines(), out.read_text().splitlines()
    assert [ln for ln in after if not re.match(r"(q_rest|grasp[12]_rpy) =", ln)] == [
        ln for ln in before if not ln.startswith(("grasp1_rpy", "grasp2_rpy"))]
    cfg = load_config(out)
    arms = build_scene(cfg)
    for i, arm in enumerate(arms):
        off = approach_offset(cfg, arm, i, arm.q_rest)
        assert abs(off.outside - 0.03) < REST_POSE_ABS
        assert off.lateral < REST_POSE_ABS and off.angle < REST_POSE_ABS
        margins = np.minimum(arm.q_rest - arm.lower, arm.upper - arm.q_rest)
        assert margins.min() >= cfg.ik.q_margin
        # the approach axis is the inward normal, whatever yaw was chosen
        rot = ToolKinematics(arm)(arm.q_rest)[1]
        assert np.allclose(rot[:, 2], [0.0, 1.0 - 2 * i, 0.0], atol=REST_POSE_ABS)


def test_rest_pose_keep_yaw(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--keep-yaw leaves grasp1_rpy and grasp2_rpy and reaches R_O R_i itself."""
    src = tmp_path / "scene.toml"
    src.write_text(_without_q_rest(DEFAULT_CONFIG.read_text()))
    out = tmp_path / "rest.toml"
    rc, stdout, _ = _run(["rest-pose", "--config", str(src), "--out", str(out), "--keep-yaw",
                          "--no-path"], capsys)
    assert rc == 0 and "tool turned" not in stdout
    cfg = load_config(out)
    assert cfg.object.grasp1_rpy == load_config(src).object.grasp1_rpy
    for i, arm in enumerate(build_scene(cfg)):
        target = grasp_target(object_se3(cfg.object.pose0), grasp_rotation(cfg, i), i,
                              0.5 * cfg.object.width_estimate + 0.02)
        res = PoseSolver(arm).result(arm.q_rest, target)
        assert res.pos_err < REST_POSE_ABS and res.rot_err < REST_POSE_ABS


def test_no_rest_posture_is_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A 3-DOF arm cannot point its tool along the grasp normal there: one line, exit 1."""
    urdf = TESTS_DIR / "data" / "rp_arm.urdf"
    text = "\n".join([
        "[arm1]", f'urdf = "{urdf}"', 'tool_frame = "flange"',
        "base = { xyz = [0.0, -0.6, 0.3], rpy = [0.0, 0.0, 0.7] }", "",
        "[arm2]", f'urdf = "{urdf}"', 'tool_frame = "flange"',
        "base = { xyz = [0.0, 0.6, 0.3], rpy = [0.0, 0.0, -0.7] }", "",
        "[object]", "pose0 = [0.0, 0.0, 0.7, 0.0, 0.0, 0.0]", "width_estimate = 0.2", ""])
    src = tmp_path / "rp.toml"
    src.write_text(text)
    out = tmp_path / "out.toml"
    rc, _, err = _run(["rest-pose", "--config", str(src), "--out", str(out)], capsys)
    assert rc == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nnvsic: error: rp.toml [arm1]: no rest "
                                                   "posture")
    # position and angle apart, never metres added to radians
    assert re.search(r"the closest ends \S+ m and \S+ rad away", lines[0]), lines[0]
    assert "m + rad" not in lines[0]
    assert not out.exists()


def test_rest_pose_bad_input_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    """A missing file, a negative stand-off, a missing output folder: one line, exit 2."""
    src = tmp_path / "scene.toml"
    src.write_text(_without_q_rest(DEFAULT_CONFIG.read_text()))
    cases = [
        (["--config", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o.toml")],
         "config file not found"),
        (["--config", str(src), "--out", str(tmp_path / "o.toml"), "--standoff", "-0.01"],
         "--standoff must be >= 0"),
        (["--config", str(src), "--out", str(tmp_path / "no" / "o.toml")],
         "--out: folder not found"),
        (["--config", str(src), "--out", str(tmp_path / "o.toml"), "--object", "rock"],
         "unknown object 'rock'"),
    ]
    for argv, msg in cases:
        rc, _, err = _run(["rest-pose", *argv], capsys)
        lines = err.strip().splitlines()
        assert rc == 2 and len(lines) == 1 and msg in lines[0], (argv, err)
        assert "Traceback" not in err
    assert not (tmp_path / "o.toml").exists()


def test_relative_urdf_paths_follow_the_output(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """A URDF path relative to the input's folder is rewritten relative to the output's."""
    scene_dir, out_dir = tmp_path / "scene", tmp_path / "elsewhere"
    scene_dir.mkdir()
    out_dir.mkdir()
    (scene_dir / "arm.urdf").write_text((DATA_DIR / "urdf" / "nnvsic_arm9.urdf").read_text())
    text = _without_q_rest(DEFAULT_CONFIG.read_text()).replace('"package:nnvsic_arm9.urdf"',
                                                               '"arm.urdf"')
    (scene_dir / "scene.toml").write_text(text)
    rc, _, _ = _run(["rest-pose", "--config", str(scene_dir / "scene.toml"), "--out",
                     str(out_dir / "rest.toml"), "--no-path"], capsys)
    assert rc == 0
    assert 'urdf = "../scene/arm.urdf"' in (out_dir / "rest.toml").read_text()
    assert build_scene(load_config(out_dir / "rest.toml"))


# --- from URDFs, bases and the object to a simulation ----------------------------------------


@pytest.mark.parametrize("scene", ["panda_1m", "ur5"])
def test_rest_pose_check_simulate(scene: str, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Two Pandas 1.0 m apart and two UR5s: rest-pose, then check, then a short simulate."""
    src = CONFIGS / f"{scene}.toml"
    assert "q_rest" not in tomllib.loads(src.read_text())["arm1"]
    rest = tmp_path / f"{scene}_rest.toml"
    rc, stdout, err = _run(["rest-pose", "--config", str(src), "--out", str(rest)], capsys)
    assert rc == 0, err
    assert stdout.count("every grasp pose reached") == 2
    rc, stdout, err = _run(["check", "--config", str(rest)], capsys)
    assert rc == 0, err
    assert stdout.strip().endswith("feasible") and err == ""
    out = tmp_path / "sim"
    rc, stdout, err = _run(["simulate", "--config", str(rest), "--object", "plastic",
                            "--trajectory", "circle", "--method", "nnvsic", "--duration", "3",
                            "--no-plots", "--out", str(out)], capsys)
    assert rc == 0, err
    assert "warning" not in err
    m = json.loads((out / "metrics.json").read_text())
    assert m["contact_time_s"] is not None and not m["dropped"] and m["status_min"] >= 0


def test_rest_pose_with_an_object_keeps_the_scene_estimate(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--object sponge: its pushes along the path, q_rest still for the scene's 0.22 m."""
    src = tmp_path / "scene.toml"
    src.write_text(_without_q_rest(DEFAULT_CONFIG.read_text()))
    out = tmp_path / "rest.toml"
    rc, stdout, _ = _run(["rest-pose", "--config", str(src), "--out", str(out), "--object",
                          "sponge"], capsys)
    assert rc == 0
    # (0.22 - 0.12) / 2 of size error and 15 N / 1000 N/m of penetration
    assert "pushes up to 3 N, squeezed 6.5 cm inside the estimated surface" in stdout
    cfg = load_config(out)
    assert cfg.object.width_estimate == 0.22
    for i, arm in enumerate(build_scene(cfg)):
        off = approach_offset(cfg, arm, i, arm.q_rest)
        assert abs(off.outside - 0.02) < REST_POSE_ABS


# --- own robots: a prismatic torso, a user's path ---------------------------------------------

TIAGO = "example-robot-data:tiago_description/robots/tiago_no_hand.urdf"

LIFT = TESTS_DIR / "data" / "paths" / "lift_5cm.csv"


def _tiago_scene(urdf: str = TIAGO) -> str:
    """Two TIAGo arms with the torso lift free (prismatic, 0-0.35 m), 1.2 m apart."""
    lines = ["[scene]", 'name = "tiago"', ""]
    for k, sign in ((1, -1.0), (2, 1.0)):
        lines += [f"[arm{k}]", f'urdf = "{urdf}"', 'tool_frame = "arm_tool_link"',
                  f"base = {{ xyz = [0.3, {0.6 * sign}, 0.0], rpy = [0.0, 0.0, "
                  f"{-sign * 1.5707963267948966}] }}",
                  "locked_joints = { head_1_joint = 0.0, head_2_joint = 0.0, "
                  "wheel_left_joint = 0.0, wheel_right_joint = 0.0 }", ""]
    lines += ["[object]", "pose0 = [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]", "width_estimate = 0.2", ""]
    return "\n".join(lines)


def _tiago_with_torso_limit(tmp_path: Path, upper: float) -> str:
    """TIAGo's URDF with the torso lift's upper limit moved to ``upper`` (m)."""
    from modelgen.config import resolve_urdf

    text = resolve_urdf(TIAGO, DATA_DIR, "tiago").read_text()
    old = '<limit effort="2000" lower="0" upper="0.35" velocity="0.07"/>'
    assert text.count(old) == 1
    path = tmp_path / "tiago_short_torso.urdf"
    path.write_text(text.replace(old, f'<limit effort="2000" lower="0" upper="{upper}" '
                                      'velocity="0.07"/>'))
    return str(path)


@pytest.mark.parametrize("upper", [0.35, 0.3])
def test_rest_pose_with_a_prismatic_torso(tmp_path: Path, upper: float) -> None:
    """TIAGo with its torso lift free: rest-pose finds a posture inside the limits.

    The pull towards the middle of the limits alone parks the lift on a limit and no start
    reaches the approach pose; the start's own posture does. With the upper limit at 0.3 m,
    it sits 5 cm from the solution's lift.
    """
    from modelgen.config import parse_config
    from modelgen.scene.rest_pose import solve_rest_pose

    urdf = TIAGO if upper == 0.35 else _tiago_with_torso_limit(tmp_path, upper)
    src = tmp_path / "tiago.toml"
    src.write_text(_tiago_scene(urdf))
    cfg = parse_config(src.read_text(), src)
    arms = build_scene(cfg, require_rest=False)
    for i, arm in enumerate(arms):
        assert arm.joints[0].kind == "prismatic" and arm.upper[0] == pytest.approx(upper)
        rp = solve_rest_pose(cfg, arm, i, path=False, n_yaw=4)
        assert rp.margin >= cfg.ik.q_margin and rp.starts > 0
        lift = float(rp.q[0])
        assert cfg.ik.q_margin <= lift <= upper - cfg.ik.q_margin
        r_new = grasp_rotation(cfg, i) @ pin.rpy.rpyToMatrix(0.0, 0.0, rp.yaw)
        target = grasp_target(object_se3(cfg.object.pose0), r_new, i,
                              0.5 * cfg.object.width_estimate + 0.02)
        p, rot, _ = ToolKinematics(arm)(rp.q)
        assert np.linalg.norm(p - target.translation) <= 1e-5
        assert np.linalg.norm(pin.log3(target.rotation @ rot.T)) <= 1e-4


def test_user_path_through_rest_pose_check_simulate(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    """TIAGo cannot follow the paper's circle, but rest-pose, check and simulate a path file.

    The 5 cm motion of the file it really does: exit 0, and the result records the file's
    digest.
    """
    import hashlib

    src = tmp_path / "tiago.toml"
    src.write_text(_tiago_scene())
    rest = tmp_path / "tiago_rest.toml"
    rc, stdout, err = _run(["rest-pose", "--config", str(src), "--out", str(rest),
                            "--trajectory", str(LIFT)], capsys)
    assert rc == 0, err
    assert "paths: lift_5cm," in stdout and stdout.count("every grasp pose reached") == 2
    rc, stdout, err = _run(["check", "--config", str(rest), "--trajectory", str(LIFT)], capsys)
    assert rc == 0, err
    assert stdout.strip().endswith("feasible")
    assert "lift_5cm: 111 samples over 55 s" in stdout  # the path's end held past the pushes
    rc, _, err = _run(["check", "--config", str(rest), "--trajectory", "circle"], capsys)
    assert rc == 1 and "circle: the tool misses its grasp pose" in err
    out = tmp_path / "sim"
    rc, stdout, err = _run(["simulate", "--config", str(rest), "--object", "plastic",
                            "--trajectory", str(LIFT), "--method", "nnvsic", "--no-plots",
                            "--out", str(out)], capsys)
    assert rc == 0, err
    assert "/ lift_5cm / nnvsic" in stdout and "22 s simulated" in stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["trajectory"] == "lift_5cm.csv"
    assert m["trajectory_sha256"] == hashlib.sha256(LIFT.read_bytes()).hexdigest()
    assert m["scenario"]["trajectory"]["path"]["sha256"] == m["trajectory_sha256"]
    assert m["contact_time_s"] is not None and not m["dropped"] and m["status_min"] >= 0
    assert m["track_err_max_m"] < 0.02
