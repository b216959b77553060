"""The simulated world's parameters: servos, mismatch, object, support, sensors, pushes, effects.

Frozen dataclasses that every plant reads (:mod:`modelgen.sim.plants`); a
:class:`modelgen.sim.scenarios.Scenario` holds one :class:`PlantParams`. Units: SI (m, s, N,
N/m, rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


Vec3 = tuple[float, float, float]


Vec6 = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class DelayParams:
    """Communication delay of the links between the controller and the two robots and sensors.

    A sample sent in control period k arrives in period ``k + cycles + j_k``, with the jitter
    ``j_k`` drawn uniformly from {0, ..., jitter} per sample and per link; the receiver uses
    the newest sample that has arrived (a late one never replaces a newer one). The links of
    arm 1 and arm 2 (and of sensor 1 and sensor 2) draw their jitter independently.

    Attributes
    ----------
    cycles : int
        Fixed delay of every joint command (control periods), on top of the servo's own
        ``servo.delay_cycles``.
    jitter : int
        Largest random extra delay of a joint command (control periods).
    sensor_cycles : int
        Fixed delay of every F/T reading (control periods).
    sensor_jitter : int
        Largest random extra delay of an F/T reading (control periods).
    """

    cycles: int = 0
    jitter: int = 0
    sensor_cycles: int = 0
    sensor_jitter: int = 0


@dataclass(frozen=True)
class ElasticParams:
    """Joint elasticity: a torsional spring-damper between each motor and its link.

    Attributes
    ----------
    stiffness : tuple of float
        k_j of each joint (N m/rad; N/m for a prismatic joint): one value for every joint or
        one per joint; empty: rigid joints (no effect).
    damping_ratio : float
        zeta_j of each joint: c_j = 2 zeta_j sqrt(k_j I_j).
    inertia : tuple of float
        Effective link inertia I_j of each joint (kg m^2; kg for a prismatic joint), one value
        or one per joint; empty: the diagonal of the true arm's joint-space inertia matrix at
        its rest posture (Pinocchio's CRBA on the URDF's inertias).
    """

    stiffness: tuple[float, ...] = ()
    damping_ratio: float = 0.05
    inertia: tuple[float, ...] = ()

    @property
    def enabled(self) -> bool:
        """Whether the joints are elastic."""
        return len(self.stiffness) > 0


@dataclass(frozen=True)
class FilterParams:
    """The F/T sensor's internal low-pass filter (both sensors).

    Attributes
    ----------
    cutoff : float
        Cut-off frequency f_c of a first-order low-pass filter on every wrench component in
        the sensor frame (Hz); time constant 1 / (2 pi f_c), so at low frequency the reading
        lags by that much. 0: no filter.
    """

    cutoff: float = 0.0

    @property
    def enabled(self) -> bool:
        """Whether the sensors filter."""
        return self.cutoff > 0.0


@dataclass(frozen=True)
class ServoParams:
    """Joint servos of both arms.

    Attributes
    ----------
    tau : float
        Time constant of the first-order lag of every joint (s); 0 follows instantly.
    delay_cycles : int
        Whole control periods between a command and the servo's use of it.
    tau_scale1, tau_scale2 : tuple of float
        Factor on ``tau`` for each joint of arm 1 and of arm 2 (one value for every joint of
        the arm, or one per joint; 0 follows instantly): servos whose bandwidth differs
        between the arms and between the joints of one arm. Default empty, a factor of 1 on
        every joint, so the feature is off: the paper gives no figure for how its two arms'
        servos differ (it reports only the consequence, Fig. 14: the internal force jumps by
        about 8.6 N at each push, which it blames on position tracking errors on a stiff
        box), and we have no other source for a size. What a size does was measured with
        ``bench/push_coupling.py`` (docs/simulation.md, "Pushes and the squeeze"): on the held
        plastic box, a 20 N push along y_O moves the true squeeze by 0.8, 1.6 and 7 N with
        ``tau_scale2`` 2, 3 and 10, and a 20 N push along Z by at most 0.18 N.
    """

    tau: float = 0.02
    delay_cycles: int = 0
    tau_scale1: tuple[float, ...] = ()
    tau_scale2: tuple[float, ...] = ()

    def joint_taus(self, arm: int, n: int) -> tuple[float, ...]:
        """The time constant of each of the n joints of arm ``arm`` (0 or 1), in s.

        Raises
        ------
        ValueError
            When the scale holds neither 1 nor n values, or a negative or non-finite one.
        """
        scale = (self.tau_scale1, self.tau_scale2)[arm]
        vals = list(scale) if scale else [1.0]
        if len(vals) == 1:
            vals = vals * n
        if len(vals) != n:
            raise ValueError(f"plant.servo.tau_scale{arm + 1}: expected 1 or {n} values, "
                             f"got {len(vals)}")
        if not all(math.isfinite(v) and v >= 0.0 for v in vals):
            raise ValueError(f"plant.servo.tau_scale{arm + 1}: every factor must be finite "
                             f"and >= 0, got {list(scale)}")
        return tuple(self.tau * float(v) for v in vals)


@dataclass(frozen=True)
class ArmMismatch:
    """How the true arm differs from the controller's model (all zero: no mismatch).

    Attributes
    ----------
    base_xyz : tuple of 3 float
        Offset of the true base in {W} (m), applied before the nominal base placement.
    base_rpy : tuple of 3 float
        Rotation of that offset, roll-pitch-yaw (rad).
    link_scale : float
        Factor on every link length: the translations of the joint placements past the first
        joint and of the tool frame placement (1: none).
    joint_bias : tuple of float
        True joint angle minus encoder reading (rad, or m for a prismatic joint), per joint;
        a single value applies to every joint; empty: none.
    """

    base_xyz: Vec3 = (0.0, 0.0, 0.0)
    base_rpy: Vec3 = (0.0, 0.0, 0.0)
    link_scale: float = 1.0
    joint_bias: tuple[float, ...] = ()


@dataclass(frozen=True)
class ObjectParams:
    """The true object (what the controller only estimates).

    Attributes
    ----------
    name : str
        Label.
    stiffness : float
        k_e, stiffness of each contact along its normal (N/m).
    mass : float
        m_o (kg).
    size : tuple of 3 float
        Extent along x_O, y_O (the true width w, the squeeze axis) and z_O (m).
    shape : str
        ``"box"`` (solid-box inertia, rectangular faces) or ``"sphere"`` (thin-shell inertia
        of diameter size[1], round contact regions).
    width_amplitude : float
        Amplitude A of the width variation w(t) = size[1] + A sin(2 pi t / width_period) (m).
    width_period : float
        Its period (s).
    normal_damping_ratio : float
        zeta_n of the normal contact: c_n = zeta_n sqrt(2 k_e m).
    mu : float
        Coulomb friction coefficient of the grip.
    grip_frequency : float
        Natural frequency of the object on the two tangential grip springs (Hz): per contact
        k_t = m (2 pi f)^2 / 2, so the grip sag under gravity is g / (2 pi f)^2.
    grip_damping_ratio : float
        zeta_t: c_t = zeta_t sqrt(2 k_t m).
    patch_radius : float
        r_p of the contact patch (m): torsional stiffness k_r = k_t r_p^2, damping
        c_r = c_t r_p^2, friction torque cap mu N r_p.
    entry_depth : float
        A contact can only begin with a penetration below this (m); a tool found deeper
        inside the object without a contact has passed through it (no force), so an object
        that falls past a tool does not explode.
    stiffness_amplitude : float
        Relative variation a_k of the contact stiffness along the path:
        k_e(t) = stiffness (1 + a_k sin(2 pi t / stiffness_period)); 0: constant.
    stiffness_period : float
        Its period (s).
    face_amplitude : float
        Amplitude A_f of a variation of the width under the tools along the path (m), added
        to the breathing: w(t) = size[1] + A sin(2 pi t / width_period)
        + A_f sin(2 pi t / face_period); 0: none.
    face_period : float
        Its period (s).
    """

    name: str = "box"
    stiffness: float = 6100.0
    mass: float = 0.5
    size: Vec3 = (0.2, 0.2, 0.2)
    shape: str = "box"
    width_amplitude: float = 0.0
    width_period: float = 20.0
    normal_damping_ratio: float = 0.1
    mu: float = 0.6
    grip_frequency: float = 25.0
    grip_damping_ratio: float = 0.7
    patch_radius: float = 0.02
    entry_depth: float = 0.01
    stiffness_amplitude: float = 0.0
    stiffness_period: float = 20.0
    face_amplitude: float = 0.0
    face_period: float = 20.0

    @property
    def grip_stiffness(self) -> float:
        """k_t, tangential stiffness of each grip (N/m)."""
        return self.mass * (2.0 * math.pi * self.grip_frequency) ** 2 / 2.0

    def width(self, t: float) -> float:
        """True width w(t) along y_O (m): the breathing plus the variation along the path."""
        w = float(self.size[1])
        if self.width_amplitude != 0.0:
            w = w + self.width_amplitude * math.sin(2.0 * math.pi * t / self.width_period)
        if self.face_amplitude != 0.0:
            w = w + self.face_amplitude * math.sin(2.0 * math.pi * t / self.face_period)
        return float(w)

    def width_rate(self, t: float) -> float:
        """dw/dt (m/s)."""
        rate = 0.0
        if self.width_amplitude != 0.0:
            om = 2.0 * math.pi / self.width_period
            rate = rate + self.width_amplitude * om * math.cos(om * t)
        if self.face_amplitude != 0.0:
            om = 2.0 * math.pi / self.face_period
            rate = rate + self.face_amplitude * om * math.cos(om * t)
        return float(rate)

    def stiffness_at(self, t: float) -> float:
        """Contact stiffness k_e(t) of each contact (N/m)."""
        if self.stiffness_amplitude == 0.0:
            return float(self.stiffness)
        return float(self.stiffness * (1.0 + self.stiffness_amplitude
                                       * math.sin(2.0 * math.pi * t / self.stiffness_period)))

    @property
    def stiffness_max(self) -> float:
        """The largest k_e(t) (N/m)."""
        return float(self.stiffness * (1.0 + abs(self.stiffness_amplitude)))

    def inertia(self) -> Array:
        """Inertia tensor about the centre in {O} (kg m^2), (3, 3)."""
        a, b, c = self.size
        m = self.mass
        if self.shape == "sphere":
            r = 0.5 * b
            return np.eye(3) * (2.0 / 3.0) * m * r * r
        return np.diag([m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b)]) / 12.0


@dataclass(frozen=True)
class SupportParams:
    """The fixture that holds the object at its initial pose before the grasp.

    Attributes
    ----------
    release_force : float
        Both normal forces above this (N) ...
    release_hold : float
        ... for this long (s) release the object.
    t_release : float
        Latest release time (s); ``inf``: only by the squeeze.
    floor_z : float
        Height below which a dropped object's centre cannot go (m).
    """

    release_force: float = 20.0
    release_hold: float = 0.2
    t_release: float = 10.0
    floor_z: float = 0.0

    def release_due(self, normal: tuple[float, float] | list[float], t: float,
                    squeezed_since: float) -> tuple[bool, float]:
        """The release rule (docs/simulation.md, "Support") at plant time ``t`` (s).

        ``normal`` holds the two normal contact forces (N); ``squeezed_since`` is when both
        last rose to ``release_force`` or above, without a break since (s; nan: not now).
        Every plant calls this once per sub-step before the release.

        Returns
        -------
        (due, squeezed_since)
            ``due``: release now (held long enough, or ``t >= t_release``); the updated
            ``squeezed_since``.
        """
        squeezed = min(normal) >= self.release_force
        if squeezed and math.isnan(squeezed_since):
            squeezed_since = t
        elif not squeezed:
            squeezed_since = math.nan
        held = not math.isnan(squeezed_since) and t - squeezed_since >= self.release_hold
        return held or t >= self.t_release, squeezed_since


@dataclass(frozen=True)
class SensorParams:
    """The two F/T sensors (readings in each sensor's frame).

    Attributes
    ----------
    noise_force, noise_torque : float
        Standard deviation of the Gaussian noise on each force (N) and torque (N m)
        component, independent per sample.
    bias1, bias2 : tuple of 6 float
        Constant offset of each sensor's reading [f; tau] (N, N m).
    payload_mass1, payload_mass2 : float
        Mass of the tool beyond each sensor (kg), whose weight the reading holds at the true
        orientation (0: none, as if tared; the scene's ``ft_payload_mass`` tells the
        controller's front-end).
    payload_com1, payload_com2 : tuple of 3 float
        Its centre of mass in the sensor frame (m).
    """

    noise_force: float = 0.2
    noise_torque: float = 0.01
    bias1: Vec6 = (0.15, -0.10, 0.20, 0.005, -0.003, 0.002)
    bias2: Vec6 = (-0.10, 0.15, -0.20, -0.004, 0.002, 0.003)
    payload_mass1: float = 0.0
    payload_mass2: float = 0.0
    payload_com1: Vec3 = (0.0, 0.0, 0.0)
    payload_com2: Vec3 = (0.0, 0.0, 0.0)


PUSH_KINDS = ("z", "squeeze", "twist")
"""What a push does (the fourth entry of an object file's push row; default ``z``):

- ``z``: a force on the object's centre along +Z of {W} (N; the paper's Fig. 11/14 pushes);
- ``squeeze``: a force on the object's centre along +y_O, the squeeze axis, from arm 1's face
  towards arm 2's (N);
- ``twist``: a torque on the object about +y_O, the grasp normal (N m)."""


@dataclass(frozen=True)
class Push:
    """A disturbance on the object: a force along Z of {W} or along y_O, or a torque about y_O.

    The profile is ``force sin^2(pi (t - t0) / duration)`` for t0 <= t <= t0 + duration
    (smooth, peak ``force`` at mid-time, impulse ``force duration / 2``), zero elsewhere.

    Attributes
    ----------
    t0 : float
        Start (s).
    duration : float
        Length (s).
    force : float
        Peak value: N for ``z`` (along +Z; negative pushes down) and ``squeeze`` (along +y_O),
        N m for ``twist`` (about +y_O).
    kind : str
        One of :data:`PUSH_KINDS`.
    """

    t0: float
    duration: float
    force: float
    kind: str = "z"

    def __post_init__(self) -> None:
        if self.kind not in PUSH_KINDS:
            raise ValueError(f"push kind must be one of {', '.join(PUSH_KINDS)}, got "
                             f"{self.kind!r}")

    def profile(self, t: float) -> float:
        """The push's value at time t (N or N m; zero outside [t0, t0 + duration])."""
        if self.t0 <= t <= self.t0 + self.duration and self.duration > 0.0:
            return self.force * math.sin(math.pi * (t - self.t0) / self.duration) ** 2
        return 0.0


PUSH_KIND_CODE = {kind: k for k, kind in enumerate(PUSH_KINDS)}
"""The compiled plant's code of each kind (``nnsim_plant_params.push[k][3]``)."""


def push_force(pushes: tuple[Push, ...], t: float) -> float:
    """Sum of the ``z`` push profiles at time t (N along +Z; the trace's ``push_z``)."""
    total = 0.0
    for p in pushes:
        if p.kind == "z":
            total += p.profile(t)
    return total


def push_wrench(pushes: tuple[Push, ...], t: float, rot: Array) -> tuple[Array, Array]:
    """The pushes' force (3,) on the object's centre and torque (3,) on it, in {W}, at t.

    ``rot`` is the object's orientation R_WO (3, 3): its column 1 is y_O. Units N and N m.
    """
    force = np.zeros(3)
    torque = np.zeros(3)
    y_o = np.asarray(rot, dtype=float)[:, 1]
    for p in pushes:
        v = p.profile(t)
        if v == 0.0:
            continue
        if p.kind == "z":
            force[2] += v
        elif p.kind == "squeeze":
            force = force + v * y_o
        else:
            torque = torque + v * y_o
    return force, torque


@dataclass(frozen=True)
class PlantParams:
    """Every parameter of the plant.

    Attributes
    ----------
    servo : ServoParams
        Both arms' servos.
    obj : ObjectParams
        The true object.
    support : SupportParams
        The fixture before the grasp.
    sensor : SensorParams
        F/T noise and bias.
    pushes : tuple of Push
        External disturbances.
    mismatch1, mismatch2 : ArmMismatch
        True arm 1 and arm 2 against the controller's model.
    pose0 : tuple of 6 float
        Initial object pose [p; rpy] in {W} (m, rad).
    gravity : float
        Gravity acceleration along -z (m/s^2).
    substep : float
        Sub-step of the dynamics (s); 0 chooses it from the stiffness and mass.
    twist0 : tuple of 6 float
        Initial object velocity [v; omega] in {W} (m/s, rad/s). The support holds the object
        still, so it matters from the release on: give it with ``support.t_release = 0``
        (a thrown or spinning object; the tests use it to exercise the rotation dynamics).
    delay : DelayParams
        Communication delay and jitter of the command and sensor links (default none).
    elastic : ElasticParams
        Joint elasticity of both arms (default rigid).
    ft_filter : FilterParams
        The F/T sensors' internal low-pass filter (default none).
    """

    servo: ServoParams = field(default_factory=ServoParams)
    obj: ObjectParams = field(default_factory=ObjectParams)
    support: SupportParams = field(default_factory=SupportParams)
    sensor: SensorParams = field(default_factory=SensorParams)
    pushes: tuple[Push, ...] = ()
    mismatch1: ArmMismatch = field(default_factory=ArmMismatch)
    mismatch2: ArmMismatch = field(default_factory=ArmMismatch)
    pose0: Vec6 = (0.0, 0.0, 0.885, 0.0, 0.0, 0.0)
    gravity: float = 9.81
    substep: float = 0.0
    twist0: Vec6 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    delay: DelayParams = field(default_factory=DelayParams)
    elastic: ElasticParams = field(default_factory=ElasticParams)
    ft_filter: FilterParams = field(default_factory=FilterParams)
