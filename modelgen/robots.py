"""Robot models: each arm of a scene as a Pinocchio model, placed in {W}, with its tool frame.

Both the symbolic side and the reference side start from these models: the symbolic side
reads their joint placements and axes and composes its own CasADi expressions, the reference
side calls Pinocchio's numerics on them.

Joint coordinates. An arm's configuration ``q`` used everywhere in nnvsic holds one number per
degree of freedom (the Pinocchio tangent dimension ``nv``): the angle of a revolute or
continuous joint (rad), the travel of a prismatic joint (m). Pinocchio stores a continuous
joint as (cos, sin); :meth:`ArmModel.pin_q` converts.

Joint order. ``q`` follows Pinocchio's order of the reduced model: a depth-first walk of the
URDF tree from its root, which is not always the order in which the URDF file lists its
joints (SO-101, Baxter, Tiago, PR2 and iCub list them otherwise). :attr:`ArmModel.joints`
names them in that order, and every command that prints a ``q`` prints these names.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import ArmSection, Placement, SceneConfig, check_text, shown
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
        The actuated joints, in the order of ``q`` (Pinocchio's depth-first order).
    lower, upper
        Joint limits, shape (n,), rad or m (``-inf``/``inf`` for continuous joints).
    q_rest
        Rest posture, shape (n,); the middle of the limits when the config gives none and
        :func:`build_arm` is told not to require it.
    reach
        Upper bound of the distance from the first joint's origin to T_i (m): the lengths of
        the chain's segments plus the largest travel of each of its prismatic joints.
    ft_frame
        The F/T sensor frame S_i in T_i (``frame`` empty): the config's ``ft_frame``, with a
        named URDF frame resolved (:func:`sensor_placement`).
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
    ft_frame: Placement = Placement()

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

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the actuated joints, in the order of ``q``."""
        return tuple(j.name for j in self.joints)

    def mid_q(self) -> Array:
        """The middle of each joint's limits (0 for a continuous joint), shape (n,)."""
        lo = np.where(np.isfinite(self.lower), self.lower, 0.0)
        hi = np.where(np.isfinite(self.upper), self.upper, 0.0)
        return 0.5 * (lo + hi)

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
    norm = float(np.linalg.norm(axis))
    if not math.isfinite(norm) or norm < 1e-9:
        raise ConfigError(f"{where}: joint {shown(model.names[jid])} has a zero or undefined "
                          f"axis ({' '.join(f'{x:g}' for x in axis)}); give it a unit axis")
    axis = axis / norm
    return JointInfo(name=model.names[jid], kind=kind,
                     axis=(float(axis[0]), float(axis[1]), float(axis[2])),
                     joint_id=jid, idx_q=jm.idx_q, idx_v=jm.idx_v)


_FRAME_PREFERENCE = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT,
                     pin.FrameType.JOINT, pin.FrameType.SENSOR)
"""Which frame a name means when several frames share it: a URDF link first (a URDF's frames
are its links), then an operational frame, a fixed joint, a moving joint."""


def frame_id(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``; a link's frame wins over a joint's of that name.

    Pinocchio keeps a frame per link and per joint, so a joint and a link may share a name
    (SO-100's ``gripper``), and ``model.getFrameId(name)`` then raises.

    Raises
    ------
    KeyError
        When no frame has that name.
    """
    found = [k for k, f in enumerate(model.frames) if f.name == name]
    if not found:
        raise KeyError(name)
    rank = {t: r for r, t in enumerate(_FRAME_PREFERENCE)}
    return min(found, key=lambda k: (rank.get(model.frames[k].type, len(rank)), k))


def _reduce(full: pin.Model, lock_ids: list[int], q_ref: Array) -> pin.Model:
    """``buildReducedModel`` by joint id, safe when a locked joint shares its name with a frame.

    Pinocchio's ``buildReducedModel`` looks a locked joint's frame up by its name, and fails
    ("Several frames match the filter") when a link has the same name. Each such joint and its
    joint frame are renamed for the call, then the name is given back to the fixed frame that
    replaces the joint.
    """
    if not lock_ids:
        return full
    model = full.copy()
    renamed: dict[str, str] = {}
    for jid in lock_ids:
        name = model.names[jid]
        if sum(1 for f in model.frames if f.name == name) > 1:
            tmp = f"{name}__nnvsic_locked_{jid}"
            model.names[jid] = tmp
            for k, fr in enumerate(model.frames):
                if fr.name == name and fr.type == pin.FrameType.JOINT:
                    fr.name = tmp
                    model.frames[k] = fr
            renamed[tmp] = name
    reduced = pin.buildReducedModel(model, sorted(lock_ids), q_ref)
    for k, fr in enumerate(reduced.frames):
        if fr.name in renamed:
            fr.name = renamed[fr.name]
            reduced.frames[k] = fr
    return reduced


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """Capture what C++ code writes to file descriptor 2 (urdfdom's parse errors).

    Yields a list that holds the captured lines once the block ends.
    """
    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(tmp.read().decode(errors="replace").splitlines())


def _load_urdf(urdf_path: Path, where: str) -> pin.Model:
    """Pinocchio's model of a URDF; a file it cannot parse is one line of ConfigError.

    urdfdom prints its parse errors (3 to 7 lines) on stderr: they are captured, and the
    first ``Error:`` line is put into the message. The lines of a URDF that parses are
    passed on to stderr.
    """
    error: Exception | None = None
    with _captured_stderr() as lines:
        try:
            model = pin.buildModelFromUrdf(str(urdf_path))
        except (RuntimeError, ValueError) as exc:
            error = exc
    if error is None:
        for line in lines:
            print(line, file=sys.stderr)
        return model
    text = str(error).strip()
    first = text.splitlines()[0] if text else type(error).__name__
    detail = next((ln.split("Error:", 1)[1].strip() for ln in lines if "Error:" in ln), "")
    why = f"{detail} ({first})" if detail else first
    raise ConfigError(f"{where} urdf: cannot parse {urdf_path.name}: {why}") from error


def build_arm(section: ArmSection, urdf_path: Path, name: str, label: str, *,
              require_rest: bool = True) -> ArmModel:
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
    require_rest
        Refuse a config without ``q_rest`` (True, what the controller needs); False gives the
        middle of the limits instead (what ``nnvsic rest-pose`` starts from).

    Raises
    ------
    ConfigError
        Unparsable URDF, unknown locked joint or tool frame, a tool frame that no joint moves,
        unsupported joint type, missing ``q_rest``, wrong length of ``q_rest`` or a rest
        posture outside the joint limits.
    """
    where = f"{label} [{name}]"
    full = _load_urdf(urdf_path, where)

    q_ref = pin.neutral(full)
    lock_ids = []
    for jname, value in section.locked_joints.items():
        if not full.existJointName(jname):
            known = ", ".join(full.names[1:])
            raise ConfigError(f"{where} locked_joints: '{jname}' is not a joint of "
                              f"{urdf_path.name} (joints: {known})")
        jid = full.getJointId(jname)
        jm = full.joints[jid]
        if jm.nq == 1:
            lo, hi = full.lowerPositionLimit[jm.idx_q], full.upperPositionLimit[jm.idx_q]
            if not lo <= value <= hi:
                raise ConfigError(f"{where} locked_joints: {jname} = {value:g} is outside "
                                  f"the limits [{lo:.4g}, {hi:.4g}] of the joint")
        if jm.shortname() in CONTINUOUS:  # stored as (cos, sin) of the angle
            q_ref[jm.idx_q] = math.cos(value)
            q_ref[jm.idx_q + 1] = math.sin(value)
        elif jm.nq == 1:
            q_ref[jm.idx_q] = value
        else:
            raise ConfigError(f"{where} locked_joints: '{jname}' has {jm.nq} coordinates; "
                              "only 1-DOF joints can be locked at a value")
        lock_ids.append(jid)
    model = _reduce(full, lock_ids, q_ref)

    joints = tuple(_joint_info(model, jid, f"{where} urdf") for jid in range(1, model.njoints))
    if not joints:
        locked = f" once {len(lock_ids)} locked joints are removed" if lock_ids else ""
        raise ConfigError(f"{where} urdf: {urdf_path.name} has no actuated joint{locked} "
                          "(an arm needs at least one revolute, continuous or prismatic "
                          "joint)")
    for j in joints:  # their names are written into the generated header
        check_text(j.name, "name", f"{where} urdf: joint name")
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

    parent_fid = frame_id(model, section.tool_frame)
    parent = model.frames[parent_fid]
    if parent.parentJoint == 0:
        raise ConfigError(f"{where} tool_frame: '{section.tool_frame}' is fixed to the root of "
                          f"{urdf_path.name} (no joint moves it); name a frame past the "
                          "first joint")
    tool_placement = parent.placement * placement_se3(section.tool_offset)
    tool_fid = model.addFrame(pin.Frame(TOOL_FRAME, parent.parentJoint, parent_fid,
                                        tool_placement, pin.FrameType.OP_FRAME))

    n = len(joints)
    order = ", ".join(j.name for j in joints)
    if not section.q_rest and require_rest:
        raise ConfigError(f"{where} q_rest: missing; `nnvsic rest-pose --config {label} --out "
                          f"FILE` solves it ({n} values, joints in this order: {order})")
    if section.q_rest and len(section.q_rest) != n:
        raise ConfigError(f"{where} q_rest: expected {n} values (joints in this order: "
                          f"{order}), got {len(section.q_rest)}")
    lower = np.full(n, -np.inf)
    upper = np.full(n, np.inf)
    for i, j in enumerate(joints):
        if j.kind != "continuous":
            lower[i] = model.lowerPositionLimit[j.idx_q]
            upper[i] = model.upperPositionLimit[j.idx_q]
    if section.q_rest:
        q_rest = np.array(section.q_rest, dtype=float)
    else:
        q_rest = 0.5 * (np.where(np.isfinite(lower), lower, 0.0)
                        + np.where(np.isfinite(upper), upper, 0.0))
    for i, j in enumerate(joints):
        if not lower[i] <= q_rest[i] <= upper[i]:
            raise ConfigError(f"{where} q_rest[{i}]: {q_rest[i]} is outside the limits "
                              f"[{lower[i]:.4g}, {upper[i]:.4g}] of joint '{j.name}'")

    # Reach: the chain's segment lengths from the first supporting joint to the tool point,
    # plus the largest travel of each prismatic joint of the chain (the first one included).
    chain = [jid for jid in model.supports[parent.parentJoint].tolist() if jid != 0]
    reach = float(sum(np.linalg.norm(model.jointPlacements[jid].translation)
                      for jid in chain[1:]))
    reach += float(np.linalg.norm(tool_placement.translation))
    by_id = {j.joint_id: i for i, j in enumerate(joints)}
    for jid in chain:
        k = by_id.get(jid)
        if k is not None and joints[k].kind == "prismatic":
            reach += float(max(abs(lower[k]), abs(upper[k])))
    return ArmModel(name=name, urdf_path=urdf_path, model=model, tool_frame_id=tool_fid,
                    joints=joints, lower=lower, upper=upper, q_rest=q_rest, reach=reach,
                    ft_frame=sensor_placement(model, section, parent.parentJoint,
                                              tool_placement, where, urdf_path.name))


def sensor_placement(model: pin.Model, section: ArmSection, tool_joint: int,
                     tool_placement: pin.SE3, where: str, urdf_name: str) -> Placement:
    """The F/T sensor frame S_i in the tool frame T_i, from the config's ``ft_frame``.

    Without ``frame`` it is ``ft_frame``'s xyz and rpy as they are (S_i in T_i). With
    ``frame = F`` (or ``ft_frame = "F"``), xyz and rpy place S_i in the URDF frame F:
    T_TS = T_TF T_FS, T_TF = (tool_frame placement * tool_offset)^-1 * placement of F, both in
    the frame of the joint that carries the tool, so F must move with the tool's link.

    Raises
    ------
    ConfigError
        When F is not a frame of the URDF, or another joint than the tool's carries it.
    """
    ft = section.ft_frame
    if not ft.frame:
        return Placement(xyz=tuple(ft.xyz), rpy=tuple(ft.rpy))
    if not model.existFrame(ft.frame):
        raise ConfigError(f"{where} ft_frame: '{ft.frame}' is not a frame of {urdf_name}")
    fr = model.frames[frame_id(model, ft.frame)]
    if fr.parentJoint != tool_joint:
        raise ConfigError(f"{where} ft_frame: '{ft.frame}' does not move with the tool frame "
                          f"'{section.tool_frame}' (joint '{model.names[fr.parentJoint]}' "
                          f"carries it, '{model.names[tool_joint]}' the tool); name a frame "
                          "fixed to the tool's link")
    t_ts = tool_placement.inverse() * fr.placement * placement_se3(ft)
    rpy = pin.rpy.matrixToRpy(t_ts.rotation)
    return Placement(xyz=tuple(float(x) for x in t_ts.translation),
                     rpy=tuple(float(x) for x in rpy))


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


def build_scene(cfg: SceneConfig, *, require_rest: bool = True) -> tuple[ArmModel, ArmModel]:
    """Build both arms of a scene and check that each can reach its initial grasp point.

    ``require_rest`` is passed to :func:`build_arm`.

    Raises
    ------
    ConfigError
        See :func:`build_arm`; also when an initial grasp point lies beyond an arm's reach.
    """
    label = cfg.path.name
    arms = tuple(build_arm(sec, path, f"arm{i + 1}", label, require_rest=require_rest)
                 for i, (sec, path) in enumerate(zip(cfg.arms, cfg.urdf_paths, strict=True)))
    for arm, target in zip(arms, initial_grasp_points(cfg), strict=True):
        dist = float(np.linalg.norm(target - first_joint_origin(arm)))
        if dist > arm.reach:
            raise ConfigError(f"{label} [{arm.name}] base: the initial grasp point is "
                              f"{dist:.3f} m from the arm's first joint, beyond its reach of "
                              f"{arm.reach:.3f} m")
    return arms[0], arms[1]
