"""Desired object trajectories of the experiments: the circle of Eq. 62 and our rectangle.

Both are written around the initial object pose x0 = [x0, y0, z0, roll0, pitch0, yaw0] with a
normalised path (u, v) of the trajectory time tau = t - t_start:

    x = x0 + A_x u,  y = y0 + A_y u,  z = z0 + A_z (v - 1),  roll = roll0 + A_r u,

pitch and yaw constant. With the paper's amplitudes (A_x, A_y, A_z, A_r) = (0.1, 0.15, 0.15,
0.2) and x0 = (0, 0, 0.885, 0, 0, 0) the circle is exactly Eq. 62:
x = 0.1 sin(pi t/40), y = 0.15 sin(pi t/40), z = 0.735 + 0.15 cos(pi t/40),
theta_x = 0.2 sin(pi t/40), period 80 s, and it starts (tau = 0) at the initial pose.

- **circle** (Eq. 62): u = sin(omega tau), v = cos(omega tau), omega = 2 pi / period.
- **rectangle** (ours; Eq. 63 is lost in the text): (u, v) runs around the square
  [-1, 1]^2 from the top middle (0, 1) in the circle's direction, through the corners (1, 1),
  (1, -1), (-1, -1), (-1, 1) and back to (0, 1), in one period. The time of each edge is
  proportional to its length in {W} (A_h = sqrt(A_x^2 + A_y^2) for the u edges, A_z for the
  v edges), so the speed along the edges is constant. Each corner is blended by a parabola of
  duration ``blend`` centred on the corner time (linear segments with parabolic blends): the
  path is C1, its acceleration piecewise constant, and it cuts the corners inside the
  rectangle, so it never leaves the extent of the circle's bounding box.

Before t_start the desired pose is x0, at rest: the arms move to the object and grasp it. At
t_start the desired velocity steps to that of the path (as Eq. 62 does, 7.9 mm/s along x).
After one period the path repeats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["TRAJECTORIES", "PaperTrajectory"]

Array = npt.NDArray[np.float64]

TRAJECTORIES = ("circle", "rectangle")
"""The trajectory kinds."""


@dataclass(frozen=True)
class PaperTrajectory:
    """A desired object trajectory x_od(t) with its first and second derivatives.

    Attributes
    ----------
    kind : str
        ``"circle"`` or ``"rectangle"``.
    pose0 : tuple of 6 float
        x0, the start pose [p; rpy] (m, rad).
    t_start : float
        Time at which the path starts (s); x0 at rest before.
    period : float
        Period of the path (s).
    amplitude : tuple of 4 float
        (A_x, A_y, A_z, A_r) in m, m, m, rad.
    blend : float
        Duration of the parabolic corner blends of the rectangle (s).
    """

    kind: str = "circle"
    pose0: tuple[float, ...] = (0.0, 0.0, 0.885, 0.0, 0.0, 0.0)
    t_start: float = 10.0
    period: float = 80.0
    amplitude: tuple[float, float, float, float] = (0.1, 0.15, 0.15, 0.2)
    blend: float = 4.0

    def __post_init__(self) -> None:
        if self.kind not in TRAJECTORIES:
            raise ValueError(f"trajectory: expected one of {', '.join(TRAJECTORIES)}, "
                             f"got {self.kind!r}")
        if self.period <= 0.0:
            raise ValueError("trajectory period must be > 0")
        if self.kind == "rectangle" and not 0.0 <= self.blend <= min(self._durations()):
            raise ValueError(f"rectangle blend must be in [0, {min(self._durations()):.3g}] s")

    # -- rectangle ---------------------------------------------------------------------------
    def _durations(self) -> list[float]:
        a_x, a_y, a_z, _ = self.amplitude
        a_h = math.hypot(a_x, a_y)
        lengths = [a_h, 2 * a_z, 2 * a_h, 2 * a_z, a_h]
        if sum(lengths) == 0.0:
            lengths = [1.0, 2.0, 2.0, 2.0, 1.0]
        total = sum(lengths)
        return [self.period * x / total for x in lengths]

    def _rect_uv(self, tau: float) -> tuple[Array, Array, Array]:
        vias = np.array([[0.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0],
                         [0.0, 1.0]])
        durs = self._durations()
        times = np.concatenate([[0.0], np.cumsum(durs)])
        vel = [(vias[k + 1] - vias[k]) / durs[k] for k in range(5)]
        tb = self.blend
        # Which segment, and are we inside a corner blend (corners 1..4)?
        for k in range(1, 5):
            if abs(tau - times[k]) < 0.5 * tb:
                s = tau - (times[k] - 0.5 * tb)
                start = vias[k] - vel[k - 1] * 0.5 * tb
                acc = (vel[k] - vel[k - 1]) / tb
                return start + vel[k - 1] * s + 0.5 * acc * s * s, vel[k - 1] + acc * s, acc
        k = int(np.searchsorted(times, tau, side="right")) - 1
        k = min(max(k, 0), 4)
        return vias[k] + vel[k] * (tau - times[k]), vel[k].copy(), np.zeros(2)

    # -- common ------------------------------------------------------------------------------
    def path(self, tau: float) -> tuple[Array, Array, Array]:
        """Normalised path (u, v) and its first and second derivatives at tau >= 0."""
        tau = math.fmod(tau, self.period)
        if self.kind == "circle":
            om = 2.0 * math.pi / self.period
            s, c = math.sin(om * tau), math.cos(om * tau)
            return (np.array([s, c]), np.array([om * c, -om * s]),
                    np.array([-om * om * s, -om * om * c]))
        return self._rect_uv(tau)

    def __call__(self, t: float) -> tuple[Array, Array, Array]:
        """Desired pose x_od, velocity and acceleration at time t, each (6,) [p; rpy]."""
        x0 = np.array(self.pose0, dtype=float)
        tau = t - self.t_start
        if tau < 0.0:
            return x0, np.zeros(6), np.zeros(6)
        uv, duv, dduv = self.path(tau)
        a_x, a_y, a_z, a_r = self.amplitude
        gain_u = np.array([a_x, a_y, 0.0, a_r, 0.0, 0.0])
        gain_v = np.array([0.0, 0.0, a_z, 0.0, 0.0, 0.0])
        x = x0 + gain_u * uv[0] + gain_v * (uv[1] - 1.0)
        dx = gain_u * duv[0] + gain_v * duv[1]
        ddx = gain_u * dduv[0] + gain_v * dduv[1]
        return x, dx, ddx
