"""``nnvsic check``: whole-path feasibility, one line per problem, and the rest-pose warning."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from modelgen.cli import main
from modelgen.config import DEFAULT_CONFIG, load_config
from modelgen.robots import build_scene
from modelgen.scene.check import push_displacement
from modelgen.sim.world import Push

DEFAULT_TEXT = DEFAULT_CONFIG.read_text()
ARM2_REST = "q_rest = [0.0, 0.0, 0.0, 1.1491, 0.0, 1.3468, 0.0, -0.9251, 0.0]"


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, list[str]]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = int(exc.code or 0)
    cap = capsys.readouterr()
    return rc, cap.out, [ln for ln in cap.err.splitlines() if ln.strip()]


def _write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_default_scene_is_feasible(capsys: pytest.CaptureFixture[str]) -> None:
    """The shipped 9-DOF scene: every grasp pose of the circle reached, exit 0, no stderr."""
    rc, out, err = _run(["check", "--config", str(DEFAULT_CONFIG), "--trajectory", "circle"],
                        capsys)
    assert rc == 0 and err == []
    assert "arm1: grasp poses reached" in out and "arm2: grasp poses reached" in out
    assert "rectangle" not in out.split("\n", 2)[2]
    assert out.strip().endswith("feasible")


def test_each_problem_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    """Thresholds the scene cannot meet: one stderr line per arm and kind, and exit 1."""
    rc, out, err = _run(["check", "--config", str(DEFAULT_CONFIG), "--trajectory", "circle",
                         "--min-margin", "0.9", "--min-sigma", "0.5", "--min-clearance", "0.5"],
                        capsys)
    assert rc == 1
    assert all(ln.startswith("nnvsic: check: default.toml ") for ln in err)
    assert len(err) == 5, err  # margin and sigma for each arm, clearance once
    assert sum("comes within" in ln and "of its limit" in ln for ln in err) == 2
    assert sum("near a singularity" in ln for ln in err) == 2
    assert sum("the arms come within" in ln for ln in err) == 1
    assert "not feasible: 5 problem(s)" in out


def test_a_path_out_of_reach_is_found(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Bases 1.8 m apart: the start is in reach, the far side of the path is not."""
    from modelgen.scene.rest_pose import rest_pose_text, solve_rest_poses

    text = DEFAULT_TEXT.replace("xyz = [0.0, -0.6, 0.3]", "xyz = [0.0, -0.9, 0.3]").replace(
        "xyz = [0.0, 0.6, 0.3]", "xyz = [0.0, 0.9, 0.3]")
    cfg = load_config(_write(tmp_path, text, "far.toml"))
    poses = solve_rest_poses(cfg, build_scene(cfg, require_rest=False), path=False)
    path = _write(tmp_path, rest_pose_text(text, cfg, poses), "far.toml")
    rc, _, err = _run(["check", "--config", str(path), "--trajectory", "circle"], capsys)
    assert rc == 1
    missed = [ln for ln in err if "misses its grasp pose" in ln]
    assert len(missed) == 2, err  # each arm, on the side of the path away from it
    assert "[arm1] circle" in missed[0] and "reach bound 1.050 m" in missed[0]


def test_rest_pose_off_its_approach_pose(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    """A q_rest that puts tool 2 elsewhere: a problem for check, a warning for generate."""
    head, tail = DEFAULT_TEXT.split("[arm2]")
    tail = tail.replace(ARM2_REST, "q_rest = [0.3, 0.0, 0.0, 1.1491, 0.0, 1.3468, 0.0, "
                                   "-0.9251, 0.0]")
    path = _write(tmp_path, head + "[arm2]" + tail, "off.toml")
    rc, _, err = _run(["check", "--config", str(path), "--trajectory", "circle",
                       "--min-margin", "0.0"], capsys)
    assert rc == 1
    off = [ln for ln in err if "off its approach pose" in ln]
    assert len(off) == 1 and "[arm2]" in off[0]
    rc, _, err = _run(["generate", "--config", str(path), "--out", str(tmp_path / "gen")],
                      capsys)
    assert rc == 0
    assert len(err) == 1 and err[0].startswith("nnvsic: warning: off.toml [arm2] q_rest puts "
                                               "the tool off its approach pose")
    rc, _, err = _run(["simulate", "--config", str(path), "--object", "plastic", "--trajectory",
                       "circle", "--method", "cic", "--backend", "python", "--duration", "0.02",
                       "--no-plots", "--out", str(tmp_path / "sim")], capsys)
    assert rc == 0
    assert sum(ln.startswith("nnvsic: warning: off.toml [arm2]") for ln in err) == 1
    rc, _, err = _run(["generate", "--config", str(DEFAULT_CONFIG), "--out",
                       str(tmp_path / "gen2")], capsys)
    assert rc == 0 and err == []


def test_push_displacement_is_the_hic_response() -> None:
    """e_z under the pushes: zero without one, F/K for a long one, none inside the dead band."""
    cfg = load_config()
    times = np.arange(0.0, 60.0, 0.5)
    assert np.all(push_displacement(times, (), cfg) == 0.0)
    small = push_displacement(times, (Push(5.0, 2.0, cfg.split.fe_deadband_force * 0.9),), cfg)
    assert np.all(small == 0.0)
    # A slow push (40 s sin^2, far slower than the HIC's 1.5 rad/s): quasi-static at its peak.
    slow = push_displacement(times, (Push(5.0, 40.0, -20.0),), cfg)
    k = float(np.argmin(np.abs(times - 25.0)))
    static = -(20.0 - cfg.split.fe_deadband_force) / cfg.hic.K[2]
    assert slow[int(k)] == pytest.approx(static, rel=0.03)
    assert np.argmin(slow) == pytest.approx(k, abs=4)
    # Stiffer HIC, smaller give.
    stiff = dataclasses.replace(cfg, hic=dataclasses.replace(cfg.hic, K=(7000.0,) * 6))
    assert abs(push_displacement(times, (Push(5.0, 40.0, -20.0),), stiff)[int(k)]) < 0.2 * abs(
        slow[int(k)])


def test_check_with_an_object(capsys: pytest.CaptureFixture[str]) -> None:
    """--object sponge: its 3 N pushes, its estimate and its squeeze depth."""
    rc, out, _ = _run(["check", "--config", str(DEFAULT_CONFIG), "--trajectory", "circle",
                       "--object", "sponge"], capsys)
    # sponge: estimate 0.14 m, true 0.12 m, 15 N on 1000 N/m: 1 cm + 1.5 cm inside
    assert "pushes up to 3 N" in out and "2.5 cm inside the estimate" in out
    assert "half-widths 0.045 m" in out
    assert rc in (0, 1)


def test_check_bad_input_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n2,0,0,0,0,0,0\n1,0,0,0,0,0,0\n")
    for argv, msg in (
        (["--config", str(tmp_path / "none.toml")], "config file not found"),
        (["--config", str(DEFAULT_CONFIG), "--min-margin", "-1"], "--min-margin must be >= 0"),
        (["--config", str(DEFAULT_CONFIG), "--object", "rock"], "unknown object 'rock'"),
        (["--config", str(DEFAULT_CONFIG), "--trajectory", "spiral"],
         "unknown trajectory 'spiral'"),
        (["--config", str(DEFAULT_CONFIG), "--trajectory", str(bad)],
         "bad.csv:4: t = 1 s does not come after 2 s"),
        (["--config", str(DEFAULT_CONFIG), "--trajectory", str(tmp_path / "gone.csv")],
         "cannot read the path file"),
    ):
        rc, _, err = _run(["check", *argv], capsys)
        assert rc == 2 and msg in err[-1] and not any("Traceback" in ln for ln in err), err


def test_the_path_carries_the_push_give() -> None:
    """The object poses of the check are x_od(t) plus e_z(t) along z, nothing else."""
    from modelgen.scene.check import object_path
    from modelgen.sim.scenarios import HARD_PUSHES, PERIOD, T_START
    from modelgen.sim.trajectories import PaperTrajectory

    cfg = load_config()
    times, poses, dz = object_path(cfg, "circle", HARD_PUSHES, 0.5)
    traj = PaperTrajectory(kind="circle", pose0=tuple(cfg.object.pose0), t_start=T_START,
                           period=PERIOD)
    for t, pose, z in zip(times, poses, dz, strict=True):
        x = traj(float(t))[0]
        assert np.allclose(pose.translation, x[:3] + np.array([0.0, 0.0, z]), atol=1e-12)
    k = int(np.argmin(np.abs(times - 36.5)))
    assert dz[k] < -0.01  # 1 cm down in the first (downward) push
    assert np.all(dz[times < 35.0] == 0.0)


def test_approach_tolerance_of_each_kind() -> None:
    """Each of the four limits of the warning on its own; the default rest pose is 2 cm out."""
    from modelgen.scene.targets import APPROACH_TOLERANCE as TOL
    from modelgen.scene.targets import ApproachOffset, approach_offset

    assert ApproachOffset(0.02, 0.0, 0.0).ok()
    assert not ApproachOffset(0.02, 1.5 * TOL.lateral, 0.0).ok()
    assert not ApproachOffset(-1.5 * TOL.inside, 0.0, 0.0).ok()
    assert not ApproachOffset(1.5 * TOL.outside, 0.0, 0.0).ok()
    assert not ApproachOffset(0.02, 0.0, 1.5 * TOL.angle).ok()
    cfg = load_config()
    for i, arm in enumerate(build_scene(cfg)):
        off = approach_offset(cfg, arm, i, arm.q_rest)
        assert off.outside == pytest.approx(0.02, abs=1e-4) and off.lateral < 1e-4
