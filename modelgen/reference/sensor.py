"""Reference conversion of a raw F/T sensor wrench into the wrench F_i on the object (numpy)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import ArmSection, Placement

Array = npt.NDArray[np.float64]


def sensor_to_world(w_sensor: npt.ArrayLike, rot_t: Array, rot_ts: Array, p_ts: Array,
                    sign: float) -> Array:
    """F_i = sign [R_WS f_S; R_WS tau_S + (R_WT p_TS) x R_WS f_S], at T_i in {W}, (6,).

    Parameters
    ----------
    w_sensor
        Raw wrench [f_S; tau_S] (N, N m) in the sensor frame, (6,).
    rot_t
        Orientation R_WT of the tool frame in {W}, (3, 3).
    rot_ts, p_ts
        Orientation (3, 3) and origin (3,) of the sensor frame in the tool frame.
    sign
        +1 or -1 (see ``ArmSection.ft_sign``).
    """
    w = np.asarray(w_sensor, dtype=float).reshape(6)
    rot_ws = rot_t @ rot_ts
    f = rot_ws @ w[:3]
    tau = rot_ws @ w[3:] + np.cross(rot_t @ p_ts, f)
    return np.asarray(sign * np.concatenate([f, tau]), dtype=np.float64)


class SensorMount:
    """Where an arm's F/T sensor sits and which way it counts.

    The sensor frame S_i is placed in the tool frame T_i by ``ft_frame`` (R_TS, p_TS); the
    sensor reports w_S = [f_S; tau_S] at its origin, in its own axes.

    Parameters
    ----------
    section
        The arm's config table (``ft_frame``, ``ft_sign``).
    placement
        S_i in T_i as the arm resolved it (:attr:`modelgen.robots.ArmModel.ft_frame`);
        required when ``ft_frame`` names a URDF frame, default: ``ft_frame`` itself.
    """

    def __init__(self, section: ArmSection, placement: Placement | None = None) -> None:
        if placement is None:
            if section.ft_frame.frame:
                raise ValueError(f"ft_frame names the URDF frame '{section.ft_frame.frame}': "
                                 "pass the arm's resolved placement (ArmModel.ft_frame)")
            placement = section.ft_frame
        self.rot_ts = np.array(pin.rpy.rpyToMatrix(*placement.rpy))
        self.p_ts = np.array(placement.xyz, dtype=float)
        self.sign = float(section.ft_sign)

    def to_world(self, w_sensor: npt.ArrayLike, rot_t: Array) -> Array:
        """F_i = sign [R_WS f_S; R_WS tau_S + (p_S - p_T) x R_WS f_S], at T_i in {W}, (6,).

        Parameters
        ----------
        w_sensor
            Raw wrench [f_S; tau_S] (N, N m) in the sensor frame, (6,).
        rot_t
            Orientation R_WT of the tool frame in {W}, (3, 3).
        """
        return sensor_to_world(w_sensor, rot_t, self.rot_ts, self.p_ts, self.sign)

    def from_world(self, wrench: npt.ArrayLike, rot_t: Array) -> Array:
        """The raw sensor reading [f_S; tau_S] of a wrench F_i (inverse of :meth:`to_world`)."""
        fw = np.asarray(wrench, dtype=float).reshape(6) * self.sign
        rot_ws = rot_t @ self.rot_ts
        lever = rot_t @ self.p_ts
        tau_s_w = fw[3:] - np.cross(lever, fw[:3])
        return np.concatenate([rot_ws.T @ fw[:3], rot_ws.T @ tau_s_w])
