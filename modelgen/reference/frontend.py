"""The runtime's F/T front-end (runtime/src/nnvsic_ft.c) in numpy: gravity, tare, low-pass.

Per reading of one sensor, in its frame S_i (N, N m), in this order:

1. gravity: ``c = w - w_g(R_WS)``, the payload's weight as the sensor reads it
   (:func:`payload_wrench`);
2. tare: ``u = c - b``; a tare window averages ``c`` over ``tare_cycles`` readings and then
   replaces ``b``, moving the filter state by the same amount (no step in the output);
3. low-pass: ``y += a (u - y)``, ``a = 1 - exp(-2 pi f_c dt)`` (:func:`lowpass_gain`), ``y``
   starting at the first sample; ``f_c = 0`` passes ``u`` through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


def payload_wrench(mass: float, com: Array, sign: float, rot_ws: Array, gravity: float) -> Array:
    """The weight of the payload beyond the sensor as the sensor reads it, in S_i, (6,).

    ``sign [-m g_S; -c x m g_S]`` with ``g_S = R_WS^T (0, 0, -g)``: the robot side holds the
    payload up (sign as ``ArmSection.ft_sign``).

    Parameters
    ----------
    mass, com
        Payload mass (kg) and centre of mass in S_i (3,), m.
    sign
        +1 or -1.
    rot_ws
        Orientation of S_i in {W}, (3, 3).
    gravity
        Gravity acceleration along -z of {W} (m/s^2).
    """
    f = -mass * (rot_ws.T @ np.array([0.0, 0.0, -gravity]))
    tau = np.cross(np.asarray(com, dtype=float), f)
    return np.asarray(sign * np.concatenate([f, tau]), dtype=np.float64)


def lowpass_gain(cutoff_hz: float, dt: float) -> float:
    """A = 1 - exp(-2 pi f_c dt) of the first-order low-pass (1 when ``cutoff_hz`` is 0)."""
    if not cutoff_hz > 0.0:
        return 1.0
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt)


@dataclass
class FrontEndState:
    """State of one sensor's front-end (``nnvsic_ft_state``).

    Attributes
    ----------
    bias
        Bias b in S_i (6,), N, N m.
    total
        Sum of the compensated readings of the running tare window (6,).
    y
        Low-pass state, the last output (6,).
    tare_left, tare_count
        Readings left in the running window (0: none) and readings summed.
    have_y
        False until the first reading.
    """

    bias: Array = field(default_factory=lambda: np.zeros(6))
    total: Array = field(default_factory=lambda: np.zeros(6))
    y: Array = field(default_factory=lambda: np.zeros(6))
    tare_left: int = 0
    tare_count: int = 0
    have_y: bool = False

    def copy(self) -> FrontEndState:
        """An independent copy."""
        return FrontEndState(self.bias.copy(), self.total.copy(), self.y.copy(),
                             self.tare_left, self.tare_count, self.have_y)

    def start_tare(self, tare_cycles: int) -> None:
        """Start a tare window of ``tare_cycles`` readings (``nnvsic_ft_start_tare``)."""
        self.total = np.zeros(6)
        self.tare_count = 0
        self.tare_left = max(0, int(tare_cycles))

    def step(self, raw: npt.ArrayLike, rot_ws: Array, *, mass: float, com: Array, sign: float,
             gravity: float, gain: float, tare_max: float = 0.0) -> tuple[Array, bool]:
        """One reading through gravity, tare and low-pass.

        Returns the output in S_i (6,), and whether this reading ended a tare window without
        a new bias (its force beyond ``tare_max`` > 0: a contact).
        """
        c = np.asarray(raw, dtype=float).reshape(6) - payload_wrench(mass, com, sign, rot_ws,
                                                                       gravity)
        aborted = False
        if self.tare_left > 0 and tare_max > 0.0 and (
                c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > tare_max * tare_max):
            self.tare_left = 0
            aborted = True
        if self.tare_left > 0:
            self.total = self.total + c
            self.tare_count += 1
            self.tare_left -= 1
            if self.tare_left == 0:
                b = self.total / float(self.tare_count)
                self.y = self.y - (b - self.bias)
                self.bias = b
        u = c - self.bias
        self.y = self.y + gain * (u - self.y) if self.have_y else u.copy()
        self.have_y = True
        return self.y.copy(), aborted


def reset_state(tare_cycles: int, tare_at_reset: bool) -> FrontEndState:
    """The state after ``nnvsic_reset``: bias 0, a tare window when ``tare_at_reset``."""
    s = FrontEndState()
    if tare_at_reset:
        s.start_tare(tare_cycles)
    return s
