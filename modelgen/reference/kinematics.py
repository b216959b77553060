"""Reference kinematics of a tool frame with Pinocchio's numerics (no CasADi)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.robots import ArmModel

Array = npt.NDArray[np.float64]


class ToolKinematics:
    """Pose and Jacobian of an arm's tool point T_i, computed by Pinocchio.

    Parameters
    ----------
    arm
        The placed arm model (see :func:`modelgen.robots.build_arm`).
    """

    def __init__(self, arm: ArmModel) -> None:
        self.arm = arm
        self.data = arm.model.createData()

    def __call__(self, q: npt.ArrayLike) -> tuple[Array, Array, Array]:
        """Evaluate at joint coordinates ``q`` (n,).

        Returns
        -------
        p : (3,) position of T_i in {W} (m)
        R : (3, 3) orientation of the tool frame in {W}
        J : (6, n) Jacobian [v; w] in {W} (``LOCAL_WORLD_ALIGNED``)
        """
        model, data, fid = self.arm.model, self.data, self.arm.tool_frame_id
        qp = self.arm.pin_q(q)
        pin.framesForwardKinematics(model, data, qp)
        jac = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        m = data.oMf[fid]
        return (np.array(m.translation), np.array(m.rotation), np.array(jac))
