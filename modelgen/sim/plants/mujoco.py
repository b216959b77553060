"""The plant in MuJoCo: servoed arms with the URDFs' inertias, a sprung object, real collisions.

The same scene as :class:`modelgen.sim.plants.analytic.Plant`, built in code (``mujoco.MjSpec``)
from the scene's URDFs and config and the scenario's :class:`~modelgen.sim.world.PlantParams`, and
advanced by a physics engine we did not write. The controller side does not change: it reads
encoders and raw F/T wrenches and sends joint commands. SI units; {W} z up; {O} at the
object's centre with y_O the squeeze axis (arm 1 at y_O < 0).

Model:

- **Arms.** Each URDF is compiled by MuJoCo's own URDF reader with ``fusestatic`` off (so the
  tool link, where the F/T sensor sits, stays a body), placed at the config's base (times the
  mismatch's base offset), with the URDF's masses and inertias and its joint limits. Each
  actuated joint has a position servo ``tau_j = kp (q_cmd - q) - kv dq`` with
  ``kv = kp tau`` (tau the joint's time constant: ``plant.servo.tau`` times its factor of
  ``plant.servo.tau_scale1/2``): with kp large against the link inertia this is the
  analytic plant's first-order lag dq/dt = (q_cmd - q)/tau. kp is scaled
  by each joint's URDF effort limit (``kp = effort / servo_angle``), and the torque is capped
  at that limit. The arms are gravity compensated (``gravcomp``, as a robot's own controller
  does) and carry a rotor inertia (``armature``). The servo's delay of whole control periods
  is the analytic plant's queue.
- **F/T sensors.** A site at each tool point T_i (the config's ``tool_frame`` and
  ``tool_offset``) carries MuJoCo ``force`` and ``torque`` sensors: the wrench between the tool
  body and the rest of the arm, at T_i. The tool body's weight is tared (subtracted) as a real
  sensor is; its inertial force (0.1 kg times the tool's acceleration) is not. The wrench the
  robot exerts on the object is then converted to the sensor's own frame, biased and made noisy
  exactly as in the analytic plant (:meth:`modelgen.reference.sensor.SensorMount.from_world`,
  the same random stream).
- **Object.** A rigid core (a box, or a sphere for the balloon) on a free joint plus one thin
  plate per squeezed face, each on a slide joint along y_O whose spring is the per-contact k_e
  and whose damper is the analytic plant's c_n = zeta_n sqrt(2 k_e m). The plates stop at
  ``travel`` (8 release_force / k_e, four times the compression under f_d since the
  release force is f_d / 2; at least 1 cm, at most what the width leaves), where the core
  takes over. The masses add up to m_o and the inertia to the analytic object's at rest. Friction
  mu at the plates (elliptic cone, torsional coefficient mu r_p) with ``noslip`` iterations, so
  the grip does not creep. The balloon's breathing moves the plates' spring rest positions.
- **Support, pushes, floor.** A weld to the world holds the object at its initial pose until
  both normal forces have stayed above ``release_force`` for ``release_hold``, or until
  ``t_release``, exactly the analytic rule. Pushes are applied wrenches (``xfrc_applied``) on
  the core: a force along Z of {W} or along y_O, or a torque about y_O
  (:func:`modelgen.sim.world.push_wrench`, on the core's orientation at the start of each
  physics step). A floor plane at ``floor_z`` catches a dropped object.
- **Collisions.** Every URDF collision geometry collides with the other arm and with the
  object (core and plates); an arm's self-collision is off (a chain's neighbouring collision
  cylinders overlap at their joints).
- **Effects of real hardware** (:mod:`modelgen.sim.plants.effects`, the analytic plant's helpers):
  link delay and jitter (``delay``), the sensors' own filter at the 1 ms physics step
  (``ft_filter``), and k_e(t) and the face variation on the plates' springs. Elastic joints
  (``elastic``) are refused with one line: they would need another arm model.

The truth recorded in the trace: ``normal[i]``, the sum of the normal contact forces between
arm i and its plate; ``penetration[i]``, the plate's compression from its rest position;
``width``, the true width w(t); the core's pose; the tool sites.
"""

from __future__ import annotations

import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.errors import NnvsicError
from modelgen.reference.sensor import SensorMount
from modelgen.robots import ArmModel
from modelgen.sim.plants.analytic import payload_reading
from modelgen.sim.plants.effects import Links, SensorFilter
from modelgen.sim.world import ArmMismatch, PlantParams, push_wrench

__all__ = ["MujocoPlant", "MujocoSettings", "build_spec", "require_mujoco"]

Array = npt.NDArray[np.float64]

SIGMA = (1.0, -1.0)
"""Grasp sides: arm i's inward normal is sigma_i y_O (arm 1 at y_O < 0)."""

ARM_BITS = (1, 2)
"""Collision bits of arm 1 and arm 2 (contype); the object has 4, the floor 8."""
OBJECT_BIT = 4
FLOOR_BIT = 8


def require_mujoco() -> ModuleType:
    """Import MuJoCo, or fail with one line saying how to install it.

    Raises
    ------
    NnvsicError
        When the optional dependency is missing.
    """
    # offscreen rendering needs no display: EGL unless the user chose (MUJOCO_GL=osmesa)
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco
    except ImportError as exc:
        raise NnvsicError("--plant mujoco needs the optional dependency 'mujoco' "
                          "(pip install 'modelgen[mujoco]'; make venv installs it)") from exc
    except RuntimeError as exc:  # MuJoCo rejects a bad MUJOCO_GL at import
        raise NnvsicError(f"cannot load mujoco: {exc}") from exc
    return mujoco


@dataclass(frozen=True)
class MujocoSettings:
    """Settings of the MuJoCo model that the analytic plant has no counterpart for.

    Attributes
    ----------
    timestep : float
        Physics step (s); the control period must be a whole number of them.
    servo_angle : float
        Joint error at which a servo reaches its URDF effort limit (rad, or m for a prismatic
        joint): kp = effort / servo_angle.
    armature : float
        Rotor inertia added to every arm joint (kg m^2, or kg).
    default_effort : float
        Effort limit of a joint whose URDF gives none (N m or N).
    plate_thickness : float
        Thickness of each face plate along y_O (m).
    plate_mass_fraction : float
        Mass of each plate as a fraction of m_o.
    plate_omega_h : float
        Bound on omega h of a plate on its spring k_e (omega = sqrt(k_e / m), h the
        timestep): a lighter plate gets a rotor inertia (armature) along its slide.
    solref_timeconst : float
        Time constant of the contacts and the support weld (s); at least 2 timesteps.
    solimp : tuple of 3 float
        MuJoCo's (d0, dwidth, width) of the contacts: d close to 1 makes a contact stiff
        against k_e even on the light plates.
    noslip_iterations : int
        Noslip solver iterations (0: the grip creeps under the soft contact).
    condim : int
        Contact dimensionality at the object: 4 (tangential and torsional friction in one
        cone, the default), 3 (tangential only) or 6 (also rolling); a measurement knob of
        docs/simulation.md, "Pushes and the squeeze" (bench/push_coupling.py).
    cone : str
        ``elliptic`` (default) or ``pyramidal`` friction cone.
    """

    timestep: float = 1e-3
    servo_angle: float = 0.002
    armature: float = 0.01
    default_effort: float = 100.0
    plate_thickness: float = 0.005
    plate_mass_fraction: float = 0.05
    plate_omega_h: float = 0.3
    solref_timeconst: float = 0.004
    solimp: tuple[float, float, float] = (0.99, 0.999, 0.001)
    noslip_iterations: int = 2
    condim: int = 4
    cone: str = "elliptic"


def _cross(a: Array, b: Array) -> Array:
    """The cross product of two 3-vectors (numpy.cross costs 30 us a call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _quat(rot: Array) -> list[float]:
    q = pin.Quaternion(np.asarray(rot, dtype=float))
    return [float(q.w), float(q.x), float(q.y), float(q.z)]


def _with_compiler(urdf_text: str) -> str:
    """The URDF text with a ``<mujoco><compiler .../></mujoco>`` block after ``<robot>``."""
    block = ('<mujoco><compiler fusestatic="false" discardvisual="true" '
             'strippath="false"/></mujoco>')
    out, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + block, urdf_text, count=1)
    if n != 1:
        raise NnvsicError("the MuJoCo plant cannot read the URDF: no <robot> element")
    return out


def _resolve_meshes(urdf_text: str, urdf_dir: Path) -> str:
    """Mesh file names made absolute: ``package://PKG/rest`` and paths relative to the URDF.

    ``package://PKG/...`` is looked up in the ancestors of the URDF's folder: the first one
    named PKG or holding a folder PKG (the layout of ROS packages and of example-robot-data).
    """
    def find(pkg: str) -> Path | None:
        for anc in [urdf_dir, *urdf_dir.parents]:
            if anc.name == pkg:
                return anc
            if (anc / pkg).is_dir():
                return anc / pkg
        return None

    def repl(m: re.Match[str]) -> str:
        name = m.group(2)
        if name.startswith("package://"):
            pkg, _, rest = name[len("package://"):].partition("/")
            root = find(pkg)
            path = (root / rest) if root is not None else Path(name)
        else:
            path = Path(name) if Path(name).is_absolute() else urdf_dir / name
        return f'{m.group(1)}"{path}"'

    return re.sub(r'(filename\s*=\s*)"([^"]*)"', repl, urdf_text)


MESH_DECODERS = (".stl", ".obj", ".msh")
"""Mesh file formats MuJoCo reads itself; any other (COLLADA ``.dae``, ...) is replaced."""


def _collada_box(path: Path) -> tuple[Array, Array] | None:
    """Axis-aligned bounds (lo, hi) of a COLLADA file's vertices in metres, or None.

    Reads the ``POSITION`` sources of every mesh, scaled by ``<asset><unit meter>`` and moved
    by the ``<matrix>`` of each node that instances it (nested nodes composed).
    """
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return None
    ns = root.tag.partition("}")[0] + "}" if root.tag.startswith("{") else ""
    unit = root.find(f"{ns}asset/{ns}unit")
    scale = float(unit.get("meter", "1")) if unit is not None else 1.0
    points: dict[str, Array] = {}
    for geom in root.iter(f"{ns}geometry"):
        mesh = geom.find(f"{ns}mesh")
        if mesh is None:
            continue
        sources = {src.get("id"): src for src in mesh.findall(f"{ns}source")}
        for inp in mesh.iter(f"{ns}input"):
            if inp.get("semantic") != "POSITION":
                continue
            src = sources.get((inp.get("source") or "").lstrip("#"))
            arr = src.find(f"{ns}float_array") if src is not None else None
            if arr is not None and arr.text:
                xyz = np.array(arr.text.split(), dtype=float)
                if xyz.size >= 3 and xyz.size % 3 == 0:
                    points[geom.get("id") or ""] = xyz.reshape(-1, 3)
    if not points:
        return None
    placed: list[Array] = []

    def visit(node: ET.Element, tf: Array) -> None:
        m = node.find(f"{ns}matrix")
        if m is not None and m.text:
            tf = tf @ np.array(m.text.split(), dtype=float).reshape(4, 4)
        for inst in node.findall(f"{ns}instance_geometry"):
            pts = points.get((inst.get("url") or "").lstrip("#"))
            if pts is not None:
                placed.append(pts @ tf[:3, :3].T + tf[:3, 3])
        for child in node.findall(f"{ns}node"):
            visit(child, tf)

    for scene in root.iter(f"{ns}visual_scene"):
        for node in scene.findall(f"{ns}node"):
            visit(node, np.eye(4))
    allp = np.vstack(placed or list(points.values())) * scale
    if not np.all(np.isfinite(allp)):
        return None
    return allp.min(axis=0), allp.max(axis=0)


def readable_meshes(urdf_text: str) -> tuple[str, list[str]]:
    """The URDF with every mesh MuJoCo cannot decode replaced, and one warning per link.

    A visual with such a mesh is dropped (the plant discards visuals anyway). A collision
    with one becomes a box of the mesh's bounds (:func:`_collada_box`, the file's ``scale``
    applied), centred where the mesh's bounds are; when the bounds cannot be read the
    collision is dropped. Mesh file names must already be absolute (:func:`_resolve_meshes`).
    """
    try:
        root = ET.fromstring(urdf_text)
    except ET.ParseError:
        return urdf_text, []  # MuJoCo's own parser then names the problem
    warnings: list[str] = []
    changed = False
    for link in root.iter("link"):
        boxes = dropped = 0
        exts: set[str] = set()
        for kind in ("visual", "collision"):
            for el in list(link.findall(kind)):
                mesh = el.find("geometry/mesh")
                name = mesh.get("filename", "") if mesh is not None else ""
                if mesh is None or Path(name).suffix.lower() in MESH_DECODERS:
                    continue
                changed = True
                exts.add(Path(name).suffix.lower() or "(none)")
                box = _collada_box(Path(name)) if kind == "collision" else None
                if box is None:
                    link.remove(el)
                    dropped += kind == "collision"
                    continue
                scale = np.array((mesh.get("scale") or "1 1 1").split(), dtype=float)
                lo, hi = box[0] * scale, box[1] * scale
                lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
                org = el.find("origin")
                if org is None:
                    org = ET.SubElement(el, "origin")
                xyz = np.array((org.get("xyz") or "0 0 0").split(), dtype=float)
                rpy = np.array((org.get("rpy") or "0 0 0").split(), dtype=float)
                centre = xyz + pin.rpy.rpyToMatrix(*rpy) @ (0.5 * (lo + hi))
                org.set("xyz", " ".join(f"{v:.9g}" for v in centre))
                geometry = el.find("geometry")
                assert geometry is not None
                geometry.remove(mesh)
                size = np.maximum(hi - lo, 1e-4)
                ET.SubElement(geometry, "box", size=" ".join(f"{v:.9g}" for v in size))
                boxes += 1
        if boxes or dropped:
            what = ", ".join(p for p in (f"{boxes} collision mesh(es) -> bounding box"
                                         if boxes else "",
                                         f"{dropped} collision mesh(es) unreadable, dropped"
                                         if dropped else "") if p)
            warnings.append(f"MuJoCo plant: link {link.get('name')}: no MuJoCo decoder for "
                            f"{'/'.join(sorted(exts))} meshes: {what}")
    return (ET.tostring(root, encoding="unicode") if changed else urdf_text), warnings


def _tool_body(arm: ArmModel) -> tuple[str, pin.SE3]:
    """The URDF link that carries the tool point, and T_i in that link's frame."""
    model = arm.model
    fid = arm.tool_frame_id
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    body = model.frames[fid].parentFrame
    while model.frames[body].type != pin.FrameType.BODY:
        parent = model.frames[body].parentFrame
        if parent == body:
            break
        body = parent
    rel = data.oMf[body].inverse() * data.oMf[fid]
    return str(model.frames[body].name), rel


def build_spec(cfg: SceneConfig, arms: tuple[ArmModel, ArmModel], params: PlantParams,
               settings: MujocoSettings) -> tuple[Any, dict[str, Any]]:
    """The MuJoCo spec of the scene and the names the plant needs.

    Parameters
    ----------
    cfg
        The scene config (URDF paths, tool frames, bases, locked joints).
    arms
        The nominal arm models (joint order, tool frames, effort limits).
    params
        The true plant of the scenario (object, servos, support, mismatch).
    settings
        The MuJoCo-only settings.

    Returns
    -------
    spec : mujoco.MjSpec
        The uncompiled model.
    names : dict
        ``joints`` (per arm, the MuJoCo joint names in the order of q), ``tools`` (site
        names), ``tool_bodies``, ``arm_bodies`` (per arm), ``plates`` (body names),
        ``travel`` (m).

    Raises
    ------
    NnvsicError
        A URDF MuJoCo cannot compile, or a joint or link it does not keep.
    """
    mj = require_mujoco()
    spec = mj.MjSpec()
    spec.modelname = f"nnvsic_{cfg.scene.name}"
    opt = spec.option
    opt.timestep = settings.timestep
    opt.gravity = [0.0, 0.0, -params.gravity]
    opt.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = (mj.mjtCone.mjCONE_PYRAMIDAL if settings.cone == "pyramidal"
                else mj.mjtCone.mjCONE_ELLIPTIC)
    opt.noslip_iterations = settings.noslip_iterations
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    solref = [settings.solref_timeconst, 1.0]
    solimp = [*settings.solimp, 0.5, 2.0]

    world = spec.worldbody
    world.add_light(pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0], diffuse=[0.8, 0.8, 0.8])
    world.add_geom(name="floor", type=mj.mjtGeom.mjGEOM_PLANE, size=[3.0, 3.0, 0.1],
                   pos=[0.0, 0.0, params.support.floor_z], rgba=[0.85, 0.85, 0.8, 1.0],
                   contype=FLOOR_BIT, conaffinity=OBJECT_BIT)

    names: dict[str, Any] = {"joints": [], "tools": [], "tool_bodies": [], "arm_bodies": []}
    mismatches = (params.mismatch1, params.mismatch2)
    for i, (arm, sec, path) in enumerate(zip(arms, cfg.arms, cfg.urdf_paths, strict=True)):
        try:
            servo_taus = params.servo.joint_taus(i, arm.n)
        except ValueError as exc:
            raise NnvsicError(str(exc)) from exc
        prefix = f"arm{i + 1}_"
        try:
            text, notes = readable_meshes(_resolve_meshes(path.read_text(),
                                                          path.resolve().parent))
            for note in notes:
                print(f"nnvsic: warning: {note}", file=sys.stderr)
            child = mj.MjSpec.from_string(_with_compiler(text))
        except (ValueError, OSError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise NnvsicError(f"the MuJoCo plant cannot load {path.name}: {first}") from exc
        mis: ArmMismatch = mismatches[i]
        offset = pin.SE3(pin.rpy.rpyToMatrix(*mis.base_rpy), np.array(mis.base_xyz, float))
        base = offset * pin.SE3(pin.rpy.rpyToMatrix(*sec.base.rpy), np.array(sec.base.xyz,
                                                                              float))
        frame = world.add_frame(pos=list(base.translation), quat=_quat(base.rotation))
        spec.attach(child, prefix=prefix, frame=frame)
        bodies = [b for b in spec.bodies if b.name.startswith(prefix)]
        names["arm_bodies"].append([b.name for b in bodies])
        bit = ARM_BITS[i]
        other = ARM_BITS[1 - i]
        shade = ([0.65, 0.65, 0.65, 1.0], [0.2, 0.35, 0.7, 1.0])
        for k, b in enumerate(bodies):
            b.gravcomp = 1.0
            for g in b.geoms:
                g.contype = bit
                g.conaffinity = other | OBJECT_BIT
                g.rgba = shade[k % 2]
        # link_scale: every body below the first moving joint (as in true_arm_model)
        if mis.link_scale != 1.0:
            for b in bodies:
                anc = b.parent
                moving = False
                while anc is not None and anc.name != "world":
                    if len(anc.joints) > 0:
                        moving = True
                        break
                    anc = anc.parent
                if moving:
                    b.pos = [mis.link_scale * float(x) for x in b.pos]
        jnames = []
        for j, servo_tau in zip(arm.joints, servo_taus, strict=True):
            jn = prefix + j.name
            joint = spec.joint(jn)
            if joint is None:
                raise NnvsicError(f"the MuJoCo plant: joint '{j.name}' of {path.name} is "
                                  "missing in MuJoCo's model")
            joint.armature = settings.armature
            effort = float(arm.model.effortLimit[j.idx_v])
            if not math.isfinite(effort) or effort <= 0.0:
                effort = settings.default_effort
            kp = effort / settings.servo_angle
            act = spec.add_actuator(name=f"{jn}_servo", target=jn,
                                    trntype=mj.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=kp, kv=kp * servo_tau)
            act.forcelimited = mj.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-effort, effort]
            jnames.append(jn)
        names["joints"].append(jnames)
        for jname, value in sec.locked_joints.items():
            eq = spec.add_equality(type=mj.mjtEq.mjEQ_JOINT, name1=prefix + jname)
            eq.data = [float(value)] + [0.0] * 11  # q = value (polycoef)
            eq.solref = solref
        link, rel = _tool_body(arm)
        body = spec.body(prefix + link)
        if body is None:
            raise NnvsicError(f"the MuJoCo plant: link '{link}' of {path.name} (the tool "
                              "frame's) is missing in MuJoCo's model")
        # the F/T sensor sits where the end effector (the links welded to the tool link
        # below the last moving joint) meets the arm: its wrench is the whole end
        # effector's (a hand's fingers included)
        sensor_body = body
        place = pin.SE3(np.eye(3), mis.link_scale * np.array(rel.translation))
        place = pin.SE3(rel.rotation, place.translation)
        while (len(sensor_body.joints) == 0 and sensor_body.parent is not None
               and sensor_body.parent.name.startswith(prefix)
               and len(sensor_body.parent.joints) == 0):
            q = [float(x) for x in sensor_body.quat]
            rot = pin.Quaternion(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix()
            place = pin.SE3(rot, np.array(sensor_body.pos, float)) * place
            sensor_body = sensor_body.parent
        sensor_body.add_site(name=f"{prefix}tool", pos=list(place.translation),
                             quat=_quat(place.rotation), size=[0.005, 0.005, 0.005],
                             rgba=[1.0, 0.2, 0.2, 1.0])
        spec.add_sensor(name=f"{prefix}force", type=mj.mjtSensor.mjSENS_FORCE,
                        objtype=mj.mjtObj.mjOBJ_SITE, objname=f"{prefix}tool")
        spec.add_sensor(name=f"{prefix}torque", type=mj.mjtSensor.mjSENS_TORQUE,
                        objtype=mj.mjtObj.mjOBJ_SITE, objname=f"{prefix}tool")
        names["tools"].append(f"{prefix}tool")
        names["tool_bodies"].append(sensor_body.name)

    # the object: a core on a free joint and one sprung plate per squeezed face
    ob = params.obj
    m_o = ob.mass
    m_p = settings.plate_mass_fraction * m_o
    w0 = float(ob.size[1])
    t_p = settings.plate_thickness
    travel = max(0.01, 8.0 * params.support.release_force / ob.stiffness)
    travel = min(travel, 0.5 * w0 - t_p - 0.005)
    if travel <= 0.0:
        raise NnvsicError(f"the MuJoCo plant: the object is too thin ({w0:g} m) for its "
                          "plates")
    names["travel"] = travel
    p0 = np.array(params.pose0[:3], float)
    r0 = np.array(pin.rpy.rpyToMatrix(*params.pose0[3:]))
    core = world.add_body(name="object", pos=list(p0), quat=_quat(r0))
    core.add_freejoint(name="object_free")
    inertia = ob.inertia()
    lever = 0.5 * w0 - 0.5 * t_p
    plates_i = np.diag([2 * m_p * lever ** 2, 0.0, 2 * m_p * lever ** 2])
    core_i = np.maximum(np.diag(inertia - plates_i), 1e-3 * np.diag(inertia))
    core.mass = m_o - 2.0 * m_p
    core.inertia = [float(x) for x in core_i]
    core.explicitinertial = True
    # the centre of mass at the body's origin, said explicitly: MuJoCo 4.0.1 compiled an
    # explicit inertial without ipos with ipos = pos, which put the core's centre of mass
    # 0.885 m above the object's centre (an inverted pendulum on the grips) and each plate's
    # one lever further out
    core.ipos = [0.0, 0.0, 0.0]
    core.iquat = [1.0, 0.0, 0.0, 0.0]
    a, _, c = (float(x) for x in ob.size)
    inner = 0.5 * w0 - t_p - travel
    friction = [ob.mu, ob.mu * ob.patch_radius, 0.0]
    look = [0.85, 0.55, 0.25, 1.0] if ob.shape == "box" else [0.9, 0.2, 0.2, 0.35]
    common = {"contype": OBJECT_BIT, "conaffinity": ARM_BITS[0] | ARM_BITS[1] | FLOOR_BIT,
              "condim": settings.condim, "priority": 1, "friction": friction, "solref": solref,
              "solimp": solimp}
    if ob.shape == "sphere":
        core.add_geom(name="object_core", type=mj.mjtGeom.mjGEOM_SPHERE, size=[inner, 0, 0],
                      mass=0.0, rgba=look, **common)
        core.add_geom(name="object_shell", type=mj.mjtGeom.mjGEOM_SPHERE,
                      size=[0.5 * w0, 0, 0], mass=0.0, contype=0, conaffinity=0, rgba=look)
    else:
        core.add_geom(name="object_core", type=mj.mjtGeom.mjGEOM_BOX,
                      size=[0.5 * a, inner, 0.5 * c], mass=0.0, rgba=look, **common)
    c_n = ob.normal_damping_ratio * math.sqrt(2.0 * ob.stiffness * m_o)
    # the plate's inertia along its slide, raised (armature) so that its mode on k_e stays
    # at plate_omega_h / timestep, where the explicit spring is well resolved
    m_slide = ob.stiffness * (settings.timestep / settings.plate_omega_h) ** 2
    plate_armature = max(0.0, m_slide - m_p)
    plates = []
    for i in range(2):
        sig = SIGMA[i]
        plate = core.add_body(name=f"plate{i + 1}", pos=[0.0, -sig * lever, 0.0])
        plate.mass = m_p
        pi = m_p * (t_p ** 2 + max(a, c) ** 2) / 12.0
        plate.inertia = [pi, pi, pi]
        plate.explicitinertial = True
        plate.ipos = [0.0, 0.0, 0.0]
        plate.iquat = [1.0, 0.0, 0.0, 0.0]
        plate.add_joint(name=f"plate{i + 1}_slide", type=mj.mjtJoint.mjJNT_SLIDE,
                        axis=[0.0, sig, 0.0], stiffness=ob.stiffness, damping=c_n,
                        armature=plate_armature,
                        range=[-max(0.02, 2.0 * (ob.width_amplitude + ob.face_amplitude)),
                               travel],
                        limited=mj.mjtLimited.mjLIMITED_TRUE, solref_limit=solref)
        if ob.shape == "sphere":
            quat = _quat(np.array(pin.rpy.rpyToMatrix(math.pi / 2, 0.0, 0.0)))
            plate.add_geom(name=f"plate{i + 1}_geom", type=mj.mjtGeom.mjGEOM_CYLINDER,
                           size=[0.5 * w0, 0.5 * t_p, 0], quat=quat, mass=0.0,
                           rgba=[0.9, 0.3, 0.3, 0.6], **common)
        else:
            plate.add_geom(name=f"plate{i + 1}_geom", type=mj.mjtGeom.mjGEOM_BOX,
                           size=[0.5 * a, 0.5 * t_p, 0.5 * c], mass=0.0,
                           rgba=[0.75, 0.45, 0.2, 1.0], **common)
        plates.append(f"plate{i + 1}")
    names["plates"] = plates
    weld = spec.add_equality(type=mj.mjtEq.mjEQ_WELD, name1="object",
                             objtype=mj.mjtObj.mjOBJ_BODY, name="support")
    # anchor (in {W}: body2 is the world) at the object's centre; the zero quaternion of the
    # relative pose makes MuJoCo take the initial pose; torque scale 1
    weld.data = [*(float(x) for x in p0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    weld.solref = solref
    # a camera in front of the scene, above and to the side of arm 2, aimed at the object
    eye = p0 + np.array([1.75, 0.6, 0.55])
    back = eye - (p0 - np.array([0.0, 0.0, 0.12]))
    back /= np.linalg.norm(back)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    world.add_camera(name="overview", pos=list(eye), xyaxes=[*right, *up], fovy=40.0)
    spec.add_texture(name="sky", type=mj.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mj.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.75, 0.82, 0.9],
                     rgb2=[0.98, 0.98, 1.0], width=64, height=64)
    return spec, names


class MujocoPlant:
    """The scene in MuJoCo, with the interface of :class:`modelgen.sim.plants.analytic.Plant`.

    Parameters
    ----------
    cfg
        The scene config.
    arms
        The nominal arm models.
    mounts
        The F/T sensor mounts of arm 1 and arm 2.
    params
        Every plant parameter of the scenario (``substep`` is ignored: the physics step is
        ``settings.timestep``).
    dt
        Control period (s), a whole number of physics steps.
    q0
        Initial encoder values of both arms.
    rng
        Source of the sensor noise.
    settings
        The MuJoCo-only settings.

    Attributes
    ----------
    t : float
        Plant time (s).
    model, data : mujoco.MjModel, mujoco.MjData
        The compiled model and its state.
    p_T, R_T : list of ndarray
        True tool points (3,) and orientations (3, 3) in {W}.
    normal, penetration : list of float
        True normal force (N) and plate compression (m) of each contact.
    released : bool
        False while the support holds the object.
    t_released : float
        Time of the release (``nan`` before).
    n_sub : int
        Physics steps per control period.
    """

    def __init__(
        self,
        cfg: SceneConfig,
        arms: tuple[ArmModel, ArmModel],
        mounts: tuple[SensorMount, SensorMount],
        params: PlantParams,
        dt: float,
        q0: tuple[Array, Array],
        rng: np.random.Generator,
        settings: MujocoSettings | None = None,
    ) -> None:
        mj = require_mujoco()
        if params.elastic.enabled:
            raise NnvsicError("plant.elastic (joint elasticity) is modelled by the analytic plant "
                              "only: use --plant analytic, or leave plant.elastic unset")
        self._mj = mj
        self.settings = settings or MujocoSettings()
        self.params = params
        self.dt = float(dt)
        self.rng = rng
        self.mounts = mounts
        self.arms = arms
        n_sub = round(self.dt / self.settings.timestep)
        if n_sub < 1 or abs(n_sub * self.settings.timestep - self.dt) > 1e-9 * self.dt:
            raise NnvsicError(f"the MuJoCo plant needs a control period that is a whole "
                              f"number of {self.settings.timestep:g} s steps, got {dt:g} s")
        self.n_sub = int(n_sub)
        self.spec, self.names = build_spec(cfg, arms, params, self.settings)
        try:
            self.model = self.spec.compile()
        except ValueError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "error"
            raise NnvsicError(f"the MuJoCo plant cannot compile the scene: {first}") from exc
        m = self.model
        self.data = mj.MjData(m)
        d = self.data
        self._bias = []
        for mis, arm in zip((params.mismatch1, params.mismatch2), arms, strict=True):
            b = np.zeros(arm.n)
            if mis.joint_bias:
                vals = list(mis.joint_bias)
                if len(vals) == 1:
                    vals = vals * arm.n
                if len(vals) != arm.n:
                    raise NnvsicError(f"joint_bias: expected 1 or {arm.n} values, got "
                                      f"{len(vals)}")
                b = np.array(vals, float)
            self._bias.append(b)
        self._qadr = [np.array([m.joint(jn).qposadr[0] for jn in js], int)
                      for js in self.names["joints"]]
        self._vadr = [np.array([m.joint(jn).dofadr[0] for jn in js], int)
                      for js in self.names["joints"]]
        self._act = [np.array([m.actuator(f"{jn}_servo").id for jn in js], int)
                     for js in self.names["joints"]]
        self._site = [m.site(s).id for s in self.names["tools"]]
        self._tool_body = [m.body(b).id for b in self.names["tool_bodies"]]
        parents = m.body_parentid
        self._ee_bodies = []
        for root in self._tool_body:
            sub = [root]
            for bid in range(root + 1, m.nbody):
                if int(parents[bid]) in sub:
                    sub.append(bid)
            self._ee_bodies.append(sub)
        arm_bodies = [set(m.body(b).id for b in bs) for bs in self.names["arm_bodies"]]
        self._arm_of_body = {b: i for i, bs in enumerate(arm_bodies) for b in bs}
        self._plate_body = [m.body(p).id for p in self.names["plates"]]
        self._plate_qadr = [m.joint(f"{p}_slide").qposadr[0] for p in self.names["plates"]]
        self._plate_jid = [m.joint(f"{p}_slide").id for p in self.names["plates"]]
        self._object_body = m.body("object").id
        self._free_qadr = m.joint("object_free").qposadr[0]
        self._weld = m.equality("support").id
        self._sens = [(m.sensor(f"arm{i + 1}_force").adr[0],
                       m.sensor(f"arm{i + 1}_torque").adr[0]) for i in range(2)]
        for i in range(2):
            q = np.asarray(q0[i], float) + self._bias[i]
            d.qpos[self._qadr[i]] = q
            d.ctrl[self._act[i]] = q
        for jid in self._locked_ids(cfg):
            d.qpos[m.jnt_qposadr[jid]] = self._locked_value(cfg, jid)
        self._spring0 = np.array(m.qpos_spring[self._plate_qadr])
        self._apply_width(0.0)
        mj.mj_forward(m, d)
        self._tune_servos((params.servo.joint_taus(0, arms[0].n),
                           params.servo.joint_taus(1, arms[1].n)))
        self.t = 0.0
        cmds = (np.array(q0[0], float), np.array(q0[1], float))
        self._queue: deque[tuple[Array, Array]] = deque(
            [cmds] * (params.servo.delay_cycles + 1), maxlen=params.servo.delay_cycles + 1)
        # the effects around the physics (modelgen.sim.plants.effects), as in the analytic plant:
        # the links' delay and jitter, the sensors' own filter at the physics step
        self._links = Links(params.delay, cmds, rng)
        self._filters: tuple[SensorFilter, SensorFilter] | None = None
        self.released = False
        self.t_released = math.nan
        self._squeezed_since = math.nan
        self.p_T: list[Array] = [np.zeros(3), np.zeros(3)]
        self.R_T: list[Array] = [np.eye(3), np.eye(3)]
        self.normal = [0.0, 0.0]
        self.penetration = [0.0, 0.0]
        self.wrench = [np.zeros(6), np.zeros(6)]
        self.arm_contact_force = 0.0
        self._update_truth()
        if params.ft_filter.enabled:
            self._filters = (
                SensorFilter(params.ft_filter, self.settings.timestep,
                             self.mounts[0].from_world(self.wrench[0], self.R_T[0])),
                SensorFilter(params.ft_filter, self.settings.timestep,
                             self.mounts[1].from_world(self.wrench[1], self.R_T[1])))

    # -- set-up helpers ------------------------------------------------------------------------
    def _locked_ids(self, cfg: SceneConfig) -> list[int]:
        out = []
        for i, sec in enumerate(cfg.arms):
            for jname in sec.locked_joints:
                out.append(self.model.joint(f"arm{i + 1}_{jname}").id)
        return out

    def _locked_value(self, cfg: SceneConfig, jid: int) -> float:
        name = self.model.joint(jid).name
        for i, sec in enumerate(cfg.arms):
            for jname, value in sec.locked_joints.items():
                if name == f"arm{i + 1}_{jname}":
                    return float(value)
        return 0.0

    def _tune_servos(self, taus: tuple[tuple[float, ...], tuple[float, ...]]) -> None:
        """Put each servo's slow pole at 1/tau_j: kv = kp tau_j + I_jj / tau_j.

        ``taus`` holds each arm's joint time constants (s; a joint with 0 keeps kv = 0).

        A joint of inertia I (its diagonal of the joint-space mass matrix at the initial
        posture, armature included) under ``kp (q_cmd - q) - kv dq`` has the poles of
        ``I s^2 + kv s + kp``; with this kv one of them is exactly -1/tau, the analytic
        plant's lag, and the other at about -kp tau / I, far faster.
        """
        m, d, mj = self.model, self.data, self._mj
        full = np.zeros((m.nv, m.nv))
        mj.mj_fullM(m, d, full)
        for acts, vadr, arm_taus in zip(self._act, self._vadr, taus, strict=True):
            for a, v, tau in zip(acts, vadr, arm_taus, strict=True):
                if tau <= 0.0:
                    continue
                kp = float(m.actuator_gainprm[a, 0])
                m.actuator_biasprm[a, 2] = -(kp * tau + float(full[v, v]) / tau)

    def _apply_width(self, t: float) -> None:
        """Apply the object's variations at time t to the plates' springs.

        Their rest positions follow the width w(t) (the balloon breathes; the face varies along
        the path), and their stiffness follows k_e(t) (``obj.stiffness_amplitude``), as in the
        analytic plant.
        """
        ob = self.params.obj
        if ob.width_amplitude != 0.0 or ob.face_amplitude != 0.0:
            dw = ob.width(t) - float(ob.size[1])
            self.model.qpos_spring[self._plate_qadr] = self._spring0 - 0.5 * dw
        if ob.stiffness_amplitude != 0.0:
            self.model.jnt_stiffness[self._plate_jid] = ob.stiffness_at(t)

    # -- what the controller reads -------------------------------------------------------------
    def read_joints(self) -> tuple[Array, Array]:
        """Encoder readings of both arms (rad): the joint angles less the mismatch's bias."""
        q = self.data.qpos
        return (np.array(q[self._qadr[0]]) - self._bias[0],
                np.array(q[self._qadr[1]]) - self._bias[1])

    def read_sensors(self) -> tuple[Array, Array]:
        """Raw F/T readings [f; tau] of both sensors in their own frames (N, N m)."""
        sp = self.params.sensor
        sd = np.array([sp.noise_force] * 3 + [sp.noise_torque] * 3)
        out = []
        for i, bias in enumerate((sp.bias1, sp.bias2)):
            if self._filters is not None:
                w = np.array(self._filters[i].y)
            else:
                w = self.mounts[i].from_world(self.wrench[i], self.R_T[i])
            w = w + payload_reading(sp, i, self.mounts[i], self.R_T[i], self.params.gravity)
            out.append(w + np.array(bias) + sd * self.rng.standard_normal(6))
        return self._links.readings(out[0], out[1])

    def command(self, q_cmd1: npt.ArrayLike, q_cmd2: npt.ArrayLike) -> None:
        """Send this cycle's joint commands: through the links, then to the servos' queue.

        The links are ``params.delay``; the servos apply them after ``servo.delay_cycles``.
        """
        q1, q2 = self._links.commands(q_cmd1, q_cmd2)
        self._queue.append((np.array(q1, dtype=float), np.array(q2, dtype=float)))

    # -- truth, for the trace ------------------------------------------------------------------
    @property
    def width(self) -> float:
        """True object width now (m)."""
        return self.params.obj.width(self.t)

    def object_pose(self) -> Array:
        """True pose [p; rpy] of the object's core (m, rad)."""
        b = self._object_body
        rot = np.array(self.data.xmat[b]).reshape(3, 3)
        return np.concatenate([np.array(self.data.xpos[b]), pin.rpy.matrixToRpy(rot)])

    def squeeze(self) -> float:
        """True internal force: the mean of the two normal contact forces (N)."""
        return 0.5 * (self.normal[0] + self.normal[1])

    def tool_wrench_world(self, i: int) -> Array:
        """Wrench [f; tau] that arm i's end effector exerts on what it touches, at T_i in {W}.

        From MuJoCo's force/torque sensors (the wrench the arm exerts on the end effector,
        the bodies welded to the tool link, through the site at T_i, in the site's frame),
        less the end effector's own load: its weight and its inertia (m a and
        I alpha + omega x I omega of each of its bodies, from MuJoCo's body accelerations),
        as an F/T driver compensates a known tool. What is left is the contact wrench.
        """
        m, d, mj = self.model, self.data, self._mj
        fa, ta = self._sens[i]
        site = self._site[i]
        p_site = np.array(d.site_xpos[site])
        rot = np.array(d.site_xmat[site]).reshape(3, 3)
        f_s = rot @ np.array(d.sensordata[fa:fa + 3])
        t_s = rot @ np.array(d.sensordata[ta:ta + 3])
        acc = np.zeros(6)
        vel = np.zeros(6)
        f = f_s.copy()
        tau = t_s.copy()
        for b in self._ee_bodies[i]:
            # at the body's centre of mass, world axes; the linear part is a - g (MuJoCo's
            # accelerometer convention), so m (a - g) is the body's whole load
            mj.mj_objectAcceleration(m, d, mj.mjtObj.mjOBJ_BODY, b, acc, 0)
            mj.mj_objectVelocity(m, d, mj.mjtObj.mjOBJ_BODY, b, vel, 0)
            mass = float(m.body_mass[b])
            r_i = np.array(d.ximat[b]).reshape(3, 3)
            inertia = r_i @ np.diag(m.body_inertia[b]) @ r_i.T
            omega = vel[:3]
            load = mass * acc[3:]
            f -= load
            tau -= (inertia @ acc[:3] + _cross(omega, inertia @ omega)
                    + _cross(np.array(d.xipos[b]) - p_site, load))
        return np.concatenate([f, tau])

    def contact_wrench_world(self, i: int) -> Array:
        """Sum of the contact wrenches that arm i's end effector exerts, at T_i in {W} (6,).

        The same quantity as :meth:`tool_wrench_world`, from MuJoCo's contact forces instead
        of its sensors (a check of the sensor model).
        """
        m, d, mj = self.model, self.data, self._mj
        ee = set(self._ee_bodies[i])
        p_site = np.array(d.site_xpos[self._site[i]])
        buf = np.zeros(6)
        out = np.zeros(6)
        for k in range(d.ncon):
            con = d.contact[k]
            in1 = int(m.geom_bodyid[con.geom1]) in ee
            in2 = int(m.geom_bodyid[con.geom2]) in ee
            if in1 == in2:
                continue
            mj.mj_contactForce(m, d, k, buf)
            frame = np.array(con.frame).reshape(3, 3)
            # the force geom1 exerts on geom2, in the contact frame (rows: normal, tangents)
            f = frame.T @ buf[:3]
            tq = frame.T @ buf[3:]
            if in2:
                f, tq = -f, -tq
            out[:3] += f
            out[3:] += tq + _cross(np.array(con.pos) - p_site, f)
        return out

    def _contact_normals(self) -> tuple[list[float], float]:
        """Normal contact force of each arm on its plate (N), and of arm on arm (N)."""
        m, d = self.model, self.data
        mj = self._mj
        out = [0.0, 0.0]
        arm_arm = 0.0
        buf = np.zeros(6)
        for k in range(d.ncon):
            con = d.contact[k]
            b1 = int(m.geom_bodyid[con.geom1])
            b2 = int(m.geom_bodyid[con.geom2])
            a1 = self._arm_of_body.get(b1)
            a2 = self._arm_of_body.get(b2)
            if a1 is None and a2 is None:
                continue
            mj.mj_contactForce(m, d, k, buf)
            if a1 is not None and a2 is not None:
                arm_arm += abs(float(buf[0]))
                continue
            if a1 is not None:
                arm, other = a1, b2
            else:
                assert a2 is not None
                arm, other = a2, b1
            if other == self._plate_body[arm]:
                out[arm] += abs(float(buf[0]))
        return out, arm_arm

    def object_contact_force(self) -> float:
        """Sum of the normal contact forces between the arms and the object (N)."""
        m, d = self.model, self.data
        buf = np.zeros(6)
        obj = {self._object_body, *self._plate_body}
        total = 0.0
        for k in range(d.ncon):
            con = d.contact[k]
            b1 = int(m.geom_bodyid[con.geom1])
            b2 = int(m.geom_bodyid[con.geom2])
            if (b1 in obj and b2 in self._arm_of_body) or (b2 in obj and b1 in self._arm_of_body):
                self._mj.mj_contactForce(m, d, k, buf)
                total += abs(float(buf[0]))
        return total

    def _update_truth(self) -> None:
        d = self.data
        for i in range(2):
            s = self._site[i]
            self.p_T[i] = np.array(d.site_xpos[s])
            self.R_T[i] = np.array(d.site_xmat[s]).reshape(3, 3)
            self.wrench[i] = self.tool_wrench_world(i)
        self.normal, self.arm_contact_force = self._contact_normals()
        qs = self.model.qpos_spring
        for i in range(2):
            a = self._plate_qadr[i]
            self.penetration[i] = max(0.0, float(d.qpos[a] - qs[a]))

    # -- dynamics ------------------------------------------------------------------------------
    def _check_release(self) -> None:
        due, self._squeezed_since = self.params.support.release_due(self.normal, self.t,
                                                                    self._squeezed_since)
        if due:
            self.released = True
            self.t_released = self.t
            self.data.eq_active[self._weld] = 0

    def advance(self) -> None:
        """Advance the plant by one control period (``n_sub`` physics steps)."""
        mj, m, d = self._mj, self.model, self.data
        q_cmd = self._queue[0]
        for i in range(2):
            d.ctrl[self._act[i]] = q_cmd[i] + self._bias[i]
        h = self.settings.timestep
        step0 = round(self.t / h)
        for k in range(self.n_sub):
            t_next = (step0 + k + 1) * h
            self._apply_width(t_next)
            if self.released and self.params.pushes:
                rot = np.array(d.xmat[self._object_body]).reshape(3, 3)
                push_f, push_t = push_wrench(self.params.pushes, t_next, rot)
                d.xfrc_applied[self._object_body, :3] = push_f
                d.xfrc_applied[self._object_body, 3:] = push_t
            else:
                d.xfrc_applied[self._object_body, :] = 0.0
            mj.mj_step(m, d)
            self.t = t_next
            if self._filters is not None:  # the sensors' own filter runs at the physics step
                for i in range(2):
                    s = self._site[i]
                    rot = np.array(d.site_xmat[s]).reshape(3, 3)
                    self._filters[i].update(
                        self.mounts[i].from_world(self.tool_wrench_world(i), rot))
            if not self.released:
                self.normal, self.arm_contact_force = self._contact_normals()
                self._check_release()
        self._update_truth()
