"""Pose inverse kinematics of an arm's tool point: damped least squares with a posture term.

The iteration is the controller's joint command (docs/cycle.md) run to convergence:

    dq = J^T A^-1 e + k_n (v - J^T A^-1 J v),  A = J J^T + lambda^2 I,  v = q_posture - q

(the damped null-space projection of the controller's joint command, both solves on one A),
its norm capped at ``max_step``, q clipped to the joint limits after each step. The error e is
the pose error [p_d - p; log3(R_d R^T)] in {W} (m, rad) for a full 6-D target, or, with
``free_yaw``, the position error and the tilt ``a x a_d`` of the tool's approach axis a
(its z axis) towards the target's: the rotation about the approach axis is left free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import ArmModel

__all__ = ["IkResult", "IkSettings", "PoseSolver", "joint_margins", "pose_error"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class IkSettings:
    """Settings of the iteration.

    Attributes
    ----------
    damping : float
        lambda of J^T (J J^T + lambda^2 I)^-1.
    posture_gain : float
        k_n of the null-space pull towards the posture, per iteration.
    max_step : float
        Largest norm of one joint step (rad|m).
    max_iter : int
        Iterations at most.
    stop : float
        The iteration stops when the position error (m) and the orientation error (rad) are
        both below this.
    """

    damping: float = 1e-3
    posture_gain: float = 0.2
    max_step: float = 0.5
    max_iter: int = 300
    stop: float = 1e-6


@dataclass(frozen=True)
class IkResult:
    """One solve.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Joint coordinates (rad|m), in the order of ``arm.joints``.
    pos_err : float
        |p_d - p| at ``q`` (m, {W}).
    rot_err : float
        |log3(R_d R^T)| at ``q`` (rad); with ``free_yaw`` the angle between the approach axes.
    margin : float
        Smallest distance of a joint to one of its limits (rad|m; inf when every joint is
        continuous).
    worst_joint : int
        Index (0-based, in ``q``) of the joint of that smallest margin.
    sigma_min : float
        Smallest singular value of the 6 x n Jacobian [v; w] (LOCAL_WORLD_ALIGNED) at ``q``.
    iterations : int
        Iterations run.
    """

    q: Array
    pos_err: float
    rot_err: float
    margin: float
    worst_joint: int
    sigma_min: float
    iterations: int

    def converged(self, pos_tol: float, rot_tol: float) -> bool:
        """Whether the pose is reached within ``pos_tol`` (m) and ``rot_tol`` (rad)."""
        return self.pos_err <= pos_tol and self.rot_err <= rot_tol


def pose_error(target: pin.SE3, p: Array, rot: Array) -> Array:
    """Pose error [p_d - p; log3(R_d R^T)] in {W} (m, rad), shape (6,)."""
    return np.concatenate([target.translation - p, pin.log3(target.rotation @ rot.T)])


def joint_margins(arm: ArmModel, q: npt.ArrayLike) -> Array:
    """Distance of each joint to its nearer limit, shape (n,) (rad|m; inf if continuous)."""
    qa = np.asarray(q, dtype=float)
    return np.minimum(qa - arm.lower, arm.upper - qa)


class PoseSolver:
    """Pose IK of one arm's tool point (Pinocchio numerics).

    Parameters
    ----------
    arm
        The placed arm (:func:`modelgen.robots.build_arm`).
    settings
        The iteration's settings.
    """

    def __init__(self, arm: ArmModel, settings: IkSettings | None = None) -> None:
        self.arm = arm
        self.settings = settings or IkSettings()
        self.kin = ToolKinematics(arm)

    def _error(self, target: pin.SE3, p: Array, rot: Array, jac: Array, free_yaw: bool
               ) -> tuple[Array, Array, float]:
        """Task error (6,), task Jacobian (6, n) and orientation error (rad)."""
        if not free_yaw:
            err = pose_error(target, p, rot)
            return err, jac, float(np.linalg.norm(err[3:]))
        a = rot[:, 2]
        a_d = target.rotation[:, 2]
        tilt = np.cross(a, a_d)
        proj = np.eye(3) - np.outer(a, a)  # rotations about a do not tilt it
        task = np.vstack([jac[:3], proj @ jac[3:]])
        angle = float(np.arctan2(np.linalg.norm(tilt), float(a @ a_d)))
        return np.concatenate([target.translation - p, tilt]), task, angle

    def result(self, q: npt.ArrayLike, target: pin.SE3, free_yaw: bool = False,
               iterations: int = 0) -> IkResult:
        """The errors, margin and conditioning of ``q`` against ``target``."""
        qa = np.array(q, dtype=float)
        p, rot, jac = self.kin(qa)
        err, _, rot_err = self._error(target, p, rot, jac, free_yaw)
        margins = joint_margins(self.arm, qa)
        worst = int(np.argmin(margins))
        return IkResult(q=qa, pos_err=float(np.linalg.norm(err[:3])), rot_err=rot_err,
                        margin=float(margins[worst]), worst_joint=worst,
                        sigma_min=float(np.linalg.svd(jac, compute_uv=False)[-1]),
                        iterations=iterations)

    def solve(self, target: pin.SE3, q0: npt.ArrayLike, *, posture: npt.ArrayLike | None = None,
              free_yaw: bool = False, max_iter: int | None = None) -> IkResult:
        """Iterate from ``q0`` towards ``target``.

        Parameters
        ----------
        target
            Desired tool pose in {W}.
        q0
            Start, shape (n,); clipped to the limits.
        posture
            Posture of the null-space pull (default: ``arm.q_rest``).
        free_yaw
            Leave the rotation about the tool's approach axis (z) free.
        max_iter
            Iterations at most (default: the settings').
        """
        arm, st = self.arm, self.settings
        post = arm.q_rest if posture is None else np.asarray(posture, dtype=float)
        q = np.clip(np.array(q0, dtype=float), arm.lower, arm.upper)
        damp = st.damping**2 * np.eye(6)
        n_iter = st.max_iter if max_iter is None else max_iter
        done = 0
        for _ in range(n_iter):
            p, rot, jac = self.kin(q)
            err, task, rot_err = self._error(target, p, rot, jac, free_yaw)
            if np.linalg.norm(err[:3]) < st.stop and rot_err < st.stop:
                break
            done += 1
            v = st.posture_gain * (post - q)
            sol = np.linalg.solve(task @ task.T + damp, np.stack([err, task @ v], axis=1))
            dq = task.T @ sol[:, 0] + v - task.T @ sol[:, 1]
            norm = float(np.linalg.norm(dq))
            if norm > st.max_step:
                dq *= st.max_step / norm
            q = np.clip(q + dq, arm.lower, arm.upper)
        return self.result(q, target, free_yaw, done)
