"""Behaviour of the reference control cycle (modelgen/reference/cycle.py) against docs/cycle.md.

Each test sets up a situation whose outcome the spec fixes (signs, gates, clips, hand-computed
one-step values) on the default scene, so that a wrong sign, frame or update order fails.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt
import pinocchio as pin
import pytest

from modelgen.config import SceneConfig, load_config
from modelgen.cycle_layout import METHODS, default_params, initial_state
from modelgen.reference.cycle import ReferenceCycle
from modelgen.reference.kinematics import ToolKinematics
from modelgen.reference.wnn import wnn_eval
from modelgen.robots import ArmModel, build_scene
from tests.tolerances import (
    CYCLE_REF_FORCE_ABS,
    CYCLE_REF_IK_NULL,
    CYCLE_REF_IK_PURE,
    CYCLE_REF_POSE_ABS,
    GRASP_FORCE_REL,
)

Array = npt.NDArray[np.float64]
Arms = tuple[ArmModel, ArmModel]
Y = np.array([0.0, 1.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])
ZERO6 = np.zeros(6)

# Which adaptive blocks each method may change; the others must pass through bit for bit.
USED_BLOCKS = {
    "cic": set(),
    "vdic": {"phi1", "phi2"},
    "vsic": {"k1", "k2"},
    "nnvsic": {"theta1", "theta2"},
}
ADAPTIVE_BLOCKS = ("theta1", "theta2", "phi1", "phi2", "k1", "k2")


@pytest.fixture(scope="module")
def cfg() -> SceneConfig:
    return load_config()


@pytest.fixture(scope="module")
def arms(cfg: SceneConfig) -> Arms:
    return build_scene(cfg)


def _cycle(cfg: SceneConfig, arms: Arms, method: str) -> ReferenceCycle:
    return ReferenceCycle(cfg, arms, method)


def _params(cfg: SceneConfig, arms: Arms, **values: npt.ArrayLike) -> Array:
    """The default params with some blocks replaced."""
    cyc = ReferenceCycle(cfg, arms, "cic")
    blocks: dict[str, npt.ArrayLike] = dict(cyc.layout.params.unpack(default_params(cfg, arms)))
    blocks.update(values)
    return cyc.layout.params.pack(blocks)


def _state(cfg: SceneConfig, arms: Arms, **values: npt.ArrayLike) -> Array:
    """The initial state with some blocks replaced."""
    cyc = ReferenceCycle(cfg, arms, "cic")
    blocks: dict[str, npt.ArrayLike] = dict(cyc.layout.state.unpack(initial_state(cfg, arms)))
    blocks.update(values)
    return cyc.layout.state.pack(blocks)


def _step(
    cyc: ReferenceCycle,
    arms: Arms,
    cfg: SceneConfig,
    *,
    q: tuple[Array, Array] | None = None,
    F: tuple[Array, Array] = (ZERO6, ZERO6),
    xod: npt.ArrayLike | None = None,
    dxod: Array = ZERO6,
    ddxod: Array = ZERO6,
    state: Array | None = None,
    params: Array | None = None,
) -> tuple[Array, Array, dict[str, Array], dict[str, Array]]:
    """One cycle at rest inputs unless told otherwise; returns q_cmd1, q_cmd2 and the dicts."""
    q1, q2 = (arms[0].q_rest, arms[1].q_rest) if q is None else q
    x_d = np.array(cfg.object.pose0) if xod is None else np.asarray(xod, dtype=float)
    s = initial_state(cfg, arms) if state is None else state
    p = default_params(cfg, arms) if params is None else params
    qc1, qc2, s_next, d = cyc.step(q1, q2, F[0], F[1], x_d, dxod, ddxod, s, p)
    return qc1, qc2, cyc.layout.state.unpack(s_next), cyc.layout.diag.unpack(d)


def _dead_band(x: Array, d: float) -> Array:
    return np.sign(x) * np.maximum(np.abs(x) - d, 0.0)


def _reference_points(diag: dict[str, Array], cfg: SceneConfig) -> tuple[Array, Array, Array]:
    """R_o and p_id of both arms from the reported x_om⁺ (estimated geometry of cfg)."""
    x = diag["x_om"]
    r_o = pin.rpy.rpyToMatrix(x[3:6])
    half = 0.5 * cfg.object.width_estimate
    p1 = x[0:3] + r_o @ np.array([0.0, -half, 0.0])
    return r_o, p1, x[0:3] + r_o @ np.array([0.0, half, 0.0])


def _repack(cyc: ReferenceCycle, blocks: dict[str, Array]) -> Array:
    """The state vector of a dict from :func:`_step` (to feed the next cycle)."""
    values: dict[str, npt.ArrayLike] = dict(blocks)
    return cyc.layout.state.pack(values)


# --- construction and inputs -----------------------------------------------------------------


def test_unknown_method_is_refused(cfg: SceneConfig, arms: Arms) -> None:
    with pytest.raises(ValueError, match="method"):
        ReferenceCycle(cfg, arms, "pid")


def test_wrong_input_size_is_refused(cfg: SceneConfig, arms: Arms) -> None:
    cyc = _cycle(cfg, arms, "cic")
    s, p = initial_state(cfg, arms), default_params(cfg, arms)
    with pytest.raises(ValueError, match="F1"):
        cyc.step(arms[0].q_rest, arms[1].q_rest, np.zeros(5), ZERO6, ZERO6, ZERO6, ZERO6, s, p)
    with pytest.raises(ValueError, match="state"):
        cyc.step(arms[0].q_rest, arms[1].q_rest, ZERO6, ZERO6, ZERO6, ZERO6, ZERO6, s[:-1], p)


def test_builds_arms_from_config_when_not_given(cfg: SceneConfig, arms: Arms) -> None:
    cyc = ReferenceCycle(cfg)
    assert cyc.method == "nnvsic"
    assert (cyc.layout.n1, cyc.layout.n2) == (arms[0].n, arms[1].n)
    assert cyc.layout.state.size == initial_state(cfg, arms).size


@pytest.mark.parametrize("method", METHODS)
def test_inputs_are_not_modified(cfg: SceneConfig, arms: Arms, method: str) -> None:
    rng = np.random.default_rng(11)
    cyc = _cycle(cfg, arms, method)
    args = [arms[0].q_rest + rng.uniform(-0.1, 0.1, arms[0].n),
            arms[1].q_rest + rng.uniform(-0.1, 0.1, arms[1].n),
            rng.uniform(-50, 50, 6), rng.uniform(-50, 50, 6),
            np.array(cfg.object.pose0) + rng.uniform(-0.05, 0.05, 6),
            rng.uniform(-0.1, 0.1, 6), rng.uniform(-0.1, 0.1, 6),
            initial_state(cfg, arms) + rng.uniform(-1e-3, 1e-3, cyc.layout.state.size),
            default_params(cfg, arms)]
    copies = [a.copy() for a in args]
    out = cyc.step(*args)
    for a, c in zip(args, copies, strict=True):
        np.testing.assert_array_equal(a, c)
    assert [o.shape for o in out] == [(arms[0].n,), (arms[1].n,), (cyc.layout.state.size,),
                                      (cyc.layout.diag.size,)]
    assert all(np.all(np.isfinite(o)) for o in out)


# --- force decomposition and object-level HIC ------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_at_rest_gravity_above_dead_band_lifts_the_object(
    cfg: SceneConfig, arms: Arms, method: str
) -> None:
    """F = 0: f_e0 = −F_G = +m g z (2.94 N), dead-banded to m g − 2 N; one step moves z only."""
    _, _, s, d = _step(_cycle(cfg, arms, method), arms, cfg)
    p = cfg.object.mass_estimate * cfg.scene.gravity
    db = cfg.split.fe_deadband_force
    assert p > db  # the premise of this test
    np.testing.assert_allclose(d["f_e"], [0, 0, p - db, 0, 0, 0], rtol=0, atol=CYCLE_REF_FORCE_ABS)
    dt, m_z = cfg.scene.dt, cfg.hic.M[2]
    expected = np.array(cfg.object.pose0) + np.array([0, 0, dt**2 * (p - db) / m_z, 0, 0, 0])
    np.testing.assert_allclose(s["x_om"], expected, rtol=0, atol=CYCLE_REF_POSE_ABS)
    np.testing.assert_allclose(s["dx_om"], [0, 0, dt * (p - db) / m_z, 0, 0, 0], rtol=1e-12,
                               atol=0)
    np.testing.assert_array_equal(d["x_om"], s["x_om"])
    assert s["x_om"][2] > cfg.object.pose0[2]


def test_at_rest_inside_dead_band_the_object_stays_put(cfg: SceneConfig, arms: Arms) -> None:
    params = _params(cfg, arms, object_mass_estimate=0.1)  # m g = 0.98 N < 2 N dead band
    _, _, s, d = _step(_cycle(cfg, arms, "nnvsic"), arms, cfg, params=params)
    np.testing.assert_array_equal(d["f_e"], ZERO6)
    np.testing.assert_array_equal(s["x_om"], cfg.object.pose0)
    np.testing.assert_array_equal(s["dx_om"], ZERO6)


def test_push_up_on_both_tools_moves_the_object_down(cfg: SceneConfig, arms: Arms) -> None:
    """F1 = F2 = +10 N z: the arms lift the object, so the outside world pushes it down."""
    push = np.concatenate([10.0 * Z, np.zeros(3)])
    _, _, s, d = _step(_cycle(cfg, arms, "cic"), arms, cfg, F=(push, push))
    f_z = -20.0 + cfg.object.mass_estimate * cfg.scene.gravity + cfg.split.fe_deadband_force
    np.testing.assert_allclose(d["f_e"], [0, 0, f_z, 0, 0, 0], rtol=0, atol=CYCLE_REF_FORCE_ABS)
    np.testing.assert_allclose(d["Fnet"][:3], 20.0 * Z, rtol=0, atol=CYCLE_REF_FORCE_ABS)
    dz = s["x_om"][2] - cfg.object.pose0[2]
    assert dz < 0.0
    np.testing.assert_allclose(dz, cfg.scene.dt**2 * f_z / cfg.hic.M[2], rtol=1e-6)


def test_external_wrench_and_hic_step_on_random_wrenches(cfg: SceneConfig, arms: Arms) -> None:
    """f_e = db(−G F − F_G) from the measured tool points, and x_om⁺ − x_od = dt² f_e / M."""
    rng = np.random.default_rng(5)
    cyc = _cycle(cfg, arms, "vsic")
    hic_m = np.array(cfg.hic.M)
    mg = cfg.object.mass_estimate * cfg.scene.gravity
    for _ in range(20):
        q = (arms[0].q_rest + rng.uniform(-0.2, 0.2, arms[0].n),
             arms[1].q_rest + rng.uniform(-0.2, 0.2, arms[1].n))
        F1 = np.concatenate([rng.uniform(-30, 30, 3), rng.uniform(-3, 3, 3)])
        F2 = np.concatenate([rng.uniform(-30, 30, 3), rng.uniform(-3, 3, 3)])
        _, _, s, d = _step(cyc, arms, cfg, q=q, F=(F1, F2))
        p_o = 0.5 * (d["p_T1"] + d["p_T2"])
        torque = (np.cross(d["p_T1"] - p_o, F1[:3]) + np.cross(d["p_T2"] - p_o, F2[:3])
                  + F1[3:] + F2[3:])
        f_net = np.concatenate([F1[:3] + F2[:3], torque])
        np.testing.assert_allclose(d["Fnet"], f_net, rtol=0, atol=CYCLE_REF_FORCE_ABS)
        f_e0 = -f_net + np.array([0, 0, mg, 0, 0, 0])
        f_e = np.concatenate([_dead_band(f_e0[:3], cfg.split.fe_deadband_force),
                              _dead_band(f_e0[3:], cfg.split.fe_deadband_torque)])
        np.testing.assert_allclose(d["f_e"], f_e, rtol=0, atol=CYCLE_REF_FORCE_ABS)
        step = s["x_om"] - np.array(cfg.object.pose0)
        np.testing.assert_allclose(step, cfg.scene.dt**2 * f_e / hic_m, rtol=0,
                                   atol=CYCLE_REF_POSE_ABS)
        moving = np.abs(f_e) > 0
        assert np.all(np.sign(step[moving]) == np.sign(f_e[moving]))
        assert np.all(step[~moving] == 0.0)


def test_hic_tracks_the_desired_pose(cfg: SceneConfig, arms: Arms) -> None:
    """x_om = pose0, x_od 1 cm higher, f_e in the dead band: one step of K (x_od − x_om) / M."""
    params = _params(cfg, arms, object_mass_estimate=0.0)
    xod = np.array(cfg.object.pose0) + np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])
    _, _, s, _ = _step(_cycle(cfg, arms, "cic"), arms, cfg, xod=xod, params=params)
    dz = s["x_om"][2] - cfg.object.pose0[2]
    np.testing.assert_allclose(dz, cfg.scene.dt**2 * cfg.hic.K[2] * 0.01 / cfg.hic.M[2],
                               rtol=1e-6)


@pytest.mark.parametrize(("mu_x", "mu_f"), [(1.0, 0.0), (0.0, 1.0), (0.5, 0.5)])
def test_hic_step_in_position_and_force_modes(
    cfg: SceneConfig, arms: Arms, mu_x: float, mu_f: float
) -> None:
    """A moving state and reference with f_e = 0 (huge dead bands): Eq. 19–21, one step."""
    rng = np.random.default_rng(29)
    f_ed = rng.uniform(-5, 5, 6)
    params = _params(cfg, arms, hic_mu_x=mu_x, hic_mu_f=mu_f, hic_f_ed=f_ed,
                     split_fe_deadband_force=1e6, split_fe_deadband_torque=1e6)
    x_om = np.array(cfg.object.pose0) + rng.uniform(-0.02, 0.02, 6)
    dx_om = rng.uniform(-0.05, 0.05, 6)
    xod = np.array(cfg.object.pose0) + rng.uniform(-0.02, 0.02, 6)
    dxod, ddxod = rng.uniform(-0.05, 0.05, 6), rng.uniform(-0.5, 0.5, 6)
    state = _state(cfg, arms, x_om=x_om, dx_om=dx_om)
    _, _, s, d = _step(_cycle(cfg, arms, "nnvsic"), arms, cfg, xod=xod, dxod=dxod,
                       ddxod=ddxod, state=state, params=params)
    np.testing.assert_array_equal(d["f_e"], ZERO6)
    m, b, stiff = (np.array(v) for v in (cfg.hic.M, cfg.hic.B, cfg.hic.K))
    xdd = (mu_x * ddxod
           + (-mu_f * f_ed + b * (mu_x * dxod - dx_om) + mu_x * stiff * (xod - x_om)) / m)
    dt = cfg.scene.dt
    np.testing.assert_allclose(s["dx_om"], dx_om + dt * xdd, rtol=0, atol=CYCLE_REF_POSE_ABS)
    np.testing.assert_allclose(s["x_om"], x_om + dt * (dx_om + dt * xdd), rtol=0,
                               atol=CYCLE_REF_POSE_ABS)
    # The tool references ride on x_om⁺ (position and orientation), not on x_om.
    r_o, p_id1, p_id2 = _reference_points(d, cfg)
    for k, p_id, sign in (("1", p_id1, 1.0), ("2", p_id2, -1.0)):
        offset = r_o @ (s["e" + k] * np.array([1.0, sign, 1.0]))
        np.testing.assert_allclose(d["p_cmd" + k], p_id + offset, rtol=0,
                                   atol=CYCLE_REF_POSE_ABS)


@pytest.mark.parametrize("fe_accel", [0.0, 1.0])
def test_external_wrench_adds_the_desired_inertia_on_request(
    cfg: SceneConfig, arms: Arms, fe_accel: float
) -> None:
    ddxod = np.array([5.0, -10.0, 20.0, 3.0, 3.0, 3.0])
    params = _params(cfg, arms, split_fe_accel=fe_accel, split_fe_deadband_force=0.0,
                     split_fe_deadband_torque=0.0)
    _, _, _, d = _step(_cycle(cfg, arms, "cic"), arms, cfg, ddxod=ddxod, params=params)
    mass = cfg.object.mass_estimate
    expected = np.array([0.0, 0.0, mass * cfg.scene.gravity, 0.0, 0.0, 0.0])
    expected[:3] += fe_accel * mass * ddxod[:3]
    np.testing.assert_allclose(d["f_e"], expected, rtol=0, atol=CYCLE_REF_FORCE_ABS)


@pytest.mark.parametrize("weighting", ["paper", "moore_penrose"])
def test_force_split_identities(cfg: SceneConfig, arms: Arms, weighting: str) -> None:
    """Split: fM + fI = F and G fI = 0 for either weighting; paper: f_Ii = ±(f1 − f2)/2."""
    scene = dataclasses.replace(cfg, split=dataclasses.replace(cfg.split, weighting=weighting))
    cyc = ReferenceCycle(scene, arms, "cic")
    rng = np.random.default_rng(7)
    for _ in range(10):
        F1, F2 = rng.uniform(-40, 40, 6), rng.uniform(-40, 40, 6)
        q = (arms[0].q_rest + rng.uniform(-0.2, 0.2, arms[0].n),
             arms[1].q_rest + rng.uniform(-0.2, 0.2, arms[1].n))
        _, _, _, d = _step(cyc, arms, cfg, q=q, F=(F1, F2))
        scale = GRASP_FORCE_REL * 40.0
        np.testing.assert_allclose(d["fM"] + d["fI"], np.concatenate([F1, F2]), rtol=0,
                                   atol=scale)
        p_o = 0.5 * (d["p_T1"] + d["p_T2"])
        fi1, fi2 = d["fI"][:6], d["fI"][6:]
        net_internal = np.concatenate([
            fi1[:3] + fi2[:3],
            np.cross(d["p_T1"] - p_o, fi1[:3]) + np.cross(d["p_T2"] - p_o, fi2[:3])
            + fi1[3:] + fi2[3:]])
        np.testing.assert_allclose(net_internal, ZERO6, rtol=0, atol=scale)
        half_diff = 0.5 * (F1[:3] - F2[:3])
        if weighting == "paper":
            np.testing.assert_allclose(fi1[:3], half_diff, rtol=0, atol=scale)
            np.testing.assert_allclose(fi2[:3], -half_diff, rtol=0, atol=scale)
        else:  # the weighting is really used: Moore–Penrose mixes torques into f_I
            assert np.abs(fi1[:3] - half_diff).max() > 1e-3


# --- manipulator level -----------------------------------------------------------------------


def _first_edd(method: str, cfg: SceneConfig, arms: Arms, df: float, e: float = 0.0) -> float:
    """ë_y of the first cycle from the initial state (de = 0, Φ = 0, k = K0, theta = theta0)."""
    if method == "cic":
        return (df - cfg.cic.K * e) / cfg.cic.M
    if method == "vdic":
        return df / cfg.vdic.M
    if method == "vsic" and cfg.vsic.law == "target":
        # the spring K0 (e - depth) against the measured force f = f_d - df
        return (df - cfg.force.f_d - cfg.vsic.K0 * (e - cfg.vsic.depth)) / cfg.vsic.M
    if method == "vsic":
        return (df - cfg.vsic.K0 * e) / cfg.vsic.M
    theta0 = initial_state(cfg, arms)[ReferenceCycle(cfg, arms).layout.state.slice("theta1")]
    nn = cfg.nnvsic
    f_hat, _ = wnn_eval([e / nn.e_scale, df / nn.f_scale], theta0, nn.n_nodes, 2, nn.wavelet)
    return (df - f_hat) / nn.M


@pytest.mark.parametrize("method", METHODS)
def test_free_approach_moves_both_tools_inward(cfg: SceneConfig, arms: Arms, method: str) -> None:
    """No contact, no force: df = (0, f_d, 0), e_y grows, tangential e stays 0, p_cmd inward."""
    cyc = _cycle(cfg, arms, method)
    state = initial_state(cfg, arms)
    dt = cfg.scene.dt
    previous = [0.0, 0.0]
    for n in range(5):
        _, _, s, d = _step(cyc, arms, cfg, state=state)
        state = _repack(cyc, s)
        r_o, p_id1, p_id2 = _reference_points(d, cfg)
        for i, p_id in ((1, p_id1), (2, p_id2)):
            k = str(i)
            np.testing.assert_array_equal(d["df" + k], [0.0, cfg.force.f_d, 0.0])
            assert d["contact" + k] == 0.0
            e = s["e" + k]
            np.testing.assert_array_equal(e[[0, 2]], [0.0, 0.0])
            np.testing.assert_array_equal(s["de" + k][[0, 2]], [0.0, 0.0])
            if method == "vsic" and n == 0 and cfg.vsic.K0 == 0.0:
                # law target: with K0 = 0 the arm moves once K has grown, from cycle 2
                assert e[1] == 0.0
            else:
                assert e[1] > previous[i - 1]
            previous[i - 1] = e[1]
            np.testing.assert_array_equal(d["e" + k], e)
            inward = r_o @ (np.array([0.0, 1.0, 0.0]) * (1.0 if i == 1 else -1.0))
            np.testing.assert_allclose(d["p_cmd" + k], p_id + e[1] * inward, rtol=0,
                                       atol=CYCLE_REF_POSE_ABS)
            if n == 0:
                np.testing.assert_allclose(e[1], dt**2 * _first_edd(method, cfg, arms,
                                                                      cfg.force.f_d),
                                           rtol=1e-12)
        assert d["f_I"] == 0.0


@pytest.mark.parametrize("method", METHODS)
def test_squeeze_above_f_d_gives_negative_force_error(
    cfg: SceneConfig, arms: Arms, method: str
) -> None:
    """F1 = +y (f_d + 20), F2 = −y (f_d + 20): f_I = f_d + 20, df_y = −20, e_y moves outward."""
    f = cfg.force.f_d + 20.0
    F1 = np.concatenate([f * Y, np.zeros(3)])
    F2 = np.concatenate([-f * Y, np.zeros(3)])
    _, _, s, d = _step(_cycle(cfg, arms, method), arms, cfg, F=(F1, F2))
    np.testing.assert_allclose(d["f_I"], f, rtol=0, atol=CYCLE_REF_FORCE_ABS)
    np.testing.assert_allclose(d["fI"][:3], 0.5 * (F1[:3] - F2[:3]), rtol=0,
                               atol=CYCLE_REF_FORCE_ABS)
    np.testing.assert_allclose(d["fI"][6:9], 0.5 * (F2[:3] - F1[:3]), rtol=0,
                               atol=CYCLE_REF_FORCE_ABS)
    for k in "12":
        np.testing.assert_allclose(d["df" + k], [0.0, -20.0, 0.0], rtol=0,
                                   atol=CYCLE_REF_FORCE_ABS)
        assert d["contact" + k] == 1.0
        assert s["e" + k][1] < 0.0
        np.testing.assert_allclose(s["e" + k][1],
                                   cfg.scene.dt**2 * _first_edd(method, cfg, arms, -20.0),
                                   rtol=1e-9)


def test_contact_comes_from_the_raw_wrench(cfg: SceneConfig, arms: Arms) -> None:
    """Both arms push +y: no internal force, but arm 1 pushes along its inward normal."""
    F = np.concatenate([10.0 * Y, np.zeros(3)])
    _, _, _, d = _step(_cycle(cfg, arms, "vsic"), arms, cfg, F=(F, F))
    np.testing.assert_allclose(d["fI"][[0, 1, 2, 6, 7, 8]], np.zeros(6), rtol=0,
                               atol=CYCLE_REF_FORCE_ABS)
    assert d["contact1"] == 1.0 and d["contact2"] == 0.0
    below = _params(cfg, arms, force_f_contact=10.0)  # strictly above f_contact counts
    _, _, _, d = _step(_cycle(cfg, arms, "vsic"), arms, cfg, F=(F, F), params=below)
    assert d["contact1"] == 0.0


@pytest.mark.parametrize("method", METHODS)
def test_force_errors_live_in_the_signed_object_axes(
    cfg: SceneConfig, arms: Arms, method: str
) -> None:
    """A turned object: forces given in {O} come back as df in each arm's signed {O} axes."""
    pose = np.array(cfg.object.pose0) + np.array([0.0, 0.0, 0.0, 0.3, -0.1, 0.2])
    params = _params(cfg, arms, split_fe_deadband_force=1e6,
                     split_fe_deadband_torque=1e6)  # freeze the object
    state = _state(cfg, arms, x_om=pose)
    r_o = pin.rpy.rpyToMatrix(pose[3:])
    a1, a2 = np.array([3.0, 60.0, -2.0]), np.array([-1.0, -60.0, 4.0])
    F = (np.concatenate([r_o @ a1, np.zeros(3)]), np.concatenate([r_o @ a2, np.zeros(3)]))
    _, _, s, d = _step(_cycle(cfg, arms, method), arms, cfg, F=F, xod=pose, state=state,
                       params=params)
    np.testing.assert_array_equal(s["x_om"], pose)
    f_d = cfg.force.f_d
    np.testing.assert_allclose(d["df1"], [-2.0, f_d - 60.0, 3.0], rtol=0,
                               atol=CYCLE_REF_FORCE_ABS)
    np.testing.assert_allclose(d["df2"], [2.0, f_d - 60.0, -3.0], rtol=0,
                               atol=CYCLE_REF_FORCE_ABS)
    np.testing.assert_allclose(d["f_I"], 60.0, rtol=0, atol=CYCLE_REF_FORCE_ABS)
    assert d["contact1"] == 1.0 and d["contact2"] == 1.0
    # Tangential axes, first cycle from rest: e⁺ = dt² df / M (K_t e = 0 since e = 0).
    m = {"cic": cfg.cic.M, "vdic": cfg.vdic.M, "vsic": cfg.vsic.M, "nnvsic": cfg.nnvsic.M}
    for k in "12":
        np.testing.assert_allclose(s["e" + k][[0, 2]],
                                   cfg.scene.dt**2 * d["df" + k][[0, 2]] / m[method],
                                   rtol=1e-12)
    _, p_id1, p_id2 = _reference_points(d, cfg)
    for k, p_id, sign in (("1", p_id1, 1.0), ("2", p_id2, -1.0)):
        offset = r_o.T @ (d["p_cmd" + k] - p_id)
        np.testing.assert_allclose(offset, s["e" + k] * np.array([1.0, sign, 1.0]), rtol=0,
                                   atol=CYCLE_REF_POSE_ABS)


@pytest.mark.parametrize("method", METHODS)
def test_tangential_stiffness_is_tan_k_for_every_method(cfg: SceneConfig, arms: Arms,
                                                        method: str) -> None:
    """Tangential e with no force: force_tangential_K pulls it back, the same for every method."""
    e0 = np.array([0.01, 0.0, -0.02])
    state = _state(cfg, arms, e1=e0, e2=-e0)
    m_of = {"cic": cfg.cic.M, "vdic": cfg.vdic.M, "vsic": cfg.vsic.M, "nnvsic": cfg.nnvsic.M}
    for tan_k in (0.0, 500.0):
        params = _params(cfg, arms, force_tangential_K=tan_k, cic_K=123.0)  # cic_K acts on y only
        _, _, s, _ = _step(_cycle(cfg, arms, method), arms, cfg, state=state, params=params)
        for k, e in (("1", e0), ("2", -e0)):
            got = s["e" + k][[0, 2]]
            expected = e[[0, 2]] * (1.0 - cfg.scene.dt**2 * tan_k / m_of[method])
            np.testing.assert_allclose(got, expected, rtol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_offset_is_clipped_to_e_max(cfg: SceneConfig, arms: Arms, method: str) -> None:
    e_max = cfg.force.e_max
    state = _state(cfg, arms, e1=[0.0, e_max, 0.0], de1=[0.0, 0.5, 0.0],
                   e2=[0.0, -e_max, 0.0], de2=[0.0, -0.5, 0.0])
    _, _, s, d = _step(_cycle(cfg, arms, method), arms, cfg, state=state)
    assert s["e1"][1] == e_max
    assert s["e2"][1] == -e_max
    assert s["de1"][1] == 0.0  # the rate is zeroed where the clip is active (no wind-up)
    assert s["de2"][1] == 0.0
    np.testing.assert_array_equal(s["de1"][[0, 2]], 0.0)  # free axes keep their own rate
    np.testing.assert_array_equal(d["e1"], s["e1"])


@pytest.mark.parametrize("method", METHODS)
def test_unused_adaptive_blocks_pass_through(cfg: SceneConfig, arms: Arms, method: str) -> None:
    """In contact with df ≠ 0 and gates open, only the method's own adaptive state changes."""
    rng = np.random.default_rng(3)
    cyc = _cycle(cfg, arms, method)
    lay = cyc.layout.state
    base = lay.unpack(initial_state(cfg, arms))
    theta = base["theta1"]
    values: dict[str, npt.ArrayLike] = {
        "theta1": theta + rng.uniform(-0.05, 0.05, theta.size),
        "theta2": theta + rng.uniform(-0.05, 0.05, theta.size),
        "phi1": 0.003, "phi2": -0.004, "k1": 1234.0, "k2": 567.0,
        "e1": [0.001, 0.002, -0.001], "de1": [0.0, 0.01, 0.0],
        "e2": [-0.002, 0.003, 0.001], "de2": [0.0, -0.01, 0.0],
    }
    state = _state(cfg, arms, **values)
    F1 = np.concatenate([25.0 * Y, np.zeros(3)])
    F2 = np.concatenate([-25.0 * Y, np.zeros(3)])
    _, _, s, _ = _step(cyc, arms, cfg, F=(F1, F2), state=state)
    before = lay.unpack(state)
    for name in ADAPTIVE_BLOCKS:
        if name in USED_BLOCKS[method]:
            assert not np.array_equal(s[name], before[name]), name
        else:
            np.testing.assert_array_equal(s[name], before[name], err_msg=name)


# --- per-method adaptation -------------------------------------------------------------------


def test_vdic_phi_is_held_without_contact_and_moves_otherwise(
    cfg: SceneConfig, arms: Arms
) -> None:
    cyc = _cycle(cfg, arms, "vdic")
    assert cfg.vdic.time_base == "impedance"
    # sigma per impedance time constant tau = M/B: Phi moves by dt sigma df / M per cycle
    rate = cfg.scene.dt / (cfg.vdic.M / cfg.vdic.B) * cfg.vdic.sigma / cfg.vdic.B
    state = initial_state(cfg, arms)
    held = _params(cfg, arms, vdic_hold_without_contact=1.0)
    for _ in range(3):
        _, _, s, d = _step(cyc, arms, cfg, state=state, params=held)
        state = _repack(cyc, s)
        assert s["phi1"] == 0.0 and s["phi2"] == 0.0
        assert d["K1"] == 0.0 and d["K2"] == 0.0
    _, _, s, _ = _step(cyc, arms, cfg, params=_params(cfg, arms, vdic_hold_without_contact=0.0))
    np.testing.assert_allclose([s["phi1"][0], s["phi2"][0]], rate * cfg.force.f_d, rtol=1e-12)
    # In contact the gate is open: df = f_d − 10.
    F = (np.concatenate([10.0 * Y, np.zeros(3)]), np.concatenate([-10.0 * Y, np.zeros(3)]))
    _, _, s, _ = _step(cyc, arms, cfg, F=F, params=held)
    np.testing.assert_allclose(s["phi1"], rate * (cfg.force.f_d - 10.0), rtol=1e-12)


@pytest.mark.parametrize(("dt", "t_ref"), [(0.001, 0.005), (0.005, 0.01)])
def test_adaptive_rates_scale_with_dt_over_t_ref(
    cfg: SceneConfig, arms: Arms, dt: float, t_ref: float
) -> None:
    """Φ and k move by (dt/τ) of their gains (continuous-time laws); VDIC's τ = vdic_tau.

    With ``time_base = "sample"`` VDIC's τ is t_ref; the default is M/B, which does not move
    with t_ref.
    """
    params = _params(cfg, arms, scene_dt=dt, scene_t_ref=t_ref, vdic_hold_without_contact=0.0,
                     vsic_hold_without_contact=0.0, vdic_tau=t_ref)
    state = _state(cfg, arms, k1=1000.0, k2=1000.0)
    _, _, s, _ = _step(_cycle(cfg, arms, "vdic"), arms, cfg, params=params)
    np.testing.assert_allclose(s["phi1"], dt / t_ref * cfg.vdic.sigma * cfg.force.f_d
                               / cfg.vdic.B, rtol=1e-12)
    default = _params(cfg, arms, scene_dt=dt, scene_t_ref=t_ref, vdic_hold_without_contact=0.0)
    _, _, s, _ = _step(_cycle(cfg, arms, "vdic"), arms, cfg, params=default)
    np.testing.assert_allclose(s["phi1"], dt * cfg.vdic.sigma * cfg.force.f_d / cfg.vdic.M,
                               rtol=1e-12)
    sign = -1.0 if cfg.vsic.law == "descent" else 1.0
    _, _, s, _ = _step(_cycle(cfg, arms, "vsic"), arms, cfg, state=state, params=params)
    np.testing.assert_allclose(s["k1"], 1000.0 + sign * dt / t_ref * cfg.vsic.lam
                               * cfg.force.f_d, rtol=1e-12)


def test_vdic_phi_is_clipped_and_drives_e(cfg: SceneConfig, arms: Arms) -> None:
    cyc = _cycle(cfg, arms, "vdic")
    phi_max = cfg.vdic.phi_max
    state = _state(cfg, arms, phi1=phi_max - 1e-6, phi2=-phi_max + 1e-6)
    params = _params(cfg, arms, vdic_hold_without_contact=0.0)
    _, _, s, _ = _step(cyc, arms, cfg, state=state, params=params)
    assert s["phi1"] == phi_max  # df = +f_d pushes Φ up into its bound
    # ë = (df + B Φ) / M with this cycle's Φ (not Φ⁺).
    dt, m, b = cfg.scene.dt, cfg.vdic.M, cfg.vdic.B
    np.testing.assert_allclose(s["e1"][1], dt**2 * (cfg.force.f_d + b * (phi_max - 1e-6)) / m,
                               rtol=1e-12)
    np.testing.assert_allclose(s["e2"][1], dt**2 * (cfg.force.f_d + b * (-phi_max + 1e-6)) / m,
                               rtol=1e-12)


@pytest.mark.parametrize(("sign", "start", "expected"), [
    (-1.0, 1000.0, 1000.0 - 0.05 * 30.0),   # descent: k falls while the squeeze is short
    (1.0, 1000.0, 1000.0 + 0.05 * 30.0),    # as printed: k grows
    (-1.0, 0.5, 0.0),                       # clipped at 0
    (1.0, 20000.0 - 0.5, 20000.0),          # clipped at K_max
])
def test_vsic_stiffness_update_in_contact(
    cfg: SceneConfig, arms: Arms, sign: float, start: float, expected: float
) -> None:
    """Squeeze of 10 N (df = +30 N) with k from the state: k⁺ = clip(k + sign λ df, 0, K_max)."""
    assert cfg.scene.dt == cfg.scene.t_ref and cfg.vsic.lam == 0.05
    assert cfg.vsic.K_max == 20000.0 and cfg.force.f_d == 40.0
    cyc = _cycle(cfg, arms, "vsic")
    e = 0.002
    state = _state(cfg, arms, k1=start, k2=start, e1=[0.0, e, 0.0], e2=[0.0, e, 0.0])
    F = (np.concatenate([10.0 * Y, np.zeros(3)]), np.concatenate([-10.0 * Y, np.zeros(3)]))
    for target in (0.0, 1.0):
        params = _params(cfg, arms, vsic_sign=sign, vsic_target=target)
        _, _, s, d = _step(cyc, arms, cfg, F=F, state=state, params=params)
        for k in "12":
            np.testing.assert_allclose(s["k" + k], expected, rtol=1e-12)
            assert d["K" + k] == start  # the value used this cycle
            if target:
                # law target: M e'' = -f - k (e - depth), f = 10 N the measured squeeze
                edd = (-10.0 - start * (e - cfg.vsic.depth)) / cfg.vsic.M
            else:
                edd = (30.0 - start * e) / cfg.vsic.M
            np.testing.assert_allclose(s["e" + k][1], e + cfg.scene.dt**2 * edd, rtol=1e-12)


def test_vsic_target_law_holds_f_d_where_k_depth_balances_it(cfg: SceneConfig,
                                                            arms: Arms) -> None:
    """Law target at rest: e'' = 0 where k (depth - e) equals the measured squeeze."""
    assert cfg.vsic.law == "target" and cfg.vsic.depth == 0.1
    cyc = _cycle(cfg, arms, "vsic")
    f = cfg.force.f_d
    e = 0.02
    k = f / (cfg.vsic.depth - e)
    state = _state(cfg, arms, k1=k, k2=k, e1=[0.0, e, 0.0], e2=[0.0, e, 0.0])
    F = (np.concatenate([f * Y, np.zeros(3)]), np.concatenate([-f * Y, np.zeros(3)]))
    _, _, s, _ = _step(cyc, arms, cfg, F=F, state=state)
    for i in "12":
        np.testing.assert_allclose(s["e" + i][1], e, rtol=1e-12)
        np.testing.assert_allclose(s["k" + i], k, rtol=1e-12)  # df = 0: k stays


def test_vsic_stiffness_is_held_without_contact(cfg: SceneConfig, arms: Arms) -> None:
    cyc = _cycle(cfg, arms, "vsic")
    held = _params(cfg, arms, vsic_hold_without_contact=1.0)
    _, _, s, d = _step(cyc, arms, cfg, params=held)
    assert s["k1"] == cfg.vsic.K0 and s["k2"] == cfg.vsic.K0
    state = _state(cfg, arms, k1=1000.0, k2=1000.0)
    _, _, s, _ = _step(cyc, arms, cfg, state=state, params=held)
    assert s["k1"] == 1000.0 and s["k2"] == 1000.0
    # the default (law target) lets k grow before contact, so that the arm reaches the object
    assert not cfg.vsic.hold_without_contact
    _, _, s, _ = _step(cyc, arms, cfg, state=state)
    np.testing.assert_allclose(s["k1"], 1000.0 + 0.05 * cfg.force.f_d, rtol=1e-12)


def _nn_expected_theta(
    cfg: SceneConfig, arms: Arms, theta: Array, e: float, de: float, df: float,
    inv_mass: bool = False, sign: float = -1.0, leak0: float = 1.0,
) -> tuple[float, Array]:
    """F̂ and the unprojected theta⁺ (default: the descent law), written out here."""
    nn = cfg.nnvsic
    theta0 = initial_state(cfg, arms)[ReferenceCycle(cfg, arms).layout.state.slice("theta1")]
    f_hat, gamma = wnn_eval([e / nn.e_scale, df / nn.f_scale], theta, nn.n_nodes, 2,
                            nn.wavelet)
    g = 1.0 / nn.M if inv_mass else 1.0
    theta_dot = (g * gamma * de - nn.beta1 * (theta - leak0 * theta0)
                 + sign * nn.beta2 * gamma * df)
    n_c = nn.n_nodes * 2
    rates = np.concatenate([np.full(n_c, nn.rate_c), np.full(n_c, nn.rate_b),
                            np.full(nn.n_nodes, nn.rate_w)])
    return f_hat, theta + cfg.scene.dt * rates * theta_dot


@pytest.mark.parametrize(("sign", "leak0"), [(-1.0, 1.0), (1.0, 0.0), (1.0, 1.0)])
def test_nnvsic_update_law_variants(
    cfg: SceneConfig, arms: Arms, sign: float, leak0: float
) -> None:
    """nnvsic_sign and nnvsic_leak0 select the descent law or Eq. 28 as printed (no projection)."""
    cyc = _cycle(cfg, arms, "nnvsic")
    theta = cyc.layout.state.unpack(initial_state(cfg, arms))["theta1"] * 1.1
    state = _state(cfg, arms, theta1=theta, e1=[0.0, 0.003, 0.0], de1=[0.0, -0.01, 0.0])
    params = _params(cfg, arms, nnvsic_project=0.0, nnvsic_sign=sign, nnvsic_leak0=leak0)
    _, _, s, _ = _step(cyc, arms, cfg, state=state, params=params)
    _, expected = _nn_expected_theta(cfg, arms, theta, 0.003, -0.01, cfg.force.f_d,
                                     sign=sign, leak0=leak0)
    np.testing.assert_allclose(s["theta1"], expected, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("inv_mass", [False, True])
def test_nnvsic_update_law_and_reported_stiffness(
    cfg: SceneConfig, arms: Arms, inv_mass: bool
) -> None:
    cyc = _cycle(cfg, arms, "nnvsic")
    theta = cyc.layout.state.unpack(initial_state(cfg, arms))["theta1"]
    e, de = 0.004, 0.02
    state = _state(cfg, arms, e1=[0.0, e, 0.0], de1=[0.0, de, 0.0],
                   e2=[0.0, e, 0.0], de2=[0.0, de, 0.0])
    params = _params(cfg, arms, nnvsic_project=0.0, nnvsic_inv_mass=float(inv_mass))
    _, _, s, d = _step(cyc, arms, cfg, state=state, params=params)
    f_hat, theta_next = _nn_expected_theta(cfg, arms, theta, e, de, cfg.force.f_d, inv_mass)
    k_eps = cfg.nnvsic.k_eps
    for k in "12":
        np.testing.assert_allclose(d["Fhat" + k], f_hat, rtol=1e-12)
        np.testing.assert_allclose(d["K" + k], f_hat * e / (e**2 + k_eps**2), rtol=1e-12)
        np.testing.assert_allclose(s["theta" + k], theta_next, rtol=1e-12, atol=1e-15)
        edd = (cfg.force.f_d - cfg.nnvsic.B * de - f_hat) / cfg.nnvsic.M
        np.testing.assert_allclose(s["de" + k][1], de + cfg.scene.dt * edd, rtol=1e-12)


def test_nnvsic_readings_offset_and_stiffness_output(cfg: SceneConfig, arms: Arms) -> None:
    """nnvsic_error_term: the Gamma term takes e; nnvsic_output: the WNN output is K (term K e)."""
    cyc = _cycle(cfg, arms, "nnvsic")
    theta = cyc.layout.state.unpack(initial_state(cfg, arms))["theta1"]
    e, de = 0.004, 0.02
    state = _state(cfg, arms, e1=[0.0, e, 0.0], de1=[0.0, de, 0.0])
    # Gamma^T e: the same update with e in place of e'
    _, _, s, _ = _step(cyc, arms, cfg, state=state,
                       params=_params(cfg, arms, nnvsic_project=0.0, nnvsic_error_term=1.0))
    _, expected = _nn_expected_theta(cfg, arms, theta, e, e, cfg.force.f_d)
    np.testing.assert_allclose(s["theta1"], expected, rtol=1e-12, atol=1e-15)
    # output stiffness: e'' = (df - B e' - F-hat e) / M and K = F-hat
    _, _, s, d = _step(cyc, arms, cfg, state=state,
                       params=_params(cfg, arms, nnvsic_project=0.0, nnvsic_output=1.0))
    f_hat, expected = _nn_expected_theta(cfg, arms, theta, e, de, cfg.force.f_d)
    np.testing.assert_allclose(d["K1"], f_hat, rtol=1e-12)
    np.testing.assert_allclose(s["theta1"], expected, rtol=1e-12, atol=1e-15)
    edd = (cfg.force.f_d - cfg.nnvsic.B * de - f_hat * e) / cfg.nnvsic.M
    np.testing.assert_allclose(s["de1"][1], de + cfg.scene.dt * edd, rtol=1e-12)


def test_nnvsic_reported_stiffness_is_finite_at_zero_offset(cfg: SceneConfig, arms: Arms) -> None:
    _, _, _, d = _step(_cycle(cfg, arms, "nnvsic"), arms, cfg)
    assert d["K1"] == 0.0 and d["Fhat1"] != 0.0


def test_nnvsic_projection_keeps_theta_in_bounds(cfg: SceneConfig, arms: Arms) -> None:
    """Widths under b_min, W above w_max, c beyond c_max: the projection restores them."""
    nn = cfg.nnvsic
    n_c = nn.n_nodes * 2
    cyc = _cycle(cfg, arms, "nnvsic")
    theta = cyc.layout.state.unpack(initial_state(cfg, arms))["theta1"].copy()
    theta[n_c:2 * n_c] = nn.b_min - 0.01
    theta[2 * n_c:] = nn.w_max + 5.0
    theta[0] = nn.c_max + 0.5
    state = _state(cfg, arms, theta1=theta, theta2=theta)
    _, _, s, _ = _step(cyc, arms, cfg, state=state, params=_params(cfg, arms, nnvsic_project=1.0))
    _, unprojected = _nn_expected_theta(cfg, arms, theta, 0.0, 0.0, cfg.force.f_d)
    got = s["theta1"]
    assert np.all(got[n_c:2 * n_c] >= nn.b_min)
    assert np.all(np.abs(got[2 * n_c:]) <= nn.w_max)
    assert np.all(np.abs(got[:n_c]) <= nn.c_max)
    projected = np.concatenate([np.clip(unprojected[:n_c], -nn.c_max, nn.c_max),
                                np.maximum(unprojected[n_c:2 * n_c], nn.b_min),
                                np.clip(unprojected[2 * n_c:], -nn.w_max, nn.w_max)])
    np.testing.assert_allclose(got, projected, rtol=1e-12, atol=1e-15)
    # Without the projection the same step leaves b below b_min.
    _, _, s, _ = _step(cyc, arms, cfg, state=state, params=_params(cfg, arms, nnvsic_project=0.0))
    assert np.any(s["theta1"][n_c:2 * n_c] < nn.b_min)
    np.testing.assert_allclose(s["theta1"], unprojected, rtol=1e-12, atol=1e-15)


def test_nnvsic_gate_holds_theta_without_contact(cfg: SceneConfig, arms: Arms) -> None:
    cyc = _cycle(cfg, arms, "nnvsic")
    state = initial_state(cfg, arms)
    before = cyc.layout.state.unpack(state)
    _, _, s, _ = _step(cyc, arms, cfg, params=_params(cfg, arms, nnvsic_hold_without_contact=1.0))
    np.testing.assert_array_equal(s["theta1"], before["theta1"])
    np.testing.assert_array_equal(s["theta2"], before["theta2"])
    _, _, s, _ = _step(cyc, arms, cfg, params=_params(cfg, arms, nnvsic_hold_without_contact=0.0))
    assert not np.array_equal(s["theta1"], before["theta1"])


# --- joint command ---------------------------------------------------------------------------


def _pose_error(kin: ToolKinematics, q: Array, p_cmd: Array, r_cmd: Array) -> tuple[float, float]:
    p, r, _ = kin(q)
    return float(np.linalg.norm(p_cmd - p)), float(np.linalg.norm(pin.log3(r_cmd @ r.T)))


@pytest.mark.parametrize("k_null", [0.0, 0.05])
def test_ik_converges_to_the_commanded_pose(cfg: SceneConfig, arms: Arms, k_null: float) -> None:
    """A fixed, reachable object pose (f_d = 0, mass 0: nothing moves it): q ← q_cmd converges."""
    pose = np.array(cfg.object.pose0) + np.array([0.03, -0.02, 0.04, 0.1, -0.05, 0.08])
    params = _params(cfg, arms, force_f_d=0.0, object_mass_estimate=0.0, ik_k_null=k_null)
    state = _state(cfg, arms, x_om=pose)
    cyc = _cycle(cfg, arms, "cic")
    kin = (ToolKinematics(arms[0]), ToolKinematics(arms[1]))
    q = (arms[0].q_rest.copy(), arms[1].q_rest.copy())
    r_o = pin.rpy.rpyToMatrix(pose[3:])
    r_cmd = (r_o @ pin.rpy.rpyToMatrix(*cfg.object.grasp1_rpy),
             r_o @ pin.rpy.rpyToMatrix(*cfg.object.grasp2_rpy))
    errors: list[list[tuple[float, float]]] = [[], []]
    for _ in range(40):
        q1, q2, s, d = _step(cyc, arms, cfg, q=q, xod=pose, state=state, params=params)
        np.testing.assert_array_equal(s["x_om"], pose)
        for i in range(2):
            errors[i].append(_pose_error(kin[i], (q1, q2)[i], d[f"p_cmd{i + 1}"], r_cmd[i]))
        q = (q1, q2)
        state = _repack(cyc, s)
    for i in range(2):
        start = _pose_error(kin[i], arms[i].q_rest, d[f"p_cmd{i + 1}"], r_cmd[i])
        assert start[0] > 0.03  # a real target
        assert errors[i][0][0] < 0.2 * start[0] and errors[i][0][1] < 0.2 * start[1]
        bound = CYCLE_REF_IK_PURE if k_null == 0.0 else CYCLE_REF_IK_NULL
        assert errors[i][-1][0] < bound and errors[i][-1][1] < bound


def test_ik_gain_scales_the_task_step(cfg: SceneConfig, arms: Arms) -> None:
    """Without the posture term, dq is linear in ik_gain."""
    pose = np.array(cfg.object.pose0) + np.array([0.02, 0.0, -0.01, 0.0, 0.05, 0.0])
    state = _state(cfg, arms, x_om=pose)
    cyc = _cycle(cfg, arms, "cic")
    q0 = arms[0].q_rest
    dq = []
    for gain in (1.0, 0.5):
        params = _params(cfg, arms, ik_gain=gain, ik_k_null=0.0)
        dq.append(_step(cyc, arms, cfg, xod=pose, state=state, params=params)[0] - q0)
    assert np.linalg.norm(dq[0]) > 1e-2
    np.testing.assert_allclose(dq[1], 0.5 * dq[0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("damping", [0.05, 1e-3])
def test_null_space_term_does_not_move_the_tool_to_first_order(
    cfg: SceneConfig, arms: Arms, damping: float
) -> None:
    """J (dq(k_null) − dq(0)) = k λ² A⁻¹ J v: bounded by λ²/(σ_min² + λ²) of k J v."""
    rng = np.random.default_rng(17)
    cyc = _cycle(cfg, arms, "cic")
    kin = ToolKinematics(arms[0])
    k_null = 0.5
    for _ in range(10):
        q = (arms[0].q_rest + rng.uniform(-0.3, 0.3, arms[0].n),
             arms[1].q_rest + rng.uniform(-0.3, 0.3, arms[1].n))
        base = _params(cfg, arms, ik_damping=damping, ik_k_null=0.0)
        pulled = _params(cfg, arms, ik_damping=damping, ik_k_null=k_null)
        q_a = _step(cyc, arms, cfg, q=q, params=base)[0]
        q_b = _step(cyc, arms, cfg, q=q, params=pulled)[0]
        _, _, jac = kin(q[0])
        delta = q_b - q_a
        v = arms[0].q_rest - q[0]
        sigma_min = np.linalg.svd(jac, compute_uv=False)[-1]
        bound = damping**2 / (sigma_min**2 + damping**2) * k_null * np.linalg.norm(jac @ v)
        assert np.linalg.norm(jac @ delta) <= bound * (1.0 + 1e-9) + 1e-15
        assert np.linalg.norm(delta) > 0.1 * k_null * np.linalg.norm(v)  # the term acts
        assert delta @ v > 0.0  # towards q_rest (I − Jᵀ A⁻¹ J is positive definite)


@pytest.mark.parametrize("method", ["cic", "nnvsic"])
def test_commands_stay_within_limits(cfg: SceneConfig, arms: Arms, method: str) -> None:
    """Random postures, far targets and bounds tight around q: q_cmd stays in [q_lo, q_hi]."""
    rng = np.random.default_rng(23)
    cyc = _cycle(cfg, arms, method)
    hit = 0
    for trial in range(20):
        q = (arms[0].random_q(rng), arms[1].random_q(rng))
        xod = np.array(cfg.object.pose0) + rng.uniform(-0.3, 0.3, 6)
        state = _state(cfg, arms, x_om=xod)
        if trial % 2:
            params = default_params(cfg, arms)
        else:
            params = _params(cfg, arms, ik_q_lo1=q[0] - 0.01, ik_q_hi1=q[0] + 0.01,
                             ik_q_lo2=q[1] - 0.01, ik_q_hi2=q[1] + 0.01)
        q1, q2, _, _ = _step(cyc, arms, cfg, q=q, xod=xod, state=state, params=params)
        p = cyc.layout.params.unpack(params)
        for k, qc in (("1", q1), ("2", q2)):
            assert np.all(qc >= p["ik_q_lo" + k]) and np.all(qc <= p["ik_q_hi" + k])
            hit += int(np.sum((qc == p["ik_q_lo" + k]) | (qc == p["ik_q_hi" + k])))
    assert hit > 0  # the clip was exercised


def test_params_are_read_at_every_step(cfg: SceneConfig, arms: Arms) -> None:
    """The same cycle object with another f_d and dt in params gives the matching result."""
    cyc = _cycle(cfg, arms, "cic")
    _, _, s, d = _step(cyc, arms, cfg, params=_params(cfg, arms, force_f_d=15.0, scene_dt=0.001))
    np.testing.assert_array_equal(d["df1"], [0.0, 15.0, 0.0])
    np.testing.assert_allclose(s["e1"][1], 0.001**2 * 15.0 / cfg.cic.M, rtol=1e-12)
