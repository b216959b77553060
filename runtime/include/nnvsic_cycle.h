/**
 * @file nnvsic_cycle.h
 * @brief One control cycle of the two-level controller (docs/cycle.md), method chosen at run
 *        time, over the generated stage functions.
 *
 * Hand-written. The cycle runs as stages (docs/cycle.md, "Stages"): the kinematics of each arm
 * (nnvsic_fk_arm<i>), the object stage (nnvsic_object), the law stage of the method for each
 * arm (nnvsic_law_<method>) and the joint stage of each arm (nnvsic_joint_arm<i>). The firmware
 * step (nnvsic_step) computes the kinematics once and shares them with the wrench conversion
 * and the command limits; nnvsic_cycle_eval computes them itself.
 *
 * No heap, no global state: the work vectors live in a caller-owned nnvsic_cycle_work (or on
 * the stack), sized at compile time by the macros of the generated nnvsic_model.h. The flat
 * vectors `state`, `params` and `diag` are laid out by the NNVSIC_STATE_*, NNVSIC_PARAM_* and
 * NNVSIC_DIAG_* offsets of nnvsic_model.h.
 */
#ifndef NNVSIC_CYCLE_H
#define NNVSIC_CYCLE_H

#include "nnvsic_kin.h"
#include "nnvsic_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Inputs of one cycle. Every pointer must be non-NULL. */
typedef struct {
    const nnvsic_real *q1;     /**< joint coordinates of arm 1, NNVSIC_NQ1 (rad or m) */
    const nnvsic_real *q2;     /**< joint coordinates of arm 2, NNVSIC_NQ2 (rad or m) */
    const nnvsic_real *F1;     /**< wrench [f; tau] of robot 1 on the object at T_1, {W}, 6 (N, N m) */
    const nnvsic_real *F2;     /**< wrench of robot 2 on the object at T_2, {W}, 6 (N, N m) */
    const nnvsic_real *xod;    /**< desired object pose [p; rpy] in {W}, 6 (m, rad) */
    const nnvsic_real *dxod;   /**< its time derivative, 6 (m/s, rad/s) */
    const nnvsic_real *ddxod;  /**< its second time derivative, 6 (m/s^2, rad/s^2) */
    const nnvsic_real *state;  /**< controller state, NNVSIC_STATE_SIZE */
    const nnvsic_real *params; /**< parameters, NNVSIC_PARAM_SIZE */
} nnvsic_cycle_in;

/** Outputs of one cycle. Every pointer must be non-NULL and must not alias an input. */
typedef struct {
    nnvsic_real *q_cmd1;     /**< joint command of arm 1, NNVSIC_NQ1 */
    nnvsic_real *q_cmd2;     /**< joint command of arm 2, NNVSIC_NQ2 */
    nnvsic_real *state_next; /**< state after the cycle, NNVSIC_STATE_SIZE */
    nnvsic_real *diag;       /**< diagnostics, NNVSIC_DIAG_SIZE */
} nnvsic_cycle_out;

/** Kinematics of the measured configuration, as the stages take them. */
typedef struct {
    const nnvsic_real *q[2]; /**< joints of arm 1 and 2 (NNVSIC_NQ1, NNVSIC_NQ2; rad or m) */
    const nnvsic_real *p[2]; /**< tool points p_Ti, {W}, 3 (m) */
    const nnvsic_real *R[2]; /**< tool orientations R_Ti, {W}, 3 x 3 column-major */
    const nnvsic_real *J[2]; /**< Jacobians [v; w] of T_i, {W}, 6 x nq column-major */
} nnvsic_cycle_kin;

/** Work of the staged cycle: the generated code's work vectors and what one stage hands to
 *  the next. Caller-owned, any content on entry. */
typedef struct {
    const casadi_real *arg[NNVSIC_SZ_ARG_MAX + 1]; /**< argument pointers of the generated code */
    casadi_real *res[NNVSIC_SZ_RES_MAX + 1];       /**< result pointers of the generated code */
    casadi_int iw[NNVSIC_SZ_IW_MAX + 1];           /**< integer work of the generated code */
    casadi_real w[NNVSIC_SZ_W_MAX + 1];            /**< real work of the generated code */
    nnvsic_real R_o[9];       /**< R(x_om+), the commanded object orientation, column-major */
    nnvsic_real p_ref[2][3];  /**< tool reference points p_id, {W} (m) */
    nnvsic_real R_ref[2][9];  /**< tool reference orientations R_id, column-major */
} nnvsic_cycle_work;

/**
 * @brief Run one control cycle with the law `method` (NNVSIC_METHOD_CIC ... _NNVSIC).
 *
 * Computes the kinematics of both arms, then the stages of nnvsic_cycle_stages.
 * @return NNVSIC_OK; NNVSIC_E_ARG for an unknown method or a NULL pointer (outputs untouched);
 *         NNVSIC_E_METHOD for a method this build does not hold (outputs untouched);
 *         NNVSIC_E_EVAL if a generated function reports an error.
 */
nnvsic_status nnvsic_cycle_eval(int method, const nnvsic_cycle_in *in, const nnvsic_cycle_out *out);

/**
 * @brief The stages of one cycle after the kinematics: object stage, law stage of each arm,
 *        joint stage of each arm.
 * @param method NNVSIC_METHOD_*, one this build holds (see nnvsic_cycle_has_method).
 * @param kin    the kinematics of both arms at the measured q.
 * @param F1, F2 the wrenches on the object, {W}, at T_i (6 each; N, N m).
 * @param xod, dxod, ddxod, state, params as in nnvsic_cycle_in.
 * @param out    the outputs (no aliasing with the inputs).
 * @param work   caller-owned work.
 * @return NNVSIC_OK, NNVSIC_E_ARG (unknown method), NNVSIC_E_METHOD (not in this build) or
 *         NNVSIC_E_EVAL. No pointer is checked: the caller passes valid ones.
 */
nnvsic_status nnvsic_cycle_stages(int method, const nnvsic_cycle_kin *kin,
                                  const nnvsic_real *F1, const nnvsic_real *F2,
                                  const nnvsic_real *xod, const nnvsic_real *dxod,
                                  const nnvsic_real *ddxod, const nnvsic_real *state,
                                  const nnvsic_real *params, const nnvsic_cycle_out *out,
                                  nnvsic_cycle_work *work);

/**
 * @brief The joint stage of one arm towards a given pose: p_cmd = p_ref + R_o D e, then one
 *        damped least-squares step (docs/cycle.md §7-8).
 *
 * The cycle calls it with the stage results; the runtime's retreat with its target as p_ref,
 * R_o = I and e = 0 (so p_cmd = p_ref).
 * @param arm    0 (arm 1) or 1 (arm 2).
 * @param kin    the kinematics of both arms at the measured q (only arm `arm` is read).
 * @param p_ref  reference point, {W}, 3 (m).
 * @param R_ref  commanded orientation, column-major 9.
 * @param R_o    object orientation, column-major 9.
 * @param e      offset in signed object axes, 3 (m).
 * @param params parameters, NNVSIC_PARAM_SIZE.
 * @param p_cmd  out: commanded tool point, 3 (m).
 * @param q_cmd  out: joint command, NNVSIC_NQ1 or NNVSIC_NQ2.
 * @param work   caller-owned work (its arg, res, iw and w).
 * @return NNVSIC_OK or NNVSIC_E_EVAL.
 */
nnvsic_status nnvsic_joint_step(int arm, const nnvsic_cycle_kin *kin, const nnvsic_real *p_ref,
                                const nnvsic_real *R_ref, const nnvsic_real *R_o,
                                const nnvsic_real *e, const nnvsic_real *params,
                                nnvsic_real *p_cmd, nnvsic_real *q_cmd, nnvsic_cycle_work *work);

/** A generated function in CasADi's calling convention. */
typedef int (*nnvsic_generated_fn)(const casadi_real **arg, casadi_real **res, casadi_int *iw,
                                   casadi_real *w, int mem);

/** @brief The generated law stage of `method` (nnvsic_law_<method>), NULL for an unknown
 *         method or one this build does not hold. */
nnvsic_generated_fn nnvsic_law_function(int method);

/** @brief 1 if this build holds `method` (NNVSIC_HAS_METHOD_<M> defined), else 0. */
int nnvsic_cycle_has_method(int method);

/** @brief Lengths of the flat vectors state, params and diag (for bindings). */
void nnvsic_cycle_sizes(int *state_size, int *params_size, int *diag_size);

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_CYCLE_H */
