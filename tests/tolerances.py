"""Numerical tolerances of the test suites, each with the reason for its size."""

# Symbolic (CasADi SX) against Pinocchio numerics: the same chain of double-precision
# products, in a different order; errors stay at a few ulp times the chain length.
FK_ABS = 1e-12

# Compiled C against the Python reference for the kinematics: same arithmetic as above.
FK_C_ABS = 1e-12

# WNN, CasADi AD against the sympy closed form: the same products of exp and polynomials in
# another order (AD's reverse sweep against prefix/suffix products), so the error is a few ulp of
# the largest term. Measured ≤ 2e-15 relative to Σ_k |W_k Ψ_k| (for F) and to the largest entry
# of the same block of Γ (c, b or W); single entries next to a zero of φ or φ' lose more, which
# is why the comparison is norm-wise. 1e-12 leaves ~500x margin.
WNN_SYM_REF_REL = 1e-12

# WNN, Γ against central differences of F with step WNN_FD_STEP: rounding eps·|F|/h ≈ 2e-10
# and truncation h²/6·|∂³F| ≈ 2e-10 (|b| ≥ 0.2 gives 1/b³ ≤ 125), both relative to Σ_k |W_k|.
# Measured ≤ 1e-10; a wrong factor in any entry is of order |W_k Ψ_k|/|b|, far above 1e-8.
WNN_FD_STEP = 1e-6
WNN_FD_REL = 1e-8

# sympy's φ' lambdified against a hand-written closed form: the same value through differently
# ordered expressions, a few ulp of |φ'| ≤ 2.
WNN_DPHI_ABS = 1e-14

# Grasp matrix identities (G A Gᵀ = 2Δ, G G† = I, G f_I = 0, closed form = general solve,
# Moore–Penrose = numpy.linalg.pinv): products and a 6 × 6 solve of matrices with entries of
# order 1 + |l|² (|l| ≤ 0.5 m, condition number of G Gᵀ below ~10); errors are a few ulp times
# the matrix size. Absolute on matrices of order 1.
GRASP_ABS = 1e-12

# Force split and external wrench: the same identities applied to wrenches of up to ~100 N,
# checked relative to max|F| (error ≈ eps·12·(1 + |l|)·max|F|).
GRASP_FORCE_REL = 1e-12
