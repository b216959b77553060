"""Workspace of the nnvsic_arm9 URDF over the grasp poses of the circle and rectangle scenes."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np
import numpy.typing as npt
import pinocchio as pin
import pytest

from modelgen.config import DATA_DIR, SceneConfig, load_config
from modelgen.reference.kinematics import ToolKinematics
from modelgen.robots import ArmModel, build_scene, first_joint_origin
from modelgen.scene.ik import IkResult, PoseSolver

Vector = npt.NDArray[np.float64]

URDF_PATH = DATA_DIR / "urdf" / "nnvsic_arm9.urdf"
TOOL_FRAME = "tool"

# The scene (base placements, tool offsets, q_rest, grasp orientations R_i) comes from the
# default config, modelgen/data/configs/default.toml, through modelgen.robots.
GRASP_SIDE = (-1.0, 1.0)
"""Sign of y_O of the grasp offset r_i = (0, side * h, 0)."""
HALF_WIDTHS = (0.05, 0.13)
"""Extremes of the object half-width h seen along y_O (m)."""
PERIOD = 80.0
"""Duration of one lap of the circle and of the rectangle (s)."""
N_SAMPLES = 80
"""Samples per lap, t = 0, 1, ..., 79 s."""

# Tolerances (stated here, as in CMSIS-DSP test files, with the reason for each size).
POS_TOL = 1e-4  # m: IK converged; the iteration stops at 1e-6, so 1e-4 only fails on a stall.
ROT_TOL = 1e-4  # rad: same for the orientation error |log3(R_d R^T)|.
LIMIT_MARGIN = 0.1  # rad: every joint this far inside its limits, room for the controller.
SIGMA_MIN = 0.05  # smallest singular value of the 6x9 Jacobian [v; w] (m/rad and rad/rad
# mixed); the arm reaches 1 m, so 0.05 is a lever arm of 5 cm: far from any singularity.
REST_POS_TOL = 1e-3  # m: q_rest is given to 4 decimals, so its tool point is off by < 1 mm.
REACH_RANGE = (0.9, 1.2)  # m: "about 1 m" reach from the joint1 axis origin.

# The IK is the package's (modelgen.scene.ik.PoseSolver: damped least squares with the
# null-space pull towards q_rest, the controller's joint command run to convergence), with its
# default settings: lambda 1e-3, posture gain 0.2 per iteration, 0.5 rad step cap, at most 300
# iterations, stop below 1e-6 m and 1e-6 rad.


@pytest.fixture(scope="module")
def scene() -> tuple[SceneConfig, tuple[ArmModel, ArmModel]]:
    """The default scene and its two placed arm models (base and tool offset folded in)."""
    cfg = load_config()
    return cfg, build_scene(cfg)


def placement(xyz: tuple[float, ...], rpy: tuple[float, ...]) -> pin.SE3:
    """Rigid placement of translation ``xyz`` (m) and roll-pitch-yaw ``rpy`` (rad)."""
    return pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), np.array(xyz, dtype=float))


def circle(t: float) -> tuple[float, float]:
    """Phase of the circle of Eq. 62.

    Parameters
    ----------
    t : float
        Time (s).

    Returns
    -------
    tuple of float
        ``(s, c) = (sin(pi t / 40), cos(pi t / 40))``.

    """
    w = 2.0 * math.pi / PERIOD
    return math.sin(w * t), math.cos(w * t)


def rectangle(t: float) -> tuple[float, float]:
    """Phase of the rectangle: the square ``[-1, 1]^2`` that bounds the circle's phase.

    The point runs at constant speed with sharp corners (any blended-corner rectangle lies
    inside it), starts at ``(0, 1)`` like the circle and turns the same way.

    Parameters
    ----------
    t : float
        Time (s).

    Returns
    -------
    tuple of float
        ``(s, c)``, each in ``[-1, 1]``.

    """
    u = (t % PERIOD) / PERIOD * 8.0  # arc length along the perimeter (length 8)
    legs: list[Callable[[float], tuple[float, float]]] = [
        lambda d: (d, 1.0),
        lambda d: (1.0, 1.0 - d),
        lambda d: (1.0 - d, -1.0),
        lambda d: (-1.0, -1.0 + d),
        lambda d: (-1.0 + d, 1.0),
    ]
    lengths = (1.0, 2.0, 2.0, 2.0, 1.0)
    for leg, length in zip(legs, lengths, strict=True):
        if u <= length:
            return leg(u)
        u -= length
    return 0.0, 1.0


def object_pose(s: float, c: float) -> pin.SE3:
    """Object pose of the scene at phase ``(s, c)``.

    x = 0.1 s, y = 0.15 s, z = 0.735 + 0.15 c, roll 0.2 s (Eq. 62 with s, c its sine and
    cosine); the rectangle uses the same map on its square phase.

    Parameters
    ----------
    s, c : float
        Phase, each in ``[-1, 1]``.

    Returns
    -------
    pinocchio.SE3
        oMo, the object frame {O} in {W}.

    """
    return placement((0.1 * s, 0.15 * s, 0.735 + 0.15 * c), (0.2 * s, 0.0, 0.0))


def tool_target(cfg: SceneConfig, i: int, o_m_obj: pin.SE3, h: float) -> pin.SE3:
    """Grasp pose of tool ``i`` (0 or 1) at half-width ``h`` (m): p_O + R_O r_i, R_O R_i."""
    r_i = np.array([0.0, GRASP_SIDE[i] * h, 0.0])
    rpy = cfg.object.grasp1_rpy if i == 0 else cfg.object.grasp2_rpy
    rot_i = pin.rpy.rpyToMatrix(np.array(rpy))
    return pin.SE3(o_m_obj.rotation @ rot_i, o_m_obj.translation + o_m_obj.rotation @ r_i)


def solve_ik(arm: ArmModel, target: pin.SE3, q0: Vector) -> IkResult:
    """Solve the 6-D tool pose IK from ``q0`` with the package's solver (posture: q_rest)."""
    return PoseSolver(arm).solve(target, q0)


def check(result: IkResult, where: str) -> None:
    """Assert convergence, limit margin and conditioning of one IK solution."""
    assert result.pos_err < POS_TOL, f"{where}: position error {result.pos_err:.2e} m"
    assert result.rot_err < ROT_TOL, f"{where}: orientation error {result.rot_err:.2e} rad"
    assert result.margin > LIMIT_MARGIN, (
        f"{where}: joint{result.worst_joint + 1} margin {result.margin:.3f} rad, q = "
        f"{np.round(result.q, 3)}"
    )
    assert result.sigma_min > SIGMA_MIN, f"{where}: sigma_min {result.sigma_min:.4f}"


def test_model_structure() -> None:
    """Name, sizes, joint names and types, limits, inertias and frames of the URDF."""
    model = pin.buildModelFromUrdf(str(URDF_PATH))
    assert model.name == "nnvsic_arm9"
    assert model.nq == 9
    assert model.nv == 9
    assert list(model.names)[1:] == [f"joint{k}" for k in range(1, 10)]
    shortnames = [model.joints[k].shortname() for k in range(1, 10)]
    assert all(s in ("JointModelRZ", "JointModelRY") for s in shortnames), shortnames
    assert shortnames.count("JointModelRY") == 4
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    assert np.all(lower < 0.0) and np.all(upper > 0.0)
    assert np.all(upper - lower < 2.0 * math.pi)
    assert len(set(np.round(upper, 4))) > 1, "limits must not all be the same"
    assert np.all(model.effortLimit > 0.0) and np.all(model.velocityLimit > 0.0)
    for k in range(1, model.njoints):
        inertia = model.inertias[k]
        assert inertia.mass > 0.0
        assert np.all(np.linalg.eigvalsh(inertia.inertia) > 0.0)
    assert model.existFrame("base_link")
    assert model.frames[model.getFrameId("base_link")].parentJoint == 0
    assert model.frames[model.getFrameId(TOOL_FRAME)].parentJoint == 9


def test_reach(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]]) -> None:
    """Largest distance from the joint1 axis origin to the tool point is about 1 m."""
    arm = scene[1][0]
    kin = ToolKinematics(arm)
    rng = np.random.default_rng(7)
    origin = first_joint_origin(arm)
    samples = [np.zeros(arm.n)] + [arm.random_q(rng) for _ in range(2000)]
    reach = max(float(np.linalg.norm(kin(q)[0] - origin)) for q in samples)
    assert REACH_RANGE[0] < reach < REACH_RANGE[1], reach
    assert reach <= arm.reach + 1e-9  # the bound used by the config's reach check holds


@pytest.mark.parametrize("i", [0, 1], ids=["arm1", "arm2"])
def test_rest_posture(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]], i: int) -> None:
    """At q_rest the tool sits on the t = 0 grasp (h = 0.13), orientation R_O R_i included."""
    cfg, arms = scene
    arm = arms[i]
    target = tool_target(cfg, i, object_pose(*circle(0.0)), HALF_WIDTHS[1])
    p, rot, jac = ToolKinematics(arm)(arm.q_rest)
    assert np.linalg.norm(target.translation - p) < REST_POS_TOL
    assert np.linalg.norm(pin.log3(target.rotation @ rot.T)) < REST_POS_TOL
    assert np.min(np.minimum(arm.q_rest - arm.lower, arm.upper - arm.q_rest)) > LIMIT_MARGIN
    assert np.linalg.svd(jac, compute_uv=False)[-1] > SIGMA_MIN


def lap(trajectory: Callable[[float], tuple[float, float]]) -> Iterator[tuple[float, pin.SE3]]:
    """Time (s) and object pose in {W} at each sample of one lap of ``trajectory``."""
    for t in np.arange(N_SAMPLES) * (PERIOD / N_SAMPLES):
        yield float(t), object_pose(*trajectory(float(t)))


@pytest.mark.parametrize("h", HALF_WIDTHS)
@pytest.mark.parametrize("trajectory", [circle, rectangle], ids=["circle", "rectangle"])
@pytest.mark.parametrize("i", [0, 1], ids=["arm1", "arm2"])
def test_trajectory_workspace(
    scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]],
    i: int,
    trajectory: Callable[[float], tuple[float, float]],
    h: float,
) -> None:
    """Every grasp pose of a lap is reached inside the limits and far from singularities."""
    cfg, arms = scene
    q = arms[i].q_rest.copy()
    for t, o_m_obj in lap(trajectory):
        result = solve_ik(arms[i], tool_target(cfg, i, o_m_obj, h), q)
        check(result, f"arm{i + 1} {trajectory.__name__} h={h} t={t:g}")
        q = result.q


@pytest.mark.parametrize("i", [0, 1], ids=["arm1", "arm2"])
def test_box_corners(scene: tuple[SceneConfig, tuple[ArmModel, ArmModel]], i: int) -> None:
    """Corners of the whole extent (x, y, z, roll and h independent) are reached from q_rest.

    These bound the corners of any rectangle of the stated extent, whichever plane and corner
    blend the scenario uses; the paths between them are checked by the lap tests only.
    """
    cfg, arms = scene
    for x in (-0.1, 0.1):
        for y in (-0.15, 0.15):
            for z in (0.585, 0.885):
                for roll in (-0.2, 0.2):
                    for h in HALF_WIDTHS:
                        o_m_obj = placement((x, y, z), (roll, 0.0, 0.0))
                        target = tool_target(cfg, i, o_m_obj, h)
                        result = solve_ik(arms[i], target, arms[i].q_rest)
                        check(result, f"arm{i + 1} x={x} y={y} z={z} roll={roll} h={h}")
