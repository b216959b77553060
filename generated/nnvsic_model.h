/*
 * nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
 * file:      nnvsic_model.h (dimensions, work-vector sizes, model name and digest, as macros)
 * made by:   template templates/nnvsic_model.h.j2
 * generator: modelgen 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
 * model:     scene 'default' from default.toml
 * digest:    sha256(config, URDFs) = 52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e
 */
/**
 * @file nnvsic_model.h
 * @brief Dimensions and work-vector sizes of the generated model of scene 'default'.
 *
 * Every exported CasADi function follows CasADi's C calling convention
 * `int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem)`;
 * the caller provides `arg`, `res`, `iw` and `w` of at least the sizes below (no heap).
 * Matrices are dense and column-major.
 */
#ifndef NNVSIC_MODEL_H
#define NNVSIC_MODEL_H

#include "nnvsic_casadi.h"

/** Name of the scene the model was generated from. */
#define NNVSIC_MODEL_NAME "default"
/** sha256 of the config file and both URDFs. */
#define NNVSIC_MODEL_DIGEST "52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e"
/** Version of the generator (modelgen). */
#define NNVSIC_GENERATOR_VERSION "0.1.0"

/** Control period of the config (s). */
#define NNVSIC_DT 0.005

/** Actuated joints of arm1 (nnvsic_arm9.urdf): joint1, joint2, joint3, joint4, joint5, joint6, joint7, joint8, joint9. */
#define NNVSIC_NQ1 9
/** Actuated joints of arm2 (nnvsic_arm9.urdf): joint1, joint2, joint3, joint4, joint5, joint6, joint7, joint8, joint9. */
#define NNVSIC_NQ2 9
/** The larger of NNVSIC_NQ1 and NNVSIC_NQ2. */
#define NNVSIC_NQ_MAX 9

/* nnvsic_fk_arm1: pose p[3], R[3x3] and Jacobian J[6xn] of tool 1 in {W}
 *   inputs:  q[9x1]
 *   outputs: p[3x1], R[3x3], J[6x9]
 */
#define NNVSIC_FK_ARM1_SZ_ARG 1
#define NNVSIC_FK_ARM1_SZ_RES 3
#define NNVSIC_FK_ARM1_SZ_IW 0
#define NNVSIC_FK_ARM1_SZ_W 63

/* nnvsic_fk_arm2: pose p[3], R[3x3] and Jacobian J[6xn] of tool 2 in {W}
 *   inputs:  q[9x1]
 *   outputs: p[3x1], R[3x3], J[6x9]
 */
#define NNVSIC_FK_ARM2_SZ_ARG 1
#define NNVSIC_FK_ARM2_SZ_RES 3
#define NNVSIC_FK_ARM2_SZ_IW 0
#define NNVSIC_FK_ARM2_SZ_W 63

/** Work sizes that fit every exported function (entries of arg, res, iw and w). */
#define NNVSIC_SZ_ARG_MAX 1
#define NNVSIC_SZ_RES_MAX 3
#define NNVSIC_SZ_IW_MAX 0
#define NNVSIC_SZ_W_MAX 63

#endif /* NNVSIC_MODEL_H */
