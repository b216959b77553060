"""Tool targets of a scene: grasp and approach poses of each tool, and the rest-pose warning.

Arm i (i = 1, 2) holds the face of the object at y_O = s_i h (s_1 = -1, s_2 = +1) for a
half-width h along the squeeze axis y_O; its inward grasp normal is n_i = -s_i y_O, and its tool
orientation is R_O R_i (``[object] grasp1_rpy``, ``grasp2_rpy``), whose z axis (the tool's
approach axis) is n_i in the shipped scenes. The grasp pose of tool i at half-width h is

    p = p_O + R_O (0, s_i h, 0),  R = R_O R_i.

The **approach pose** is the grasp pose at the initial object pose ``[object] pose0`` with
h = w_est / 2 + d: the tool on its grasp normal, a stand-off d outside the estimated surface
(``STANDOFF``, 2 cm, the shipped scenes' choice; ``nnvsic rest-pose --standoff``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import ArmModel

__all__ = ["APPROACH_TOLERANCE", "SIDE", "STANDOFF", "ApproachOffset", "approach_offset",
           "grasp_rotation", "grasp_target", "object_se3", "rest_pose_warnings"]

Array = npt.NDArray[np.float64]

SIDE = (-1.0, 1.0)
"""s_i: arm i holds the face at y_O = s_i h."""

STANDOFF = 0.02
"""Default stand-off of the approach pose outside the estimated surface (m)."""


@dataclass(frozen=True)
class ApproachTolerance:
    """When a rest posture counts as "on its approach pose" (for the warning).

    Attributes
    ----------
    lateral : float
        Largest distance of the tool point from the grasp normal line (m).
    inside : float
        Deepest the tool point may start inside the estimated surface (m).
    outside : float
        Farthest it may start outside the estimated surface along the normal (m).
    angle : float
        Largest angle between the tool orientation and R_O R_i (rad).
    """

    lateral: float = 0.005
    inside: float = 0.002
    outside: float = 0.10
    angle: float = 0.05


APPROACH_TOLERANCE = ApproachTolerance()
"""The tolerance of :func:`rest_pose_warnings`."""


def object_se3(x_o: Sequence[float]) -> pin.SE3:
    """The object frame {O} in {W} of a pose x_o = [p; rpy] (m, rad)."""
    x = np.asarray(x_o, dtype=float)
    return pin.SE3(pin.rpy.rpyToMatrix(x[3], x[4], x[5]), x[:3].copy())


def grasp_rotation(cfg: SceneConfig, i: int) -> Array:
    """R_i of arm ``i`` (0 or 1): the tool orientation in {O}, (3, 3)."""
    rpy = cfg.object.grasp1_rpy if i == 0 else cfg.object.grasp2_rpy
    return np.array(pin.rpy.rpyToMatrix(*rpy))


def grasp_target(o_m_obj: pin.SE3, r_i: Array, i: int, h: float) -> pin.SE3:
    """Grasp pose of tool ``i`` (0 or 1) at half-width ``h`` (m): p_O + R_O r, R_O R_i."""
    r = np.array([0.0, SIDE[i] * h, 0.0])
    return pin.SE3(o_m_obj.rotation @ r_i, o_m_obj.translation + o_m_obj.rotation @ r)


@dataclass(frozen=True)
class ApproachOffset:
    """Where a tool is at ``q_rest`` against its approach line.

    Attributes
    ----------
    outside : float
        Distance of the tool point outside the estimated surface, along the normal (m;
        negative: inside).
    lateral : float
        Distance of the tool point from the grasp normal line (m).
    angle : float
        Angle between the tool orientation and R_O R_i (rad).
    """

    outside: float
    lateral: float
    angle: float

    def ok(self, tol: ApproachTolerance = APPROACH_TOLERANCE) -> bool:
        """Whether this is an approach pose within ``tol``."""
        return (self.lateral <= tol.lateral and -tol.inside <= self.outside <= tol.outside
                and self.angle <= tol.angle)


def approach_offset(cfg: SceneConfig, arm: ArmModel, i: int, q: npt.ArrayLike) -> ApproachOffset:
    """The tool of arm ``i`` (0 or 1) at ``q`` against its approach line at ``pose0``."""
    o_m_obj = object_se3(cfg.object.pose0)
    h = 0.5 * cfg.object.width_estimate
    surf = grasp_target(o_m_obj, grasp_rotation(cfg, i), i, h)
    n_in = -SIDE[i] * o_m_obj.rotation[:, 1]
    p, rot, _ = ToolKinematics(arm)(q)
    d = p - surf.translation
    outside = -float(d @ n_in)
    lateral = float(np.linalg.norm(d + outside * n_in))
    angle = float(np.linalg.norm(pin.log3(surf.rotation @ rot.T)))
    return ApproachOffset(outside=outside, lateral=lateral, angle=angle)


def rest_pose_warnings(cfg: SceneConfig, arms: Sequence[ArmModel]) -> list[str]:
    """One line per arm whose ``q_rest`` puts its tool off its approach pose (empty: none)."""
    out = []
    tol = APPROACH_TOLERANCE
    for i, arm in enumerate(arms):
        off = approach_offset(cfg, arm, i, arm.q_rest)
        if off.ok():
            continue
        out.append(f"{cfg.path.name} [{arm.name}] q_rest puts the tool off its approach pose: "
                   f"{100 * off.lateral:.1f} cm from the grasp normal, "
                   f"{100 * off.outside:.1f} cm outside the estimated surface, turned "
                   f"{off.angle:.2f} rad from R_O R_{i + 1} (allowed: {100 * tol.lateral:.1f} cm, "
                   f"{-100 * tol.inside:.1f} to {100 * tol.outside:.0f} cm, {tol.angle:.2f} rad);"
                   " `nnvsic rest-pose` solves one")
    return out
