"""CasADi SX grasp matrix, weighted pseudo-inverse and motion/internal force split (Eq. 1–14).

Frames and units: every vector is in the world frame {W}. A wrench is [f; τ] (N; N·m);
F_i ∈ R⁶ is the wrench robot i exerts on the object at its tool point T_i, and
l_i = p_Ti − p_O (m) is the lever arm from the object centre O to T_i.

    G_i  = [[I₃, 0], [skew(l_i), I₃]]         (6 × 6, maps F_i at T_i to its wrench at O)
    G    = [G₁ G₂]                              (6 × 12), F_net = G F, F = [F₁; F₂]
    G†   = A Gᵀ (G A Gᵀ)⁻¹                      (12 × 6, Eq. 10–11)
    f_M  = G† G F,   f_I = (I₁₂ − G† G) F       (Eq. 12–13)

Weighting ``"paper"``: A = blockdiag(Δ, Δ), Δ = [[0, I₃], [I₃, 0]]. Then G A Gᵀ = 2Δ for every
l_i and Δ⁻¹ = Δ, so G† = ½ A Gᵀ Δ = ½ [[I, 0], [−skew(l_i), I]] stacked over i (closed form).
Weighting ``"moore_penrose"``: A = I₁₂, G† = Gᵀ (G Gᵀ)⁻¹ with (G Gᵀ)⁻¹ formed by a 3 × 3
block (Schur complement) inverse.
"""

from __future__ import annotations

import casadi

__all__ = [
    "WEIGHTINGS",
    "build_grasp_split",
    "external_wrench_expr",
    "grasp_exprs",
    "grasp_matrix_expr",
    "grasp_pinv_expr",
    "skew_expr",
]

WEIGHTINGS: tuple[str, ...] = ("paper", "moore_penrose")
"""Weightings A of the pseudo-inverse: the paper's blockdiag(Δ, Δ) or the identity."""

_DELTA = casadi.DM(casadi.Sparsity.triplet(6, 6, [3, 4, 5, 0, 1, 2], [0, 1, 2, 3, 4, 5]), 1.0)
"""Δ = [[0, I₃], [I₃, 0]] with structural zeros, so products with it add no SX nodes."""


def _check_weighting(weighting: str) -> None:
    """Refuse an unknown weighting with a one-line message."""
    if weighting not in WEIGHTINGS:
        raise ValueError(f"weighting: expected one of {WEIGHTINGS}, got {weighting!r}")


def _check_shape(name: str, value: casadi.SX, rows: int) -> None:
    """Refuse an expression that is not a column of ``rows`` entries."""
    if value.shape != (rows, 1):
        raise ValueError(f"{name}: expected shape ({rows}, 1), got {value.shape}")


def skew_expr(v: casadi.SX) -> casadi.SX:
    """Return the cross-product matrix S of v, so that S w = v × w.

    Parameters
    ----------
    v : casadi.SX, shape (3, 1)
        Vector (any unit).

    Returns
    -------
    casadi.SX, shape (3, 3)
        [[0, −v_z, v_y], [v_z, 0, −v_x], [−v_y, v_x, 0]], with structural zeros on the diagonal.

    """
    _check_shape("v", v, 3)
    s = casadi.SX(3, 3)
    s[0, 1] = -v[2]
    s[0, 2] = v[1]
    s[1, 0] = v[2]
    s[1, 2] = -v[0]
    s[2, 0] = -v[1]
    s[2, 1] = v[0]
    return s


def grasp_matrix_expr(l1: casadi.SX, l2: casadi.SX) -> casadi.SX:
    """Return the grasp matrix G = [G₁ G₂] of a two-arm grasp.

    Parameters
    ----------
    l1, l2 : casadi.SX, shape (3, 1)
        Lever arms l_i = p_Ti − p_O in {W} (m).

    Returns
    -------
    casadi.SX, shape (6, 12)
        G with G_i = [[I₃, 0], [skew(l_i), I₃]]; G F is the net wrench at O in {W}.

    """
    eye3 = casadi.SX.eye(3)
    blocks = []
    for name, lever in (("l1", l1), ("l2", l2)):
        _check_shape(name, lever, 3)
        blocks.append(
            casadi.vertcat(
                casadi.horzcat(eye3, casadi.SX(3, 3)),
                casadi.horzcat(skew_expr(lever), eye3),
            )
        )
    return casadi.horzcat(*blocks)


def _inv3(m: casadi.SX) -> casadi.SX:
    """Invert a 3 × 3 SX matrix by its adjugate (cheap and branch-free)."""
    cof = casadi.SX(3, 3)
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != i]
            c = [k for k in range(3) if k != j]
            minor = m[r[0], c[0]] * m[r[1], c[1]] - m[r[0], c[1]] * m[r[1], c[0]]
            cof[i, j] = minor if (i + j) % 2 == 0 else -minor
    det = m[0, 0] * cof[0, 0] + m[0, 1] * cof[0, 1] + m[0, 2] * cof[0, 2]
    return cof.T / det


def _inv6_blocks(m: casadi.SX) -> casadi.SX:
    """Invert a 6 × 6 SX matrix by 3 × 3 blocks (Schur complement of the top-left block)."""
    a11, a12 = m[:3, :3], m[:3, 3:]
    a21, a22 = m[3:, :3], m[3:, 3:]
    a11_inv = _inv3(a11)
    schur_inv = _inv3(a22 - casadi.mtimes([a21, a11_inv, a12]))
    top_right = -casadi.mtimes([a11_inv, a12, schur_inv])
    bottom_left = -casadi.mtimes([schur_inv, a21, a11_inv])
    top_left = a11_inv - casadi.mtimes([top_right, a21, a11_inv])
    return casadi.vertcat(
        casadi.horzcat(top_left, top_right), casadi.horzcat(bottom_left, schur_inv)
    )


def grasp_pinv_expr(G: casadi.SX, weighting: str = "paper") -> casadi.SX:
    """Return the weighted pseudo-inverse G† = A Gᵀ (G A Gᵀ)⁻¹ of a grasp matrix.

    Parameters
    ----------
    G : casadi.SX, shape (6, 12)
        Grasp matrix of :func:`grasp_matrix_expr` (the ``"paper"`` closed form relies on its
        structure).
    weighting : {"paper", "moore_penrose"}
        ``"paper"``: A = blockdiag(Δ, Δ), closed form G† = ½ A Gᵀ Δ (since G A Gᵀ = 2Δ,
        Δ⁻¹ = Δ). ``"moore_penrose"``: A = I₁₂, (G Gᵀ)⁻¹ by a 3 × 3 block inverse.

    Returns
    -------
    casadi.SX, shape (12, 6)
        G†, with G G† = I₆. Maps a wrench at O (N, N·m) to the two tool wrenches.

    """
    _check_weighting(weighting)
    if G.shape != (6, 12):
        raise ValueError(f"G: expected shape (6, 12), got {G.shape}")
    if weighting == "paper":
        a_gt = casadi.vertcat(casadi.mtimes(_DELTA, G[:, :6].T), casadi.mtimes(_DELTA, G[:, 6:].T))
        return 0.5 * casadi.mtimes(a_gt, _DELTA)
    return casadi.mtimes(G.T, _inv6_blocks(casadi.mtimes(G, G.T)))


def grasp_exprs(
    l1: casadi.SX,
    l2: casadi.SX,
    F1: casadi.SX,
    F2: casadi.SX,
    weighting: str = "paper",
) -> dict[str, casadi.SX]:
    """Build the grasp matrix, its pseudo-inverse and the force split as SX expressions.

    Parameters
    ----------
    l1, l2 : casadi.SX, shape (3, 1)
        Lever arms l_i = p_Ti − p_O in {W} (m).
    F1, F2 : casadi.SX, shape (6, 1)
        Wrenches [f; τ] (N; N·m) that robot 1 and 2 exert on the object, in {W} at T_i.
    weighting : {"paper", "moore_penrose"}
        Weighting A of the pseudo-inverse (see :func:`grasp_pinv_expr`).

    Returns
    -------
    dict of str to casadi.SX
        ``"G"`` (6 × 12), ``"Gpinv"`` (12 × 6), ``"fM"`` = G†G F (12 × 1, motion-inducing
        part), ``"fI"`` = (I − G†G) F (12 × 1, internal part), ``"Fnet"`` = G F (6 × 1, net
        wrench on the object at O in {W}); fM and fI stack [arm 1; arm 2] like F.

    """
    _check_weighting(weighting)
    _check_shape("F1", F1, 6)
    _check_shape("F2", F2, 6)
    g = grasp_matrix_expr(l1, l2)
    g_pinv = grasp_pinv_expr(g, weighting)
    forces = casadi.vertcat(F1, F2)
    f_net = casadi.mtimes(g, forces)
    f_motion = casadi.mtimes(g_pinv, f_net)
    f_internal = forces - f_motion
    return {"G": g, "Gpinv": g_pinv, "fM": f_motion, "fI": f_internal, "Fnet": f_net}


def build_grasp_split(weighting: str = "paper") -> casadi.Function:
    """Build the CasADi function ``nnvsic_grasp_split``: (l1, l2, F1, F2) → (G, G†, fM, fI, Fnet).

    Parameters
    ----------
    weighting : {"paper", "moore_penrose"}
        Weighting A of the pseudo-inverse (see :func:`grasp_pinv_expr`).

    Returns
    -------
    casadi.Function
        Inputs ``l1``, ``l2`` (3 × 1, m, {W}), ``F1``, ``F2`` (6 × 1, N and N·m, {W}, on the
        object at T_i); outputs ``G`` (6 × 12), ``Gpinv`` (12 × 6), ``fM`` (12 × 1),
        ``fI`` (12 × 1), ``Fnet`` (6 × 1), as in :func:`grasp_exprs`, all dense (the
        structural zeros of G and of the closed-form G† are stored as zeros).

    """
    _check_weighting(weighting)
    l1 = casadi.SX.sym("l1", 3)
    l2 = casadi.SX.sym("l2", 3)
    f1 = casadi.SX.sym("F1", 6)
    f2 = casadi.SX.sym("F2", 6)
    out = grasp_exprs(l1, l2, f1, f2, weighting)
    names_out = ["G", "Gpinv", "fM", "fI", "Fnet"]
    # Dense outputs: the C signature (column-major full matrices) is the same for both
    # weightings; common subexpressions are merged once here.
    outputs = casadi.cse([casadi.densify(out[name]) for name in names_out])
    return casadi.Function(
        "nnvsic_grasp_split", [l1, l2, f1, f2], outputs, ["l1", "l2", "F1", "F2"], names_out
    )


def external_wrench_expr(
    Fnet: casadi.SX,
    mass: float | casadi.SX,
    gravity: float | casadi.SX = 9.81,
    accel: casadi.SX | None = None,
) -> casadi.SX:
    """Return the external wrench on the object, f_e = −F_net − F_G (+ m [ẍ_o; 0]).

    From the object's balance m [ẍ_o; 0] = F_net + F_G + f_e, with the rotational inertia
    neglected and the object's centre of mass at O.

    Parameters
    ----------
    Fnet : casadi.SX, shape (6, 1)
        Net wrench G F of the two arms on the object at O, in {W} (N; N·m).
    mass : float or casadi.SX
        Estimated object mass m (kg).
    gravity : float or casadi.SX
        Gravitational acceleration g (m/s²), along −z of {W}.
    accel : casadi.SX, shape (3, 1), optional
        Object acceleration ẍ_o (m/s², {W}); when given, m ẍ_o is added ("include m ẍ_o").

    Returns
    -------
    casadi.SX, shape (6, 1)
        f_e in {W} at O (N; N·m), with F_G = [0, 0, −m g, 0, 0, 0].

    """
    if not isinstance(Fnet, casadi.MX):
        Fnet = casadi.SX(Fnet)
    _check_shape("Fnet", Fnet, 6)
    f_gravity = casadi.vertcat(0, 0, -mass * gravity, 0, 0, 0)
    f_ext = -Fnet - f_gravity
    if accel is not None:
        if not isinstance(accel, casadi.MX):
            accel = casadi.SX(accel)
        _check_shape("accel", accel, 3)
        f_ext = f_ext + casadi.vertcat(mass * accel, 0, 0, 0)
    return f_ext
