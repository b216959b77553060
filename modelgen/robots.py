"""Robot models: each arm of a scene as a Pinocchio model, placed in {W}, with its tool frame.

Both the symbolic side and the reference side start from these models: the symbolic side
reads their joint placements and axes and composes its own CasADi expressions, the reference
side calls Pinocchio's numerics on them.

Joint coordinates. An arm's configuration ``q`` used everywhere in nnvsic holds one number per
degree of freedom (the Pinocchio tangent dimension ``nv``): the angle of a revolute or
continuous joint (rad), the travel of a prismatic joint (m). Pinocchio stores a continuous
joint as (cos, sin); :meth:`ArmModel.pin_q` converts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import ArmSection, Placement, SceneConfig
from modelgen.errors import ConfigError

Array = npt.NDArray[np.float64]

TOOL_FRAME = "nnvsic_tool"
"""Name of the frame added to every arm model at the tool point T_i."""

REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
              "JointModelRevoluteUnboundedUnaligned"}
PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


def placement_se3(p: Placement) -> pin.SE3:
    """The SE3 of a config placement (``R = Rz(yaw) Ry(pitch) Rx(roll)``, then ``xyz``)."""
    return pin.SE3(pin.rpy.rpyToMatrix(*p.rpy), np.array(p.xyz, dtype=float))


@dataclass(frozen=True)
class JointInfo:
    """One actuated joint: its kind, unit axis in the joint frame and Pinocchio indices."""

    name: str
    kind: str
    """``"revolute"``, ``"continuous"`` or ``"prismatic"``."""
    axis: tuple[float, float, float]
    joint_id: int
    idx_q: int
    idx_v: int


@dataclass
class ArmModel:
    """An arm of the scene, ready for kinematics.

    Attributes
    ----------
    name
        ``"arm1"`` or ``"arm2"``.
    model
        Pinocchio model with locked joints removed, the base placement folded into the joints
        attached to the universe (so ``oMf`` is in {W}) and the frame ``nnvsic_tool`` at T_i.
    tool_frame_id
        Index of ``nnvsic_tool`` in ``model.frames``.
    joints
        The actuated joints, in the order of ``q``.
    lower, upper
        Joint limits, shape (n,), rad or m (``-inf``/``inf`` for continuous joints).
    q_rest
        Rest posture, shape (n,).
    reach
        Upper bound of the distance from the first joint's origin to T_i (m).
    """

    name: str
    urdf_path: Path
    model: pin.Model
    tool_frame_id: int
    joints: tuple[JointInfo, ...]
    lower: Array
    upper: Array
    q_rest: Array
    reach: float

    @property
    def n(self) -> int:
        """Number of actuated degrees of freedom (length of ``q``)."""
        return len(self.joints)

    def pin_q(self, q: npt.ArrayLike) -> Array:
        """Pinocchio configuration (``model.nq``) of the joint coordinates ``q`` (n,)."""
        qa = np.asarray(q, dtype=float).reshape(self.n)
        out = pin.neutral(self.model)
        for j, x in zip(self.joints, qa, strict=True):
            if j.kind == "continuous":
                out[j.idx_q] = math.cos(x)
                out[j.idx_q + 1] = math.sin(x)
            else:
                out[j.idx_q] = x
        return out

    def random_q(self, rng: np.random.Generator) -> Array:
        """A uniformly random configuration inside the limits (continuous: in [-pi, pi])."""
        lo = np.where(np.isfinite(self.lower), self.lower, -math.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, math.pi)
        return rng.uniform(lo, hi)


def _joint_info(model: pin.Model, jid: int, where: str) -> JointInfo:
    jm = model.joints[jid]
    short = jm.shortname()
    if short in REVOLUTE or short in CONTINUOUS:
        kind = "continuous" if short in CONTINUOUS else "revolute"
    elif short in PRISMATIC:
        kind = "prismatic"
    else:
        raise ConfigError(f"{where}: joint '{model.names[jid]}' of type {short} is not supported "
                          "(revolute, continuous, prismatic and fixed joints are)")
    # The joint's motion subspace S = [v; w] (constant for these kinds) gives its unit axis.
    jdata = jm.createData()
    jm.calc(jdata, pin.neutral(model))
    s = np.asarray(jdata.S, dtype=float).reshape(6)
    axis = s[0:3] if kind == "prismatic" else s[3:6]
    axis = axis / np.linalg.norm(axis)
    return JointInfo(name=model.names[jid], kind=kind,
                     axis=(float(axis[0]), float(axis[1]), float(axis[2])),
                     joint_id=jid, idx_q=jm.idx_q, idx_v=jm.idx_v)


def build_arm(section: ArmSection, urdf_path: Path, name: str, label: str) -> ArmModel:
    """Build the placed, reduced Pinocchio model of one arm of a config.

    Parameters
    ----------
    section
        The arm's table of the config.
    urdf_path
        Resolved path of its URDF.
    name
        ``"arm1"`` or ``"arm2"``.
    label
        Config file name, for error messages.

    Raises
    ------
    ConfigError
        Unparsable URDF, unknown locked joint or tool frame, unsupported joint type, wrong
        length of ``q_rest`` or a rest posture outside the joint limits.
    """
    where = f"{label} [{name}]"
    try:
        full = pin.buildModelFromUrdf(str(urdf_path))
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"{where} urdf: cannot parse {urdf_path.name}: {first}") from exc

    q_ref = pin.neutral(full)
    lock_ids = []
    for jname, value in section.locked_joints.items():
        if not full.existJointName(jname):
            known = ", ".join(full.names[1:])
            raise ConfigError(f"{where} locked_joints: '{jname}' is not a joint of "
                              f"{urdf_path.name} (joints: {known})")
        jid = full.getJointId(jname)
        jm = full.joints[jid]
        if jm.nq != 1:
            raise ConfigError(f"{where} locked_joints: '{jname}' has {jm.nq} coordinates; "
                              "only 1-coordinate joints can be locked at a value")
        q_ref[jm.idx_q] = value
        lock_ids.append(jid)
    model = pin.buildReducedModel(full, sorted(lock_ids), q_ref) if lock_ids else full

    joints = tuple(_joint_info(model, jid, f"{where} urdf") for jid in range(1, model.njoints))
    if not model.existFrame(section.tool_frame):
        names = [f.name for f in model.frames]
        shown = ", ".join(names[-8:])
        raise ConfigError(f"{where} tool_frame: '{section.tool_frame}' is not a frame of "
                          f"{urdf_path.name} (last frames: {shown})")

    # Fold the base placement into everything attached to the universe.
    base = placement_se3(section.base)
    for jid in range(1, model.njoints):
        if model.parents[jid] == 0:
            model.jointPlacements[jid] = base * model.jointPlacements[jid]
    for fid in range(len(model.frames)):
        fr = model.frames[fid]
        if fr.parentJoint == 0:
            fr.placement = base * fr.placement
            model.frames[fid] = fr

    parent_fid = model.getFrameId(section.tool_frame)
    parent = model.frames[parent_fid]
    tool_placement = parent.placement * placement_se3(section.tool_offset)
    tool_fid = model.addFrame(pin.Frame(TOOL_FRAME, parent.parentJoint, parent_fid,
                                        tool_placement, pin.FrameType.OP_FRAME))

    n = len(joints)
    if len(section.q_rest) != n:
        raise ConfigError(f"{where} q_rest: expected {n} values (joints: "
                          f"{', '.join(j.name for j in joints)}), got {len(section.q_rest)}")
    lower = np.full(n, -np.inf)
    upper = np.full(n, np.inf)
    for i, j in enumerate(joints):
        if j.kind != "continuous":
            lower[i] = model.lowerPositionLimit[j.idx_q]
            upper[i] = model.upperPositionLimit[j.idx_q]
    q_rest = np.array(section.q_rest, dtype=float)
    for i, j in enumerate(joints):
        if not lower[i] <= q_rest[i] <= upper[i]:
            raise ConfigError(f"{where} q_rest[{i}]: {q_rest[i]} is outside the limits "
                              f"[{lower[i]:.4g}, {upper[i]:.4g}] of joint '{j.name}'")

    # Reach: the chain's segment lengths from the first supporting joint to the tool point.
    chain = [jid for jid in model.supports[parent.parentJoint].tolist() if jid != 0]
    reach = float(sum(np.linalg.norm(model.jointPlacements[jid].translation)
                      for jid in chain[1:]))
    reach += float(np.linalg.norm(tool_placement.translation))
    return ArmModel(name=name, urdf_path=urdf_path, model=model, tool_frame_id=tool_fid,
                    joints=joints, lower=lower, upper=upper, q_rest=q_rest, reach=reach)


def first_joint_origin(arm: ArmModel) -> Array:
    """Origin of the first joint of the tool's chain in {W} (it does not move with q), (3,)."""
    chain = [jid for jid in arm.model.supports[arm.model.frames[arm.tool_frame_id].parentJoint]
             if jid != 0]
    return np.array(arm.model.jointPlacements[chain[0]].translation, dtype=float)


def initial_grasp_points(cfg: SceneConfig) -> tuple[Array, Array]:
    """Estimated tool points at the initial object pose: p_o0 + R_o0 r_i, each (3,) in {W}."""
    p0 = np.array(cfg.object.pose0[:3])
    r0 = pin.rpy.rpyToMatrix(*cfg.object.pose0[3:])
    half = 0.5 * cfg.object.width_estimate
    return (p0 + r0 @ np.array([0.0, -half, 0.0]), p0 + r0 @ np.array([0.0, half, 0.0]))


def build_scene(cfg: SceneConfig) -> tuple[ArmModel, ArmModel]:
    """Build both arms of a scene and check that each can reach its initial grasp point.

    Raises
    ------
    ConfigError
        See :func:`build_arm`; also when an initial grasp point lies beyond an arm's reach.
    """
    label = cfg.path.name
    arms = tuple(build_arm(sec, path, f"arm{i + 1}", label)
                 for i, (sec, path) in enumerate(zip(cfg.arms, cfg.urdf_paths, strict=True)))
    for arm, target in zip(arms, initial_grasp_points(cfg), strict=True):
        dist = float(np.linalg.norm(target - first_joint_origin(arm)))
        if dist > arm.reach:
            raise ConfigError(f"{label} [{arm.name}] base: the initial grasp point is "
                              f"{dist:.3f} m from the arm's first joint, beyond its reach of "
                              f"{arm.reach:.3f} m")
    return arms[0], arms[1]
