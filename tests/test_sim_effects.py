"""The plant-independent effects (sim/plants/effects.py): delays, jitter, filter, joint step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modelgen.sim.plants.effects import (
    DelayLine,
    Links,
    SensorFilter,
    expm,
    jitter_cycles,
    joint_transition,
    lag_factor,
)
from modelgen.sim.world import DelayParams, FilterParams


def _arrival_model(sent: int, cycles: int, jit: list[int], k: int) -> int:
    """The newest sample (its send period; -1: the first one, before the start) at period k."""
    arrived = [s for s in range(min(sent, k + 1)) if s + cycles + jit[s] <= k]
    return max(arrived) if arrived else 0


@pytest.mark.parametrize("cycles", [0, 1, 2, 5])
def test_fixed_delay_line(cycles: int) -> None:
    line = DelayLine(cycles, 0)
    out = [float(line.send([float(k)], 0.5)[0]) for k in range(12)]
    assert out == [float(max(0, k - cycles)) for k in range(12)]
    assert line.length == cycles + 1


@pytest.mark.parametrize(("cycles", "jitter"), [(0, 1), (1, 1), (1, 2), (2, 3)])
def test_jittered_delay_line_uses_the_newest_arrived_sample(cycles: int, jitter: int) -> None:
    rng = np.random.default_rng(11)
    line = DelayLine(cycles, jitter)
    u = rng.random(400)
    jit = [jitter_cycles(float(x), jitter) for x in u]
    got = [int(line.send([float(k), -float(k)], float(u[k]))[0]) for k in range(400)]
    want = [_arrival_model(k + 1, cycles, jit, k) for k in range(400)]
    assert got == want
    # never older than the previous one, never more than cycles + jitter late, and the jitter
    # does make some samples late and some on time
    assert all(b >= a for a, b in zip(got, got[1:], strict=False))
    lateness = [k - s for k, s in enumerate(got)][cycles + jitter:]
    assert min(lateness) == cycles and max(lateness) == cycles + jitter
    x, seq, jits = line.snapshot()
    assert x.shape == (cycles + jitter + 1, 2)
    assert list(seq) == list(range(400 - cycles - jitter - 1, 400))
    assert list(jits) == jit[-(cycles + jitter + 1):]


def test_jitter_is_uniform_over_its_cycles() -> None:
    u = np.random.default_rng(3).random(30000)
    counts = np.bincount([jitter_cycles(float(x), 2) for x in u], minlength=3)
    assert counts.size == 3 and np.all(np.abs(counts / u.size - 1 / 3) < 0.01)
    assert jitter_cycles(1.0 - 1e-17, 2) == 2 and jitter_cycles(0.0, 2) == 0
    assert jitter_cycles(0.99, 0) == 0
    with pytest.raises(ValueError):
        DelayLine(-1, 0)


def test_sensor_filter_step_response() -> None:
    """A step through a first-order filter at f_c: 1 - exp(-2 pi f_c t), 63 % at 1/(2 pi f_c)."""
    h = 1e-4
    cutoff = 20.0
    flt = SensorFilter(FilterParams(cutoff=cutoff), h, np.zeros(6))
    x = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    n = int(round(1.0 / (2.0 * math.pi * cutoff) / h))
    for _ in range(n):
        y = flt.update(x)
    assert y == pytest.approx(x * (1.0 - math.exp(-2.0 * math.pi * cutoff * n * h)), rel=1e-12)
    assert y == pytest.approx(x * (1.0 - math.exp(-1.0)), rel=0.01)
    assert lag_factor(0.0, h) == 1.0 and not FilterParams().enabled
    assert lag_factor(cutoff, h) == pytest.approx(1.0 - math.exp(-2.0 * math.pi * cutoff * h))


def test_expm_of_a_rotation_generator_and_a_nilpotent() -> None:
    for angle in (1e-6, 0.3, 3.0, 40.0):
        e = expm(np.array([[0.0, -angle], [angle, 0.0]]))
        assert e == pytest.approx(np.array([[math.cos(angle), -math.sin(angle)],
                                            [math.sin(angle), math.cos(angle)]]), abs=1e-12)
    n = np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 3.0], [0.0, 0.0, 0.0]])
    assert expm(n) == pytest.approx(np.eye(3) + n + n @ n / 2.0, abs=1e-15)


@pytest.mark.parametrize(("k", "inertia"), [(1e4, 2.0), (1e4, 4e-4), (3e3, 0.06)])
def test_joint_transition_is_the_spring_damper(k: float, inertia: float) -> None:
    """Exact step: static deflection tau/k, the damped frequency, a fine integration."""
    zeta = 0.05
    c = 2.0 * zeta * math.sqrt(k * inertia)
    h = 7.5e-4
    phi, gamma = joint_transition(k, c, inertia, h)
    assert np.all(np.abs(np.linalg.eigvals(phi)) < 1.0)  # stable even for k h^2 / I >> 1
    # the exact free response over one step
    om = math.sqrt(k / inertia)
    wd = om * math.sqrt(1.0 - zeta ** 2)
    decay = math.exp(-zeta * om * h)
    q1 = decay * (math.cos(wd * h) + zeta * om / wd * math.sin(wd * h))
    assert phi[0, 0] == pytest.approx(q1, rel=1e-9, abs=1e-12)
    # a fine explicit integration of one step from rest with the inputs held
    u = np.array([0.01, 0.2, 1.5])
    n = 20000
    dt = h / n
    q, v = 0.0, 0.0
    for _ in range(n):
        a = (k * (u[0] - q) + c * (u[1] - v) + u[2]) / inertia
        v += dt * a
        q += dt * v
    step = gamma @ u
    scale = max(abs(q), 1e-9)
    assert abs(step[0] - q) <= 1e-3 * scale
    # held to rest: theta + tau / k
    x = np.zeros(2)
    u = np.array([0.01, 0.0, 1.5])
    for _ in range(int(60.0 / (zeta * om * h)) + 10):
        x = phi @ x + gamma @ u
    assert x[0] == pytest.approx(0.01 + 1.5 / k, rel=1e-9)
    assert abs(x[1]) < 1e-9


def test_links_draw_jitter_from_a_child_and_leave_the_noise_alone() -> None:
    """The links' jitter comes from the seed's first child; the noise stream does not move.

    Two draws at the reading (sensor 1, 2), two at the command (arm 1, 2).
    """
    rng = np.random.default_rng(21)
    links = Links(DelayParams(cycles=1, jitter=2, sensor_cycles=0, sensor_jitter=1),
                  (np.zeros(3), np.ones(3)), rng)
    assert np.array_equal(rng.standard_normal(4), np.random.default_rng(21).standard_normal(4))
    child = np.random.default_rng(21).spawn(1)[0].random((50, 4))
    for k in range(50):
        w1, _ = links.readings(np.full(6, float(k)), np.full(6, -float(k)))
        q1, q2 = links.commands(np.full(3, float(k)), np.full(3, 2.0 * k))
        snap = links.snapshot()
        assert snap["sensor_link1_jit"][-1] == jitter_cycles(child[k, 0], 1)
        assert snap["sensor_link2_jit"][-1] == jitter_cycles(child[k, 1], 1)
        assert snap["cmd_link1_jit"][-1] == jitter_cycles(child[k, 2], 2)
        assert snap["cmd_link2_jit"][-1] == jitter_cycles(child[k, 3], 2)
        if k == 0:  # the servos hold their start posture; the sensors have the first reading
            assert np.array_equal(q1, np.zeros(3)) and np.array_equal(q2, np.ones(3))
            assert np.array_equal(w1, np.zeros(6))
