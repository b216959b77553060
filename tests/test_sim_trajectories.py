"""Trajectories: the circle is Eq. 62; the rectangle stays in the extent and is C1."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modelgen.errors import NnvsicError
from modelgen.sim.scenarios import OBJECTS, apply_overrides, make_scenario
from modelgen.sim.trajectories import PaperTrajectory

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
    assert s2.plant.servo.delay_cycles == 2 and s2.trajectory.blend == 2.0
    for bad in ({"plant.obj.nope": "1"}, {"plant.obj.mu": "abc"}, {"duration": "-1"}):
        with pytest.raises(NnvsicError):
            apply_overrides(s, bad)
    with pytest.raises(NnvsicError, match="unknown object"):
        make_scenario("rock")
    with pytest.raises(NnvsicError, match="stiffness"):
        make_scenario("sponge", stiffness=-3.0)
