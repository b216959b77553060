"""Numpy and Pinocchio reference of one control cycle (``docs/cycle.md``).

Independent of CasADi and of :mod:`modelgen.symbolic`: the same cycle as the generated
``nnvsic_cycle_<method>``, written once more from the spec with numpy, Pinocchio's numerics
(:class:`~modelgen.reference.kinematics.ToolKinematics`), the grasp split of
:mod:`modelgen.reference.grasp` and the sympy-derived WNN of :mod:`modelgen.reference.wnn`.

Each private function below is one section of ``docs/cycle.md``; :meth:`ReferenceCycle.step`
calls them in the spec's order. Conventions: SI units, vectors in the world frame {W} unless
said otherwise, wrenches [f; τ] (N; N·m), poses [p; rpy] (m; rad) with
R = Rz(yaw) Ry(pitch) Rx(roll). The manipulator-level quantities e_i, de_i, df_i live in the
*signed* object axes D_i R_oᵀ (…), where D_i = diag(1, σ_i, 1), σ_1 = +1, σ_2 = −1, so that
their y component is along arm i's inward grasp normal.

Every gain is read from the ``params`` vector at each call (layout
:func:`modelgen.cycle_layout.cycle_layout`), so a tuned parameter needs no rebuild; the config
only fixes the structure: the pseudo-inverse weighting, the wavelet, the number of WNN nodes
and the arm models.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from modelgen.config import SceneConfig
from modelgen.cycle_layout import METHODS, N_INPUTS, CycleLayout, layout_of
from modelgen.reference.grasp import grasp_split
from modelgen.reference.kinematics import ToolKinematics
from modelgen.reference.wnn import wnn_eval
from modelgen.robots import ArmModel, build_scene

__all__ = ["SIGMA", "ReferenceCycle"]

Array = npt.NDArray[np.float64]

SIGMA: tuple[float, float] = (1.0, -1.0)
"""Grasp sides σ_1 = +1, σ_2 = −1: arm i's inward normal is σ_i y_O."""

_GATE_PARAM: dict[str, str | None] = {
    "cic": None,
    "vdic": "vdic_hold_without_contact",
    "vsic": "vsic_hold_without_contact",
    "nnvsic": "nnvsic_hold_without_contact",
}
"""Name of each method's adaptation gate param (CIC adapts nothing, so it has none)."""


class _Params:
    """Read access to the blocks of one ``params`` vector, by name.

    Parameters
    ----------
    layout : CycleLayout
        The scene's layouts.
    params : ndarray, shape (layout.params.size,)
        The parameter vector (not copied; never written).
    """

    def __init__(self, layout: CycleLayout, params: Array) -> None:
        self._layout = layout.params
        self._vec = params

    def s(self, name: str) -> float:
        """Return the scalar block ``name``."""
        return float(self._vec[self._layout.offsets[name]])

    def v(self, name: str) -> Array:
        """Return the vector block ``name`` (a read-only view)."""
        view = self._vec[self._layout.slice(name)]
        view.flags.writeable = False
        return view


@dataclass(frozen=True)
class _ForceSplit:
    """Section 2: the force decomposition of this cycle (all in {W}).

    Attributes
    ----------
    fI, fM : ndarray, shape (12,)
        Internal and motion wrenches [f_I1; f_I2], [f_M1; f_M2] (N; N·m), at the tool points.
    Fnet : ndarray, shape (6,)
        Net wrench G F of both arms on the object at p_O (N; N·m).
    f_e : ndarray, shape (6,)
        Dead-banded external wrench estimate on the object at p_O (N; N·m).
    """

    fI: Array
    fM: Array
    Fnet: Array
    f_e: Array


@dataclass(frozen=True)
class _Adaptive:
    """The adaptive state of one arm (only the running method's part changes).

    Attributes
    ----------
    theta : ndarray, shape (n(2N+1),)
        WNN parameters [c; b; W] (NNVSIC).
    phi : float
        Adaptive term Φ (m/s, VDIC).
    k : float
        Adaptive stiffness (N/m, VSIC).
    """

    theta: Array
    phi: float
    k: float


@dataclass(frozen=True)
class _SqueezeLaw:
    """Result of a method's law on the squeeze axis (y of the signed {O} axes) of one arm.

    Attributes
    ----------
    edd : float
        Acceleration ë_y of the offset (m/s²).
    K : float
        Reported stiffness on the squeeze axis (N/m).
    Fhat : float
        WNN output F̂ (N); 0 for the methods without a WNN.
    adaptive : _Adaptive
        The adaptive state after this cycle's update.
    margin : float
        Margin of the paper's Lyapunov condition, min(α₁, α₂) (1/s; :func:`lyapunov_margin`);
        0 for the methods without a WNN.
    """

    edd: float
    K: float
    Fhat: float
    adaptive: _Adaptive
    margin: float = 0.0


def _dead_band(x: Array, d: float) -> Array:
    """Return db(x, d) = x − clip(x, −d, d), component by component (same unit as x)."""
    return np.asarray(x - np.clip(x, -d, d), dtype=np.float64)


def _vee(s: Array) -> Array:
    """Return the vector (s[2,1], s[0,2], s[1,0]) of a skew-symmetric 3 × 3 matrix."""
    return np.array([s[2, 1], s[0, 2], s[1, 0]])


# --- Section 2 -------------------------------------------------------------------------------


def _decompose_forces(
    p_T1: Array, p_T2: Array, F1: Array, F2: Array, ddxod: Array, p: _Params, weighting: str
) -> _ForceSplit:
    """Split the measured wrenches and estimate the external wrench (docs/cycle.md §2).

    Parameters
    ----------
    p_T1, p_T2 : ndarray, shape (3,)
        Measured tool points in {W} (m); p_O = ½ (p_T1 + p_T2), l_i = p_Ti − p_O.
    F1, F2 : ndarray, shape (6,)
        Wrenches robot i exerts on the object, {W}, at T_i (N; N·m).
    ddxod : ndarray, shape (6,)
        Desired object acceleration (m/s²; rad/s²); only used when ``split_fe_accel`` = 1.
    p : _Params
        Reads ``object_mass_estimate``, ``scene_gravity``, ``split_fe_accel``,
        ``split_fe_deadband_force``, ``split_fe_deadband_torque``.
    weighting : {"paper", "moore_penrose"}
        Weighting A of G† = A Gᵀ (G A Gᵀ)⁻¹.

    Returns
    -------
    _ForceSplit
        fI, fM (12,), Fnet (6,) and the dead-banded f_e (6,), all in {W}.
    """
    p_O = 0.5 * (p_T1 + p_T2)
    split = grasp_split(p_T1 - p_O, p_T2 - p_O, F1, F2, weighting)
    mass = p.s("object_mass_estimate")
    f_gravity = np.array([0.0, 0.0, -mass * p.s("scene_gravity"), 0.0, 0.0, 0.0])
    accel = np.concatenate([ddxod[0:3], np.zeros(3)])
    f_e0 = -split["Fnet"] - f_gravity + p.s("split_fe_accel") * mass * accel
    f_e = np.concatenate([
        _dead_band(f_e0[0:3], p.s("split_fe_deadband_force")),
        _dead_band(f_e0[3:6], p.s("split_fe_deadband_torque")),
    ])
    return _ForceSplit(fI=split["fI"], fM=split["fM"], Fnet=split["Fnet"], f_e=f_e)


# --- Section 3 -------------------------------------------------------------------------------


def _hic_step(
    x_om: Array, dx_om: Array, f_e: Array, xod: Array, dxod: Array, ddxod: Array, p: _Params
) -> tuple[Array, Array]:
    """Advance the object-level hybrid impedance by one semi-implicit Euler step (§3).

    Parameters
    ----------
    x_om, dx_om : ndarray, shape (6,)
        Commanded object pose [p; rpy] in {W} (m; rad) and its rate (m/s; rad/s).
    f_e : ndarray, shape (6,)
        External wrench estimate (N; N·m); its torques drive the rpy axes directly.
    xod, dxod, ddxod : ndarray, shape (6,)
        Desired object pose and its first two time derivatives, component by component.
    p : _Params
        Reads ``scene_dt``, ``hic_mu_x``, ``hic_mu_f``, ``hic_f_ed``, ``hic_M``, ``hic_B``,
        ``hic_K``.

    Returns
    -------
    x_om_next, dx_om_next : ndarray, shape (6,)
        x_om⁺ and dx_om⁺.
    """
    dt, mu_x, mu_f = p.s("scene_dt"), p.s("hic_mu_x"), p.s("hic_mu_f")
    drive = (f_e - mu_f * p.v("hic_f_ed") + p.v("hic_B") * (mu_x * dxod - dx_om)
             + mu_x * p.v("hic_K") * (xod - x_om))
    xdd_om = mu_x * ddxod + drive / p.v("hic_M")
    dx_next = dx_om + dt * xdd_om
    x_next = x_om + dt * dx_next
    return x_next, dx_next


# --- Section 4 -------------------------------------------------------------------------------


def _tool_references(
    x_om_next: Array, p: _Params
) -> tuple[Array, tuple[Array, Array], tuple[Array, Array]]:
    """Reference poses of both tools on the estimated object (§4).

    Parameters
    ----------
    x_om_next : ndarray, shape (6,)
        x_om⁺, the commanded object pose after this cycle's HIC step (m; rad).
    p : _Params
        Reads the grasp offsets ``object_r1``, ``object_r2`` (m, in {O}) and ``object_rot1``,
        ``object_rot2`` (column-major).

    Returns
    -------
    R_o : ndarray, shape (3, 3)
        R(x_om⁺[3:6]), object orientation in {W}.
    p_id : tuple of ndarray, shape (3,)
        p_o + R_o r_i, reference tool points in {W} (m).
    R_id : tuple of ndarray, shape (3, 3)
        R_o R_i, reference tool orientations in {W}.
    """
    R_o = np.asarray(pin.rpy.rpyToMatrix(x_om_next[3:6]), dtype=np.float64)
    p_o = x_om_next[0:3]
    p_id = (p_o + R_o @ p.v("object_r1"), p_o + R_o @ p.v("object_r2"))
    R_id = (R_o @ p.v("object_rot1").reshape(3, 3, order="F"),
            R_o @ p.v("object_rot2").reshape(3, 3, order="F"))
    return R_o, p_id, R_id


# --- Section 5 -------------------------------------------------------------------------------


def _manipulator_errors(
    R_o: Array, fI: Array, F1: Array, F2: Array, p: _Params
) -> tuple[tuple[Array, Array], float, tuple[float, float]]:
    """Force errors, tracked internal force and contact flags of both arms (§5).

    Parameters
    ----------
    R_o : ndarray, shape (3, 3)
        Object orientation R(x_om⁺[3:6]).
    fI : ndarray, shape (12,)
        Internal wrenches [f_I1; f_I2] in {W} (N; N·m).
    F1, F2 : ndarray, shape (6,)
        Raw wrenches of the arms on the object, {W} (N; N·m); only their forces are used.
    p : _Params
        Reads ``force_f_d`` and ``force_f_contact`` (N).

    Returns
    -------
    df : tuple of ndarray, shape (3,)
        df_i = (0, f_d, 0) − D_i R_oᵀ f_Ii, in the signed {O} axes of arm i (N).
    f_I : float
        ½ (f̃_1[1] + f̃_2[1]), the tracked compression (N, > 0 squeezing).
    contact : tuple of float
        1.0 when n_i · f_i > f_contact (n_i = R_o (0, σ_i, 0)), else 0.0.
    """
    f_desired = np.array([0.0, p.s("force_f_d"), 0.0])
    f_contact = p.s("force_f_contact")
    f_tilde = []
    contact = []
    for i, F in enumerate((F1, F2)):
        D = np.diag([1.0, SIGMA[i], 1.0])
        f_tilde.append(D @ R_o.T @ fI[6 * i:6 * i + 3])
        n_i = R_o @ np.array([0.0, SIGMA[i], 0.0])
        contact.append(1.0 if float(n_i @ F[0:3]) > f_contact else 0.0)
    df = (f_desired - f_tilde[0], f_desired - f_tilde[1])
    f_I = 0.5 * (float(f_tilde[0][1]) + float(f_tilde[1][1]))
    return df, f_I, (contact[0], contact[1])


# --- Section 6 -------------------------------------------------------------------------------


def _impedance(method: str, p: _Params) -> tuple[float, float, float]:
    """Return the method's inertia M (kg), damping B (N s/m) and tangential stiffness K_t (N/m).

    K_t is ``force_tangential_K``, the same for every method (§6).
    """
    if method not in ("cic", "vdic", "vsic", "nnvsic"):
        raise KeyError(method)
    return p.s(f"{method}_M"), p.s(f"{method}_B"), p.s("force_tangential_K")


def _hold(method: str, contact: float, p: _Params) -> float:
    """Return hold = gate_param · (1 − contact): 1 freezes the adaptation this cycle (§6).

    CIC has no gate param and nothing to adapt; its hold is 0.
    """
    gate = _GATE_PARAM[method]
    return 0.0 if gate is None else p.s(gate) * (1.0 - contact)


def _tangential_accel(
    e: Array, de: Array, df: Array, M: float, B: float, K_t: float
) -> Array:
    """Return ë on the tangential axes 0 and 2 (m/s²), with ë_y left at 0 (§6).

    Parameters
    ----------
    e, de, df : ndarray, shape (3,)
        Offset (m), its rate (m/s) and the force error (N), signed {O} axes.
    M, B, K_t : float
        The method's inertia (kg), damping (N s/m) and tangential stiffness (N/m).

    Returns
    -------
    ndarray, shape (3,)
        (df − B de − K_t e) / M on axes 0 and 2; 0 on axis 1.
    """
    edd = (df - B * de - K_t * e) / M
    edd[1] = 0.0
    return np.asarray(edd, dtype=np.float64)


def _squeeze_cic(e: float, de: float, df: float, adaptive: _Adaptive, p: _Params) -> _SqueezeLaw:
    """CIC (Method 1) on the squeeze axis: ë = (df − B ė − K e) / M, K = ``cic_K`` (§6).

    Parameters
    ----------
    e, de, df : float
        Squeeze-axis offset (m), its rate (m/s) and force error (N).
    adaptive : _Adaptive
        Passed through unchanged.
    p : _Params
        Reads ``cic_M``, ``cic_B``, ``cic_K``.

    Returns
    -------
    _SqueezeLaw
        ë, K = cic_K, F̂ = 0 and the unchanged adaptive state.
    """
    K = p.s("cic_K")
    edd = (df - p.s("cic_B") * de - K * e) / p.s("cic_M")
    return _SqueezeLaw(edd=edd, K=K, Fhat=0.0, adaptive=adaptive)


def _squeeze_vdic(
    e: float, de: float, df: float, hold: float, adaptive: _Adaptive, p: _Params
) -> _SqueezeLaw:
    """VDIC (Method 2) on the squeeze axis, with its Φ update (§6).

    ë = (df − B ė + B Φ) / M with this cycle's Φ, then
    Φ⁺ = clip(Φ + (1 − hold) (dt/τ) σ df / B, −Φ_max, Φ_max), τ = ``vdic_tau`` (s): M/B
    (σ per impedance time constant) or t_ref (σ per sample).

    Parameters
    ----------
    e, de, df : float
        Squeeze-axis offset (m, unused by the law), its rate (m/s) and force error (N).
    hold : float
        1 freezes Φ this cycle.
    adaptive : _Adaptive
        Current adaptive state; only ``phi`` (m/s) is used and updated.
    p : _Params
        Reads ``scene_dt``, ``vdic_tau``, ``vdic_M``, ``vdic_B``, ``vdic_sigma``, ``vdic_phi_max``.

    Returns
    -------
    _SqueezeLaw
        ë, K = 0, F̂ = 0 and the state with Φ⁺.
    """
    B = p.s("vdic_B")
    phi = adaptive.phi
    edd = (df - B * de + B * phi) / p.s("vdic_M")
    rate = (p.s("scene_dt") / p.s("vdic_tau")) * p.s("vdic_sigma")
    phi_max = p.s("vdic_phi_max")
    phi_next = min(max(phi + (1.0 - hold) * rate * df / B, -phi_max), phi_max)
    return _SqueezeLaw(edd=edd, K=0.0, Fhat=0.0,
                       adaptive=_Adaptive(theta=adaptive.theta, phi=phi_next, k=adaptive.k))


def _squeeze_vsic(
    e: float, de: float, df: float, hold: float, adaptive: _Adaptive, p: _Params
) -> _SqueezeLaw:
    """VSIC (Method 3, our reading of Jiao et al. 2022) on the squeeze axis (§6).

    With ``vsic_target`` = 1 (law ``target``): ë = (df − f_d − B ė − k (e − d)) / M, the arm a
    spring of stiffness k towards a target at depth d = ``vsic_depth`` (m) behind the estimated
    surface against the measured force f = f_d − df; with 0: ë = (df − B ė − k e) / M. In
    both, with this cycle's k, then k⁺ = clip(k + (1 − hold) (dt/t_ref) sign λ df, 0, K_max).

    Parameters
    ----------
    e, de, df : float
        Squeeze-axis offset (m), its rate (m/s) and force error (N).
    hold : float
        1 freezes k this cycle.
    adaptive : _Adaptive
        Current adaptive state; only ``k`` (N/m) is used and updated.
    p : _Params
        Reads ``scene_dt``, ``scene_t_ref``, ``force_f_d``, ``vsic_M``, ``vsic_B``, ``vsic_lam``,
        ``vsic_sign``, ``vsic_K_max``, ``vsic_target``, ``vsic_depth``.

    Returns
    -------
    _SqueezeLaw
        ë, K = k (the value used this cycle), F̂ = 0 and the state with k⁺.
    """
    k = adaptive.k
    tgt = p.s("vsic_target")
    force_term = df - tgt * p.s("force_f_d")  # -f, the measured force, under law target
    edd = (force_term - p.s("vsic_B") * de - k * (e - tgt * p.s("vsic_depth"))) / p.s("vsic_M")
    rate = (p.s("scene_dt") / p.s("scene_t_ref")) * p.s("vsic_sign") * p.s("vsic_lam")
    k_next = min(max(k + (1.0 - hold) * rate * df, 0.0), p.s("vsic_K_max"))
    return _SqueezeLaw(edd=edd, K=k, Fhat=0.0,
                       adaptive=_Adaptive(theta=adaptive.theta, phi=adaptive.phi, k=k_next))


def _squeeze_nnvsic(
    e: float,
    de: float,
    df: float,
    hold: float,
    adaptive: _Adaptive,
    p: _Params,
    n_nodes: int,
    wavelet: str,
) -> _SqueezeLaw:
    """NNVSIC on the squeeze axis: ë = (df − B ė − F̂) / M, then the WNN update (§6).

    With ``nnvsic_output`` = 1 the WNN's output is the stiffness: ë = (df − B ė − F̂ e) / M and
    K = F̂; with ``nnvsic_error_term`` = 1 the Γ term of the update takes e (m) instead of ė.

    Parameters
    ----------
    e, de, df : float
        Squeeze-axis offset (m), its rate (m/s) and force error (N).
    hold : float
        1 freezes theta this cycle.
    adaptive : _Adaptive
        Current adaptive state; only ``theta`` is used and updated.
    p : _Params
        Reads ``nnvsic_*`` and ``scene_dt``.
    n_nodes : int
        Number of WNN nodes n.
    wavelet : str
        Mother wavelet name (:data:`modelgen.reference.wnn.WAVELETS`).

    Returns
    -------
    _SqueezeLaw
        ë, the guarded K = F̂ e / (e² + k_eps²) (N/m), F̂ (N, from this cycle's theta), the
        state with theta⁺ and the margin of the paper's Lyapunov condition at this cycle's
        theta and X (:func:`lyapunov_margin`).
    """
    X = np.array([e / p.s("nnvsic_e_scale"), df / p.s("nnvsic_f_scale")])
    f_hat, gamma = wnn_eval(X, adaptive.theta, n_nodes, N_INPUTS, wavelet)
    M = p.s("nnvsic_M")
    kout, use_e = p.s("nnvsic_output"), p.s("nnvsic_error_term")  # 0 or 1 (flags)
    term = (1.0 - kout) * f_hat + kout * f_hat * e  # output stiffness: K(t) = F-hat, term K e
    edd = (df - p.s("nnvsic_B") * de - term) / M
    rate_or_offset = (1.0 - use_e) * de + use_e * e
    theta_next = _wnn_update(adaptive.theta, gamma, rate_or_offset, df, hold, M, p, n_nodes)
    k_eps = p.s("nnvsic_k_eps")
    K = (1.0 - kout) * f_hat * e / (e * e + k_eps * k_eps) + kout * f_hat
    margin = lyapunov_margin(gamma, M, p.s("nnvsic_B"), p.s("nnvsic_beta1"),
                             p.s("nnvsic_beta2"))
    return _SqueezeLaw(edd=edd, K=K, Fhat=f_hat,
                       adaptive=_Adaptive(theta=theta_next, phi=adaptive.phi, k=adaptive.k),
                       margin=margin)


def lyapunov_margin(gamma: Array, M: float, B: float, beta1: float, beta2: float) -> float:
    """Margin of the stability condition of the paper's Lyapunov proof (1/s).

    Section 4 of the paper bounds v̇ ≤ −α₁ ėᵀė − α₂ ϑ̃ᵀϑ̃ + Ξ (Eq. 52-53) with
    α₁ = (B − ½)/M and α₂ = β₁/2 − β₂*, β₂* = (2β₂ + 1/(2M)) ΓᵀΓ, and needs
    0 < ρ ≤ min(α₁, α₂) (Eq. 54). The margin is min(α₁, α₂): the condition holds when it is
    positive.

    Parameters
    ----------
    gamma : ndarray, shape (n(2N+1),)
        Γ = ∂F̂/∂ϑ at this cycle's ϑ and X (the Γ of the update).
    M, B : float
        NNVSIC's inertia (kg) and damping (N s/m).
    beta1, beta2 : float
        The update law's leakage gain (1/s) and force-error gain.
    """
    alpha1 = (B - 0.5) / M
    g2 = float(np.dot(gamma, gamma))
    alpha2 = beta1 / 2.0 - (2.0 * beta2 + 1.0 / (2.0 * M)) * g2
    return min(alpha1, alpha2)


def _wnn_update(
    theta: Array,
    gamma: Array,
    de: float,
    df: float,
    hold: float,
    M: float,
    p: _Params,
    n_nodes: int,
) -> Array:
    """One explicit Euler step of the WNN update law, then the optional projection (§6).

    theta_dot = g Γ ė − β₁ (theta − leak0 theta0) + sign β₂ Γ df, g = 1/M if ``nnvsic_inv_mass``
    else 1; theta⁺ = theta + (1 − hold) dt Λ theta_dot, Λ the block rates
    (``nnvsic_rate_c``, ``nnvsic_rate_b``, ``nnvsic_rate_w``); then
    theta⁺ = project · P(theta⁺) + (1 − project) · theta⁺.

    Parameters
    ----------
    theta, gamma : ndarray, shape (n(2N+1),)
        This cycle's WNN parameters and Γ = ∂F̂/∂theta.
    de, df : float
        Squeeze-axis rate (m/s; the offset e in m when ``nnvsic_error_term`` = 1) and force
        error (N).
    hold : float
        1 freezes theta this cycle.
    M : float
        ``nnvsic_M`` (kg).
    p : _Params
        Reads ``scene_dt``, ``nnvsic_inv_mass``, ``nnvsic_beta1``, ``nnvsic_beta2``,
        ``nnvsic_sign``, ``nnvsic_leak0``, ``nnvsic_theta0``, ``nnvsic_project`` and the
        projection bounds.
    n_nodes : int
        Number of WNN nodes n.

    Returns
    -------
    ndarray, shape (n(2N+1),)
        theta⁺.
    """
    inv_mass = p.s("nnvsic_inv_mass")
    g = 1.0 / M if inv_mass != 0.0 else 1.0
    theta_dot = (g * gamma * de
                 - p.s("nnvsic_beta1") * (theta - p.s("nnvsic_leak0") * p.v("nnvsic_theta0"))
                 + p.s("nnvsic_sign") * p.s("nnvsic_beta2") * gamma * df)
    m = n_nodes * 2
    rates = np.concatenate([np.full(m, p.s("nnvsic_rate_c")), np.full(m, p.s("nnvsic_rate_b")),
                            np.full(n_nodes, p.s("nnvsic_rate_w"))])
    theta_next = theta + (1.0 - hold) * p.s("scene_dt") * rates * theta_dot
    project = p.s("nnvsic_project")
    return np.asarray(project * _project_theta(theta_next, p, n_nodes)
                      + (1.0 - project) * theta_next, dtype=np.float64)


def _project_theta(theta: Array, p: _Params, n_nodes: int) -> Array:
    """Project theta = [c; b; W] block by block into its bounds (§6).

    c ← clip(c, −c_max, c_max), b ← max(b, b_min), W ← clip(W, −w_max, w_max).

    Parameters
    ----------
    theta : ndarray, shape (n(2N+1),)
        WNN parameters, c and b node by node.
    p : _Params
        Reads ``nnvsic_c_max``, ``nnvsic_b_min``, ``nnvsic_w_max``.
    n_nodes : int
        Number of WNN nodes n.

    Returns
    -------
    ndarray, shape (n(2N+1),)
        The projected copy.
    """
    n_c = n_nodes * N_INPUTS
    c_max, b_min, w_max = p.s("nnvsic_c_max"), p.s("nnvsic_b_min"), p.s("nnvsic_w_max")
    return np.concatenate([
        np.clip(theta[:n_c], -c_max, c_max),
        np.maximum(theta[n_c:2 * n_c], b_min),
        np.clip(theta[2 * n_c:], -w_max, w_max),
    ])


def _integrate_offset(e: Array, de: Array, edd: Array, p: _Params) -> tuple[Array, Array]:
    """Semi-implicit Euler step of the offset on all three axes, e clipped to ±e_max (§6).

    Parameters
    ----------
    e, de, edd : ndarray, shape (3,)
        Offset (m), rate (m/s) and acceleration (m/s²), signed {O} axes.
    p : _Params
        Reads ``scene_dt`` and ``force_e_max`` (m).

    Returns
    -------
    e_next, de_next : ndarray, shape (3,)
        e⁺ = clip(e + dt de⁺, −e_max, e_max) and de⁺ = de + dt ë, set to 0 on the axes
        where the clip is active (no wind-up of the rate at the bound).
    """
    dt, e_max = p.s("scene_dt"), p.s("force_e_max")
    de_next = de + dt * edd
    e_raw = e + dt * de_next
    e_next = np.clip(e_raw, -e_max, e_max)
    de_next = np.where(np.abs(e_raw) > e_max, 0.0, de_next)
    return np.asarray(e_next, dtype=np.float64), np.asarray(de_next, dtype=np.float64)


# --- Section 7 -------------------------------------------------------------------------------


def _commanded_point(p_id: Array, R_o: Array, sigma: float, e_next: Array) -> Array:
    """Return p_im = p_id + R_o D_i e_i⁺, the commanded tool point in {W} (m) (§7).

    Parameters
    ----------
    p_id : ndarray, shape (3,)
        Reference tool point in {W} (m).
    R_o : ndarray, shape (3, 3)
        Object orientation R(x_om⁺[3:6]).
    sigma : float
        Grasp side σ_i (D_i = diag(1, σ_i, 1)).
    e_next : ndarray, shape (3,)
        e_i⁺ in the signed {O} axes (m).
    """
    return np.asarray(p_id + R_o @ (np.array([1.0, sigma, 1.0]) * e_next), dtype=np.float64)


# --- Section 8 -------------------------------------------------------------------------------


def _ik_step(
    q: Array,
    p_T: Array,
    R_T: Array,
    J: Array,
    p_cmd: Array,
    R_cmd: Array,
    q_rest: Array,
    q_lo: Array,
    q_hi: Array,
    p: _Params,
) -> Array:
    """One damped least-squares step towards the commanded tool pose, with posture term (§8).

    err = [p_im − p_T; ½ vee(R_im R_Tᵀ − R_T R_imᵀ)], A = J Jᵀ + λ² I₆,
    dq = gain Jᵀ A⁻¹ err + k_null (v − Jᵀ A⁻¹ J v), v = q_rest − q, both solves on one A.

    Parameters
    ----------
    q : ndarray, shape (n,)
        Measured joint coordinates (rad | m).
    p_T, R_T : ndarray, shapes (3,), (3, 3)
        Measured tool pose FK(q) in {W}.
    J : ndarray, shape (6, n)
        Tool Jacobian [v; ω] in {W} (LOCAL_WORLD_ALIGNED).
    p_cmd, R_cmd : ndarray, shapes (3,), (3, 3)
        Commanded tool pose p_im, R_im in {W}.
    q_rest, q_lo, q_hi : ndarray, shape (n,)
        Rest posture and command bounds (rad | m).
    p : _Params
        Reads ``ik_damping``, ``ik_gain``, ``ik_k_null``.

    Returns
    -------
    ndarray, shape (n,)
        q_cmd = clip(q + dq, q_lo, q_hi).
    """
    rot = R_cmd @ R_T.T
    err = np.concatenate([p_cmd - p_T, 0.5 * _vee(rot - rot.T)])
    lam = p.s("ik_damping")
    A = J @ J.T + lam * lam * np.eye(6)
    v = q_rest - q
    sol = np.linalg.solve(A, np.column_stack([err, J @ v]))
    dq = p.s("ik_gain") * (J.T @ sol[:, 0]) + p.s("ik_k_null") * (v - J.T @ sol[:, 1])
    return np.asarray(np.clip(q + dq, q_lo, q_hi), dtype=np.float64)


# --- The cycle -------------------------------------------------------------------------------


def _as_input(name: str, value: npt.ArrayLike, size: int) -> Array:
    """Return a float copy of ``value`` with ``size`` entries, or raise a one-line ValueError."""
    arr = np.array(value, dtype=np.float64).reshape(-1)
    if arr.size != size:
        raise ValueError(f"{name}: expected {size} values, got {np.size(value)}")
    return arr


class ReferenceCycle:
    """The reference control cycle of one scene and one method (``docs/cycle.md``).

    Parameters
    ----------
    cfg : SceneConfig
        The scene; only its structural choices are used (``split.weighting``,
        ``nnvsic.wavelet``, ``nnvsic.n_nodes``, and the arms when ``arms`` is None).
    arms : tuple of ArmModel, optional
        Both arm models; built from ``cfg`` by :func:`modelgen.robots.build_scene` when None.
    method : {"cic", "vdic", "vsic", "nnvsic"}
        The manipulator-level law.

    Attributes
    ----------
    layout : CycleLayout
        Layouts of ``state``, ``params`` and ``diag``.
    method : str
        The manipulator-level law.

    Raises
    ------
    ValueError
        If ``method`` is not one of :data:`modelgen.cycle_layout.METHODS`.
    """

    def __init__(
        self,
        cfg: SceneConfig,
        arms: tuple[ArmModel, ArmModel] | None = None,
        method: str = "nnvsic",
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
        self.method = method
        self._arms = build_scene(cfg) if arms is None else arms
        self.layout: CycleLayout = layout_of(cfg, self._arms)
        self._weighting = cfg.split.weighting
        self._wavelet = cfg.nnvsic.wavelet
        self._n_nodes = cfg.nnvsic.n_nodes
        self._kin = (ToolKinematics(self._arms[0]), ToolKinematics(self._arms[1]))

    def _squeeze(
        self, e: float, de: float, df: float, hold: float, adaptive: _Adaptive, p: _Params
    ) -> _SqueezeLaw:
        """Dispatch to the running method's squeeze-axis law (§6)."""
        if self.method == "cic":
            return _squeeze_cic(e, de, df, adaptive, p)
        if self.method == "vdic":
            return _squeeze_vdic(e, de, df, hold, adaptive, p)
        if self.method == "vsic":
            return _squeeze_vsic(e, de, df, hold, adaptive, p)
        return _squeeze_nnvsic(e, de, df, hold, adaptive, p, self._n_nodes, self._wavelet)

    def step(
        self,
        q1: npt.ArrayLike,
        q2: npt.ArrayLike,
        F1: npt.ArrayLike,
        F2: npt.ArrayLike,
        xod: npt.ArrayLike,
        dxod: npt.ArrayLike,
        ddxod: npt.ArrayLike,
        state: npt.ArrayLike,
        params: npt.ArrayLike,
    ) -> tuple[Array, Array, Array, Array]:
        """Run one control cycle; the inputs are not modified.

        Parameters
        ----------
        q1, q2 : array_like, shapes (n1,), (n2,)
            Measured joint coordinates of arm 1 and 2 (rad | m).
        F1, F2 : array_like, shape (6,)
            Wrench [f; τ] robot i exerts on the object, {W}, at its tool point (N; N·m).
        xod, dxod, ddxod : array_like, shape (6,)
            Desired object pose [p; rpy] in {W} (m; rad) and its first and second time
            derivatives, component by component.
        state : array_like, shape (layout.state.size,)
            Controller state (layout ``self.layout.state``).
        params : array_like, shape (layout.params.size,)
            Every gain and bound (layout ``self.layout.params``), read at each call.

        Returns
        -------
        q_cmd1, q_cmd2 : ndarray, shapes (n1,), (n2,)
            Joint commands, inside [q_lo_i, q_hi_i].
        state_next : ndarray, shape (layout.state.size,)
            The state after this cycle; blocks the method does not use are copied through.
        diag : ndarray, shape (layout.diag.size,)
            Diagnostics (layout ``self.layout.diag``).

        Raises
        ------
        ValueError
            If an argument has the wrong number of entries.
        """
        lay = self.layout
        qs = (_as_input("q1", q1, lay.n1), _as_input("q2", q2, lay.n2))
        Fs = (_as_input("F1", F1, 6), _as_input("F2", F2, 6))
        x_d, dx_d, ddx_d = (_as_input(n, v, 6) for n, v in
                            (("xod", xod), ("dxod", dxod), ("ddxod", ddxod)))
        s = _as_input("state", state, lay.state.size)
        p = _Params(lay, _as_input("params", params, lay.params.size))
        st = lay.state

        # 1. Kinematics.
        fk = (self._kin[0](qs[0]), self._kin[1](qs[1]))
        p_T = (fk[0][0], fk[1][0])

        # 2. Force decomposition.
        split = _decompose_forces(p_T[0], p_T[1], Fs[0], Fs[1], ddx_d, p, self._weighting)

        # 3. Object-level HIC.
        x_om, dx_om = _hic_step(s[st.slice("x_om")], s[st.slice("dx_om")], split.f_e,
                                x_d, dx_d, ddx_d, p)

        # 4. Tool references.
        R_o, p_id, R_id = _tool_references(x_om, p)

        # 5. Manipulator-level errors.
        df, f_I, contact = _manipulator_errors(R_o, split.fI, Fs[0], Fs[1], p)

        # 6. Manipulator-level laws, 7. commanded poses, 8. joint commands, arm by arm.
        M, B, K_t = _impedance(self.method, p)
        state_next = s.copy()
        state_next[st.slice("x_om")] = x_om
        state_next[st.slice("dx_om")] = dx_om
        diag: dict[str, npt.ArrayLike] = {
            "f_I": f_I, "f_e": split.f_e, "fI": split.fI, "fM": split.fM,
            "Fnet": split.Fnet, "x_om": x_om,
        }
        q_cmd = []
        for i in range(2):
            k = str(i + 1)
            e = s[st.slice("e" + k)]
            de = s[st.slice("de" + k)]
            adaptive = _Adaptive(theta=s[st.slice("theta" + k)].copy(),
                                 phi=float(s[st.offsets["phi" + k]]),
                                 k=float(s[st.offsets["k" + k]]))
            hold = _hold(self.method, contact[i], p)
            edd = _tangential_accel(e, de, df[i], M, B, K_t)
            law = self._squeeze(float(e[1]), float(de[1]), float(df[i][1]), hold, adaptive, p)
            edd[1] = law.edd
            e_next, de_next = _integrate_offset(e, de, edd, p)

            state_next[st.slice("e" + k)] = e_next
            state_next[st.slice("de" + k)] = de_next
            state_next[st.slice("theta" + k)] = law.adaptive.theta
            state_next[st.offsets["phi" + k]] = law.adaptive.phi
            state_next[st.offsets["k" + k]] = law.adaptive.k

            p_cmd = _commanded_point(p_id[i], R_o, SIGMA[i], e_next)
            _, R_T, J = fk[i]
            q_cmd.append(_ik_step(qs[i], p_T[i], R_T, J, p_cmd, R_id[i],
                                  p.v(f"arm{k}_q_rest"), p.v("ik_q_lo" + k), p.v("ik_q_hi" + k), p))
            diag.update({
                "K" + k: law.K, "Fhat" + k: law.Fhat, "lyap" + k: law.margin,
                "e" + k: e_next, "df" + k: df[i],
                "contact" + k: contact[i], "p_T" + k: p_T[i], "p_cmd" + k: p_cmd,
            })
        return q_cmd[0], q_cmd[1], state_next, lay.diag.pack(diag)


def ik_command(cycle: ReferenceCycle, arm_index: int, q: npt.ArrayLike, p_cmd: npt.ArrayLike,
               rot_cmd: npt.ArrayLike, params: npt.ArrayLike) -> Array:
    """The joint-command step of §8 alone, for arm ``arm_index`` (1 or 2).

    The runtime's retreat uses it (docs/runtime.md); the generated ``nnvsic_ik_arm<i>`` is
    its compiled twin.

    Parameters
    ----------
    cycle
        The reference cycle of the scene (its arm kinematics and layout).
    arm_index
        1 or 2.
    q
        Measured joints (n,).
    p_cmd, rot_cmd
        Commanded tool point (3,) and orientation (3, 3) in {W}.
    params
        The cycle's params vector.

    Returns
    -------
    ndarray, shape (n,)
        q_cmd.
    """
    lay = cycle.layout
    n = lay.n1 if arm_index == 1 else lay.n2
    qa = _as_input("q", q, n)
    p = _Params(lay, _as_input("params", params, lay.params.size))
    p_t, r_t, jac = cycle._kin[arm_index - 1](qa)
    return _ik_step(qa, p_t, r_t, jac, _as_input("p_cmd", p_cmd, 3),
                    np.asarray(rot_cmd, dtype=float).reshape(3, 3), p.v(f"arm{arm_index}_q_rest"),
                    p.v(f"ik_q_lo{arm_index}"), p.v(f"ik_q_hi{arm_index}"), p)
