"""CasADi SX wavelet neural network F̂(X | ϑ) of the NNVSIC (paper Eq. 15–18) and its gradient Γϑ.

The network maps the normalised input X ∈ R^N (N = 2: X = [e/e_s, Δf/f_s], dimensionless) to
the impedance force term F̂ (N, the unit of Δf):

    z_kj   = (X_j − c_kj) / b_kj
    Φ_kj   = φ(z_kj)                  (Eq. 15–16, φ the mother wavelet)
    Ψ_k    = Π_j Φ_kj                 (Eq. 17)
    F̂      = Σ_k W_k Ψ_k              (Eq. 18)

Parameter vector ϑ = [c (n·N), b (n·N), W (n)], length n(2N + 1), with c and b stored node by
node: ``theta[k*N + j]`` is c_kj, ``theta[n*N + k*N + j]`` is b_kj, ``theta[2*n*N + k]`` is W_k.
Γϑ = ∂F̂/∂ϑ is built by CasADi automatic differentiation (one reverse sweep).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi

__all__ = [
    "WAVELETS",
    "available_wavelets",
    "build_wnn",
    "register_wavelet",
    "theta_size",
    "wnn_expr",
]

WaveletBuilder = Callable[[casadi.SX], casadi.SX]
"""Builds φ(z) elementwise from a CasADi expression z (dimensionless in, dimensionless out)."""


def _mexican_hat(z: casadi.SX) -> casadi.SX:
    """Return the Mexican hat φ(z) = (1 − z²) exp(−z²/2) (the paper's Eq. 15 reading)."""
    z2 = z * z
    return (1 - z2) * casadi.exp(-z2 / 2)


def _morlet(z: casadi.SX) -> casadi.SX:
    """Return the real Morlet wavelet φ(z) = cos(1.75 z) exp(−z²/2)."""
    return casadi.cos(1.75 * z) * casadi.exp(-(z * z) / 2)


WAVELETS: dict[str, WaveletBuilder] = {
    "mexican_hat": _mexican_hat,
    "morlet": _morlet,
}
"""Registry of mother wavelets: name → CasADi builder of φ(z). ``"mexican_hat"`` is the default."""


ENVELOPES: dict[str, WaveletBuilder] = {
    "mexican_hat": lambda z: 1 - z * z,
    "morlet": lambda z: casadi.cos(1.75 * z),
}
"""Wavelets of the form φ(z) = g(z) exp(−z²/2), by their factor g.

For these the product layer is built as Ψ_k = Π_j g(z_kj) · exp(−½ Σ_j z_kj²): the same
function with one exponential per node instead of one per node and input (half of the
``exp`` calls of the generated code). Other registered wavelets use the plain product.
"""


def available_wavelets() -> tuple[str, ...]:
    """Return the names of the registered wavelets, sorted.

    Returns
    -------
    tuple of str
        Keys of :data:`WAVELETS`.

    """
    return tuple(sorted(WAVELETS))


def register_wavelet(name: str, builder: WaveletBuilder) -> None:
    """Add a mother wavelet to the registry.

    Parameters
    ----------
    name : str
        New wavelet name; an existing name is refused so that built functions stay consistent.
    builder : callable
        ``builder(z) -> phi`` applied elementwise to a CasADi SX column z (dimensionless).

    Raises
    ------
    ValueError
        If ``name`` is already registered.

    """
    if name in WAVELETS:
        raise ValueError(f"wavelet {name!r} is already registered")
    WAVELETS[name] = builder


def _wavelet(name: str) -> WaveletBuilder:
    """Look a wavelet builder up by name, with a one-line error naming the known ones."""
    try:
        return WAVELETS[name]
    except KeyError:
        known = ", ".join(available_wavelets())
        raise ValueError(f"wavelet: unknown name {name!r} (known: {known})") from None


def _check_sizes(n_nodes: int, n_inputs: int) -> None:
    """Refuse non-positive node or input counts."""
    if int(n_nodes) != n_nodes or n_nodes < 1:
        raise ValueError(f"n_nodes: expected a positive integer, got {n_nodes!r}")
    if int(n_inputs) != n_inputs or n_inputs < 1:
        raise ValueError(f"n_inputs: expected a positive integer, got {n_inputs!r}")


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
    _check_sizes(n_nodes, n_inputs)
    return int(n_nodes) * (2 * int(n_inputs) + 1)


def wnn_expr(
    X: casadi.SX,
    theta: casadi.SX,
    n_nodes: int = 8,
    n_inputs: int = 2,
    wavelet: str = "mexican_hat",
) -> casadi.SX:
    """Build the CasADi expression of the network output F̂(X | ϑ).

    Parameters
    ----------
    X : casadi.SX, shape (N, 1)
        Normalised network input (dimensionless).
    theta : casadi.SX, shape (n(2N+1), 1)
        Parameters [c, b, W]; c and b node by node (``theta[k*N + j]`` = c_kj), W in the unit
        of F̂ (N).
    n_nodes : int
        Number of hidden nodes n.
    n_inputs : int
        Number of inputs N.
    wavelet : str
        Name of the mother wavelet in :data:`WAVELETS`.

    Returns
    -------
    casadi.SX, shape (1, 1)
        F̂ = Σ_k W_k Π_j φ((X_j − c_kj)/b_kj), in the unit of W.

    Raises
    ------
    ValueError
        If a shape does not match ``n_nodes``/``n_inputs`` or the wavelet is unknown.

    """
    phi = _wavelet(wavelet)
    size = theta_size(n_nodes, n_inputs)
    n, m = int(n_nodes), int(n_inputs)
    if X.shape != (m, 1):
        raise ValueError(f"X: expected shape ({m}, 1), got {X.shape}")
    if theta.shape != (size, 1):
        raise ValueError(f"theta: expected shape ({size}, 1), got {theta.shape}")
    c = theta[: n * m]
    b = theta[n * m : 2 * n * m]
    w = theta[2 * n * m :]
    x_rep = casadi.repmat(X, n, 1)  # row k*N + j holds X_j
    z = (x_rep - c) / b  # z_kj at row k*N + j
    envelope = ENVELOPES.get(wavelet)
    f_hat = casadi.SX(0)
    if envelope is not None:  # Ψ_k = Π_j g(z_kj) · exp(−½ Σ_j z_kj²)
        g = envelope(z)
        for k in range(n):
            psi_k = g[k * m]
            z2 = z[k * m] * z[k * m]
            for j in range(1, m):
                psi_k = psi_k * g[k * m + j]
                z2 = z2 + z[k * m + j] * z[k * m + j]
            f_hat = f_hat + w[k] * (psi_k * casadi.exp(-0.5 * z2))
        return f_hat
    phis = phi(z)  # Φ_kj at row k*N + j
    for k in range(n):
        psi_k = phis[k * m]
        for j in range(1, m):
            psi_k = psi_k * phis[k * m + j]
        f_hat = f_hat + w[k] * psi_k
    return f_hat


def build_wnn(n_nodes: int = 8, n_inputs: int = 2, wavelet: str = "mexican_hat") -> casadi.Function:
    """Build the CasADi function ``nnvsic_wnn``: (X, theta) → (F, Gamma).

    Parameters
    ----------
    n_nodes : int
        Number of hidden nodes n (paper: 8).
    n_inputs : int
        Number of inputs N (paper: 2).
    wavelet : str
        Name of the mother wavelet in :data:`WAVELETS` (default the Mexican hat).

    Returns
    -------
    casadi.Function
        Inputs ``X`` (N × 1, dimensionless) and ``theta`` (n(2N+1) × 1); outputs ``F``
        (1 × 1, unit of W) and ``Gamma`` = ∂F̂/∂ϑ (n(2N+1) × 1 column, same layout as theta),
        computed by CasADi reverse-mode AD.

    """
    _wavelet(wavelet)
    size = theta_size(n_nodes, n_inputs)
    x_sym = casadi.SX.sym("X", int(n_inputs))
    theta_sym = casadi.SX.sym("theta", size)
    f_hat = wnn_expr(x_sym, theta_sym, n_nodes, n_inputs, wavelet)
    gamma = casadi.gradient(f_hat, theta_sym)
    return casadi.Function(
        "nnvsic_wnn", [x_sym, theta_sym], [f_hat, gamma], ["X", "theta"], ["F", "Gamma"]
    )
