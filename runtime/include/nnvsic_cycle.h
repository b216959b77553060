/**
 * @file nnvsic_cycle.h
 * @brief One control cycle of the two-level controller (docs/cycle.md), method chosen at run
 *        time, over the generated functions nnvsic_cycle_<method>.
 *
 * Hand-written. No heap, no global state: the work vectors live on the caller's stack, sized
 * at compile time by the macros of the generated nnvsic_model.h. The flat vectors `state`,
 * `params` and `diag` are laid out by the NNVSIC_STATE_*, NNVSIC_PARAM_* and NNVSIC_DIAG_*
 * offsets of nnvsic_model.h.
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

/**
 * @brief Run one control cycle with the law `method` (NNVSIC_METHOD_CIC ... _NNVSIC).
 * @return NNVSIC_OK; NNVSIC_E_ARG for an unknown method or a NULL pointer (outputs untouched);
 *         NNVSIC_E_EVAL if the generated function reports an error.
 */
nnvsic_status nnvsic_cycle_eval(int method, const nnvsic_cycle_in *in, const nnvsic_cycle_out *out);

/** A generated function in CasADi's calling convention. */
typedef int (*nnvsic_generated_fn)(const casadi_real **arg, casadi_real **res, casadi_int *iw,
                                   casadi_real *w, int mem);

/** @brief The generated cycle of `method` (nnvsic_cycle_<method>), NULL for an unknown one. */
nnvsic_generated_fn nnvsic_cycle_function(int method);

/** @brief Lengths of the flat vectors state, params and diag (for bindings). */
void nnvsic_cycle_sizes(int *state_size, int *params_size, int *diag_size);

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_CYCLE_H */
