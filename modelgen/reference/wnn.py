"""Numpy reference of the wavelet neural network F̂(X | ϑ) (paper Eq. 15–18) with a sympy-derived Γϑ.

Independent of CasADi and of :mod:`modelgen.symbolic`. The network maps the normalised input
X ∈ R^N (dimensionless) to the force term F̂ (N):

    z_kj = (X_j − c_kj) / b_kj,   Φ_kj = φ(z_kj),   Ψ_k = Π_j Φ_kj,   F̂ = Σ_k W_k Ψ_k.

Parameter vector ϑ = [c (n·N), b (n·N), W (n)], c and b stored node by node
(``theta[k*N + j]`` = c_kj, ``theta[n*N + k*N + j]`` = b_kj, ``theta[2*n*N + k]`` = W_k).

The gradient is the closed form

    ∂F̂/∂c_kj = W_k · (Π_{i≠j} Φ_ki) · φ'(z_kj) · (−1/b_kj)
    ∂F̂/∂b_kj = W_k · (Π_{i≠j} Φ_ki) · φ'(z_kj) · (−z_kj/b_kj)
    ∂F̂/∂W_k  = Ψ_k

with φ' obtained by ``sympy.diff`` of the registered wavelet and the products of the other
factors formed from prefix and suffix products (never by dividing Ψ_k by Φ_kj, which can be 0).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
import numpy.typing as npt
import sympy

__all__ = [
    "WAVELETS",
    "available_wavelets",
    "default_theta0",
    "pack_theta",
    "register_wavelet",
    "theta_size",
    "unpack_theta",
    "wavelet_functions",
    "wnn_eval",
]

FloatArray = npt.NDArray[np.float64]
SympyWavelet = Callable[[sympy.Symbol], sympy.Expr]
"""Builds the sympy expression of φ(z) from the symbol z."""
NumpyUfunc = Callable[[FloatArray], FloatArray]


def _mexican_hat(z: sympy.Symbol) -> sympy.Expr:
    """Return the Mexican hat φ(z) = (1 − z²) exp(−z²/2)."""
    return (1 - z**2) * sympy.exp(-(z**2) / 2)


def _morlet(z: sympy.Symbol) -> sympy.Expr:
    """Return the real Morlet wavelet φ(z) = cos(1.75 z) exp(−z²/2)."""
    return sympy.cos(sympy.Rational(7, 4) * z) * sympy.exp(-(z**2) / 2)


WAVELETS: dict[str, SympyWavelet] = {
    "mexican_hat": _mexican_hat,
    "morlet": _morlet,
}
"""Registry of mother wavelets: name → sympy builder of φ(z). ``"mexican_hat"`` is the default."""


def available_wavelets() -> tuple[str, ...]:
    """Return the names of the registered wavelets, sorted.

    Returns
    -------
    tuple of str
        Keys of :data:`WAVELETS`.

    """
    return tuple(sorted(WAVELETS))


def register_wavelet(name: str, builder: SympyWavelet) -> None:
    """Add a mother wavelet to the registry.

    Parameters
    ----------
    name : str
        New wavelet name; an existing name is refused so that cached derivatives stay valid.
    builder : callable
        ``builder(z) -> sympy.Expr``, φ as an expression of the sympy symbol z.

    Raises
    ------
    ValueError
        If ``name`` is already registered.

    """
    if name in WAVELETS:
        raise ValueError(f"wavelet {name!r} is already registered")
    WAVELETS[name] = builder


def _broadcasting(fn: Callable[..., object]) -> NumpyUfunc:
    """Wrap a lambdified function so that a constant expression still returns an array of z."""

    def wrapped(z: FloatArray) -> FloatArray:
        z_arr = np.asarray(z, dtype=np.float64)
        return np.broadcast_to(np.asarray(fn(z_arr), dtype=np.float64), z_arr.shape).copy()

    return wrapped


@cache
def wavelet_functions(name: str) -> tuple[sympy.Expr, sympy.Expr, NumpyUfunc, NumpyUfunc]:
    """Return φ, φ' = dφ/dz (sympy, in the symbol ``z``) and their numpy versions, cached.

    Parameters
    ----------
    name : str
        Wavelet name in :data:`WAVELETS`.

    Returns
    -------
    phi_expr, dphi_expr : sympy.Expr
        φ(z) and its derivative from ``sympy.diff``.
    phi, dphi : callable
        Elementwise numpy functions (from ``sympy.lambdify``) of an array z, same shape out.

    Raises
    ------
    ValueError
        If the wavelet is unknown.

    """
    if name not in WAVELETS:
        known = ", ".join(available_wavelets())
        raise ValueError(f"wavelet: unknown name {name!r} (known: {known})")
    z = sympy.Symbol("z", real=True)
    phi_expr = WAVELETS[name](z)
    dphi_expr = sympy.diff(phi_expr, z)
    phi = _broadcasting(sympy.lambdify(z, phi_expr, modules="numpy"))
    dphi = _broadcasting(sympy.lambdify(z, dphi_expr, modules="numpy"))
    return phi_expr, dphi_expr, phi, dphi


def _check_sizes(n_nodes: int, n_inputs: int) -> tuple[int, int]:
    """Refuse non-positive node or input counts; return them as ints."""
    if int(n_nodes) != n_nodes or n_nodes < 1:
        raise ValueError(f"n_nodes: expected a positive integer, got {n_nodes!r}")
    if int(n_inputs) != n_inputs or n_inputs < 1:
        raise ValueError(f"n_inputs: expected a positive integer, got {n_inputs!r}")
    return int(n_nodes), int(n_inputs)


def theta_size(n_nodes: int = 8, n_inputs: int = 2) -> int:
    """Return the length n(2N + 1) of the parameter vector ϑ = [c, b, W].

    Parameters
    ----------
    n_nodes : int
        Number of hidden nodes n.
    n_inputs : int
        Number of inputs N.

    Returns
    -------
    int
        ``n_nodes * (2 * n_inputs + 1)`` (40 for n = 8, N = 2).

    """
    n, m = _check_sizes(n_nodes, n_inputs)
    return n * (2 * m + 1)


def _as_vector(name: str, value: npt.ArrayLike, length: int) -> FloatArray:
    """Return ``value`` as a float vector of ``length`` entries, or raise a one-line ValueError."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.reshape(-1)
    if arr.shape != (length,):
        raise ValueError(f"{name}: expected {length} entries, got shape {np.shape(value)}")
    return arr


def unpack_theta(
    theta: npt.ArrayLike, n_nodes: int = 8, n_inputs: int = 2
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Split ϑ into centres, widths and weights.

    Parameters
    ----------
    theta : array_like, shape (n(2N+1),)
        Parameters [c, b, W], c and b node by node.
    n_nodes : int
        Number of hidden nodes n.
    n_inputs : int
        Number of inputs N.

    Returns
    -------
    c : ndarray, shape (n, N)
        Centres, ``c[k, j]`` = ``theta[k*N + j]`` (dimensionless, like X).
    b : ndarray, shape (n, N)
        Widths, ``b[k, j]`` = ``theta[n*N + k*N + j]`` (dimensionless).
    W : ndarray, shape (n,)
        Output weights, ``W[k]`` = ``theta[2*n*N + k]`` (unit of F̂, N).

    Raises
    ------
    ValueError
        If ``theta`` does not have n(2N+1) entries.

    """
    n, m = _check_sizes(n_nodes, n_inputs)
    th = _as_vector("theta", theta, theta_size(n, m))
    c = th[: n * m].reshape(n, m).copy()
    b = th[n * m : 2 * n * m].reshape(n, m).copy()
    w = th[2 * n * m :].copy()
    return c, b, w


def pack_theta(c: npt.ArrayLike, b: npt.ArrayLike, W: npt.ArrayLike) -> FloatArray:
    """Join centres, widths and weights into ϑ = [c, b, W] (c and b node by node).

    Parameters
    ----------
    c : array_like, shape (n, N)
        Centres (dimensionless).
    b : array_like, shape (n, N)
        Widths (dimensionless).
    W : array_like, shape (n,)
        Output weights (unit of F̂, N).

    Returns
    -------
    ndarray, shape (n(2N+1),)
        The parameter vector; inverse of :func:`unpack_theta`.

    Raises
    ------
    ValueError
        If the shapes do not agree.

    """
    c_arr = np.asarray(c, dtype=np.float64)
    if c_arr.ndim != 2 or c_arr.size == 0:
        raise ValueError(f"c: expected a non-empty (n, N) array, got shape {c_arr.shape}")
    n, m = c_arr.shape
    b_arr = np.asarray(b, dtype=np.float64)
    if b_arr.shape != (n, m):
        raise ValueError(f"b: expected shape {(n, m)} like c, got {b_arr.shape}")
    w_arr = _as_vector("W", W, n)
    return np.concatenate([c_arr.reshape(-1), b_arr.reshape(-1), w_arr])


def default_theta0(
    n_nodes: int = 8,
    n_inputs: int = 2,
    w0: float = 10.0,
    b0: float = 1.0,
    c_span: float = 1.0,
) -> FloatArray:
    """Return the initial parameter vector ϑ(0).

    Layout: node k has the same centre on every input,
    ``c[k, j] = -c_span + 2 * c_span * k / (n - 1)`` (``numpy.linspace(-c_span, c_span, n)``;
    centre 0 when n = 1), so the centres are spread evenly over [−c_span, c_span] on each input
    axis and lie on the diagonal X_1 = … = X_N of the input box; every width is ``b0`` and every
    weight is ``w0`` (paper Table 2: Ŵ(0) = 10).

    Parameters
    ----------
    n_nodes : int
        Number of hidden nodes n.
    n_inputs : int
        Number of inputs N.
    w0 : float
        Initial output weight (unit of F̂, N).
    b0 : float
        Initial width (dimensionless); must not be 0.
    c_span : float
        Half range of the centres (dimensionless, in the normalised input); must be ≥ 0.

    Returns
    -------
    ndarray, shape (n(2N+1),)
        ϑ(0) = [c, b, W] in the layout of :func:`pack_theta`.

    Raises
    ------
    ValueError
        If ``b0`` is 0 or ``c_span`` is negative or a value is not finite.

    """
    n, m = _check_sizes(n_nodes, n_inputs)
    if not np.isfinite(b0) or b0 == 0.0:
        raise ValueError(f"b0: expected a finite non-zero width, got {b0!r}")
    if not np.isfinite(c_span) or c_span < 0.0:
        raise ValueError(f"c_span: expected a finite non-negative half range, got {c_span!r}")
    if not np.isfinite(w0):
        raise ValueError(f"w0: expected a finite weight, got {w0!r}")
    centres = np.linspace(-c_span, c_span, n) if n > 1 else np.zeros(1)
    c = np.repeat(centres[:, None], m, axis=1)
    b = np.full((n, m), float(b0))
    w = np.full(n, float(w0))
    return pack_theta(c, b, w)


def wnn_eval(
    X: npt.ArrayLike,
    theta: npt.ArrayLike,
    n_nodes: int = 8,
    n_inputs: int = 2,
    wavelet: str = "mexican_hat",
) -> tuple[float, FloatArray]:
    """Evaluate the network output F̂ and its gradient Γϑ = ∂F̂/∂ϑ.

    Parameters
    ----------
    X : array_like, shape (N,)
        Normalised input (dimensionless), e.g. [e/e_s, Δf/f_s].
    theta : array_like, shape (n(2N+1),)
        Parameters [c, b, W], c and b node by node; no width may be 0.
    n_nodes : int
        Number of hidden nodes n.
    n_inputs : int
        Number of inputs N.
    wavelet : str
        Name of the mother wavelet in :data:`WAVELETS`.

    Returns
    -------
    F : float
        F̂(X | ϑ), in the unit of W (N).
    Gamma : ndarray, shape (n(2N+1),)
        ∂F̂/∂ϑ in the layout of theta: [∂F̂/∂c (node by node), ∂F̂/∂b (node by node), Ψ].

    Raises
    ------
    ValueError
        If ``X`` or ``theta`` has the wrong number of entries or the wavelet is unknown.

    """
    n, m = _check_sizes(n_nodes, n_inputs)
    _, _, phi, dphi = wavelet_functions(wavelet)
    x = _as_vector("X", X, m)
    c, b, w = unpack_theta(theta, n, m)

    z = (x[None, :] - c) / b  # (n, N)
    phis = phi(z)
    dphis = dphi(z)
    ones = np.ones((n, 1))
    # Π_{i<j} Φ_ki and Π_{i>j} Φ_ki, without dividing by Φ_kj (which may be 0).
    prefix = np.cumprod(np.hstack([ones, phis[:, :-1]]), axis=1)
    suffix = np.cumprod(np.hstack([ones, phis[:, :0:-1]]), axis=1)[:, ::-1]
    others = prefix * suffix  # (n, N)
    psi = prefix[:, -1] * phis[:, -1]  # (n,)

    common = w[:, None] * others * dphis
    d_c = -common / b
    d_b = -common * z / b
    gamma = np.concatenate([d_c.reshape(-1), d_b.reshape(-1), psi])
    f_hat = float(np.dot(w, psi))
    return f_hat, gamma
