"""Tests of the grasp matrix, its weighted pseudo-inverse, force split and external wrench."""

from __future__ import annotations

import casadi
import numpy as np
import numpy.typing as npt
import pytest
import sympy

from modelgen.reference import grasp as ref
from modelgen.symbolic import grasp as sym
from tests.tolerances import GRASP_ABS, GRASP_FORCE_REL

FloatArray = npt.NDArray[np.float64]
WEIGHTINGS = ["paper", "moore_penrose"]
N_SAMPLES = 200


def _samples(seed: int, count: int = N_SAMPLES) -> list[tuple[FloatArray, ...]]:
    """Random lever arms (|l| ≲ 0.5 m) and wrenches (forces ≲ 50 N, torques ≲ 5 N·m)."""
    rng = np.random.default_rng(seed)
    out: list[tuple[FloatArray, ...]] = []
    for _ in range(count):
        l1 = rng.uniform(-0.3, 0.3, 3)
        l2 = rng.uniform(-0.3, 0.3, 3)
        f1 = np.concatenate([rng.uniform(-50, 50, 3), rng.uniform(-5, 5, 3)])
        f2 = np.concatenate([rng.uniform(-50, 50, 3), rng.uniform(-5, 5, 3)])
        out.append((l1, l2, f1, f2))
    return out


def _sym_split(
    fn: casadi.Function, l1: FloatArray, l2: FloatArray, f1: FloatArray, f2: FloatArray
) -> dict[str, FloatArray]:
    """Evaluate ``nnvsic_grasp_split`` numerically; vectors come back 1-D."""
    res = fn(l1=l1, l2=l2, F1=f1, F2=f2)
    out = {}
    for key, value in res.items():
        arr = np.asarray(casadi.DM(value))
        out[key] = arr.reshape(-1) if arr.shape[1] == 1 else arr
    return out


def _paper_closed_form(l1: FloatArray, l2: FloatArray) -> FloatArray:
    """½ [[I, 0], [−skew(l_i), I]] stacked, written out by hand."""
    blocks = [
        0.5 * np.block([[np.eye(3), np.zeros((3, 3))], [-ref.skew(lever), np.eye(3)]])
        for lever in (l1, l2)
    ]
    return np.vstack(blocks)


def test_weighted_gram_is_two_delta() -> None:
    a = ref.weighting_matrix("paper")
    fn = sym.build_grasp_split("paper")
    for l1, l2, f1, f2 in _samples(1):
        g = ref.grasp_matrix(l1, l2)
        np.testing.assert_allclose(g @ a @ g.T, 2.0 * ref.DELTA, rtol=0.0, atol=GRASP_ABS)
        g_sym = _sym_split(fn, l1, l2, f1, f2)["G"]
        np.testing.assert_allclose(g_sym @ a @ g_sym.T, 2.0 * ref.DELTA, rtol=0, atol=GRASP_ABS)


def test_grasp_matrix_structure() -> None:
    l1, l2 = np.array([0.1, -0.2, 0.3]), np.array([-0.4, 0.5, 0.6])
    g = ref.grasp_matrix(l1, l2)
    assert g.shape == (6, 12)
    f = np.array([1.0, 2.0, 3.0])
    # A pure force at T_1 gives the force and the moment l_1 × f at O.
    np.testing.assert_allclose(g[:, :3] @ f, np.concatenate([f, np.cross(l1, f)]), atol=1e-15)
    np.testing.assert_allclose(ref.skew(l2) @ f, np.cross(l2, f), atol=1e-15)
    g_sym = _sym_split(sym.build_grasp_split(), l1, l2, np.zeros(6), np.zeros(6))["G"]
    np.testing.assert_array_equal(g_sym, g)


@pytest.mark.parametrize("weighting", WEIGHTINGS)
def test_right_inverse(weighting: str) -> None:
    fn = sym.build_grasp_split(weighting)
    for l1, l2, f1, f2 in _samples(2):
        g = ref.grasp_matrix(l1, l2)
        g_pinv_ref = ref.grasp_pinv(g, weighting)
        g_pinv_sym = _sym_split(fn, l1, l2, f1, f2)["Gpinv"]
        np.testing.assert_allclose(g @ g_pinv_ref, np.eye(6), rtol=0.0, atol=GRASP_ABS)
        np.testing.assert_allclose(g @ g_pinv_sym, np.eye(6), rtol=0.0, atol=GRASP_ABS)


@pytest.mark.parametrize("weighting", WEIGHTINGS)
@pytest.mark.parametrize("side", ["symbolic", "reference"])
def test_force_split(weighting: str, side: str) -> None:
    fn = sym.build_grasp_split(weighting)
    for l1, l2, f1, f2 in _samples(3):
        if side == "symbolic":
            out = _sym_split(fn, l1, l2, f1, f2)
        else:
            out = ref.grasp_split(l1, l2, f1, f2, weighting)
        forces = np.concatenate([f1, f2])
        tol = GRASP_FORCE_REL * float(np.max(np.abs(forces)))
        g = ref.grasp_matrix(l1, l2)
        np.testing.assert_allclose(g @ out["fI"], 0.0, rtol=0.0, atol=tol)
        np.testing.assert_allclose(out["fM"] + out["fI"], forces, rtol=0.0, atol=tol)
        np.testing.assert_allclose(out["Fnet"], g @ forces, rtol=0.0, atol=tol)
        np.testing.assert_allclose(g @ out["fM"], out["Fnet"], rtol=0.0, atol=tol)


@pytest.mark.parametrize("weighting", WEIGHTINGS)
def test_symbolic_equals_reference(weighting: str) -> None:
    fn = sym.build_grasp_split(weighting)
    for l1, l2, f1, f2 in _samples(4):
        out_sym = _sym_split(fn, l1, l2, f1, f2)
        out_ref = ref.grasp_split(l1, l2, f1, f2, weighting)
        assert set(out_sym) == set(out_ref) == {"G", "Gpinv", "fM", "fI", "Fnet"}
        force_tol = GRASP_FORCE_REL * float(np.max(np.abs(np.concatenate([f1, f2]))))
        for key in ("G", "Gpinv"):
            np.testing.assert_allclose(out_sym[key], out_ref[key], rtol=0.0, atol=GRASP_ABS)
        for key in ("fM", "fI", "Fnet"):
            np.testing.assert_allclose(out_sym[key], out_ref[key], rtol=0.0, atol=force_tol)


def test_paper_closed_form_equals_general_formula() -> None:
    fn = sym.build_grasp_split("paper")
    for l1, l2, f1, f2 in _samples(5):
        g_pinv_sym = _sym_split(fn, l1, l2, f1, f2)["Gpinv"]
        g_pinv_general = ref.grasp_pinv(ref.grasp_matrix(l1, l2), "paper")
        np.testing.assert_allclose(g_pinv_sym, g_pinv_general, rtol=0.0, atol=GRASP_ABS)
        np.testing.assert_allclose(g_pinv_sym, _paper_closed_form(l1, l2), rtol=0.0, atol=GRASP_ABS)


def test_paper_closed_form_holds_symbolically() -> None:
    """½ A Gᵀ Δ = A Gᵀ (G A Gᵀ)⁻¹ for symbolic lever arms (sympy)."""
    l1 = sympy.Matrix(sympy.symbols("l1x l1y l1z", real=True))
    l2 = sympy.Matrix(sympy.symbols("l2x l2y l2z", real=True))

    def skew(v: sympy.Matrix) -> sympy.Matrix:
        return sympy.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])

    eye3, zero3 = sympy.eye(3), sympy.zeros(3, 3)
    g = sympy.Matrix.hstack(
        *[sympy.Matrix(sympy.BlockMatrix([[eye3, zero3], [skew(v), eye3]])) for v in (l1, l2)]
    )
    delta = sympy.Matrix(sympy.BlockMatrix([[zero3, eye3], [eye3, zero3]]))
    a = sympy.diag(delta, delta)
    gram = g * a * g.T
    assert sympy.simplify(gram - 2 * delta) == sympy.zeros(6, 6)
    general = a * g.T * gram.inv()
    closed = sympy.Rational(1, 2) * a * g.T * delta
    assert sympy.simplify(general - closed) == sympy.zeros(12, 6)
    # And the CasADi closed form is this matrix, entry by entry.
    l1_num, l2_num = np.array([0.11, -0.23, 0.37]), np.array([-0.05, 0.41, -0.19])
    subs = dict(zip(list(l1) + list(l2), list(l1_num) + list(l2_num), strict=True))
    closed_num = np.array(closed.subs(subs).evalf(), dtype=float)
    out = _sym_split(sym.build_grasp_split("paper"), l1_num, l2_num, np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(out["Gpinv"], closed_num, rtol=0.0, atol=GRASP_ABS)


@pytest.mark.parametrize("side", ["symbolic", "reference"])
def test_moore_penrose_equals_numpy_pinv(side: str) -> None:
    fn = sym.build_grasp_split("moore_penrose")
    for l1, l2, f1, f2 in _samples(6):
        g = ref.grasp_matrix(l1, l2)
        if side == "symbolic":
            g_pinv = _sym_split(fn, l1, l2, f1, f2)["Gpinv"]
        else:
            g_pinv = ref.grasp_pinv(g, "moore_penrose")
        np.testing.assert_allclose(g_pinv, np.linalg.pinv(g), rtol=0.0, atol=GRASP_ABS)


def test_weightings_differ() -> None:
    """The two weightings are not the same matrix (else one of the tests above is vacuous)."""
    l1, l2 = np.array([0.1, -0.3, 0.05]), np.array([-0.1, 0.3, 0.0])
    g = ref.grasp_matrix(l1, l2)
    diff = ref.grasp_pinv(g, "paper") - ref.grasp_pinv(g, "moore_penrose")
    assert np.max(np.abs(diff)) > 1e-3


@pytest.mark.parametrize("weighting", WEIGHTINGS)
@pytest.mark.parametrize("mass", [0.05, 0.4, 2.0])
def test_external_wrench_of_static_object_is_zero(weighting: str, mass: float) -> None:
    """Arms holding the object still (G F = −F_G, plus any squeeze) leave f_e = 0."""
    rng = np.random.default_rng(7)
    gravity = 9.81
    f_gravity = np.array([0.0, 0.0, -mass * gravity, 0.0, 0.0, 0.0])
    fn = sym.build_grasp_split(weighting)
    fnet_sx = casadi.SX.sym("Fnet", 6)
    m_sx = casadi.SX.sym("m")
    a_sx = casadi.SX.sym("a", 3)
    fe_static = casadi.Function("fe", [fnet_sx, m_sx], [sym.external_wrench_expr(fnet_sx, m_sx)])
    fe_accel = casadi.Function(
        "fe_a", [fnet_sx, m_sx, a_sx], [sym.external_wrench_expr(fnet_sx, m_sx, accel=a_sx)]
    )
    for l1, l2, _, _ in _samples(8, 50):
        g = ref.grasp_matrix(l1, l2)
        g_pinv = ref.grasp_pinv(g, weighting)
        squeeze = (np.eye(12) - g_pinv @ g) @ rng.uniform(-40, 40, 12)
        forces = -g_pinv @ f_gravity + squeeze
        np.testing.assert_allclose(g @ forces, -f_gravity, atol=GRASP_FORCE_REL * 100)
        out = _sym_split(fn, l1, l2, forces[:6], forces[6:])
        tol = GRASP_FORCE_REL * float(np.max(np.abs(forces)))
        fe_ref = ref.external_wrench(out["Fnet"], mass, gravity)
        fe_sym = np.asarray(fe_static(out["Fnet"], mass)).reshape(-1)
        np.testing.assert_allclose(fe_ref, 0.0, rtol=0.0, atol=tol)
        np.testing.assert_allclose(fe_sym, 0.0, rtol=0.0, atol=tol)
        # Including m ẍ_o: a held object accelerated by the arms alone gives f_e = 0 again.
        accel = rng.uniform(-2, 2, 3)
        fnet_moving = -f_gravity + np.concatenate([mass * accel, np.zeros(3)])
        fe_ref_a = ref.external_wrench(fnet_moving, mass, gravity, accel=accel)
        fe_sym_a = np.asarray(fe_accel(fnet_moving, mass, accel)).reshape(-1)
        np.testing.assert_allclose(fe_ref_a, 0.0, rtol=0.0, atol=tol)
        np.testing.assert_allclose(fe_sym_a, 0.0, rtol=0.0, atol=tol)
        # Without the m ẍ_o option the same motion shows up as an external push.
        fe_ref_no_a = ref.external_wrench(fnet_moving, mass, gravity)
        np.testing.assert_allclose(fe_ref_no_a[:3], -mass * accel, rtol=1e-12, atol=tol)


def test_external_wrench_sign() -> None:
    """A 1 kg object with no arm wrench: f_e must supply +m g upwards."""
    fe_ref = ref.external_wrench(np.zeros(6), 1.0, 9.81)
    fe_sym = np.asarray(casadi.DM(sym.external_wrench_expr(casadi.SX.zeros(6), 1.0))).reshape(-1)
    expected = np.array([0.0, 0.0, 9.81, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(fe_ref, expected)
    np.testing.assert_array_equal(fe_sym, expected)


def test_function_interface() -> None:
    for weighting in WEIGHTINGS:
        fn = sym.build_grasp_split(weighting)
        assert fn.name() == "nnvsic_grasp_split"
        assert fn.name_in() == ["l1", "l2", "F1", "F2"]
        assert fn.name_out() == ["G", "Gpinv", "fM", "fI", "Fnet"]
        assert [fn.size_in(i) for i in range(4)] == [(3, 1), (3, 1), (6, 1), (6, 1)]
        sizes = [fn.size_out(i) for i in range(5)]
        assert sizes == [(6, 12), (12, 6), (12, 1), (12, 1), (6, 1)]
        assert all(fn.sparsity_out(i).is_dense() for i in range(5))


def test_validation() -> None:
    with pytest.raises(ValueError, match="^weighting:"):
        sym.build_grasp_split("pseudo")
    with pytest.raises(ValueError, match="^weighting:"):
        ref.grasp_split(np.zeros(3), np.zeros(3), np.zeros(6), np.zeros(6), "pseudo")
    with pytest.raises(ValueError, match="^l2:"):
        ref.grasp_matrix(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="^F1:"):
        ref.grasp_split(np.zeros(3), np.zeros(3), np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="^G:"):
        ref.grasp_pinv(np.zeros((6, 6)))
    with pytest.raises(ValueError, match="^accel:"):
        ref.external_wrench(np.zeros(6), 1.0, accel=np.zeros(2))
    with pytest.raises(ValueError, match="^F2:"):
        sym.grasp_exprs(
            casadi.SX.sym("a", 3),
            casadi.SX.sym("b", 3),
            casadi.SX.sym("c", 6),
            casadi.SX.sym("d", 5),
        )
    with pytest.raises(ValueError, match="^Fnet:"):
        sym.external_wrench_expr(casadi.SX.sym("f", 5), 1.0)
