/**
 * @file nnvsic_kin.h
 * @brief Tool kinematics of both arms, over the generated CasADi functions.
 *
 * Hand-written. No heap, no global state: work vectors live on the caller's stack, sized at
 * compile time by the macros of the generated nnvsic_model.h.
 */
#ifndef NNVSIC_KIN_H
#define NNVSIC_KIN_H

#include "nnvsic_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Pose and Jacobian of the tool point T_i of one arm.
 *
 * @param arm 1 or 2.
 * @param q   joint coordinates, NNVSIC_NQ1 or NNVSIC_NQ2 entries (rad or m).
 * @param p   out: position of T_i in {W}, 3 entries (m).
 * @param R   out: orientation of the tool frame in {W}, 3x3 column-major.
 * @param J   out: Jacobian [v; w] of T_i in {W}, 6 x nq column-major (LOCAL_WORLD_ALIGNED).
 * @return NNVSIC_OK, NNVSIC_E_ARG or NNVSIC_E_EVAL.
 */
nnvsic_status nnvsic_kin_tool_pose(int arm, const nnvsic_real *q, nnvsic_real *p,
                                   nnvsic_real *R, nnvsic_real *J);

/** @brief Number of joint coordinates of arm 1 or 2 (0 for any other index). */
int nnvsic_kin_nq(int arm);

/** @brief sha256 of the config and URDFs the library was generated from (hex string). */
const char *nnvsic_model_digest(void);

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_KIN_H */
