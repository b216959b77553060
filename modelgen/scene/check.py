"""Whole-path feasibility of a scene (``nnvsic check``): reach, margins, conditioning, clearance.

Along the experiment's timeline (docs/simulation.md: 10 s of approach at ``[object] pose0``,
then one 80 s period of the circle or of the rectangle, or a user's path file to its last
sample and held there until the last push has ended), each tool is asked to hold its grasp
pose (:mod:`modelgen.scene.targets`) on the object as the HIC moves it:

- **the object's pose** is the desired x_od(t) plus the HIC's compliance to the pushes: the
  pushes act on the object along Z, the HIC lets the commanded pose x_om give way by
  e_z(t), the solution of M_z e'' + B_z e' + mu_x K_z e = db(f_push(t)) from rest (the z row of
  Eq. 19-21 in position mode, with ``[hic]`` M, B, K, mu_x and the dead band
  ``[split] fe_deadband_force`` of f_e; semi-implicit Euler at ``[scene] dt``, as the cycle
  integrates it). The pushes are the object's (``--object``, ``--object-file``), else those
  of the paper's hard objects (20 N down at 35 s, up at 53 s, 2 s each): the largest of the
  campaign. Only the pushes along Z count: a ``squeeze`` push's give along y_O (about 17 mm
  at 20 N on the plastic box, docs/simulation.md "Pushes and the squeeze") and a ``twist``
  are not in the path;
- **the half-widths** are the squeezed one, h_sq = w_est / 2 - inset (the tools end inside the
  estimated surface: by the size error and by the penetration f_d / k_e of each contact; with
  an object, inset = (w_est - w_true) / 2 + f_d / k_e + its width amplitude, else 2 cm), and
  the estimated one, w_est / 2;
- **the arm's joints** follow the pose IK of :mod:`modelgen.scene.ik`, started at ``q_rest``
  and continued from sample to sample with the null-space pull towards ``q_rest`` (what the
  controller's joint command does cycle after cycle), clipped to the joint limits.

At each sample (every ``sample_dt``, 0.5 s) the check records whether the grasp pose is
reached (1e-4 m, 1e-3 rad), the smallest joint-limit margin, the smallest singular value of
the 6 x n Jacobian [v; w], and the clearance between the two arms: the smallest distance
between their skeletons, each the polyline through the origins of the joints of its tool's
chain and its tool point (links drawn as segments: the links' thickness is not counted). The
start at ``q_rest`` must also be the approach pose (:func:`modelgen.scene.targets
.rest_pose_warnings`).

A problem is one line, per arm, trajectory and kind, naming the worst sample.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.robots import ArmModel, first_joint_origin
from modelgen.scene.ik import PoseSolver
from modelgen.scene.targets import (
    STANDOFF,
    grasp_rotation,
    grasp_target,
    object_se3,
    rest_pose_warnings,
)
from modelgen.sim.scenarios import HARD_PUSHES, PERIOD, T_START, Scenario
from modelgen.sim.trajectories import (
    TRAJECTORIES,
    PathTrajectory,
    UserPath,
    make_trajectory,
    trajectory_label,
)
from modelgen.sim.world import Push, push_force

__all__ = ["DEFAULT_INSET", "ArmPath", "CheckReport", "CheckSettings", "PathSample",
           "check_scene", "inset_of", "object_path", "push_displacement", "track_arm"]

Array = npt.NDArray[np.float64]

DEFAULT_INSET = 0.02
"""Squeeze depth inside the estimated surface when no object is given (m): the plastic box of
the campaign ends 1.7 cm inside (1 cm of size error, 6.6 mm of penetration)."""


@dataclass(frozen=True)
class CheckSettings:
    """Thresholds and sampling of the check.

    Attributes
    ----------
    min_margin : float
        Smallest joint-limit margin allowed (rad|m): 2.5 times the controller's default
        command margin ``[ik] q_margin`` (0.02), room for the compliance motions.
    min_sigma : float
        Smallest singular value of J allowed (m/rad and rad/rad mixed): 0.02 is a lever arm
        of 2 cm, far from a singularity for arms of about 1 m.
    min_clearance : float
        Smallest distance allowed between the two arms' skeletons (m).
    sample_dt : float
        Time between samples (s).
    pos_tol, rot_tol : float
        A grasp pose counts as reached within these (m, rad).
    max_iter : int
        IK iterations per sample (each starts from the previous sample's solution).
    standoff : float
        Stand-off of the approach pose (m), for the start's check.
    """

    min_margin: float = 0.05
    min_sigma: float = 0.02
    min_clearance: float = 0.05
    sample_dt: float = 0.5
    pos_tol: float = 1e-4
    rot_tol: float = 1e-3
    max_iter: int = 300
    standoff: float = STANDOFF


def inset_of(scenario: Scenario | None) -> float:
    """How far inside the estimated surface the tools end when squeezing (m, >= 0).

    ``(w_est - w_true) / 2 + f_d / k_e + A`` for the object of a scenario (w_est and f_d as
    told to the controller, A the width amplitude), :data:`DEFAULT_INSET` without one.
    """
    if scenario is None:
        return DEFAULT_INSET
    ob = scenario.plant.obj
    return max(0.0, 0.5 * (scenario.width_estimate - ob.size[1]) + scenario.f_d / ob.stiffness
               + ob.width_amplitude)


def push_displacement(times: Array, pushes: Sequence[Push], cfg: SceneConfig) -> Array:
    """The HIC's give e_z(t) under the pushes along Z (m, along +Z), at ``times`` (s, increasing).

    Integrates M_z e'' + B_z e' + mu_x K_z e = db(f_push) by semi-implicit Euler at the
    scene's dt from rest at t = 0 (module docstring).
    """
    dt = float(cfg.scene.dt)
    m, b, k = cfg.hic.M[2], cfg.hic.B[2], cfg.hic.K[2] * cfg.hic.mu_x
    band = cfg.split.fe_deadband_force
    t_end = float(times[-1]) if len(times) else 0.0
    n = int(math.ceil(t_end / dt)) + 1
    e = np.zeros(n + 1)
    v = 0.0
    for j in range(n):
        f = push_force(tuple(pushes), j * dt)
        f = f - max(-band, min(band, f))
        v += dt * (f - b * v - k * e[j]) / m
        e[j + 1] = e[j] + dt * v
    return np.interp(times, np.arange(n + 1) * dt, e)


def object_path(cfg: SceneConfig, kind: str | UserPath, pushes: Sequence[Push],
                sample_dt: float) -> tuple[Array, list[pin.SE3], Array]:
    """Sample times (s), object poses {O} in {W} and the push give e_z (m) of one run.

    ``kind`` is ``circle``, ``rectangle`` (one period after the approach) or a user's path
    (to its last sample, then held until the last push has ended).
    """
    traj = make_trajectory(kind, cfg.object.pose0, T_START, PERIOD)
    t_end = T_START + traj.period
    if isinstance(traj, PathTrajectory):
        t_end = max([t_end] + [p.t0 + p.duration for p in pushes if p.force != 0.0])
    times = np.arange(0.0, t_end + 1e-9, sample_dt)
    dz = push_displacement(times, pushes, cfg)
    poses = []
    for t, z in zip(times, dz, strict=True):
        x = traj(float(t))[0].copy()
        x[2] += z
        poses.append(object_se3(x.tolist()))
    return times, poses, dz


@dataclass
class PathSample:
    """One sample of an arm along a path (see :class:`modelgen.scene.ik.IkResult`)."""

    t: float
    h: float
    q: Array
    reached: bool
    pos_err: float
    rot_err: float
    margin: float
    worst_joint: int
    sigma_min: float
    skeleton: Array
    """Polyline of the arm (k, 3) in {W}: first joint origin, joint origins, tool point."""


@dataclass
class ArmPath:
    """An arm along one trajectory at each half-width."""

    arm: ArmModel
    kind: str
    samples: list[PathSample] = field(default_factory=list)

    def worst(self, key: str) -> PathSample:
        """The sample with the smallest ``margin`` or ``sigma_min``."""
        return min(self.samples, key=lambda s: float(getattr(s, key)))

    @property
    def failures(self) -> list[PathSample]:
        """Samples whose grasp pose is not reached."""
        return [s for s in self.samples if not s.reached]


def _skeleton(solver: PoseSolver) -> Array:
    """The arm's polyline after the last kinematics call of ``solver``."""
    arm = solver.arm
    data = solver.kin.data
    tool = arm.model.frames[arm.tool_frame_id]
    chain = [j for j in arm.model.supports[tool.parentJoint] if j != 0]
    pts = [first_joint_origin(arm)] + [np.array(data.oMi[j].translation) for j in chain]
    pts.append(np.array(data.oMf[arm.tool_frame_id].translation))
    return np.array(pts)


def track_arm(solver: PoseSolver, i: int, r_i: Array, q_rest: Array, times: Array,
              poses: Sequence[pin.SE3], halfwidths: Sequence[float],
              settings: CheckSettings, kind: str = "") -> ArmPath:
    """Follow the grasp pose of tool ``i`` (0 or 1) along ``poses`` for each half-width.

    Parameters
    ----------
    solver
        The arm's pose IK.
    i
        Arm index (0: arm 1 at y_O < 0).
    r_i
        R_i, the tool orientation in {O} (3, 3).
    q_rest
        Start and posture of the null-space pull, shape (n,).
    times, poses
        Sample times (s) and object frames in {W}.
    halfwidths
        Half-widths h (m) to follow, each from ``q_rest``.
    settings
        Tolerances.
    kind
        Name of the trajectory, for the report.
    """
    out = ArmPath(arm=solver.arm, kind=kind)
    for h in halfwidths:
        q = np.array(q_rest, dtype=float)
        for t, o_m_obj in zip(times, poses, strict=True):
            target = grasp_target(o_m_obj, r_i, i, h)
            res = solver.solve(target, q, posture=q_rest, max_iter=settings.max_iter)
            skel = _skeleton(solver)
            out.samples.append(PathSample(
                t=float(t), h=float(h), q=res.q, reached=res.converged(settings.pos_tol,
                                                                        settings.rot_tol),
                pos_err=res.pos_err, rot_err=res.rot_err, margin=res.margin,
                worst_joint=res.worst_joint, sigma_min=res.sigma_min, skeleton=skel))
            q = res.q
    return out


def _segment_distance(p0: Array, p1: Array, q0: Array, q1: Array) -> float:
    """Smallest distance between the segments [p0, p1] and [q0, q1] (m)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    eps = 1e-12
    if a <= eps and e <= eps:
        return float(np.linalg.norm(r))
    if a <= eps:
        s, t = 0.0, min(max(f / e, 0.0), 1.0)
    else:
        c = float(d1 @ r)
        if e <= eps:
            s, t = min(max(-c / a, 0.0), 1.0), 0.0
        else:
            b = float(d1 @ d2)
            den = a * e - b * b
            s = min(max((b * f - c * e) / den, 0.0), 1.0) if den > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                s, t = min(max(-c / a, 0.0), 1.0), 0.0
            elif t > 1.0:
                s, t = min(max((b - c) / a, 0.0), 1.0), 1.0
    return float(np.linalg.norm((p0 + d1 * s) - (q0 + d2 * t)))


def skeleton_clearance(a: Array, b: Array) -> float:
    """Smallest distance between two polylines (k, 3) and (m, 3) (m)."""
    best = math.inf
    for k in range(len(a) - 1):
        for j in range(len(b) - 1):
            best = min(best, _segment_distance(a[k], a[k + 1], b[j], b[j + 1]))
    return best


@dataclass
class CheckReport:
    """What :func:`check_scene` found.

    Attributes
    ----------
    lines : list of str
        The report, for stdout.
    problems : list of str
        One line per problem (empty: feasible).
    """

    lines: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        """Whether no problem was found."""
        return not self.problems


def _span(samples: Sequence[PathSample]) -> str:
    ts = sorted({s.t for s in samples})
    return f"t = {ts[0]:g} s" if len(ts) == 1 else f"t = {ts[0]:g}-{ts[-1]:g} s"


def _unit(arm: ArmModel, k: int) -> str:
    return "m" if arm.joints[k].kind == "prismatic" else "rad"


def check_scene(cfg: SceneConfig, arms: Sequence[ArmModel], *,
                trajectories: Sequence[str | UserPath] = TRAJECTORIES,
                pushes: Sequence[Push] = HARD_PUSHES, inset: float = DEFAULT_INSET,
                settings: CheckSettings | None = None) -> CheckReport:
    """Check the whole path of both arms (module docstring).

    Parameters
    ----------
    cfg, arms
        The scene and its arms (``arm.q_rest`` is the start).
    trajectories
        ``circle``, ``rectangle`` and/or users' paths (:class:`UserPath`).
    pushes
        The pushes on the object.
    inset
        Squeeze depth inside the estimated surface (m).
    settings
        Thresholds (:class:`CheckSettings`).
    """
    st = settings or CheckSettings()
    rep = CheckReport()
    h_est = 0.5 * cfg.object.width_estimate
    halfwidths = (max(h_est - inset, 1e-3), h_est)
    peak = max((abs(p.force) for p in pushes), default=0.0)
    names = [trajectory_label(k) for k in trajectories]
    rep.lines.append(f"scene '{cfg.scene.name}' ({cfg.path.name}): {', '.join(names)}, "
                     f"pushes up to {peak:g} N, half-widths {halfwidths[0]:.3f} m (squeezed, "
                     f"{100 * inset:.1f} cm inside the estimate) and {h_est:.3f} m")
    rep.lines.append(f"thresholds: joint margin >= {st.min_margin:g} rad|m, sigma_min(J) >= "
                     f"{st.min_sigma:g}, clearance >= {st.min_clearance:g} m")
    for line in rest_pose_warnings(cfg, arms):
        rep.problems.append(line)
    solvers = [PoseSolver(a) for a in arms]
    for spec, kind in zip(trajectories, names, strict=True):
        times, poses, dz = object_path(cfg, spec, pushes, st.sample_dt)
        paths = [track_arm(solvers[i], i, grasp_rotation(cfg, i), arms[i].q_rest, times,
                           poses, halfwidths, st, kind) for i in range(2)]
        rep.lines.append(f"{kind}: {len(times)} samples over {times[-1]:g} s, push give "
                         f"{100 * float(np.min(dz)):.1f} to {100 * float(np.max(dz)):.1f} cm "
                         "along z")
        for i, path in enumerate(paths):
            arm = arms[i]
            fail = path.failures
            wm, ws = path.worst("margin"), path.worst("sigma_min")
            state = "reached" if not fail else f"{len(fail)} of {len(path.samples)} missed"
            rep.lines.append(
                f"  {arm.name}: grasp poses {state}; smallest margin {wm.margin:.3f} "
                f"{_unit(arm, wm.worst_joint)} ({arm.joints[wm.worst_joint].name}, t = "
                f"{wm.t:g} s, h = {wm.h:.3f}); smallest sigma_min {ws.sigma_min:.3f} (t = "
                f"{ws.t:g} s)")
            where = f"{cfg.path.name} [{arm.name}] {kind}"
            if fail:
                # worst: farthest beyond its tolerance (metres and radians never added)
                bad = max(fail, key=lambda s: max(s.pos_err / st.pos_tol, s.rot_err / st.rot_tol))
                dist = float(np.linalg.norm(
                    grasp_target(poses[int(round(bad.t / st.sample_dt))],
                                 grasp_rotation(cfg, i), i, bad.h).translation
                    - first_joint_origin(arm)))
                rep.problems.append(
                    f"{where}: the tool misses its grasp pose at {len(fail)} samples "
                    f"({_span(fail)}); worst at t = {bad.t:g} s, h = {bad.h:.3f} m: "
                    f"{100 * bad.pos_err:.1f} cm and {bad.rot_err:.3f} rad off (the target is "
                    f"{dist:.3f} m from the first joint, reach bound {arm.reach:.3f} m)")
            low = [s for s in path.samples if s.reached and s.margin < st.min_margin]
            if low:
                w = min(low, key=lambda s: s.margin)
                rep.problems.append(
                    f"{where}: joint '{arm.joints[w.worst_joint].name}' comes within "
                    f"{w.margin:.3f} {_unit(arm, w.worst_joint)} of its limit ({_span(low)}; "
                    f"worst at t = {w.t:g} s, h = {w.h:.3f} m; needs >= {st.min_margin:g})")
            sing = [s for s in path.samples if s.reached and s.sigma_min < st.min_sigma]
            if sing:
                w = min(sing, key=lambda s: s.sigma_min)
                rep.problems.append(
                    f"{where}: near a singularity, smallest singular value of J "
                    f"{w.sigma_min:.4f} ({_span(sing)}; worst at t = {w.t:g} s; needs >= "
                    f"{st.min_sigma:g})")
        clear = [(skeleton_clearance(a.skeleton, b.skeleton), a.t, a.h)
                 for a, b in zip(paths[0].samples, paths[1].samples, strict=True)]
        c_min, c_t, c_h = min(clear)
        rep.lines.append(f"  clearance between the arms: {c_min:.3f} m at t = {c_t:g} s "
                         f"(h = {c_h:.3f} m)")
        close = [c for c in clear if c[0] < st.min_clearance]
        if close:
            ts = sorted({c[1] for c in close})
            rep.problems.append(
                f"{cfg.path.name} {kind}: the arms come within {c_min:.3f} m of each other "
                f"(t = {ts[0]:g}-{ts[-1]:g} s; worst at t = {c_t:g} s; needs >= "
                f"{st.min_clearance:g} m)")
    rep.lines.append("feasible" if rep.feasible else f"not feasible: {len(rep.problems)} "
                     "problem(s)")
    return rep
