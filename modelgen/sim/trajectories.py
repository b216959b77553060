"""Desired object trajectories: the circle of Eq. 62, our rectangle, and a user's path file.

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

A user's path
-------------
A CSV file (:func:`load_path`) with the header ``t,x,y,z,roll,pitch,yaw`` (any column order;
blank lines and lines starting with ``#`` are skipped): the object pose relative to the
scene's pose0, x0 + [x, y, z, roll, pitch, yaw], at the path time tau = t - t_start (s, m,
rad). The first sample is t = 0 at 0 (the object rests at pose0 until the path starts), t
increases strictly. Between the samples each coordinate follows a C2 spline:

- the **clamped cubic spline** through the samples with zero velocity at both ends (the
  tridiagonal system of the knots' second derivatives), giving each knot its velocity and
  acceleration;
- except on the **first and last segments**, which are the quintics that match the position,
  velocity and acceleration of the cubic at their inner knot and are at rest (zero velocity
  and zero acceleration) at the path's ends. With two samples the path is one minimum-jerk
  quintic.

Position, velocity and acceleration are continuous everywhere, also at t_start and at the
end, after which the last sample is held (velocity and acceleration 0); the path does not
repeat. Its speed (the spline's, sampled 16 times per segment) must stay within the command
limits: the object's linear speed within ``safety.v_tool_max`` (m/s) and its angular rate
|w| (rad/s, from the rpy rates) within ``safety.qd_max``. A bad file is one line
(:class:`modelgen.errors.NnvsicError`).
"""

from __future__ import annotations

import functools
import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from modelgen.config import SafetySection
from modelgen.errors import NnvsicError

__all__ = ["PATH_COLUMNS", "PATH_MAX_BYTES", "PATH_MAX_ROWS", "TRAJECTORIES", "PaperTrajectory",
           "PathTrajectory", "Trajectory", "UserPath", "is_paper", "load_path",
           "make_trajectory", "path_speeds", "resolve_path", "scene_path", "spline_coefficients",
           "trajectory_label"]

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


# -- a user's path ---------------------------------------------------------------------------

PATH_COLUMNS = ("t", "x", "y", "z", "roll", "pitch", "yaw")
"""The header of a path file: time (s), position (m), roll-pitch-yaw (rad)."""

PATH_MAX_BYTES = 16 * 2**20
"""Largest path file read (bytes)."""

PATH_MAX_ROWS = 100_000
"""Most samples of a path file."""

START_TOL = 1e-9
"""The first sample must be the scene's pose0 within this (m, rad): the path starts there."""


@dataclass(frozen=True, eq=False)
class UserPath:
    """A user's path: samples of the object pose relative to pose0 and their C2 spline.

    The spline (module docstring, "A user's path") is stored per segment k in [t_k, t_{k+1}]
    as the coefficients of x_j(t) - x0_j = sum_p c[k, j, p] s^p, s = t - t_k.

    Attributes
    ----------
    name : str
        The file's name, for reports.
    digest : str
        SHA-256 of the file's bytes (hex).
    times : ndarray, shape (N + 1,)
        Sample times (s), t_0 = 0, strictly increasing.
    samples : ndarray, shape (N + 1, 6)
        Poses relative to pose0 [x, y, z, roll, pitch, yaw] (m, rad); the first is 0.
    coef : ndarray, shape (N, 6, 6)
        Segment, coordinate, power (0..5).
    """

    name: str
    digest: str
    times: Array
    samples: Array
    coef: Array

    @property
    def t_end(self) -> float:
        """The last sample's time (s): the pose is held after it."""
        return float(self.times[-1])

    @property
    def segments(self) -> int:
        """Number of spline segments (samples - 1)."""
        return int(self.coef.shape[0])

    def record(self) -> dict[str, object]:
        """What a result records of the path: file name, content digest, samples, length."""
        return {"file": self.name, "sha256": self.digest, "samples": int(len(self.times)),
                "t_end_s": self.t_end}

    def __call__(self, tau: float) -> tuple[Array, Array, Array]:
        """Pose relative to pose0, its rate and second derivative at path time tau, each (6,).

        Before 0 and after :attr:`t_end` the path rests at its first and last sample. The
        order of operations is that of csrc/nnsim_traj.c (Horner), so that both agree to the
        last bit.
        """
        if tau <= 0.0:
            return self.samples[0].copy(), np.zeros(6), np.zeros(6)
        if tau >= self.times[-1]:
            return self.samples[-1].copy(), np.zeros(6), np.zeros(6)
        k = int(np.searchsorted(self.times, tau, side="right")) - 1
        k = min(max(k, 0), self.segments - 1)
        s = tau - float(self.times[k])
        c = self.coef[k]
        x = ((((c[:, 5] * s + c[:, 4]) * s + c[:, 3]) * s + c[:, 2]) * s + c[:, 1]) * s + c[:, 0]
        dx = (((5.0 * c[:, 5] * s + 4.0 * c[:, 4]) * s + 3.0 * c[:, 3]) * s
              + 2.0 * c[:, 2]) * s + c[:, 1]
        ddx = ((20.0 * c[:, 5] * s + 12.0 * c[:, 4]) * s + 6.0 * c[:, 3]) * s + 2.0 * c[:, 2]
        return x, dx, ddx


def spline_coefficients(times: Array, samples: Array) -> Array:
    """The C2 spline through the samples, at rest at both ends (module docstring).

    Parameters
    ----------
    times : ndarray, shape (N + 1,)
        Strictly increasing (s), N >= 1.
    samples : ndarray, shape (N + 1, d)
        Values at the times.

    Returns
    -------
    ndarray, shape (N, d, 6)
        Coefficients of s^0 .. s^5 per segment and coordinate.
    """
    t = np.asarray(times, dtype=float)
    y = np.asarray(samples, dtype=float)
    n = len(t) - 1
    h = np.diff(t)
    slope = np.diff(y, axis=0) / h[:, None]
    # clamped cubic spline, y' = 0 at both ends: tridiagonal system in the knots' y''
    sub = np.concatenate([h, [0.0]])            # below the diagonal (row k+1 uses sub[k])
    diag = np.empty(n + 1)
    diag[0], diag[n] = 2.0 * h[0], 2.0 * h[n - 1]
    diag[1:n] = 2.0 * (h[:-1] + h[1:])
    rhs = np.empty_like(y)
    rhs[0] = 6.0 * slope[0]
    rhs[n] = -6.0 * slope[n - 1]
    rhs[1:n] = 6.0 * (slope[1:] - slope[:-1])
    sup = np.concatenate([h, [0.0]])            # above the diagonal (row k uses sup[k])
    # Thomas algorithm (diagonally dominant: no pivoting needed)
    cp = np.zeros(n + 1)
    dp = np.zeros_like(y)
    cp[0] = sup[0] / diag[0]
    dp[0] = rhs[0] / diag[0]
    for k in range(1, n + 1):
        den = diag[k] - sub[k - 1] * cp[k - 1]
        cp[k] = sup[k] / den if k < n else 0.0
        dp[k] = (rhs[k] - sub[k - 1] * dp[k - 1]) / den
    acc = np.zeros_like(y)
    acc[n] = dp[n]
    for k in range(n - 1, -1, -1):
        acc[k] = dp[k] - cp[k] * acc[k + 1]
    vel = np.zeros_like(y)
    vel[:n] = slope - h[:, None] * (2.0 * acc[:-1] + acc[1:]) / 6.0
    vel[n] = 0.0
    vel[0] = 0.0
    coef = np.zeros((n, y.shape[1], 6))
    coef[:, :, 0] = y[:-1]
    coef[:, :, 1] = vel[:-1]
    coef[:, :, 2] = 0.5 * acc[:-1]
    coef[:, :, 3] = (acc[1:] - acc[:-1]) / (6.0 * h[:, None])
    # the end segments: quintics that also bring the acceleration to 0 (at rest, C2 with the
    # hold before and after the path)
    a_end = acc.copy()
    a_end[0] = 0.0
    a_end[n] = 0.0
    for k in {0, n - 1}:
        coef[k] = _quintic(y[k], vel[k], a_end[k], y[k + 1], vel[k + 1], a_end[k + 1], h[k])
    return coef


def _quintic(y0: Array, v0: Array, a0: Array, y1: Array, v1: Array, a1: Array, h: float
             ) -> Array:
    """Quintic Hermite coefficients (d, 6) from (y, y', y'') at s = 0 to those at s = h."""
    dy = y1 - y0
    out = np.zeros((len(y0), 6))
    out[:, 0] = y0
    out[:, 1] = v0
    out[:, 2] = 0.5 * a0
    out[:, 3] = (20.0 * dy - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h * h) / (2.0 * h**3)
    out[:, 4] = (-30.0 * dy + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h * h) / (
        2.0 * h**4)
    out[:, 5] = (12.0 * dy - 6.0 * (v1 + v0) * h - (a0 - a1) * h * h) / (2.0 * h**5)
    return out


def path_speeds(path: UserPath, per_segment: int = 16) -> tuple[Array, Array, Array]:
    """Times (s), linear speeds (m/s) and angular rates (rad/s) of the spline, sampled.

    ``per_segment`` points per segment (and the last sample); the angular rate is |w| in {W}
    of the rotation rpy(t) relative to pose0 (pose0's own rotation does not change it).
    Vectorised over the segments, in chunks (a path of :data:`PATH_MAX_ROWS` samples takes
    about a second).
    """
    frac = np.arange(per_segment) / per_segment
    h = np.diff(path.times)
    times, lin, ang = [], [], []
    for lo in range(0, path.segments, 4096):
        c = path.coef[lo:lo + 4096]                         # (m, 6, 6)
        s = (h[lo:lo + 4096, None] * frac)[:, :, None]      # (m, per, 1)
        cc = c[:, None, :, :]                               # (m, 1, 6, 6)
        x = ((((cc[..., 5] * s + cc[..., 4]) * s + cc[..., 3]) * s + cc[..., 2]) * s
             + cc[..., 1]) * s + cc[..., 0]                 # (m, per, 6)
        dx = (((5.0 * cc[..., 5] * s + 4.0 * cc[..., 4]) * s + 3.0 * cc[..., 3]) * s
              + 2.0 * cc[..., 2]) * s + cc[..., 1]
        pitch, yaw = x[..., 4], x[..., 5]
        dr, dp, dy = dx[..., 3], dx[..., 4], dx[..., 5]
        cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        # w = E(rpy) d(rpy)/dt, ZYX: E = [[cy cp, -sy, 0], [sy cp, cy, 0], [-sp, 0, 1]]
        w = np.stack([cy * cp * dr - sy * dp, sy * cp * dr + cy * dp, -sp * dr + dy], axis=-1)
        times.append((path.times[:-1][lo:lo + 4096, None] + s[..., 0]).reshape(-1))
        lin.append(np.linalg.norm(dx[..., :3], axis=-1).reshape(-1))
        ang.append(np.linalg.norm(w, axis=-1).reshape(-1))
    times.append(path.times[-1:])
    lin.append(np.zeros(1))
    ang.append(np.zeros(1))
    return np.concatenate(times), np.concatenate(lin), np.concatenate(ang)


def _parse_path(text: str, name: str) -> tuple[Array, Array]:
    """The (times, samples) of a path file's text (module docstring); one-line errors."""
    lines = [(i, ln) for i, ln in enumerate(text.splitlines(), start=1)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise NnvsicError(f"{name}: the path file is empty (expected the header "
                          f"{','.join(PATH_COLUMNS)} and at least 2 samples)")
    head_no, head = lines[0]
    cols = [c.strip() for c in head.split(",")]
    missing = [c for c in PATH_COLUMNS if c not in cols]
    extra = [c for c in cols if c not in PATH_COLUMNS]
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if missing or extra or dup:
        what = "; ".join(x for x in (
            f"missing column(s) {', '.join(missing)}" if missing else "",
            f"unknown column(s) {', '.join(repr(c) for c in extra)}" if extra else "",
            f"repeated column(s) {', '.join(dup)}" if dup else "") if x)
        raise NnvsicError(f"{name}:{head_no}: bad header: {what} (expected "
                          f"{','.join(PATH_COLUMNS)})")
    rows = lines[1:]
    if len(rows) < 2:
        raise NnvsicError(f"{name}: {len(rows)} sample(s); a path needs at least 2 (t = 0 at "
                          "pose0, and where it goes)")
    if len(rows) > PATH_MAX_ROWS:
        raise NnvsicError(f"{name}: {len(rows)} samples are more than {PATH_MAX_ROWS}")
    order = [cols.index(c) for c in PATH_COLUMNS]
    data = np.empty((len(rows), 7))
    for r, (no, ln) in enumerate(rows):
        fields = ln.split(",")
        if len(fields) != len(cols):
            raise NnvsicError(f"{name}:{no}: {len(fields)} fields, the header has {len(cols)}")
        for j, src in enumerate(order):
            raw = fields[src].strip()
            try:
                v = float(raw)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise NnvsicError(f"{name}:{no}: {PATH_COLUMNS[j]} = '{raw}' is not a finite "
                                  "number")
            data[r, j] = v
        if r == 0 and data[0, 0] != 0.0:
            raise NnvsicError(f"{name}:{no}: the first sample is at t = {data[0, 0]:g} s; the "
                              "path starts at t = 0")
        if r > 0 and not data[r, 0] > data[r - 1, 0]:
            raise NnvsicError(f"{name}:{no}: t = {data[r, 0]:g} s does not come after "
                              f"{data[r - 1, 0]:g} s (t must increase strictly)")
    if np.max(np.abs(data[0, 1:])) > START_TOL:
        raise NnvsicError(f"{name}:{rows[0][0]}: the first sample must be 0,0,0,0,0,0 (the "
                          "path is relative to the scene's pose0 and starts there)")
    data[0, 1:] = 0.0  # exactly pose0 (within START_TOL above)
    return data[:, 0].copy(), data[:, 1:].copy()


def load_path(file: str | Path, *, v_max: float | None = None, w_max: float | None = None
              ) -> UserPath:
    """Read and check a path file, and fit its spline (cached by file, size and mtime).

    Parameters
    ----------
    file
        CSV with the header ``t,x,y,z,roll,pitch,yaw`` (module docstring).
    v_max, w_max
        The command limits the path must respect: the object's linear speed at most
        ``v_max`` (m/s, the scene's ``safety.v_tool_max``) and its angular rate at most
        ``w_max`` (rad/s, ``safety.qd_max``); None: not checked.

    Raises
    ------
    NnvsicError
        One line naming the problem: unreadable, too large, empty, a bad header, a row of
        the wrong length, a value that is not a finite number, t not strictly increasing
        from 0, a first sample other than pose0, or a motion faster than the limits.
    """
    p = Path(file)
    try:
        st = p.stat()
    except OSError as exc:
        raise NnvsicError(f"{p}: cannot read the path file ({exc.strerror or exc})") from exc
    if not p.is_file():
        raise NnvsicError(f"{p}: the path is not a file")
    if st.st_size > PATH_MAX_BYTES:
        raise NnvsicError(f"{p}: {st.st_size} bytes; a path file may hold at most "
                          f"{PATH_MAX_BYTES} bytes")
    return _load_cached(str(p.resolve()), p.name, st.st_mtime_ns, st.st_size, v_max, w_max)


@functools.lru_cache(maxsize=16)
def _load_cached(resolved: str, name: str, _mtime: int, _size: int, v_max: float | None,
                 w_max: float | None) -> UserPath:
    try:
        raw = Path(resolved).read_bytes()
        text = raw.decode("utf-8-sig")
    except OSError as exc:
        raise NnvsicError(f"{name}: cannot read the path file ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise NnvsicError(f"{name}: the path file is not UTF-8 text ({exc.reason} at byte "
                          f"{exc.start})") from exc
    if len(raw) > PATH_MAX_BYTES:
        raise NnvsicError(f"{name}: {len(raw)} bytes; a path file may hold at most "
                          f"{PATH_MAX_BYTES} bytes")
    times, samples = _parse_path(text, name)
    path = UserPath(name=name, digest=hashlib.sha256(raw).hexdigest(), times=times,
                    samples=samples, coef=spline_coefficients(times, samples))
    if v_max is not None or w_max is not None:
        ts, lin, ang = path_speeds(path)
        for what, speed, limit, unit, key in (("moves the object at", lin, v_max, "m/s",
                                               "safety.v_tool_max"),
                                              ("turns the object at", ang, w_max, "rad/s",
                                               "safety.qd_max")):
            if limit is None:
                continue
            k = int(np.argmax(speed))
            if speed[k] > limit:
                seg = min(int(np.searchsorted(times, ts[k], side="right")) - 1, len(times) - 2)
                raise NnvsicError(
                    f"{name}: the path {what} {speed[k]:.3g} {unit} at t = {ts[k]:.3g} s "
                    f"(between the samples at {times[seg]:g} and {times[seg + 1]:g} s), "
                    f"faster than {key} = {limit:g} {unit} allows")
    return path


@dataclass(frozen=True)
class PathTrajectory:
    """A user's path as the desired object trajectory x_od(t) (same interface as the paper's).

    Attributes
    ----------
    path : UserPath
        The path (relative to pose0).
    pose0 : tuple of 6 float
        x0, the scene's initial object pose [p; rpy] (m, rad).
    t_start : float
        Time at which the path's t = 0 falls (s); x0 at rest before.
    """

    path: UserPath
    pose0: tuple[float, ...] = (0.0, 0.0, 0.885, 0.0, 0.0, 0.0)
    t_start: float = 10.0

    @property
    def kind(self) -> str:
        """``"path"``."""
        return "path"

    @property
    def label(self) -> str:
        """The file's name."""
        return self.path.name

    @property
    def period(self) -> float:
        """The path's length in time (s): its last sample's t (it does not repeat)."""
        return self.path.t_end

    def __call__(self, t: float) -> tuple[Array, Array, Array]:
        """Desired pose x_od, velocity and acceleration at time t, each (6,) [p; rpy]."""
        x0 = np.array(self.pose0, dtype=float)
        tau = t - self.t_start
        if tau < 0.0:
            return x0, np.zeros(6), np.zeros(6)
        x, dx, ddx = self.path(tau)
        return x0 + x, dx, ddx


Trajectory = PaperTrajectory | PathTrajectory
"""A desired object trajectory: the paper's or a user's."""


def is_paper(spec: str) -> bool:
    """Whether a ``--trajectory`` value names a paper trajectory (else it is a path file)."""
    return spec in TRAJECTORIES


def trajectory_label(spec: str | UserPath) -> str:
    """A short name for tables and file names: the kind, or the path file's stem."""
    if isinstance(spec, UserPath):
        return Path(spec.name).stem
    return spec if is_paper(spec) else Path(spec).stem


def resolve_path(spec: str | UserPath, *, v_max: float | None = None,
                 w_max: float | None = None) -> str | UserPath:
    """``circle``/``rectangle`` as they are; a file name loaded (:func:`load_path`).

    Raises
    ------
    NnvsicError
        For a bad file, or a name that is neither a trajectory nor a file.
    """
    if isinstance(spec, UserPath) or is_paper(spec):
        return spec
    if not Path(spec).suffix and "/" not in spec and not Path(spec).exists():
        raise NnvsicError(f"unknown trajectory '{spec}' (known: {', '.join(TRAJECTORIES)}, or a "
                          f"path file with the header {','.join(PATH_COLUMNS)})")
    return load_path(spec, v_max=v_max, w_max=w_max)


def scene_path(spec: str | UserPath, safety: SafetySection) -> str | UserPath:
    """:func:`resolve_path` with the speed limits of a scene's ``[safety]`` section.

    The limits are ``v_tool_max`` (m/s) and ``qd_max`` (rad/s).
    """
    return resolve_path(spec, v_max=float(safety.v_tool_max), w_max=float(safety.qd_max))


def make_trajectory(spec: str | UserPath, pose0: Sequence[float], t_start: float,
                    period: float) -> Trajectory:
    """The trajectory of a spec: a paper kind (with ``period``) or a user's path."""
    sp = resolve_path(spec)
    if isinstance(sp, UserPath):
        return PathTrajectory(path=sp, pose0=tuple(float(v) for v in pose0), t_start=t_start)
    return PaperTrajectory(kind=sp, pose0=tuple(float(v) for v in pose0), t_start=t_start,
                           period=period)
