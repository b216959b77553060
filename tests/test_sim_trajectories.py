"""Trajectories: Eq. 62's circle, the rectangle (in the extent, C1), a user's C2 path file.

A path file is read and checked (one line per bad file) and interpolated C2, at rest at its
ends.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from modelgen.errors import NnvsicError
from modelgen.sim import trajectories
from modelgen.sim.scenarios import OBJECTS, apply_overrides, make_scenario
from modelgen.sim.trajectories import (
    PATH_COLUMNS,
    PaperTrajectory,
    PathTrajectory,
    UserPath,
    load_path,
)

T0 = 10.0


def test_circle_is_eq62() -> None:
    traj = PaperTrajectory("circle")
    for t in np.linspace(T0, T0 + 160.0, 97):
        x, _, _ = traj(float(t))
        s = math.sin(math.pi * (t - T0) / 40.0)
        c = math.cos(math.pi * (t - T0) / 40.0)
        np.testing.assert_allclose(x, [0.1 * s, 0.15 * s, 0.735 + 0.15 * c, 0.2 * s, 0.0, 0.0],
                                   atol=1e-12)
    # before the start: the initial pose, at rest, which is where the circle starts
    x, dx, ddx = traj(3.0)
    np.testing.assert_allclose(x, [0, 0, 0.885, 0, 0, 0])
    assert not dx.any() and not ddx.any()
    np.testing.assert_allclose(traj(T0)[0], x, atol=1e-15)


@pytest.mark.parametrize("kind", ["circle", "rectangle"])
def test_derivatives_match_finite_differences(kind: str) -> None:
    traj = PaperTrajectory(kind)
    h = 1e-5
    for t in np.linspace(T0 + 0.01, T0 + 159.9, 157):
        _, dx, ddx = traj(float(t))
        xp, dxp, _ = traj(float(t) + h)
        xm, dxm, _ = traj(float(t) - h)
        np.testing.assert_allclose((xp - xm) / (2 * h), dx, atol=1e-8)
        if kind == "circle":
            np.testing.assert_allclose((dxp - dxm) / (2 * h), ddx, atol=1e-7)


def test_rectangle_inside_extent_and_c1() -> None:
    rect = PaperTrajectory("rectangle")
    ts = np.arange(T0, T0 + 160.0, 0.02)
    xs = np.array([rect(float(t))[0] for t in ts])
    dxs = np.array([rect(float(t))[1] for t in ts])
    lo = np.array([-0.1, -0.15, 0.585, -0.2, 0.0, 0.0]) - 1e-12
    hi = np.array([0.1, 0.15, 0.885, 0.2, 0.0, 0.0]) + 1e-12
    assert np.all(xs >= lo) and np.all(xs <= hi)
    # it is a rectangle, not a circle: it comes close to every corner
    for sx, sz in ((1, 0.885), (1, 0.585), (-1, 0.585), (-1, 0.885)):
        d = np.hypot(xs[:, 0] - 0.1 * sx, xs[:, 2] - sz)
        assert d.min() < 0.02
    # C1: the velocity changes by no more than (max acceleration) * step
    ddmax = max(np.abs(rect(float(t))[2]).max() for t in ts)
    assert np.abs(np.diff(dxs, axis=0)).max() <= ddmax * 0.02 + 1e-12
    assert np.abs(np.diff(xs, axis=0)).max() <= np.abs(dxs).max() * 0.02 + 1e-12
    # one period is 80 s
    np.testing.assert_allclose(rect(T0 + 80.0)[0], rect(T0)[0], atol=1e-12)
    np.testing.assert_allclose(rect(T0 + 17.0)[0], rect(T0 + 97.0)[0], atol=1e-12)


def test_scenarios_and_overrides() -> None:
    for name in OBJECTS:
        s = make_scenario(name, "rectangle")
        assert s.duration == pytest.approx(90.0)
        assert s.width_estimate > s.plant.obj.size[1]  # the estimate is too wide
        assert s.f_d == (40.0 if s.hard else 15.0)
    s = make_scenario("plastic", stiffness=5000.0, width=0.19, width_estimate=0.21, force=30.0,
                      duration=12.0, overrides={"plant.obj.mu": "0.4",
                                                "plant.pushes": "[[20, 1, -5]]"})
    assert s.plant.obj.stiffness == 5000.0 and s.plant.obj.size[1] == 0.19
    assert s.width_estimate == 0.21 and s.f_d == 30.0 and s.plant.obj.mu == 0.4
    assert s.plant.pushes[0].force == -5.0 and s.first_push is None  # beyond 12 s
    s2 = apply_overrides(s, {"plant.servo.delay_cycles": "2", "trajectory.blend": "2"})
    assert isinstance(s2.trajectory, PaperTrajectory)
    assert s2.plant.servo.delay_cycles == 2 and s2.trajectory.blend == 2.0
    for bad in ({"plant.obj.nope": "1"}, {"plant.obj.mu": "abc"}, {"duration": "-1"}):
        with pytest.raises(NnvsicError):
            apply_overrides(s, bad)
    with pytest.raises(NnvsicError, match="unknown object"):
        make_scenario("rock")
    with pytest.raises(NnvsicError, match="stiffness"):
        make_scenario("sponge", stiffness=-3.0)


# -- a user's path ----------------------------------------------------------------------------

LIFT = Path(__file__).parent / "data" / "paths" / "lift_5cm.csv"
"""A user's path: 5 cm up and 3 cm along x and y with 0.05 rad of roll, over 12 s."""

HEADER = ",".join(PATH_COLUMNS)


def _write(tmp_path: Path, text: str, name: str = "p.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _segment_values(path: UserPath, k: int, s: float) -> np.ndarray:
    """Value, rate and second derivative (3, 6) of segment k's polynomials at s."""
    c = path.coef[k]
    powers = np.array([s**p for p in range(6)])
    d1 = np.array([p * s ** (p - 1) if p >= 1 else 0.0 for p in range(6)])
    d2 = np.array([p * (p - 1) * s ** (p - 2) if p >= 2 else 0.0 for p in range(6)])
    return np.stack([c @ powers, c @ d1, c @ d2])


@pytest.mark.parametrize("n", [1, 2, 3, 9])
def test_path_spline_is_c2_interpolates_and_rests_at_both_ends(tmp_path: Path, n: int) -> None:
    rng = np.random.default_rng(n)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(1.0, 3.0, n))])
    y = rng.uniform(-0.02, 0.02, (n + 1, 6))
    y[0] = 0.0
    lines = [HEADER] + [",".join(repr(float(v)) for v in (t[k], *y[k])) for k in range(n + 1)]
    path = load_path(_write(tmp_path, "\n".join(lines) + "\n"))
    assert path.segments == n and path.t_end == pytest.approx(t[-1])
    for k in range(n):
        start = _segment_values(path, k, 0.0)
        end = _segment_values(path, k, float(t[k + 1] - t[k]))
        np.testing.assert_allclose(start[0], y[k], atol=1e-12)      # interpolates
        np.testing.assert_allclose(end[0], y[k + 1], atol=1e-12)
        if k + 1 < n:  # position, velocity, acceleration continuous at the inner knots
            np.testing.assert_allclose(end, _segment_values(path, k + 1, 0.0), atol=1e-9)
    np.testing.assert_allclose(_segment_values(path, 0, 0.0)[1:], 0.0, atol=1e-12)
    np.testing.assert_allclose(_segment_values(path, n - 1, float(t[n] - t[n - 1]))[1:], 0.0,
                               atol=1e-9)
    traj = PathTrajectory(path, pose0=(0.1, -0.2, 0.9, 0.0, 0.1, 0.0), t_start=T0)
    before, after = traj(T0 - 1.0), traj(T0 + t[-1] + 5.0)
    np.testing.assert_array_equal(before[0], traj.pose0)
    np.testing.assert_allclose(after[0], np.array(traj.pose0) + y[-1], atol=1e-15)
    assert not np.any(before[1]) and not np.any(after[1]) and not np.any(after[2])


def test_two_samples_are_one_minimum_jerk_move(tmp_path: Path) -> None:
    path = load_path(_write(tmp_path, f"{HEADER}\n0,0,0,0,0,0,0\n4,0,0,0.04,0,0,0\n"))
    for tau in np.linspace(0.0, 4.0, 17):
        r = tau / 4.0
        assert path(float(tau))[0][2] == pytest.approx(
            0.04 * (10 * r**3 - 15 * r**4 + 6 * r**5), abs=1e-15)


def test_path_file_with_comments_any_column_order_and_a_digest(tmp_path: Path) -> None:
    text = "# my path\nyaw,pitch,roll,z,y,x,t\n0,0,0,0,0,0,0\n\n0,0,0.01,0.02,0,0,3\n"
    path = load_path(_write(tmp_path, text))
    np.testing.assert_allclose(path.samples[-1], [0, 0, 0.02, 0.01, 0, 0])
    assert path.digest == hashlib.sha256(text.encode()).hexdigest()
    assert path.record() == {"file": "p.csv", "sha256": path.digest, "samples": 2,
                             "t_end_s": 3.0}


BAD_PATHS = {
    # kind: (file text, a word the one line names)
    "empty": ("", "empty"),
    "comments only": ("# nothing\n\n", "empty"),
    "header only": (HEADER + "\n", "0 sample(s)"),
    "one sample": (HEADER + "\n0,0,0,0,0,0,0\n", "at least 2"),
    "missing column": ("t,x,y,z,roll,pitch\n0,0,0,0,0,0\n1,0,0,0,0,0\n", "missing column(s) yaw"),
    "extra column": (HEADER + ",speed\n0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0\n",
                     "unknown column(s) 'speed'"),
    "repeated column": ("t,x,y,z,roll,pitch,yaw,x\n0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0\n",
                        "repeated column(s) x"),
    "short row": (HEADER + "\n0,0,0,0,0,0,0\n1,0,0,0,0,0\n", "6 fields"),
    "nan": (HEADER + "\n0,0,0,0,0,0,0\n1,0,nan,0,0,0,0\n", "y = 'nan'"),
    "inf": (HEADER + "\n0,0,0,0,0,0,0\n1,0,0,inf,0,0,0\n", "z = 'inf'"),
    "text": (HEADER + "\n0,0,0,0,0,0,0\n1,0,0,0,0,0,abc\n", "yaw = 'abc'"),
    "non-monotonic t": (HEADER + "\n0,0,0,0,0,0,0\n2,0,0,0,0,0,0\n1,0,0,0,0,0,0\n",
                        "t must increase strictly"),
    "repeated t": (HEADER + "\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n1,0,0,0,0,0,0\n",
                   "t must increase strictly"),
    "late start": (HEADER + "\n1,0,0,0,0,0,0\n2,0,0,0,0,0,0\n", "path starts at t = 0"),
    "off pose0": (HEADER + "\n0,0.01,0,0,0,0,0\n2,0,0,0,0,0,0\n", "0,0,0,0,0,0"),
    "too fast": (HEADER + "\n0,0,0,0,0,0,0\n0.1,0,0,0.2,0,0,0\n", "safety.v_tool_max"),
    "turns too fast": (HEADER + "\n0,0,0,0,0,0,0\n0.5,0,0,0,1.5,0,0\n", "safety.qd_max"),
    "not utf-8": ("\xff\xfe", "not UTF-8"),
}


@pytest.mark.parametrize("kind", list(BAD_PATHS))
def test_bad_path_file_is_one_line(tmp_path: Path, kind: str) -> None:
    text, word = BAD_PATHS[kind]
    p = tmp_path / "bad.csv"
    p.write_bytes(text.encode("latin-1") if kind == "not utf-8" else text.encode())
    with pytest.raises(NnvsicError) as err:
        load_path(p, v_max=0.5, w_max=4.0)
    msg = str(err.value)
    assert "\n" not in msg and word in msg and "bad.csv" in msg, msg


def test_unreadable_missing_and_huge_path_files(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(NnvsicError, match="cannot read the path file"):
        load_path(tmp_path / "nope.csv")
    with pytest.raises(NnvsicError, match="not a file"):
        load_path(tmp_path)
    with pytest.raises(NnvsicError, match="unknown trajectory 'circel'"):
        make_scenario("plastic", "circel")
    big = tmp_path / "big.csv"
    big.write_text(HEADER + "\n" + "".join(f"{k},0,0,0,0,0,0\n" for k in range(50)))
    monkeypatch.setattr(trajectories, "PATH_MAX_BYTES", 100)
    with pytest.raises(NnvsicError, match="at most 100 bytes"):
        load_path(big)
    monkeypatch.setattr(trajectories, "PATH_MAX_BYTES", 2**24)
    monkeypatch.setattr(trajectories, "PATH_MAX_ROWS", 10)
    with pytest.raises(NnvsicError, match="50 samples are more than 10"):
        load_path(big)


def test_speed_limit_names_where_the_path_is_too_fast(tmp_path: Path) -> None:
    text = f"{HEADER}\n0,0,0,0,0,0,0\n10,0,0,0.05,0,0,0\n10.5,0,0,0.3,0,0,0\n20,0,0,0.3,0,0,0\n"
    p = _write(tmp_path, text)
    load_path(p)  # no limits: read
    with pytest.raises(NnvsicError, match=r"between the samples at 10 and 10.5 s"):
        load_path(p, v_max=0.5)


def test_scenario_of_a_path_file() -> None:
    scen = make_scenario("plastic", str(LIFT), pose0=(0.0, 0.0, 0.885, 0.0, 0.0, 0.0))
    tr = scen.trajectory
    assert isinstance(tr, PathTrajectory) and tr.kind == "path" and tr.label == "lift_5cm.csv"
    assert scen.duration == pytest.approx(T0 + 12.0)  # the approach, then the path
    x, _, _ = tr(T0 + 6.0)
    np.testing.assert_allclose(x[:4], [0.03, 0.03, 0.935, 0.05], atol=1e-12)
    # the pushes stay the object's, and configurable beside the path
    moved = apply_overrides(scen, {"plant.pushes": "[[12, 1, -5]]"})
    assert moved.plant.pushes[0].force == -5.0 and moved.trajectory is tr
