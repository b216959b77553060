"""Plant-independent effects of real hardware: link delay with jitter, the F/T sensor's own filter.

These helpers sit *around* a plant's dynamics, so any plant (the analytic one of
:mod:`modelgen.sim.plants.analytic`, a MuJoCo one) gets the same effect from one implementation:

- :class:`DelayLine` delays a stream of samples (joint commands on their way to a robot, F/T
  readings on their way to the controller) by a fixed number of control periods plus a random
  extra delay per sample (jitter). The receiver uses the newest sample that has arrived.
  :class:`Links` holds the four lines of a dual-arm cell (commands to arm 1 and 2, readings of
  sensor 1 and 2) and their jitter Generator: a plant passes its readings through
  :meth:`Links.readings` and the controller's commands through :meth:`Links.commands`.
- :class:`SensorFilter` is the F/T sensor's internal first-order low-pass filter, run at the
  plant's own sub-step on the wrench in the sensor frame.
- :func:`joint_transition` discretises a torsional spring-damper between a motor and a link of
  given inertia exactly over a sub-step (the harmonic drive of an elastic joint); the plant
  calls it once per joint and steps the link with the matrices it returns.

The parameters of the effects are the dataclasses :class:`DelayParams`, :class:`ElasticParams`
and :class:`FilterParams` (fields of :class:`modelgen.sim.world.PlantParams`). Everything is
deterministic: the jitter is drawn by the caller from a numpy Generator and passed in as a
uniform number in [0, 1), so a compiled plant can replay the same draws.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from modelgen.sim.world import DelayParams, FilterParams

Array = npt.NDArray[np.float64]


def jitter_cycles(u: float, jitter: int) -> int:
    """The extra delay of one sample (cycles) from a uniform draw u in [0, 1)."""
    if jitter <= 0:
        return 0
    return min(jitter, int(math.floor(u * (jitter + 1))))


class DelayLine:
    """A link that delays samples by ``cycles`` control periods plus a per-sample jitter.

    Call :meth:`send` once per control period, in order; it returns the sample the receiver
    uses in that period. Until the first sample arrives the receiver has ``initial`` (the
    stream is taken to have been sending it before the start), or the first sample if
    ``initial`` is None.

    Parameters
    ----------
    cycles
        Fixed delay (control periods, >= 0).
    jitter
        Largest random extra delay (control periods, >= 0).
    initial
        What the stream sent before the start (a servo's hold posture), or None.

    Attributes
    ----------
    length : int
        Samples held: ``cycles + jitter + 1``.
    """

    def __init__(self, cycles: int, jitter: int, initial: npt.ArrayLike | None = None
                 ) -> None:
        if cycles < 0 or jitter < 0:
            raise ValueError(f"delay and jitter must be >= 0 cycles, got {cycles}, {jitter}")
        self.cycles = int(cycles)
        self.jitter = int(jitter)
        self.length = self.cycles + self.jitter + 1
        self._k = 0
        self._seq = np.zeros(self.length, dtype=np.int64)
        self._jit = np.zeros(self.length, dtype=np.int64)
        self._x: Array | None = None
        self._head = 0  # slot of the oldest sample
        if initial is not None:
            self._prefill(np.array(initial, dtype=float))

    def _prefill(self, x: Array) -> None:
        """The stream before the start: x sent in each of the ``length`` last periods."""
        self._x = np.tile(x, (self.length, 1))
        self._seq[:] = self._k - self.length + np.arange(self.length)
        self._jit[:] = 0
        self._head = 0

    def send(self, sample: npt.ArrayLike, u: float) -> Array:
        """Send this period's sample (with the jitter draw u in [0, 1)); return the one used.

        Returns
        -------
        ndarray
            A copy of the newest sample that has arrived by this period.
        """
        x = np.array(sample, dtype=float)
        k = self._k
        if self._x is None:  # the stream before the start: this sample, already arrived
            self._prefill(x)
        assert self._x is not None
        slot = self._head
        self._x[slot] = x
        self._seq[slot] = k
        self._jit[slot] = jitter_cycles(u, self.jitter)
        self._head = (slot + 1) % self.length
        best = -1
        best_seq = 0
        for m in range(self.length):  # the oldest always qualifies: seq = k - cycles - jitter
            s = int(self._seq[m])
            if s + self.cycles + int(self._jit[m]) <= k and (best < 0 or s > best_seq):
                best, best_seq = m, s
        self._k = k + 1
        return self._x[best].copy()

    def snapshot(self) -> tuple[Array, Array, Array]:
        """Samples (length, m), their send periods and their jitters (length,), oldest first.

        Before the first :meth:`send` the samples are empty (0, 0) and the rest zero.
        """
        order = [(self._head + j) % self.length for j in range(self.length)]
        if self._x is None:
            return (np.zeros((0, 0)), np.zeros(self.length), np.zeros(self.length))
        return (self._x[order].copy(), self._seq[order].astype(float),
                self._jit[order].astype(float))


class Links:
    """The four links of a dual-arm cell, with the jitter drawn from the case's seed.

    Parameters
    ----------
    params
        Delay and jitter of the command and the sensor links.
    q0
        The arms' start postures: each servo holds it until the first command arrives.
    rng
        The plant's noise Generator (the one seeded with the case's seed); the jitter comes
        from its first spawned child, so the noise stream is unchanged and a compiled plant
        can replay the draws (``numpy.random.default_rng(seed).spawn(1)[0]``: per period two
        uniforms at the reading, sensor 1 then 2, two at the command, arm 1 then 2).
    """

    NAMES = ("cmd_link1", "cmd_link2", "sensor_link1", "sensor_link2")
    """Names of the lines in :meth:`snapshot`, in the order of the compiled plant's."""

    def __init__(self, params: DelayParams, q0: tuple[npt.ArrayLike, npt.ArrayLike],
                 rng: np.random.Generator) -> None:
        self.rng = rng.spawn(1)[0]
        self.lines = (DelayLine(params.cycles, params.jitter, q0[0]),
                      DelayLine(params.cycles, params.jitter, q0[1]),
                      DelayLine(params.sensor_cycles, params.sensor_jitter),
                      DelayLine(params.sensor_cycles, params.sensor_jitter))

    def readings(self, w1: npt.ArrayLike, w2: npt.ArrayLike) -> tuple[Array, Array]:
        """Pass the F/T readings of this period; return the ones the controller receives."""
        u = self.rng.random(2)
        return self.lines[2].send(w1, float(u[0])), self.lines[3].send(w2, float(u[1]))

    def commands(self, q1: npt.ArrayLike, q2: npt.ArrayLike) -> tuple[Array, Array]:
        """Pass the joint commands of this period; return the ones that reach the servos."""
        u = self.rng.random(2)
        return self.lines[0].send(q1, float(u[0])), self.lines[1].send(q2, float(u[1]))

    def snapshot(self) -> dict[str, Array]:
        """Per line (:data:`NAMES`): its samples, ``<name>_seq`` and ``<name>_jit``."""
        out: dict[str, Array] = {}
        for name, line in zip(self.NAMES, self.lines, strict=True):
            x, seq, jit = line.snapshot()
            out.update({name: x, f"{name}_seq": seq, f"{name}_jit": jit})
        return out


def lag_factor(cutoff: float, h: float) -> float:
    """Per-step factor ``1 - exp(-2 pi f_c h)`` of a first-order low-pass at cut-off f_c (Hz)."""
    if cutoff <= 0.0:
        return 1.0
    return 1.0 - math.exp(-2.0 * math.pi * cutoff * h)


class SensorFilter:
    """The first-order low-pass inside an F/T sensor, y <- y + beta (x - y) every sub-step.

    Parameters
    ----------
    params
        The filter's cut-off.
    h
        The step at which the plant calls :meth:`update` (s), the sensor's internal rate.
    x0
        The wrench the filter starts from (its input at rest), (6,).

    Attributes
    ----------
    beta : float
        :func:`lag_factor` of the cut-off and h.
    y : ndarray, shape (6,)
        The filtered wrench [f; tau] in the sensor frame (N, N m).
    """

    def __init__(self, params: FilterParams, h: float, x0: npt.ArrayLike) -> None:
        self.beta = lag_factor(params.cutoff, h)
        self.y = np.array(x0, dtype=float)

    def update(self, x: npt.ArrayLike) -> Array:
        """Advance one step with input x (6,); return the filtered wrench."""
        self.y = self.y + self.beta * (np.asarray(x, dtype=float) - self.y)
        return self.y


def expm(a: npt.ArrayLike) -> Array:
    """Matrix exponential by scaling and squaring of a degree-18 Taylor series (small matrices).

    Accurate to a few ulp relative to the norm for the 5 x 5 systems of
    :func:`joint_transition` (numpy has no expm, and the plant needs no SciPy).
    """
    m = np.array(a, dtype=float)
    norm = float(np.max(np.sum(np.abs(m), axis=1))) if m.size else 0.0
    s = max(0, int(math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0)
    x = m / (2.0 ** s)
    term = np.eye(m.shape[0])
    out = np.eye(m.shape[0])
    for k in range(1, 19):
        term = term @ x / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def joint_transition(stiffness: float, damping: float, inertia: float, h: float
                     ) -> tuple[Array, Array]:
    """Exact step of a link on a spring-damper to its motor, inputs held over the step.

    The link angle q and rate v obey ``I dv/dt = k (theta - q) + c (dtheta - v) + tau`` with
    the motor angle theta, its rate dtheta and the external joint torque tau held constant over
    the step h (zero-order hold). Then ``[q, v](t + h) = Phi [q, v](t) + Gamma [theta, dtheta,
    tau]`` exactly, whatever k h^2 / I: the step stays stable for stiff joints on light links.

    Parameters
    ----------
    stiffness, damping, inertia
        k (N m/rad), c (N m s/rad), I (kg m^2), all > 0 (k, I) and >= 0 (c).
    h
        Step (s).

    Returns
    -------
    phi : ndarray, shape (2, 2)
    gamma : ndarray, shape (2, 3)
    """
    k, c, i = float(stiffness), float(damping), float(inertia)
    aug = np.zeros((5, 5))
    aug[0, 1] = 1.0
    aug[1, 0] = -k / i
    aug[1, 1] = -c / i
    aug[1, 2] = k / i
    aug[1, 3] = c / i
    aug[1, 4] = 1.0 / i
    e = expm(aug * h)
    return e[:2, :2].copy(), e[:2, 2:].copy()
