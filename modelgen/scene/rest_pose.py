"""Rest postures (``nnvsic rest-pose``): each arm's ``q_rest`` solved at its approach pose.

For arm i the rest posture puts the tool on its approach pose (:mod:`modelgen.scene.targets`):
on the grasp normal, ``standoff`` (2 cm) outside the estimated surface at ``[object] pose0``,
the approach axis along the inward normal. The rotation of the tool about that normal (its
yaw) is free unless ``keep_yaw``: the search picks it, and the chosen yaw psi_i is written
into the grasp orientation, ``grasp<i>_rpy`` = rpy(R_i Rz(psi_i)), so that the controller
commands the tool the way it rests.

The search, per arm:

1. **starts**: the config's ``q_rest`` when it has one, the middle of the limits and
   ``n_starts`` random postures inside the limits (seeded), each solved by the pose IK
   (:class:`modelgen.scene.ik.PoseSolver`) with a null-space pull towards the middle of the
   limits.
   The candidates are the free-yaw optimum and one per yaw of a grid (``n_yaw``, 24: every
   15 degrees), each the best of its starts (only the config's yaw with ``keep_yaw``);
2. **score** of a posture: S(q) = min(m(q), 1 rad) + sigma_min(J(q)), m the smallest joint-limit
   margin (rad|m), sigma_min the smallest singular value of the 6 x n Jacobian [v; w]
   (manipulability: the worst-case lever arm, m/rad); postures with m below the
   controller's ``[ik] q_margin`` are dropped;
3. **refinement**: gradient ascent of a smooth S (soft-min of the margins) in the null space of
   the approach task (the self-motion of a redundant arm and the free yaw), projected back
   onto the task after every step;
4. **whole path**: every candidate is followed along the circle and the rectangle (or the
   user's path of ``--trajectory``) with the pushes, at the squeezed and the estimated
   half-width, every 5 s, then the best ``n_fine`` (4) again every 2 s
   (:func:`modelgen.scene.check.track_arm`, what ``nnvsic check`` does every 0.5 s). The
   winner misses the fewest grasp poses, then has the fewest samples below the check's
   thresholds (joint margin 0.05, sigma_min 0.02), then the largest worst S along the paths.
   ``path=False`` skips this step and takes the best S at rest.

"No posture": when no start reaches the approach pose inside the limits, the scene has no rest
posture; :func:`solve_rest_poses` raises :class:`modelgen.errors.InfeasibleError` (exit 1 on the
command line: the config is valid, the scene is not feasible; exit 2 is for a bad config).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.errors import InfeasibleError, NnvsicError
from modelgen.robots import ArmModel, first_joint_origin
from modelgen.scene.check import CheckSettings, inset_of, object_path, track_arm
from modelgen.scene.ik import IkResult, IkSettings, PoseSolver, joint_margins
from modelgen.scene.targets import STANDOFF, grasp_rotation, grasp_target, object_se3
from modelgen.scene.toml_edit import set_values, toml_array
from modelgen.sim.scenarios import HARD_PUSHES
from modelgen.sim.trajectories import TRAJECTORIES, UserPath
from modelgen.sim.world import Push

__all__ = ["MARGIN_CAP", "RestPose", "rest_pose_text", "score", "solve_rest_pose",
           "solve_rest_poses"]

Array = npt.NDArray[np.float64]

MARGIN_CAP = 1.0
"""Joint-limit margin beyond which more margin does not add to the score (rad|m)."""

SOFTMIN_TAU = 0.05
"""Temperature of the soft-min of the margins in the refinement (rad|m)."""

POS_TOL = 1e-5
"""The approach pose counts as reached within this (m) ..."""

ROT_TOL = 1e-4
"""... and this (rad)."""

PATH_DT_COARSE = 5.0
"""Sampling of the paths that shortlist the candidates (s)."""

PATH_DT = 2.0
"""Sampling of the paths that choose among the shortlist (s; ``nnvsic check``: 0.5 s)."""


@dataclass(frozen=True)
class RestPose:
    """The rest posture of one arm.

    Attributes
    ----------
    q : ndarray, shape (n,)
        ``q_rest`` (rad|m), in the order of ``arm.joints``.
    yaw : float
        psi: the tool's turn about the grasp normal against the config's R_i (rad).
    grasp_rpy : tuple of 3 float
        rpy(R_i Rz(psi)), the new ``grasp<i>_rpy``.
    margin : float
        Smallest joint-limit margin at ``q`` (rad|m).
    worst_joint : int
        Index of that joint.
    sigma_min : float
        Smallest singular value of J at ``q``.
    path_score : float or None
        Worst S along the paths (None when not evaluated).
    path_margin, path_sigma : float or None
        Smallest margin and sigma_min along the paths.
    path_missed : int
        Path samples whose grasp pose is not reached.
    starts : int
        Starts that reached the approach pose.
    """

    q: Array
    yaw: float
    grasp_rpy: tuple[float, float, float]
    margin: float
    worst_joint: int
    sigma_min: float
    path_score: float | None
    path_margin: float | None
    path_sigma: float | None
    path_missed: int
    starts: int


def score(margin: float, sigma_min: float) -> float:
    """S = min(margin, MARGIN_CAP) + sigma_min (module docstring)."""
    return min(margin, MARGIN_CAP) + sigma_min


def _smooth_score(solver: PoseSolver, q: Array) -> float:
    m = joint_margins(solver.arm, q)
    m = m[np.isfinite(m)]
    terms = np.append(-m / SOFTMIN_TAU, -MARGIN_CAP / SOFTMIN_TAU)
    top = float(np.max(terms))
    soft = -SOFTMIN_TAU * (top + math.log(float(np.sum(np.exp(terms - top)))))
    jac = solver.kin(q)[2]
    return soft + float(np.linalg.svd(jac, compute_uv=False)[-1])


def _task_jacobian(solver: PoseSolver, q: Array, free_yaw: bool) -> Array:
    _, rot, jac = solver.kin(q)
    if not free_yaw:
        return jac
    a = rot[:, 2]
    return np.vstack([jac[:3], (np.eye(3) - np.outer(a, a)) @ jac[3:]])


def _refine(solver: PoseSolver, target: pin.SE3, q: Array, free_yaw: bool, mid: Array,
            iterations: int = 40) -> Array:
    """Null-space gradient ascent of the smooth score from ``q`` (on the task)."""
    arm = solver.arm
    best = _smooth_score(solver, q)
    step = 0.1
    eps = 1e-5
    for _ in range(iterations):
        grad = np.zeros(arm.n)
        for j in range(arm.n):
            dq = np.zeros(arm.n)
            dq[j] = eps
            grad[j] = (_smooth_score(solver, q + dq) - best) / eps
        task = _task_jacobian(solver, q, free_yaw)
        null = np.eye(arm.n) - np.linalg.pinv(task, rcond=1e-6) @ task
        d = null @ grad
        norm = float(np.linalg.norm(d))
        if norm < 1e-9:
            break
        improved = False
        while step >= 1e-3:
            trial = np.clip(q + step * d / norm, arm.lower, arm.upper)
            res = solver.solve(target, trial, posture=mid, free_yaw=free_yaw, max_iter=50)
            if res.converged(POS_TOL, ROT_TOL):
                s = _smooth_score(solver, res.q)
                if s > best + 1e-9:
                    q, best, improved = res.q, s, True
                    step = min(0.2, step * 1.5)
                    break
            step *= 0.5
        if not improved:
            break
    return q


def _yaw_of(rot_d: Array, rot: Array) -> float:
    """Psi with rot = rot_d Rz(psi) (the rotation between them about rot_d's z axis)."""
    rel = rot_d.T @ rot
    return math.atan2(float(rel[1, 0]), float(rel[0, 0]))


@dataclass
class _Closest:
    """The start that came closest to the approach pose, for the "no posture" message."""

    pos_err: float = math.inf
    rot_err: float = math.inf
    at_limit: int = 0
    """Starts that reached the pose with a joint closer than ``q_margin`` to its limit."""
    limit_joint: str = ""

    def add(self, res: IkResult, reached: bool, joint: str) -> None:
        if reached:
            self.at_limit += 1
            self.limit_joint = joint
        if max(res.pos_err / POS_TOL, res.rot_err / ROT_TOL) < max(self.pos_err / POS_TOL,
                                                                    self.rot_err / ROT_TOL):
            self.pos_err, self.rot_err = res.pos_err, res.rot_err


def _best_at(solver: PoseSolver, target: pin.SE3, starts: Sequence[Array], free_yaw: bool,
             mid: Array, q_margin: float, closest: _Closest | None = None
             ) -> tuple[Array | None, int]:
    """The refined best posture reaching ``target`` from ``starts`` (None if none does).

    Each start is solved with the null-space pull towards the middle of the limits, and when
    that does not reach the target inside the limits, again with the pull towards the start
    itself: the pull towards the middle can hold a joint on its limit where the task needs it
    elsewhere (a prismatic torso lift whose middle is far from the solution: the pull and the
    clip at the limit fight the task to a standstill). Also returns how many starts reached
    the target; ``closest`` collects the nearest miss.
    """
    arm = solver.arm
    found: list[tuple[float, Array]] = []
    for q0 in starts:
        for posture in (mid, q0):
            res = solver.solve(target, q0, posture=posture, free_yaw=free_yaw, max_iter=150)
            reached = res.converged(POS_TOL, ROT_TOL)
            if reached and res.margin >= q_margin:
                found.append((score(res.margin, res.sigma_min), res.q))
                break
            if closest is not None:
                closest.add(res, reached, arm.joints[res.worst_joint].name)
    if not found:
        return None, 0
    found.sort(key=lambda x: -x[0])
    return _refine(solver, target, found[0][1], free_yaw, mid), len(found)


def _margin_sigma(solver: PoseSolver, q: Array) -> tuple[float, float]:
    m = joint_margins(solver.arm, q)
    jac = solver.kin(q)[2]
    return float(np.min(m)), float(np.linalg.svd(jac, compute_uv=False)[-1])


def _path_score(solver: PoseSolver, i: int, r_i: Array, candidate: tuple[float, Array],
                halfwidths: Sequence[float], paths: Sequence[tuple[Array, list[pin.SE3]]]
                ) -> tuple[float, float, float, int, int]:
    """One candidate (yaw, q) along the paths (times, object poses).

    Returns the worst S, the smallest margin, the smallest sigma_min, the samples missed and
    the samples below the check's thresholds.
    """
    yaw, q = candidate
    st = CheckSettings(max_iter=100)
    r_new = r_i @ pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
    worst, wm, ws, missed, low = math.inf, math.inf, math.inf, 0, 0
    for times, poses in paths:
        for smp in track_arm(solver, i, r_new, q, times, poses, halfwidths, st).samples:
            missed += 0 if smp.reached else 1
            low += int(smp.reached and (smp.margin < st.min_margin
                                        or smp.sigma_min < st.min_sigma))
            s = score(smp.margin, smp.sigma_min) if smp.reached else -1.0
            worst, wm, ws = min(worst, s), min(wm, smp.margin), min(ws, smp.sigma_min)
    return worst, wm, ws, missed, low


def solve_rest_pose(cfg: SceneConfig, arm: ArmModel, i: int, *, standoff: float = STANDOFF,
                    keep_yaw: bool = False, path: bool = True,
                    trajectories: Sequence[str | UserPath] = TRAJECTORIES,
                    pushes: Sequence[Push] = HARD_PUSHES, inset: float | None = None,
                    n_yaw: int = 24, n_starts: int = 4, n_fine: int = 4,
                    seed: int = 0) -> RestPose:
    """Solve the rest posture of arm ``i`` (0 or 1) (module docstring).

    Parameters
    ----------
    cfg, arm
        The scene and the arm (its ``q_rest`` is a start when the config gives one).
    i
        0 for arm 1, 1 for arm 2.
    standoff
        Distance of the approach pose outside the estimated surface (m).
    keep_yaw
        Keep the config's grasp orientation R_i (no yaw search).
    path
        Choose among the candidates by their whole path (step 4).
    trajectories, pushes, inset
        The paths of step 4: ``circle``, ``rectangle`` and/or users' paths (inset: default
        :func:`modelgen.scene.check.inset_of` without an object).
    n_yaw
        Yaws of the grid, each a candidate of its own (besides the free-yaw optimum).
    n_starts, seed
        Random starts per candidate, seed of the starts.
    n_fine
        Candidates followed along the paths at the fine sampling.

    Raises
    ------
    InfeasibleError
        When no start reaches the approach pose inside the joint limits.
    """
    solver = PoseSolver(arm, IkSettings())
    o_m_obj = object_se3(cfg.object.pose0)
    r_i = grasp_rotation(cfg, i)
    h = 0.5 * cfg.object.width_estimate
    mid = arm.mid_q()
    rng = np.random.default_rng(seed)
    given = [np.array(cfg.arms[i].q_rest, dtype=float)] if cfg.arms[i].q_rest else []

    def approach(rot: Array) -> pin.SE3:
        """The approach pose with tool orientation R_O ``rot`` in {W}."""
        return grasp_target(o_m_obj, rot, i, h + standoff)

    # Candidates: (yaw or None for the free-yaw optimum).
    options: list[float | None] = [0.0] if keep_yaw else (
        [None] + [float(y) for y in np.linspace(-math.pi, math.pi, n_yaw, endpoint=False)])
    candidates: list[tuple[float, Array]] = []
    closest, reached = _Closest(), 0
    for yaw in options:
        r_y = r_i if yaw is None else r_i @ pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
        target = approach(r_y)
        starts = given + [mid] + [arm.random_q(rng) for _ in range(n_starts)]
        q, n_ok = _best_at(solver, target, starts, yaw is None, mid, cfg.ik.q_margin, closest)
        reached += n_ok
        if q is None:
            continue
        final_yaw = _yaw_of(o_m_obj.rotation @ r_i, solver.kin(q)[1]) if yaw is None else yaw
        if all(np.max(np.abs(q - other)) > 0.05 for _, other in candidates):
            candidates.append((0.0 if keep_yaw else final_yaw, q))
    if not candidates:
        dist = float(np.linalg.norm(approach(r_i).translation - first_joint_origin(arm)))
        limit = (f"; {closest.at_limit} solves reach it only with a joint (last: "
                 f"'{closest.limit_joint}') within [ik] q_margin = {cfg.ik.q_margin:g} of its "
                 "limit") if closest.at_limit else ""
        raise InfeasibleError(
            f"{cfg.path.name} [{arm.name}]: no rest posture: no start reaches the approach "
            f"pose (tool on the grasp normal {100 * standoff:g} cm outside the estimated "
            f"surface at pose0, {dist:.3f} m from the first joint, reach bound "
            f"{arm.reach:.3f} m) inside the joint limits, at any tool yaw; the closest ends "
            f"{closest.pos_err:.3g} m and {closest.rot_err:.3g} rad away{limit}")
    path_info: dict[int, tuple[float, float, float, int, int]] = {}
    if path:
        inset_m = inset_of(None) if inset is None else inset
        halfwidths = (max(h - inset_m, 1e-3), h)

        sampled = {dt: [object_path(cfg, kind, pushes, dt)[:2] for kind in trajectories]
                   for dt in (PATH_DT_COARSE, PATH_DT)}

        def follow(k: int, dt: float) -> tuple[float, float, float, int, int]:
            return _path_score(solver, i, r_i, candidates[k], halfwidths, sampled[dt])

        def rank(k: int, info: tuple[float, float, float, int, int]) -> tuple[float, ...]:
            # fewest missed poses, then fewest samples below the check's thresholds, then
            # the largest worst score, then the best rest
            return (-info[3], -info[4], info[0], score(*_margin_sigma(solver, candidates[k][1])))

        coarse = {k: follow(k, PATH_DT_COARSE) for k in range(len(candidates))}
        shortlist = sorted(coarse, key=lambda k: rank(k, coarse[k]), reverse=True)[:n_fine]
        path_info = {k: follow(k, PATH_DT) for k in shortlist}
        best_k = max(path_info, key=lambda k: rank(k, path_info[k]))
    else:
        best_k = max(range(len(candidates)),
                     key=lambda k: score(*_margin_sigma(solver, candidates[k][1])))
    yaw, q = candidates[best_k]
    r_new = r_i @ pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
    # Polish on the full pose with the new R_i, so that q_rest matches it exactly.
    final = solver.solve(approach(r_new), q, posture=q, max_iter=100)
    if not final.converged(POS_TOL, ROT_TOL):  # pragma: no cover - the candidate reached it
        raise InfeasibleError(f"{cfg.path.name} [{arm.name}]: the rest posture does not reach "
                              f"its approach pose ({final.pos_err:.2g} m, "
                              f"{final.rot_err:.2g} rad off)")
    rpy = [round(float(x), 12) + 0.0 for x in pin.rpy.matrixToRpy(r_new)]
    info = path_info.get(best_k)
    return RestPose(q=final.q, yaw=yaw, grasp_rpy=(rpy[0], rpy[1], rpy[2]),
                    margin=final.margin, worst_joint=final.worst_joint,
                    sigma_min=final.sigma_min, path_score=info[0] if info else None,
                    path_margin=info[1] if info else None,
                    path_sigma=info[2] if info else None,
                    path_missed=info[3] if info else 0, starts=reached)


def solve_rest_poses(cfg: SceneConfig, arms: Sequence[ArmModel], **kw: object
                     ) -> tuple[RestPose, RestPose]:
    """:func:`solve_rest_pose` for both arms (keywords passed on)."""
    out = tuple(solve_rest_pose(cfg, arm, i, **kw)  # type: ignore[arg-type]
                for i, arm in enumerate(arms))
    return out[0], out[1]


def rest_pose_text(text: str, cfg: SceneConfig, poses: Sequence[RestPose], *,
                   keep_yaw: bool = False) -> str:
    """The config text with ``q_rest`` (and, unless ``keep_yaw``, ``grasp<i>_rpy``) set.

    Raises
    ------
    NnvsicError
        When the text cannot be edited in place (:func:`modelgen.scene.toml_edit.set_values`).
    """
    edits: dict[tuple[str, str], str] = {}
    for k, rp in enumerate(poses, start=1):
        if not np.all(np.isfinite(rp.q)):
            raise NnvsicError(f"arm{k}: the rest posture is not finite")  # pragma: no cover
        edits[(f"arm{k}", "q_rest")] = toml_array(rp.q)
        if not keep_yaw:
            edits[("object", f"grasp{k}_rpy")] = toml_array(rp.grasp_rpy, "{!r}")
    return set_values(text, edits, cfg.path.name)
