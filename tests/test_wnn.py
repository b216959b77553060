"""Tests of the wavelet neural network: CasADi AD (symbolic) against the sympy closed form."""

from __future__ import annotations

from collections.abc import Callable

import casadi
import numpy as np
import numpy.typing as npt
import pytest
import sympy

from modelgen.reference import wnn as ref
from modelgen.symbolic import wnn as sym
from tests.tolerances import WNN_DPHI_ABS, WNN_FD_REL, WNN_FD_STEP, WNN_SYM_REF_REL

FloatArray = npt.NDArray[np.float64]
N_INPUTS = 2
WAVELETS = ["mexican_hat", "morlet"]
NODES = [4, 8, 16]


def _phi_by_hand(name: str, z: FloatArray) -> FloatArray:
    """Write the mother wavelets out independently of both modules."""
    if name == "mexican_hat":
        return (1.0 - z**2) * np.exp(-(z**2) / 2.0)
    if name == "morlet":
        return np.cos(1.75 * z) * np.exp(-(z**2) / 2.0)
    raise AssertionError(name)


def _dphi_by_hand(name: str, z: FloatArray) -> FloatArray:
    """Differentiate the mother wavelets by hand."""
    if name == "mexican_hat":
        return z * (z**2 - 3.0) * np.exp(-(z**2) / 2.0)
    if name == "morlet":
        return -(1.75 * np.sin(1.75 * z) + z * np.cos(1.75 * z)) * np.exp(-(z**2) / 2.0)
    raise AssertionError(name)


def _random_samples(
    rng: np.random.Generator, count: int, n_nodes: int, n_inputs: int = N_INPUTS
) -> tuple[FloatArray, FloatArray]:
    """Draw inputs X (count, N) and parameters theta (count, n(2N+1)), |b| in [0.2, 3]."""
    nm = n_nodes * n_inputs
    x = rng.uniform(-1.5, 1.5, (count, n_inputs))
    c = rng.uniform(-1.0, 1.0, (count, nm))
    b = rng.uniform(0.2, 3.0, (count, nm)) * rng.choice([-1.0, 1.0], (count, nm))
    w = rng.uniform(-20.0, 20.0, (count, n_nodes))
    return x, np.hstack([c, b, w])


def _symbolic_batch(
    fn: casadi.Function, x: FloatArray, theta: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Evaluate the CasADi function on every row of x and theta."""
    f_out, g_out = fn.map(x.shape[0])(x.T, theta.T)
    return np.asarray(f_out).reshape(-1), np.asarray(g_out).T


def _block_slices(n_nodes: int, n_inputs: int = N_INPUTS) -> list[slice]:
    """Slices of the c, b and W blocks of theta."""
    nm = n_nodes * n_inputs
    return [slice(0, nm), slice(nm, 2 * nm), slice(2 * nm, nm * 2 + n_nodes)]


def _central_differences(
    f: Callable[[FloatArray], float], theta: FloatArray, step: float
) -> FloatArray:
    """Central differences of a scalar function of theta."""
    grad = np.empty_like(theta)
    for i in range(theta.size):
        e = np.zeros_like(theta)
        e[i] = step
        grad[i] = (f(theta + e) - f(theta - e)) / (2.0 * step)
    return grad


@pytest.mark.parametrize("wavelet", WAVELETS)
@pytest.mark.parametrize("n_nodes", NODES)
def test_symbolic_equals_reference(wavelet: str, n_nodes: int) -> None:
    rng = np.random.default_rng(1000 + n_nodes)
    x, theta = _random_samples(rng, 1000, n_nodes)
    f_sym, g_sym = _symbolic_batch(sym.build_wnn(n_nodes, N_INPUTS, wavelet), x, theta)
    for i in range(x.shape[0]):
        f_ref, g_ref = ref.wnn_eval(x[i], theta[i], n_nodes, N_INPUTS, wavelet)
        w = theta[i, -n_nodes:]
        psi = g_ref[-n_nodes:]
        f_scale = max(float(np.sum(np.abs(w * psi))), np.finfo(float).tiny)
        assert abs(f_sym[i] - f_ref) <= WNN_SYM_REF_REL * f_scale, (i, f_sym[i], f_ref)
        for block in _block_slices(n_nodes):
            scale = max(float(np.max(np.abs(g_ref[block]))), np.finfo(float).tiny)
            err = float(np.max(np.abs(g_sym[i, block] - g_ref[block])))
            assert err <= WNN_SYM_REF_REL * scale, (i, block, err, scale)


@pytest.mark.parametrize("wavelet", WAVELETS)
@pytest.mark.parametrize("n_nodes", NODES)
@pytest.mark.parametrize("side", ["symbolic", "reference"])
def test_gamma_equals_finite_differences(wavelet: str, n_nodes: int, side: str) -> None:
    rng = np.random.default_rng(2000 + n_nodes)
    x, theta = _random_samples(rng, 30, n_nodes)
    fn = sym.build_wnn(n_nodes, N_INPUTS, wavelet)
    for i in range(x.shape[0]):
        xi = x[i]
        if side == "symbolic":

            def f_of(th: FloatArray, xi: FloatArray = xi) -> float:
                return float(fn(xi, th)[0])

            gamma = np.asarray(fn(xi, theta[i])[1]).reshape(-1)
        else:

            def f_of(th: FloatArray, xi: FloatArray = xi) -> float:
                return ref.wnn_eval(xi, th, n_nodes, N_INPUTS, wavelet)[0]

            gamma = ref.wnn_eval(xi, theta[i], n_nodes, N_INPUTS, wavelet)[1]
        fd = _central_differences(f_of, theta[i], WNN_FD_STEP)
        scale = float(np.sum(np.abs(theta[i, -n_nodes:])))
        assert np.max(np.abs(fd - gamma)) <= WNN_FD_REL * scale


@pytest.mark.parametrize("wavelet", WAVELETS)
@pytest.mark.parametrize("n_nodes", NODES)
def test_gamma_w_block_is_psi(wavelet: str, n_nodes: int) -> None:
    rng = np.random.default_rng(3000 + n_nodes)
    x, theta = _random_samples(rng, 50, n_nodes)
    nm = n_nodes * N_INPUTS
    fn = sym.build_wnn(n_nodes, N_INPUTS, wavelet)
    for i in range(x.shape[0]):
        c = theta[i, :nm].reshape(n_nodes, N_INPUTS)
        b = theta[i, nm : 2 * nm].reshape(n_nodes, N_INPUTS)
        psi = np.prod(_phi_by_hand(wavelet, (x[i][None, :] - c) / b), axis=1)
        g_ref = ref.wnn_eval(x[i], theta[i], n_nodes, N_INPUTS, wavelet)[1]
        g_sym = np.asarray(fn(x[i], theta[i])[1]).reshape(-1)
        np.testing.assert_allclose(g_ref[2 * nm :], psi, rtol=WNN_SYM_REF_REL, atol=0.0)
        np.testing.assert_allclose(g_sym[2 * nm :], psi, rtol=WNN_SYM_REF_REL, atol=0.0)
        f_ref = ref.wnn_eval(x[i], theta[i], n_nodes, N_INPUTS, wavelet)[0]
        w = theta[i, 2 * nm :]
        assert abs(f_ref - float(w @ psi)) <= WNN_SYM_REF_REL * float(np.sum(np.abs(w * psi)))


@pytest.mark.parametrize("wavelet", WAVELETS)
def test_sympy_derivative_matches_hand_derivation(wavelet: str) -> None:
    _, _, phi, dphi = ref.wavelet_functions(wavelet)
    z = np.linspace(-6.0, 6.0, 1201)
    np.testing.assert_allclose(phi(z), _phi_by_hand(wavelet, z), rtol=0.0, atol=WNN_DPHI_ABS)
    np.testing.assert_allclose(dphi(z), _dphi_by_hand(wavelet, z), rtol=0.0, atol=WNN_DPHI_ABS)


def test_sympy_derivative_of_mexican_hat_is_exact() -> None:
    phi_expr, dphi_expr, _, _ = ref.wavelet_functions("mexican_hat")
    z = sympy.Symbol("z", real=True)
    assert sympy.simplify(dphi_expr - z * (z**2 - 3) * sympy.exp(-(z**2) / 2)) == 0
    assert sympy.simplify(phi_expr - (1 - z**2) * sympy.exp(-(z**2) / 2)) == 0


@pytest.mark.parametrize(("wavelet", "z_zero"), [("mexican_hat", 1.0), ("morlet", np.pi / 3.5)])
def test_gradient_where_a_factor_vanishes(wavelet: str, z_zero: float) -> None:
    """Φ_20 ≈ 0 makes Ψ_2 ≈ 0 while ∂F̂/∂c_20 is not: no division by Φ may hide it."""
    n_nodes = 4
    nm = n_nodes * N_INPUTS
    rng = np.random.default_rng(4000)
    x, theta = _random_samples(rng, 1, n_nodes)
    x0, th0 = x[0], theta[0]
    i_c, i_b, i_w = 2 * N_INPUTS + 0, nm + 2 * N_INPUTS + 0, 2 * nm + 2
    th0[i_c] = x0[0] - z_zero * th0[i_b]  # z_20 = z_zero, a zero of φ
    f_ref, g_ref = ref.wnn_eval(x0, th0, n_nodes, N_INPUTS, wavelet)
    assert np.all(np.isfinite(g_ref))
    assert abs(g_ref[i_w]) < 1e-12
    assert abs(g_ref[i_c]) > 1e-3
    g_sym = np.asarray(sym.build_wnn(n_nodes, N_INPUTS, wavelet)(x0, th0)[1]).reshape(-1)
    assert np.max(np.abs(g_sym - g_ref)) <= WNN_SYM_REF_REL * float(np.max(np.abs(g_ref)))
    fd = _central_differences(
        lambda th: ref.wnn_eval(x0, th, n_nodes, N_INPUTS, wavelet)[0], th0, WNN_FD_STEP
    )
    assert np.max(np.abs(fd - g_ref)) <= WNN_FD_REL * float(np.sum(np.abs(th0[2 * nm :])))


def test_gradient_where_a_factor_is_exactly_zero() -> None:
    """Mexican hat at z = 1 exactly: Φ = 0.0, Ψ = 0.0, ∂F̂/∂c = W Φ_other φ'(1) (−1/b)."""
    n_nodes = 2
    x0 = np.array([0.5, -0.25])
    c = np.array([[x0[0] - 1.0, 0.1], [0.2, -0.3]])
    b = np.array([[1.0, 0.7], [0.9, 1.3]])
    w = np.array([10.0, -4.0])
    f_ref, g_ref = ref.wnn_eval(x0, ref.pack_theta(c, b, w), n_nodes, N_INPUTS)
    assert g_ref[2 * n_nodes * N_INPUTS] == 0.0
    phi_other = _phi_by_hand("mexican_hat", np.array((x0[1] - c[0, 1]) / b[0, 1]))
    expected = w[0] * phi_other * _dphi_by_hand("mexican_hat", np.array(1.0)) * (-1.0 / b[0, 0])
    assert g_ref[0] == pytest.approx(float(expected), rel=WNN_SYM_REF_REL)
    assert g_ref[0] != 0.0


def test_theta_layout_is_node_by_node() -> None:
    n_nodes, n_inputs = 3, 2
    c = np.array([[0.1, -0.2], [0.3, 0.4], [-0.5, 0.6]])
    b = np.array([[1.1, 1.2], [0.7, -0.8], [1.5, 2.0]])
    w = np.array([2.0, -3.0, 5.0])
    theta = ref.pack_theta(c, b, w)
    assert theta[1 * n_inputs + 0] == c[1, 0]
    assert theta[n_nodes * n_inputs + 2 * n_inputs + 1] == b[2, 1]
    assert theta[2 * n_nodes * n_inputs + 1] == w[1]
    c2, b2, w2 = ref.unpack_theta(theta, n_nodes, n_inputs)
    np.testing.assert_array_equal(c2, c)
    np.testing.assert_array_equal(b2, b)
    np.testing.assert_array_equal(w2, w)
    x = np.array([0.25, -0.35])
    expected = sum(
        w[k] * np.prod(_phi_by_hand("mexican_hat", (x - c[k]) / b[k])) for k in range(n_nodes)
    )
    f_ref = ref.wnn_eval(x, theta, n_nodes, n_inputs)[0]
    f_sym = float(sym.build_wnn(n_nodes, n_inputs)(x, theta)[0])
    assert f_ref == pytest.approx(expected, rel=WNN_SYM_REF_REL)
    assert f_sym == pytest.approx(expected, rel=WNN_SYM_REF_REL)


def test_default_theta0() -> None:
    theta0 = ref.default_theta0()
    assert theta0.shape == (40,) == (ref.theta_size(),)
    c, b, w = ref.unpack_theta(theta0)
    np.testing.assert_allclose(c[:, 0], np.linspace(-1.0, 1.0, 8))
    np.testing.assert_array_equal(c[:, 1], c[:, 0])
    np.testing.assert_array_equal(b, np.ones((8, 2)))
    np.testing.assert_array_equal(w, np.full(8, 10.0))
    single = ref.default_theta0(n_nodes=1, n_inputs=3, w0=2.0, b0=0.5, c_span=2.0)
    np.testing.assert_array_equal(single, [0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 2.0])
    with pytest.raises(ValueError, match="b0"):
        ref.default_theta0(b0=0.0)
    with pytest.raises(ValueError, match="c_span"):
        ref.default_theta0(c_span=-1.0)


@pytest.mark.parametrize(("n_nodes", "n_inputs", "size"), [(8, 2, 40), (4, 2, 20), (16, 3, 112)])
def test_theta_size(n_nodes: int, n_inputs: int, size: int) -> None:
    assert ref.theta_size(n_nodes, n_inputs) == size
    assert sym.theta_size(n_nodes, n_inputs) == size


def test_function_interface() -> None:
    fn = sym.build_wnn()
    assert fn.name() == "nnvsic_wnn"
    assert fn.name_in() == ["X", "theta"]
    assert fn.name_out() == ["F", "Gamma"]
    assert fn.size_in(0) == (2, 1)
    assert fn.size_in(1) == (40, 1)
    assert fn.size_out(0) == (1, 1)
    assert fn.size_out(1) == (40, 1)
    assert set(sym.available_wavelets()) >= set(WAVELETS)
    assert set(ref.available_wavelets()) >= set(WAVELETS)


def test_shape_validation() -> None:
    theta = ref.default_theta0()
    with pytest.raises(ValueError, match="^X:"):
        ref.wnn_eval(np.zeros(3), theta)
    with pytest.raises(ValueError, match="^theta:"):
        ref.wnn_eval(np.zeros(2), theta[:-1])
    with pytest.raises(ValueError, match="^theta:"):
        ref.unpack_theta(np.zeros(41))
    with pytest.raises(ValueError, match="^b:"):
        ref.pack_theta(np.zeros((8, 2)), np.ones((8, 3)), np.zeros(8))
    with pytest.raises(ValueError, match="^W:"):
        ref.pack_theta(np.zeros((8, 2)), np.ones((8, 2)), np.zeros(7))
    with pytest.raises(ValueError, match="^wavelet:"):
        ref.wnn_eval(np.zeros(2), theta, wavelet="haar")
    with pytest.raises(ValueError, match="^n_nodes:"):
        ref.theta_size(0, 2)
    with pytest.raises(ValueError, match="^X:"):
        sym.wnn_expr(casadi.SX.sym("X", 3), casadi.SX.sym("theta", 40))
    with pytest.raises(ValueError, match="^theta:"):
        sym.wnn_expr(casadi.SX.sym("X", 2), casadi.SX.sym("theta", 39))
    with pytest.raises(ValueError, match="^wavelet:"):
        sym.build_wnn(wavelet="haar")
    for message in _messages_of_errors():
        assert "\n" not in message


def _messages_of_errors() -> list[str]:
    """Collect the messages of a few validation errors (they must be one line)."""
    messages = []
    for call in (
        lambda: ref.wnn_eval(np.zeros((2, 2)), ref.default_theta0()),
        lambda: ref.wnn_eval(np.zeros(2), np.zeros(5)),
        lambda: sym.build_wnn(wavelet="nope"),
    ):
        with pytest.raises(ValueError) as info:
            call()
        messages.append(str(info.value))
    return messages


def test_registered_wavelet_is_used_on_both_sides() -> None:
    name = "gauss_test_only"
    if name not in sym.WAVELETS:
        sym.register_wavelet(name, lambda z: casadi.exp(-(z * z) / 2))
    if name not in ref.WAVELETS:
        ref.register_wavelet(name, lambda z: sympy.exp(-(z**2) / 2))
    with pytest.raises(ValueError, match="already registered"):
        ref.register_wavelet(name, lambda z: z)
    rng = np.random.default_rng(5000)
    x, theta = _random_samples(rng, 20, 4)
    fn = sym.build_wnn(4, N_INPUTS, name)
    for i in range(x.shape[0]):
        f_ref, g_ref = ref.wnn_eval(x[i], theta[i], 4, N_INPUTS, name)
        f_sym, g_sym = fn(x[i], theta[i])
        f_scale = float(np.sum(np.abs(theta[i, -4:] * g_ref[-4:])))
        assert abs(float(f_sym) - f_ref) <= WNN_SYM_REF_REL * f_scale
        err = np.max(np.abs(np.asarray(g_sym).reshape(-1) - g_ref))
        assert err <= WNN_SYM_REF_REL * float(np.max(np.abs(g_ref)))
