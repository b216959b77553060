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

# Compiled control cycle against the reference on random inputs: about a hundred products and
# an LDL^T solve against numpy's LU (different pivoting and order): errors of 1e-13 relative
# are usual; 1e-9 * (1 + |ref|) is the budget and leaves room for ill-conditioned
# random postures (condition numbers of J J^T + lambda^2 I up to 1e3).
CYCLE_RANDOM_REL = 1e-9

# Along a 2,000-cycle closed loop the two backends each integrate their own plant; differences
# at rounding level grow only through the loop's (stable) dynamics.
CYCLE_ROLLOUT_REL = 1e-8

# Reference cycle against values written out in tests/test_reference_cycle.py: the same
# formulas in another order on forces of up to ~100 N (a few ulp of 100 N is ~1e-13), and on
# poses of order 1 m (a few ulp ~1e-15; the one-step HIC displacements checked with it are
# ~1e-7 m, so it still resolves them to ~1e-7 relative).
CYCLE_REF_FORCE_ABS = 1e-11
CYCLE_REF_POSE_ABS = 1e-14

# IK convergence after 40 cycles of q <- q_cmd on a fixed target (m and rad). Without the
# posture term the damped Newton step contracts the error by about lambda^2/(sigma_min^2 +
# lambda^2) ~ 0.06 per cycle, so it ends at rounding level (measured 1e-16). With k_null > 0
# the posture pull, seen through the damped inverse, balances a residual pose error (measured
# 1.6e-4 m and 6.5e-5 rad with k_null = 0.05); 1e-3 leaves 6x margin and is still 30x below
# the 3 cm target offset.
CYCLE_REF_IK_PURE = 1e-12
CYCLE_REF_IK_NULL = 1e-3

# The C runtime against its Python twin (ReferenceController) along a closed loop with
# faults: the same cycle tolerance, plus the command limits' FK (a few more products).
RUNTIME_TWIN_REL = 1e-9

# float32 against double on the 80 s closed loop of runtime/tests/sim_loop.c: measured
# 0.56 mN and 1.1 urad; the budget is 0.1 % of f_d = 40 N and 1e-4 rad (a tenth of the
# repeatability of an industrial joint), so a regression in the float export shows.
FLOAT32_FI_ABS = 0.04
FLOAT32_DQ_ABS = 1e-4

# Firmware on QEMU (tests/test_firmware.py) against the Python ReferenceController: the 200
# cycles of firmware/make_vectors.py (contact, a NaN fault, the force-limit retreat) replayed.
# Cortex-M7, double: the same IEEE double arithmetic as the host library (-std=c99 turns off
# FMA contraction), only newlib's libm instead of glibc's (both < 1 ulp) and CasADi's operation
# order; measured 6.7e-16 rad on q_cmd and 2.8e-14 N on f_I. The budget is the compiled
# cycle's (CYCLE_RANDOM_REL), relative to 1 + |reference|.
FIRMWARE_DOUBLE_REL = 1e-9
# Cortex-M4F, float32: inputs rounded to float (6e-8 relative), every operation in float and
# the state carried over 200 cycles; measured 6.7e-7 rad on q_cmd and 1.6e-5 N on f_I (which
# reaches 248 N). Budget: 1e-5 rad (some 80 float ulps of a 1 rad joint; 10 um at 1 m, far
# below a servo's resolution) and 1e-3 N (2.5e-5 of f_d = 40 N): 15x and 60x margin.
FIRMWARE_F32_Q_ABS = 1e-5
FIRMWARE_F32_FI_ABS = 1e-3

# Metrics of one whole simulated case, C backend against Python backend: the two controllers
# agree to ~1e-12 per cycle (RUNTIME_TWIN_REL budget), the plant is the same code; issue 5
# asks for 1e-6 relative on the metrics.
BACKEND_METRICS_REL = 1e-6

# The compiled closed loop (modelgen/sim/plants/compiled.py, C plant and trajectory) against the
# Python loop over modelgen/sim/plants/analytic.py, on every trace column and every plant state
# entry, period by period: |C - Python| <= CLOOP_TOL max(1, |Python|) in SI units (absolute below 1,
# so on positions, forces and angles; relative on the reported stiffness K = F/e of ~1e3 N/m): issue
# 11's budget. The C plant transcribes the same operations in the same order; the two differ
# by an ulp where numpy's BLAS (with FMA) or Pinocchio's Eigen products round a 3x3 product
# otherwise, and the loop's stable dynamics carry that along. Measured: 1e-13 to 1e-11 over
# 2-6.5 s runs (K, a ratio with a small e, up to 1.2e-12 relative).
CLOOP_TOL = 1e-9

# The C transcriptions of Pinocchio's log3, exp3 and matrixToRpy against Pinocchio: the same
# operations (Eigen 3.4 and pinocchio 4.1 sources), so a few ulp of values of order pi.
CLOOP_SO3_ABS = 1e-14

# The compiled FK of a mismatched true arm against pinocchio.framesForwardKinematics: the same
# chain of SE3 products (FK_C_ABS, the generated code's budget against Pinocchio).
CLOOP_FK_ABS = 1e-12

# The C trajectory against PaperTrajectory: the same operations on values of order 1.
CLOOP_TRAJ_ABS = 1e-14

# The MuJoCo plant against the analytic plant (tests/test_sim_mujoco.py).
# Kinematics: MuJoCo composes the URDF's placements in its own order (quaternions, float
# positions); measured 4e-16 m at the tool points, the budget is the FK one with room for the
# quaternion round trip.
MUJOCO_FK_ABS = 1e-9
# The load-compensated F/T sensor against the sum of the contact wrenches on the end
# effector: Newton-Euler on the same MuJoCo state, only rounding (measured 4e-14 N).
MUJOCO_SENSOR_ABS = 1e-9
# The ideal-settings cross-check (no pushes, noise or bias) asked for by issue 14: settling
# time, overshoot and hold RMSE within 5 % relative, the true squeeze within 0.5 N.
MUJOCO_METRIC_REL = 0.05
MUJOCO_SQUEEZE_ABS = 0.5
# A metric (overshoot, hold RMSE) under 1 % of f_d (0.4 N / 0.15 N) is below the resolution
# that matters for tracking (a tenth of the 10 % band, under the 0.2 N sensor noise of the
# real settings): there a relative comparison of two near-zero numbers says nothing, and the
# test asserts that both plants are under it instead (docs/simulation.md, "MuJoCo").
MUJOCO_RESOLUTION_FRAC = 0.01
# Object stiffness measured in MuJoCo (normal force over the tool's geometric depth into the
# face, at the end of the squeeze) against k_e: the contact's own compliance is in series
# (solimp d = 0.99..0.999 on the light plates); measured 0.3-0.6 % low on the plastic box,
# 0.7-0.9 % on the balloon; the prototype reported 1 %. MuJoCo's default solimp
# (0.9, 0.95) makes it several percent softer.
MUJOCO_STIFFNESS_REL = 0.01
# The MuJoCo servo against the first-order lag, a 1 mrad elbow step, as a fraction of the
# step: the servo's second, fast pole (-kp tau / I) delays the first samples (measured 2.2 %
# at 5 ms); once it has died (t >= 25 ms) the slow pole is the lag's (measured 0.3 %; with
# kv = kp tau alone, without the inertia term, 1.2 %).
MUJOCO_SERVO_ABS = 0.05
MUJOCO_SERVO_TAIL_ABS = 0.006

# Rest postures (nnvsic rest-pose) against their approach pose: the IK stops below 1e-6 m and
# rad, then q_rest is written with 6 decimals (a rounding of <= 5e-7 rad per joint, times a
# lever of up to ~1 m, over up to 9 joints: <= 5e-6 m). 2e-5 m and rad leave 4x room; a wrong
# stand-off or yaw is off by centimetres or tenths of a radian.
REST_POSE_ABS = 2e-5

# The F/T filter's lag on a force ramp, measured in the plant against the unfiltered reading:
# the lag of a first-order filter on a ramp is its time constant only once the start
# transient (e^(-t/tau)) has died out, and the ramp is not quite linear (the servo lag
# bends the tool's speed at the start): 10 % of 8 ms, well below the 100 % of a filter off or
# run at the control period instead of the sub-step.
EFFECT_FILTER_LAG_REL = 0.1

# Elastic joints held against a box: the link deflection is (J^T F)/k only in the static
# limit; after 1.5 s at damping ratio 0.7 the residual motion and the change of J over the
# deflection are below 1e-3 relative.
EFFECT_ELASTIC_REL = 1e-3
