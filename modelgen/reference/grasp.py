"""Numpy reference of the grasp matrix, its weighted pseudo-inverse and the force split (Eq. 1–14).

Independent of CasADi. Frames and units: every vector is in the world frame {W}; a wrench is
[f; τ] (N; N·m); F_i is the wrench robot i exerts on the object at its tool point T_i and
l_i = p_Ti − p_O (m). G_i = [[I₃, 0], [skew(l_i), I₃]], G = [G₁ G₂] (6 × 12),
G† = A Gᵀ (G A Gᵀ)⁻¹ solved in general with ``numpy.linalg.solve`` (no closed form), with
A = blockdiag(Δ, Δ), Δ = [[0, I₃], [I₃, 0]] (``"paper"``) or A = I₁₂ (``"moore_penrose"``);
f_M = G†G F, f_I = (I₁₂ − G†G) F, F_net = G F.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = [
    "DELTA",
    "WEIGHTINGS",
    "external_wrench",
    "grasp_matrix",
    "grasp_pinv",
    "grasp_split",
    "skew",
    "weighting_matrix",
]

FloatArray = npt.NDArray[np.float64]

WEIGHTINGS: tuple[str, ...] = ("paper", "moore_penrose")
"""Weightings A of the pseudo-inverse: the paper's blockdiag(Δ, Δ) or the identity."""

DELTA: FloatArray = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
"""Δ = [[0, I₃], [I₃, 0]] (6 × 6), the swap of force and torque."""


def _as_vector(name: str, value: npt.ArrayLike, length: int) -> FloatArray:
    """Return ``value`` as a float vector of ``length`` entries, or raise a one-line ValueError."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.reshape(-1)
    if arr.shape != (length,):
        raise ValueError(f"{name}: expected {length} entries, got shape {np.shape(value)}")
    return arr


def skew(v: npt.ArrayLike) -> FloatArray:
    """Return the cross-product matrix S of v, so that S w = v × w.

    Parameters
    ----------
    v : array_like, shape (3,)
        Vector (any unit).

    Returns
    -------
    ndarray, shape (3, 3)
        [[0, −v_z, v_y], [v_z, 0, −v_x], [−v_y, v_x, 0]].

    """
    x, y, z = _as_vector("v", v, 3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def grasp_matrix(l1: npt.ArrayLike, l2: npt.ArrayLike) -> FloatArray:
    """Return the grasp matrix G = [G₁ G₂].

    Parameters
    ----------
    l1, l2 : array_like, shape (3,)
        Lever arms l_i = p_Ti − p_O in {W} (m).

    Returns
    -------
    ndarray, shape (6, 12)
        G with G_i = [[I₃, 0], [skew(l_i), I₃]]; G F is the net wrench at O in {W}.

    """
    blocks = []
    for name, lever in (("l1", l1), ("l2", l2)):
        arm = _as_vector(name, lever, 3)
        blocks.append(np.block([[np.eye(3), np.zeros((3, 3))], [skew(arm), np.eye(3)]]))
    return np.hstack(blocks)


def weighting_matrix(weighting: str = "paper") -> FloatArray:
    """Return the weighting A of the pseudo-inverse.

    Parameters
    ----------
    weighting : {"paper", "moore_penrose"}
        ``"paper"``: A = blockdiag(Δ, Δ); ``"moore_penrose"``: A = I₁₂.

    Returns
    -------
    ndarray, shape (12, 12)
        A.

    Raises
    ------
    ValueError
        If the weighting is unknown.

    """
    if weighting not in WEIGHTINGS:
        raise ValueError(f"weighting: expected one of {WEIGHTINGS}, got {weighting!r}")
    if weighting == "paper":
        return np.block([[DELTA, np.zeros((6, 6))], [np.zeros((6, 6)), DELTA]])
    return np.eye(12)


def grasp_pinv(G: npt.ArrayLike, weighting: str = "paper") -> FloatArray:
    """Return the weighted pseudo-inverse G† = A Gᵀ (G A Gᵀ)⁻¹ by a general linear solve.

    Parameters
    ----------
    G : array_like, shape (6, 12)
        Grasp matrix.
    weighting : {"paper", "moore_penrose"}
        Weighting A (see :func:`weighting_matrix`).

    Returns
    -------
    ndarray, shape (12, 6)
        G†, with G G† = I₆; computed as (solve((G A Gᵀ)ᵀ, G Aᵀ))ᵀ.

    Raises
    ------
    ValueError
        If ``G`` is not 6 × 12 or the weighting is unknown.

    """
    g = np.asarray(G, dtype=np.float64)
    if g.shape != (6, 12):
        raise ValueError(f"G: expected shape (6, 12), got {g.shape}")
    a = weighting_matrix(weighting)
    m = g @ a @ g.T
    return np.asarray(np.linalg.solve(m.T, g @ a.T).T, dtype=np.float64)


def grasp_split(
    l1: npt.ArrayLike,
    l2: npt.ArrayLike,
    F1: npt.ArrayLike,
    F2: npt.ArrayLike,
    weighting: str = "paper",
) -> dict[str, FloatArray]:
    """Split the two arms' wrenches into motion-inducing and internal parts.

    Parameters
    ----------
    l1, l2 : array_like, shape (3,)
        Lever arms l_i = p_Ti − p_O in {W} (m).
    F1, F2 : array_like, shape (6,)
        Wrenches [f; τ] (N; N·m) that robot 1 and 2 exert on the object, in {W} at T_i.
    weighting : {"paper", "moore_penrose"}
        Weighting A of the pseudo-inverse.

    Returns
    -------
    dict of str to ndarray
        ``"G"`` (6, 12), ``"Gpinv"`` (12, 6), ``"fM"`` = G†G F (12,), ``"fI"`` = (I − G†G) F
        (12,), ``"Fnet"`` = G F (6,), with F = [F1; F2] and fM, fI stacked the same way.

    Raises
    ------
    ValueError
        If an argument has the wrong number of entries or the weighting is unknown.

    """
    g = grasp_matrix(l1, l2)
    g_pinv = grasp_pinv(g, weighting)
    forces = np.concatenate([_as_vector("F1", F1, 6), _as_vector("F2", F2, 6)])
    projector = g_pinv @ g
    f_motion = projector @ forces
    f_internal = (np.eye(12) - projector) @ forces
    return {"G": g, "Gpinv": g_pinv, "fM": f_motion, "fI": f_internal, "Fnet": g @ forces}


def external_wrench(
    Fnet: npt.ArrayLike,
    mass: float,
    gravity: float = 9.81,
    accel: npt.ArrayLike | None = None,
) -> FloatArray:
    """Return the external wrench on the object, f_e = −F_net − F_G (+ m [ẍ_o; 0]).

    Parameters
    ----------
    Fnet : array_like, shape (6,)
        Net wrench G F of the two arms on the object at O, in {W} (N; N·m).
    mass : float
        Estimated object mass m (kg).
    gravity : float
        Gravitational acceleration g (m/s²), along −z of {W}.
    accel : array_like, shape (3,), optional
        Object acceleration ẍ_o (m/s², {W}); when given, m ẍ_o is added.

    Returns
    -------
    ndarray, shape (6,)
        f_e in {W} at O (N; N·m), with F_G = [0, 0, −m g, 0, 0, 0].

    Raises
    ------
    ValueError
        If ``Fnet`` or ``accel`` has the wrong number of entries.

    """
    f_net = _as_vector("Fnet", Fnet, 6)
    f_gravity = np.array([0.0, 0.0, -mass * gravity, 0.0, 0.0, 0.0])
    f_ext = -f_net - f_gravity
    if accel is not None:
        f_ext[:3] += mass * _as_vector("accel", accel, 3)
    return f_ext
