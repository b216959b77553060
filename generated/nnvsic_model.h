/*
 * nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
 * file:      nnvsic_model.h (dimensions, work-vector sizes, stage arguments, methods of the build, model name and digest, as macros)
 * made by:   template templates/nnvsic_model.h.j2
 * generator: nnvsic 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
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
 * Unlike CasADi's own convention, every arg[k] and res[k] of an argument must be non-NULL:
 * the generated code reads and writes them without a NULL test (drop_null_checks in
 * modelgen/export/generate.py). Matrices are dense and column-major.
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

/** Actuated joints of arm1 (nnvsic_arm9.urdf), in the order of q (Pinocchio's depth-first
 * order of the URDF tree, not always the file's): joint1, joint2, joint3, joint4, joint5, joint6, joint7, joint8, joint9. */
#define NNVSIC_NQ1 9
/** Actuated joints of arm2 (nnvsic_arm9.urdf), in the order of q (Pinocchio's depth-first
 * order of the URDF tree, not always the file's): joint1, joint2, joint3, joint4, joint5, joint6, joint7, joint8, joint9. */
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

/* nnvsic_object: object stage (docs/cycle.md §2-5): force split, external wrench, HIC, tool references, force errors and contact of both arms
 *   inputs:  p_T1[3x1], p_T2[3x1], F1[6x1], F2[6x1], xod[6x1], dxod[6x1], ddxod[6x1], x_om[6x1], dx_om[6x1], params[195x1]
 *   outputs: x_om_next[6x1], dx_om_next[6x1], R_o[9x1], p_ref1[3x1], R_ref1[9x1], p_ref2[3x1], R_ref2[9x1], df1[3x1], df2[3x1], contact1[1x1], contact2[1x1], f_I[1x1], f_e[6x1], fI[12x1], fM[12x1], Fnet[6x1], diag_x_om[6x1], diag_p_T1[3x1], diag_p_T2[3x1]
 */
#define NNVSIC_OBJECT_SZ_ARG 10
#define NNVSIC_OBJECT_SZ_RES 19
#define NNVSIC_OBJECT_SZ_IW 0
#define NNVSIC_OBJECT_SZ_W 62

/* nnvsic_law_cic: law stage of the CIC method for one arm (docs/cycle.md §6): (e, de, df, contact, theta, phi, k, params) -> (e_next, de_next, diag_e, K, Fhat, theta_next, phi_next, k_next, lyap)
 *   inputs:  e[3x1], de[3x1], df[3x1], contact[1x1], theta[40x1], phi[1x1], k[1x1], params[195x1]
 *   outputs: e_next[3x1], de_next[3x1], diag_e[3x1], K[1x1], Fhat[1x1], theta_next[40x1], phi_next[1x1], k_next[1x1], lyap[1x1]
 */
#define NNVSIC_LAW_CIC_SZ_ARG 8
#define NNVSIC_LAW_CIC_SZ_RES 9
#define NNVSIC_LAW_CIC_SZ_IW 0
#define NNVSIC_LAW_CIC_SZ_W 16

/* nnvsic_law_vdic: law stage of the VDIC method for one arm (docs/cycle.md §6): (e, de, df, contact, theta, phi, k, params) -> (e_next, de_next, diag_e, K, Fhat, theta_next, phi_next, k_next, lyap)
 *   inputs:  e[3x1], de[3x1], df[3x1], contact[1x1], theta[40x1], phi[1x1], k[1x1], params[195x1]
 *   outputs: e_next[3x1], de_next[3x1], diag_e[3x1], K[1x1], Fhat[1x1], theta_next[40x1], phi_next[1x1], k_next[1x1], lyap[1x1]
 */
#define NNVSIC_LAW_VDIC_SZ_ARG 8
#define NNVSIC_LAW_VDIC_SZ_RES 9
#define NNVSIC_LAW_VDIC_SZ_IW 0
#define NNVSIC_LAW_VDIC_SZ_W 18

/* nnvsic_law_vsic: law stage of the VSIC method for one arm (docs/cycle.md §6): (e, de, df, contact, theta, phi, k, params) -> (e_next, de_next, diag_e, K, Fhat, theta_next, phi_next, k_next, lyap)
 *   inputs:  e[3x1], de[3x1], df[3x1], contact[1x1], theta[40x1], phi[1x1], k[1x1], params[195x1]
 *   outputs: e_next[3x1], de_next[3x1], diag_e[3x1], K[1x1], Fhat[1x1], theta_next[40x1], phi_next[1x1], k_next[1x1], lyap[1x1]
 */
#define NNVSIC_LAW_VSIC_SZ_ARG 8
#define NNVSIC_LAW_VSIC_SZ_RES 9
#define NNVSIC_LAW_VSIC_SZ_IW 0
#define NNVSIC_LAW_VSIC_SZ_W 17

/* nnvsic_law_nnvsic: law stage of the NNVSIC method for one arm (docs/cycle.md §6): (e, de, df, contact, theta, phi, k, params) -> (e_next, de_next, diag_e, K, Fhat, theta_next, phi_next, k_next, lyap)
 *   inputs:  e[3x1], de[3x1], df[3x1], contact[1x1], theta[40x1], phi[1x1], k[1x1], params[195x1]
 *   outputs: e_next[3x1], de_next[3x1], diag_e[3x1], K[1x1], Fhat[1x1], theta_next[40x1], phi_next[1x1], k_next[1x1], lyap[1x1]
 */
#define NNVSIC_LAW_NNVSIC_SZ_ARG 8
#define NNVSIC_LAW_NNVSIC_SZ_RES 9
#define NNVSIC_LAW_NNVSIC_SZ_IW 0
#define NNVSIC_LAW_NNVSIC_SZ_W 120

/* nnvsic_joint_arm1: joint stage of arm 1 (docs/cycle.md §7-8): commanded tool point and one damped least-squares step; also arm 2's when both have as many joints, and the retreat's
 *   inputs:  q[9x1], p_T[3x1], R_T[9x1], J[54x1], p_ref[3x1], R_ref[9x1], R_o[9x1], e[3x1], sigma[1x1], q_rest[9x1], q_lo[9x1], q_hi[9x1], params[195x1]
 *   outputs: p_cmd[3x1], q_cmd[9x1]
 */
#define NNVSIC_JOINT_ARM1_SZ_ARG 13
#define NNVSIC_JOINT_ARM1_SZ_RES 2
#define NNVSIC_JOINT_ARM1_SZ_IW 0
#define NNVSIC_JOINT_ARM1_SZ_W 126

/** WNN: nodes and length of one arm's parameter vector theta = [c; b; W]. */
#define NNVSIC_WNN_NODES 8
#define NNVSIC_WNN_NTHETA 40

/** Manipulator-level laws of the control cycle (chosen at run time, nnvsic_init). The
 * numbers are the same in every build; NNVSIC_HAS_METHOD_<M> is defined for the methods whose
 * law stage this build holds (cic, vdic, vsic, nnvsic). */
#define NNVSIC_METHOD_CIC 0
#define NNVSIC_METHOD_VDIC 1
#define NNVSIC_METHOD_VSIC 2
#define NNVSIC_METHOD_NNVSIC 3
#define NNVSIC_N_METHODS 4
/** The methods whose law this build holds (nnvsic_init returns NNVSIC_E_METHOD for the
 * others). */
#define NNVSIC_HAS_METHOD_CIC 1
#define NNVSIC_HAS_METHOD_VDIC 1
#define NNVSIC_HAS_METHOD_VSIC 1
#define NNVSIC_HAS_METHOD_NNVSIC 1
/** Number of methods in this build. */
#define NNVSIC_N_METHODS_BUILT 4

/** 1 when arm 2 has as many joints as arm 1 and runs nnvsic_joint_arm1 (no nnvsic_joint_arm2). */
#define NNVSIC_JOINT_ARM2_IS_ARM1 1

/* Arguments of the nnvsic_object stage (docs/cycle.md, "Stages"):
 * the index of each input in arg[] and of each output in res[] (with its length). */
#define NNVSIC_OBJECT_IN_P_T1 0 /**< p_T1[3] */
#define NNVSIC_OBJECT_IN_P_T2 1 /**< p_T2[3] */
#define NNVSIC_OBJECT_IN_F1 2 /**< F1[6] */
#define NNVSIC_OBJECT_IN_F2 3 /**< F2[6] */
#define NNVSIC_OBJECT_IN_XOD 4 /**< xod[6] */
#define NNVSIC_OBJECT_IN_DXOD 5 /**< dxod[6] */
#define NNVSIC_OBJECT_IN_DDXOD 6 /**< ddxod[6] */
#define NNVSIC_OBJECT_IN_X_OM 7 /**< x_om[6] */
#define NNVSIC_OBJECT_IN_DX_OM 8 /**< dx_om[6] */
#define NNVSIC_OBJECT_IN_PARAMS 9 /**< params[195] */
#define NNVSIC_OBJECT_N_IN 10
#define NNVSIC_OBJECT_OUT_X_OM_NEXT 0 /**< x_om_next[6] */
#define NNVSIC_OBJECT_OUT_DX_OM_NEXT 1 /**< dx_om_next[6] */
#define NNVSIC_OBJECT_OUT_R_O 2 /**< R_o[9] */
#define NNVSIC_OBJECT_OUT_P_REF1 3 /**< p_ref1[3] */
#define NNVSIC_OBJECT_OUT_R_REF1 4 /**< R_ref1[9] */
#define NNVSIC_OBJECT_OUT_P_REF2 5 /**< p_ref2[3] */
#define NNVSIC_OBJECT_OUT_R_REF2 6 /**< R_ref2[9] */
#define NNVSIC_OBJECT_OUT_DF1 7 /**< df1[3] */
#define NNVSIC_OBJECT_OUT_DF2 8 /**< df2[3] */
#define NNVSIC_OBJECT_OUT_CONTACT1 9 /**< contact1[1] */
#define NNVSIC_OBJECT_OUT_CONTACT2 10 /**< contact2[1] */
#define NNVSIC_OBJECT_OUT_F_I 11 /**< f_I[1] */
#define NNVSIC_OBJECT_OUT_F_E 12 /**< f_e[6] */
#define NNVSIC_OBJECT_OUT_FI 13 /**< fI[12] */
#define NNVSIC_OBJECT_OUT_FM 14 /**< fM[12] */
#define NNVSIC_OBJECT_OUT_FNET 15 /**< Fnet[6] */
#define NNVSIC_OBJECT_OUT_DIAG_X_OM 16 /**< diag_x_om[6] */
#define NNVSIC_OBJECT_OUT_DIAG_P_T1 17 /**< diag_p_T1[3] */
#define NNVSIC_OBJECT_OUT_DIAG_P_T2 18 /**< diag_p_T2[3] */
#define NNVSIC_OBJECT_N_OUT 19

/* Arguments of the nnvsic_law_<method> stage (docs/cycle.md, "Stages"):
 * the index of each input in arg[] and of each output in res[] (with its length). */
#define NNVSIC_LAW_IN_E 0 /**< e[3] */
#define NNVSIC_LAW_IN_DE 1 /**< de[3] */
#define NNVSIC_LAW_IN_DF 2 /**< df[3] */
#define NNVSIC_LAW_IN_CONTACT 3 /**< contact[1] */
#define NNVSIC_LAW_IN_THETA 4 /**< theta[40] */
#define NNVSIC_LAW_IN_PHI 5 /**< phi[1] */
#define NNVSIC_LAW_IN_K 6 /**< k[1] */
#define NNVSIC_LAW_IN_PARAMS 7 /**< params[195] */
#define NNVSIC_LAW_N_IN 8
#define NNVSIC_LAW_OUT_E_NEXT 0 /**< e_next[3] */
#define NNVSIC_LAW_OUT_DE_NEXT 1 /**< de_next[3] */
#define NNVSIC_LAW_OUT_DIAG_E 2 /**< diag_e[3] */
#define NNVSIC_LAW_OUT_K 3 /**< K[1] */
#define NNVSIC_LAW_OUT_FHAT 4 /**< Fhat[1] */
#define NNVSIC_LAW_OUT_THETA_NEXT 5 /**< theta_next[40] */
#define NNVSIC_LAW_OUT_PHI_NEXT 6 /**< phi_next[1] */
#define NNVSIC_LAW_OUT_K_NEXT 7 /**< k_next[1] */
#define NNVSIC_LAW_OUT_LYAP 8 /**< lyap[1] */
#define NNVSIC_LAW_N_OUT 9

/* Arguments of the nnvsic_joint_arm<i> stage (docs/cycle.md, "Stages"):
 * the index of each input in arg[] and of each output in res[] (with its length). */
#define NNVSIC_JOINT_IN_Q 0 /**< q[9] */
#define NNVSIC_JOINT_IN_P_T 1 /**< p_T[3] */
#define NNVSIC_JOINT_IN_R_T 2 /**< R_T[9] */
#define NNVSIC_JOINT_IN_J 3 /**< J[54] */
#define NNVSIC_JOINT_IN_P_REF 4 /**< p_ref[3] */
#define NNVSIC_JOINT_IN_R_REF 5 /**< R_ref[9] */
#define NNVSIC_JOINT_IN_R_O 6 /**< R_o[9] */
#define NNVSIC_JOINT_IN_E 7 /**< e[3] */
#define NNVSIC_JOINT_IN_SIGMA 8 /**< sigma[1] */
#define NNVSIC_JOINT_IN_Q_REST 9 /**< q_rest[9] */
#define NNVSIC_JOINT_IN_Q_LO 10 /**< q_lo[9] */
#define NNVSIC_JOINT_IN_Q_HI 11 /**< q_hi[9] */
#define NNVSIC_JOINT_IN_PARAMS 12 /**< params[195] */
#define NNVSIC_JOINT_N_IN 13
#define NNVSIC_JOINT_OUT_P_CMD 0 /**< p_cmd[3] */
#define NNVSIC_JOINT_OUT_Q_CMD 1 /**< q_cmd[9] */
#define NNVSIC_JOINT_N_OUT 2

/* Layout of the flat `state` vector of the control cycle (docs/cycle.md):
 * NNVSIC_STATE_<BLOCK> is the offset of a block, NNVSIC_STATE_<BLOCK>_N its
 * length. */
#define NNVSIC_STATE_SIZE 108
#define NNVSIC_STATE_X_OM 0 /**< [m|rad] commanded object pose [p; rpy] in {W} (HIC state) */
#define NNVSIC_STATE_X_OM_N 6
#define NNVSIC_STATE_DX_OM 6 /**< [m/s|rad/s] its rate */
#define NNVSIC_STATE_DX_OM_N 6
#define NNVSIC_STATE_E1 12 /**< [m] offset of arm 1's command from its reference, signed {O} axes */
#define NNVSIC_STATE_E1_N 3
#define NNVSIC_STATE_DE1 15 /**< [m/s] its rate */
#define NNVSIC_STATE_DE1_N 3
#define NNVSIC_STATE_E2 18 /**< [m] offset of arm 2's command from its reference, signed {O} axes */
#define NNVSIC_STATE_E2_N 3
#define NNVSIC_STATE_DE2 21 /**< [m/s] its rate */
#define NNVSIC_STATE_DE2_N 3
#define NNVSIC_STATE_THETA1 24 /**< [mixed] WNN parameters [c; b; W] of arm 1 (NNVSIC) */
#define NNVSIC_STATE_THETA1_N 40
#define NNVSIC_STATE_THETA2 64 /**< [mixed] WNN parameters [c; b; W] of arm 2 (NNVSIC) */
#define NNVSIC_STATE_THETA2_N 40
#define NNVSIC_STATE_PHI1 104 /**< [m/s] adaptive term Phi of arm 1 (VDIC) */
#define NNVSIC_STATE_PHI1_N 1
#define NNVSIC_STATE_PHI2 105 /**< [m/s] adaptive term Phi of arm 2 (VDIC) */
#define NNVSIC_STATE_PHI2_N 1
#define NNVSIC_STATE_K1 106 /**< [N/m] adaptive stiffness of arm 1 (VSIC) */
#define NNVSIC_STATE_K1_N 1
#define NNVSIC_STATE_K2 107 /**< [N/m] adaptive stiffness of arm 2 (VSIC) */
#define NNVSIC_STATE_K2_N 1

/* Layout of the flat `params` vector of the control cycle (docs/cycle.md):
 * NNVSIC_PARAM_<BLOCK> is the offset of a block, NNVSIC_PARAM_<BLOCK>_N its
 * length. */
#define NNVSIC_PARAM_SIZE 195
#define NNVSIC_PARAM_SCENE_DT 0 /**< [s] control period (from [scene] dt) */
#define NNVSIC_PARAM_SCENE_DT_N 1
#define NNVSIC_PARAM_SCENE_T_REF 1 /**< [s] sample period of the per-sample gains sigma, lambda (from [scene] t_ref) */
#define NNVSIC_PARAM_SCENE_T_REF_N 1
#define NNVSIC_PARAM_SCENE_GRAVITY 2 /**< [m/s^2] gravity acceleration (from [scene] gravity) */
#define NNVSIC_PARAM_SCENE_GRAVITY_N 1
#define NNVSIC_PARAM_OBJECT_MASS_ESTIMATE 3 /**< [kg] estimated object mass (from [object] mass_estimate) */
#define NNVSIC_PARAM_OBJECT_MASS_ESTIMATE_N 1
#define NNVSIC_PARAM_HIC_M 4 /**< [kg|kg m^2] object-level inertia per axis (from [hic] M) */
#define NNVSIC_PARAM_HIC_M_N 6
#define NNVSIC_PARAM_HIC_B 10 /**< [N s/m|N m s] object-level damping per axis (from [hic] B) */
#define NNVSIC_PARAM_HIC_B_N 6
#define NNVSIC_PARAM_HIC_K 16 /**< [N/m|N m] object-level stiffness per axis (from [hic] K) */
#define NNVSIC_PARAM_HIC_K_N 6
#define NNVSIC_PARAM_HIC_MU_X 22 /**< [-] position-mode selector (from [hic] mu_x) */
#define NNVSIC_PARAM_HIC_MU_X_N 1
#define NNVSIC_PARAM_HIC_MU_F 23 /**< [-] force-mode selector (from [hic] mu_f) */
#define NNVSIC_PARAM_HIC_MU_F_N 1
#define NNVSIC_PARAM_HIC_F_ED 24 /**< [N|N m] desired external wrench (force mode) (from [hic] f_ed) */
#define NNVSIC_PARAM_HIC_F_ED_N 6
#define NNVSIC_PARAM_SPLIT_FE_DEADBAND_FORCE 30 /**< [N] dead band of the force components of f_e (from [split] fe_deadband_force) */
#define NNVSIC_PARAM_SPLIT_FE_DEADBAND_FORCE_N 1
#define NNVSIC_PARAM_SPLIT_FE_DEADBAND_TORQUE 31 /**< [N m] dead band of the torque components of f_e (from [split] fe_deadband_torque) */
#define NNVSIC_PARAM_SPLIT_FE_DEADBAND_TORQUE_N 1
#define NNVSIC_PARAM_SPLIT_FE_ACCEL 32 /**< [-] 1: add m xdd_od to f_e; 0: not (from [split] fe_accel) */
#define NNVSIC_PARAM_SPLIT_FE_ACCEL_N 1
#define NNVSIC_PARAM_OBJECT_R1 33 /**< [m] grasp offset of tool 1 in {O} (estimated geometry) (from [object] width_estimate) */
#define NNVSIC_PARAM_OBJECT_R1_N 3
#define NNVSIC_PARAM_OBJECT_R2 36 /**< [m] grasp offset of tool 2 in {O} (from [object] width_estimate) */
#define NNVSIC_PARAM_OBJECT_R2_N 3
#define NNVSIC_PARAM_OBJECT_ROT1 39 /**< [-] grasp orientation of tool 1 in {O}, column-major (from [object] grasp1_rpy) */
#define NNVSIC_PARAM_OBJECT_ROT1_N 9
#define NNVSIC_PARAM_OBJECT_ROT2 48 /**< [-] grasp orientation of tool 2 in {O}, column-major (from [object] grasp2_rpy) */
#define NNVSIC_PARAM_OBJECT_ROT2_N 9
#define NNVSIC_PARAM_FORCE_F_D 57 /**< [N] desired internal force (from [force] f_d) */
#define NNVSIC_PARAM_FORCE_F_D_N 1
#define NNVSIC_PARAM_FORCE_F_CONTACT 58 /**< [N] normal force of contact (adaptation gate) (from [force] f_contact) */
#define NNVSIC_PARAM_FORCE_F_CONTACT_N 1
#define NNVSIC_PARAM_FORCE_E_MAX 59 /**< [m] bound on each component of e_i (from [force] e_max) */
#define NNVSIC_PARAM_FORCE_E_MAX_N 1
#define NNVSIC_PARAM_FORCE_TANGENTIAL_K 60 /**< [N/m] stiffness of the tangential axes of every method (from [force] tangential_K) */
#define NNVSIC_PARAM_FORCE_TANGENTIAL_K_N 1
#define NNVSIC_PARAM_CIC_M 61 /**< [kg] CIC inertia (from [cic] M) */
#define NNVSIC_PARAM_CIC_M_N 1
#define NNVSIC_PARAM_CIC_B 62 /**< [N s/m] CIC damping (from [cic] B) */
#define NNVSIC_PARAM_CIC_B_N 1
#define NNVSIC_PARAM_CIC_K 63 /**< [N/m] CIC stiffness (from [cic] K) */
#define NNVSIC_PARAM_CIC_K_N 1
#define NNVSIC_PARAM_VDIC_M 64 /**< [kg] VDIC inertia (from [vdic] M) */
#define NNVSIC_PARAM_VDIC_M_N 1
#define NNVSIC_PARAM_VDIC_B 65 /**< [N s/m] VDIC damping (from [vdic] B) */
#define NNVSIC_PARAM_VDIC_B_N 1
#define NNVSIC_PARAM_VDIC_SIGMA 66 /**< [-] VDIC update rate per t_ref (from [vdic] sigma) */
#define NNVSIC_PARAM_VDIC_SIGMA_N 1
#define NNVSIC_PARAM_VDIC_PHI_MAX 67 /**< [m/s] VDIC bound on |Phi| (from [vdic] phi_max) */
#define NNVSIC_PARAM_VDIC_PHI_MAX_N 1
#define NNVSIC_PARAM_VDIC_HOLD_WITHOUT_CONTACT 68 /**< [-] 1: hold Phi without contact (from [vdic] hold_without_contact) */
#define NNVSIC_PARAM_VDIC_HOLD_WITHOUT_CONTACT_N 1
#define NNVSIC_PARAM_VDIC_TAU 69 /**< [s] time base of sigma: M/B (impedance) or t_ref (sample) (from [scene] t_ref, [vdic] M, [vdic] B, [vdic] time_base) */
#define NNVSIC_PARAM_VDIC_TAU_N 1
#define NNVSIC_PARAM_VSIC_M 70 /**< [kg] VSIC inertia (from [vsic] M) */
#define NNVSIC_PARAM_VSIC_M_N 1
#define NNVSIC_PARAM_VSIC_B 71 /**< [N s/m] VSIC damping (from [vsic] B) */
#define NNVSIC_PARAM_VSIC_B_N 1
#define NNVSIC_PARAM_VSIC_LAM 72 /**< [1/m] VSIC update rate per t_ref (from [vsic] lam) */
#define NNVSIC_PARAM_VSIC_LAM_N 1
#define NNVSIC_PARAM_VSIC_K_MAX 73 /**< [N/m] VSIC bound on K (from [vsic] K_max) */
#define NNVSIC_PARAM_VSIC_K_MAX_N 1
#define NNVSIC_PARAM_VSIC_SIGN 74 /**< [-] -1: K falls with df (descent); +1: K grows (printed) (from [vsic] law) */
#define NNVSIC_PARAM_VSIC_SIGN_N 1
#define NNVSIC_PARAM_VSIC_HOLD_WITHOUT_CONTACT 75 /**< [-] 1: hold K without contact (from [vsic] hold_without_contact) */
#define NNVSIC_PARAM_VSIC_HOLD_WITHOUT_CONTACT_N 1
#define NNVSIC_PARAM_VSIC_TARGET 76 /**< [-] 1: K pulls e towards vsic_depth against -f (law target) (from [vsic] law) */
#define NNVSIC_PARAM_VSIC_TARGET_N 1
#define NNVSIC_PARAM_VSIC_DEPTH 77 /**< [m] depth of the target behind the estimated surface (from [vsic] depth) */
#define NNVSIC_PARAM_VSIC_DEPTH_N 1
#define NNVSIC_PARAM_NNVSIC_M 78 /**< [kg] NNVSIC inertia (from [nnvsic] M) */
#define NNVSIC_PARAM_NNVSIC_M_N 1
#define NNVSIC_PARAM_NNVSIC_B 79 /**< [N s/m] NNVSIC damping (from [nnvsic] B) */
#define NNVSIC_PARAM_NNVSIC_B_N 1
#define NNVSIC_PARAM_NNVSIC_BETA1 80 /**< [1/s] leakage gain (from [nnvsic] beta1) */
#define NNVSIC_PARAM_NNVSIC_BETA1_N 1
#define NNVSIC_PARAM_NNVSIC_BETA2 81 /**< [-] force-error gain (from [nnvsic] beta2) */
#define NNVSIC_PARAM_NNVSIC_BETA2_N 1
#define NNVSIC_PARAM_NNVSIC_SIGN 82 /**< [-] sign of the beta2 term: -1 descent, +1 as printed (from [nnvsic] law) */
#define NNVSIC_PARAM_NNVSIC_SIGN_N 1
#define NNVSIC_PARAM_NNVSIC_LEAK0 83 /**< [-] 1: leak towards theta0; 0: towards 0 (as printed) (from [nnvsic] law) */
#define NNVSIC_PARAM_NNVSIC_LEAK0_N 1
#define NNVSIC_PARAM_NNVSIC_PROJECT 84 /**< [-] 1: project theta into its bounds; 0: not (from [nnvsic] law) */
#define NNVSIC_PARAM_NNVSIC_PROJECT_N 1
#define NNVSIC_PARAM_NNVSIC_INV_MASS 85 /**< [-] 1: scale the Gamma e' term by 1/M (from [nnvsic] inv_mass) */
#define NNVSIC_PARAM_NNVSIC_INV_MASS_N 1
#define NNVSIC_PARAM_NNVSIC_ERROR_TERM 86 /**< [-] 1: the Gamma term takes e instead of e' (error_term offset); 0: e' (rate) (from [nnvsic] error_term) */
#define NNVSIC_PARAM_NNVSIC_ERROR_TERM_N 1
#define NNVSIC_PARAM_NNVSIC_OUTPUT 87 /**< [-] 1: the WNN output is K(t), the law's term K e (output stiffness) (from [nnvsic] output) */
#define NNVSIC_PARAM_NNVSIC_OUTPUT_N 1
#define NNVSIC_PARAM_NNVSIC_RATE_C 88 /**< [-] adaptation rate of the centres c (multiplies their rows) (from [nnvsic] law, [nnvsic] rate_c) */
#define NNVSIC_PARAM_NNVSIC_RATE_C_N 1
#define NNVSIC_PARAM_NNVSIC_RATE_B 89 /**< [-] adaptation rate of the widths b (from [nnvsic] law, [nnvsic] rate_b) */
#define NNVSIC_PARAM_NNVSIC_RATE_B_N 1
#define NNVSIC_PARAM_NNVSIC_RATE_W 90 /**< [-] adaptation rate of the weights W (from [nnvsic] law, [nnvsic] rate_w) */
#define NNVSIC_PARAM_NNVSIC_RATE_W_N 1
#define NNVSIC_PARAM_NNVSIC_HOLD_WITHOUT_CONTACT 91 /**< [-] 1: hold theta without contact (from [nnvsic] hold_without_contact) */
#define NNVSIC_PARAM_NNVSIC_HOLD_WITHOUT_CONTACT_N 1
#define NNVSIC_PARAM_NNVSIC_E_SCALE 92 /**< [m] e_s (from [nnvsic] e_scale) */
#define NNVSIC_PARAM_NNVSIC_E_SCALE_N 1
#define NNVSIC_PARAM_NNVSIC_F_SCALE 93 /**< [N] f_s (from [nnvsic] f_scale) */
#define NNVSIC_PARAM_NNVSIC_F_SCALE_N 1
#define NNVSIC_PARAM_NNVSIC_B_MIN 94 /**< [-] projection: lower bound of b (from [nnvsic] b_min) */
#define NNVSIC_PARAM_NNVSIC_B_MIN_N 1
#define NNVSIC_PARAM_NNVSIC_W_MAX 95 /**< [N] projection: bound on |W| (from [nnvsic] w_max) */
#define NNVSIC_PARAM_NNVSIC_W_MAX_N 1
#define NNVSIC_PARAM_NNVSIC_C_MAX 96 /**< [-] projection: bound on |c| (from [nnvsic] c_max) */
#define NNVSIC_PARAM_NNVSIC_C_MAX_N 1
#define NNVSIC_PARAM_NNVSIC_K_EPS 97 /**< [m] guard of the reported stiffness (from [nnvsic] k_eps) */
#define NNVSIC_PARAM_NNVSIC_K_EPS_N 1
#define NNVSIC_PARAM_NNVSIC_THETA0 98 /**< [mixed] initial WNN parameters (and leakage target) (from [nnvsic] w0, [nnvsic] b0, [nnvsic] c_span) */
#define NNVSIC_PARAM_NNVSIC_THETA0_N 40
#define NNVSIC_PARAM_IK_DAMPING 138 /**< [-] DLS damping lambda (from [ik] damping) */
#define NNVSIC_PARAM_IK_DAMPING_N 1
#define NNVSIC_PARAM_IK_GAIN 139 /**< [-] fraction of the pose error removed per cycle (from [ik] gain) */
#define NNVSIC_PARAM_IK_GAIN_N 1
#define NNVSIC_PARAM_IK_K_NULL 140 /**< [-] null-space pull towards q_rest (from [ik] k_null) */
#define NNVSIC_PARAM_IK_K_NULL_N 1
#define NNVSIC_PARAM_ARM1_Q_REST 141 /**< [rad|m] rest posture of arm 1 (from [arm1] q_rest) */
#define NNVSIC_PARAM_ARM1_Q_REST_N 9
#define NNVSIC_PARAM_IK_Q_LO1 150 /**< [rad|m] lowest command of arm 1 (limit + margin) (from [ik] q_margin) */
#define NNVSIC_PARAM_IK_Q_LO1_N 9
#define NNVSIC_PARAM_IK_Q_HI1 159 /**< [rad|m] highest command of arm 1 (limit - margin) (from [ik] q_margin) */
#define NNVSIC_PARAM_IK_Q_HI1_N 9
#define NNVSIC_PARAM_ARM2_Q_REST 168 /**< [rad|m] rest posture of arm 2 (from [arm2] q_rest) */
#define NNVSIC_PARAM_ARM2_Q_REST_N 9
#define NNVSIC_PARAM_IK_Q_LO2 177 /**< [rad|m] lowest command of arm 2 (from [ik] q_margin) */
#define NNVSIC_PARAM_IK_Q_LO2_N 9
#define NNVSIC_PARAM_IK_Q_HI2 186 /**< [rad|m] highest command of arm 2 (from [ik] q_margin) */
#define NNVSIC_PARAM_IK_Q_HI2_N 9
/* The blocks' names before they took the TOML names (docs/params.md), kept as aliases so that
 * firmware written against them still builds (NNVSIC_PARAM_Q_REST1 is NNVSIC_PARAM_ARM1_Q_REST). */
#define NNVSIC_PARAM_DT NNVSIC_PARAM_SCENE_DT
#define NNVSIC_PARAM_DT_N NNVSIC_PARAM_SCENE_DT_N
#define NNVSIC_PARAM_E_MAX NNVSIC_PARAM_FORCE_E_MAX
#define NNVSIC_PARAM_E_MAX_N NNVSIC_PARAM_FORCE_E_MAX_N
#define NNVSIC_PARAM_F_CONTACT NNVSIC_PARAM_FORCE_F_CONTACT
#define NNVSIC_PARAM_F_CONTACT_N NNVSIC_PARAM_FORCE_F_CONTACT_N
#define NNVSIC_PARAM_F_D NNVSIC_PARAM_FORCE_F_D
#define NNVSIC_PARAM_F_D_N NNVSIC_PARAM_FORCE_F_D_N
#define NNVSIC_PARAM_F_ED NNVSIC_PARAM_HIC_F_ED
#define NNVSIC_PARAM_F_ED_N NNVSIC_PARAM_HIC_F_ED_N
#define NNVSIC_PARAM_FE_ACCEL NNVSIC_PARAM_SPLIT_FE_ACCEL
#define NNVSIC_PARAM_FE_ACCEL_N NNVSIC_PARAM_SPLIT_FE_ACCEL_N
#define NNVSIC_PARAM_FE_DB_FORCE NNVSIC_PARAM_SPLIT_FE_DEADBAND_FORCE
#define NNVSIC_PARAM_FE_DB_FORCE_N NNVSIC_PARAM_SPLIT_FE_DEADBAND_FORCE_N
#define NNVSIC_PARAM_FE_DB_TORQUE NNVSIC_PARAM_SPLIT_FE_DEADBAND_TORQUE
#define NNVSIC_PARAM_FE_DB_TORQUE_N NNVSIC_PARAM_SPLIT_FE_DEADBAND_TORQUE_N
#define NNVSIC_PARAM_GRAVITY NNVSIC_PARAM_SCENE_GRAVITY
#define NNVSIC_PARAM_GRAVITY_N NNVSIC_PARAM_SCENE_GRAVITY_N
#define NNVSIC_PARAM_MASS NNVSIC_PARAM_OBJECT_MASS_ESTIMATE
#define NNVSIC_PARAM_MASS_N NNVSIC_PARAM_OBJECT_MASS_ESTIMATE_N
#define NNVSIC_PARAM_MU_F NNVSIC_PARAM_HIC_MU_F
#define NNVSIC_PARAM_MU_F_N NNVSIC_PARAM_HIC_MU_F_N
#define NNVSIC_PARAM_MU_X NNVSIC_PARAM_HIC_MU_X
#define NNVSIC_PARAM_MU_X_N NNVSIC_PARAM_HIC_MU_X_N
#define NNVSIC_PARAM_NN_B NNVSIC_PARAM_NNVSIC_B
#define NNVSIC_PARAM_NN_B_N NNVSIC_PARAM_NNVSIC_B_N
#define NNVSIC_PARAM_NN_M NNVSIC_PARAM_NNVSIC_M
#define NNVSIC_PARAM_NN_M_N NNVSIC_PARAM_NNVSIC_M_N
#define NNVSIC_PARAM_NN_B_MIN NNVSIC_PARAM_NNVSIC_B_MIN
#define NNVSIC_PARAM_NN_B_MIN_N NNVSIC_PARAM_NNVSIC_B_MIN_N
#define NNVSIC_PARAM_NN_BETA1 NNVSIC_PARAM_NNVSIC_BETA1
#define NNVSIC_PARAM_NN_BETA1_N NNVSIC_PARAM_NNVSIC_BETA1_N
#define NNVSIC_PARAM_NN_BETA2 NNVSIC_PARAM_NNVSIC_BETA2
#define NNVSIC_PARAM_NN_BETA2_N NNVSIC_PARAM_NNVSIC_BETA2_N
#define NNVSIC_PARAM_NN_C_MAX NNVSIC_PARAM_NNVSIC_C_MAX
#define NNVSIC_PARAM_NN_C_MAX_N NNVSIC_PARAM_NNVSIC_C_MAX_N
#define NNVSIC_PARAM_NN_E_SCALE NNVSIC_PARAM_NNVSIC_E_SCALE
#define NNVSIC_PARAM_NN_E_SCALE_N NNVSIC_PARAM_NNVSIC_E_SCALE_N
#define NNVSIC_PARAM_NN_F_SCALE NNVSIC_PARAM_NNVSIC_F_SCALE
#define NNVSIC_PARAM_NN_F_SCALE_N NNVSIC_PARAM_NNVSIC_F_SCALE_N
#define NNVSIC_PARAM_NN_GATE NNVSIC_PARAM_NNVSIC_HOLD_WITHOUT_CONTACT
#define NNVSIC_PARAM_NN_GATE_N NNVSIC_PARAM_NNVSIC_HOLD_WITHOUT_CONTACT_N
#define NNVSIC_PARAM_NN_INV_MASS NNVSIC_PARAM_NNVSIC_INV_MASS
#define NNVSIC_PARAM_NN_INV_MASS_N NNVSIC_PARAM_NNVSIC_INV_MASS_N
#define NNVSIC_PARAM_NN_K_EPS NNVSIC_PARAM_NNVSIC_K_EPS
#define NNVSIC_PARAM_NN_K_EPS_N NNVSIC_PARAM_NNVSIC_K_EPS_N
#define NNVSIC_PARAM_NN_K_OUT NNVSIC_PARAM_NNVSIC_OUTPUT
#define NNVSIC_PARAM_NN_K_OUT_N NNVSIC_PARAM_NNVSIC_OUTPUT_N
#define NNVSIC_PARAM_NN_LEAK0 NNVSIC_PARAM_NNVSIC_LEAK0
#define NNVSIC_PARAM_NN_LEAK0_N NNVSIC_PARAM_NNVSIC_LEAK0_N
#define NNVSIC_PARAM_NN_PROJECT NNVSIC_PARAM_NNVSIC_PROJECT
#define NNVSIC_PARAM_NN_PROJECT_N NNVSIC_PARAM_NNVSIC_PROJECT_N
#define NNVSIC_PARAM_NN_RATE_B NNVSIC_PARAM_NNVSIC_RATE_B
#define NNVSIC_PARAM_NN_RATE_B_N NNVSIC_PARAM_NNVSIC_RATE_B_N
#define NNVSIC_PARAM_NN_RATE_C NNVSIC_PARAM_NNVSIC_RATE_C
#define NNVSIC_PARAM_NN_RATE_C_N NNVSIC_PARAM_NNVSIC_RATE_C_N
#define NNVSIC_PARAM_NN_RATE_W NNVSIC_PARAM_NNVSIC_RATE_W
#define NNVSIC_PARAM_NN_RATE_W_N NNVSIC_PARAM_NNVSIC_RATE_W_N
#define NNVSIC_PARAM_NN_SIGN NNVSIC_PARAM_NNVSIC_SIGN
#define NNVSIC_PARAM_NN_SIGN_N NNVSIC_PARAM_NNVSIC_SIGN_N
#define NNVSIC_PARAM_NN_THETA0 NNVSIC_PARAM_NNVSIC_THETA0
#define NNVSIC_PARAM_NN_THETA0_N NNVSIC_PARAM_NNVSIC_THETA0_N
#define NNVSIC_PARAM_NN_USE_E NNVSIC_PARAM_NNVSIC_ERROR_TERM
#define NNVSIC_PARAM_NN_USE_E_N NNVSIC_PARAM_NNVSIC_ERROR_TERM_N
#define NNVSIC_PARAM_NN_W_MAX NNVSIC_PARAM_NNVSIC_W_MAX
#define NNVSIC_PARAM_NN_W_MAX_N NNVSIC_PARAM_NNVSIC_W_MAX_N
#define NNVSIC_PARAM_Q_HI1 NNVSIC_PARAM_IK_Q_HI1
#define NNVSIC_PARAM_Q_HI1_N NNVSIC_PARAM_IK_Q_HI1_N
#define NNVSIC_PARAM_Q_HI2 NNVSIC_PARAM_IK_Q_HI2
#define NNVSIC_PARAM_Q_HI2_N NNVSIC_PARAM_IK_Q_HI2_N
#define NNVSIC_PARAM_Q_LO1 NNVSIC_PARAM_IK_Q_LO1
#define NNVSIC_PARAM_Q_LO1_N NNVSIC_PARAM_IK_Q_LO1_N
#define NNVSIC_PARAM_Q_LO2 NNVSIC_PARAM_IK_Q_LO2
#define NNVSIC_PARAM_Q_LO2_N NNVSIC_PARAM_IK_Q_LO2_N
#define NNVSIC_PARAM_Q_REST1 NNVSIC_PARAM_ARM1_Q_REST
#define NNVSIC_PARAM_Q_REST1_N NNVSIC_PARAM_ARM1_Q_REST_N
#define NNVSIC_PARAM_Q_REST2 NNVSIC_PARAM_ARM2_Q_REST
#define NNVSIC_PARAM_Q_REST2_N NNVSIC_PARAM_ARM2_Q_REST_N
#define NNVSIC_PARAM_R1 NNVSIC_PARAM_OBJECT_R1
#define NNVSIC_PARAM_R1_N NNVSIC_PARAM_OBJECT_R1_N
#define NNVSIC_PARAM_R2 NNVSIC_PARAM_OBJECT_R2
#define NNVSIC_PARAM_R2_N NNVSIC_PARAM_OBJECT_R2_N
#define NNVSIC_PARAM_ROT1 NNVSIC_PARAM_OBJECT_ROT1
#define NNVSIC_PARAM_ROT1_N NNVSIC_PARAM_OBJECT_ROT1_N
#define NNVSIC_PARAM_ROT2 NNVSIC_PARAM_OBJECT_ROT2
#define NNVSIC_PARAM_ROT2_N NNVSIC_PARAM_OBJECT_ROT2_N
#define NNVSIC_PARAM_T_REF NNVSIC_PARAM_SCENE_T_REF
#define NNVSIC_PARAM_T_REF_N NNVSIC_PARAM_SCENE_T_REF_N
#define NNVSIC_PARAM_TAN_K NNVSIC_PARAM_FORCE_TANGENTIAL_K
#define NNVSIC_PARAM_TAN_K_N NNVSIC_PARAM_FORCE_TANGENTIAL_K_N
#define NNVSIC_PARAM_VDIC_GATE NNVSIC_PARAM_VDIC_HOLD_WITHOUT_CONTACT
#define NNVSIC_PARAM_VDIC_GATE_N NNVSIC_PARAM_VDIC_HOLD_WITHOUT_CONTACT_N
#define NNVSIC_PARAM_VSIC_GATE NNVSIC_PARAM_VSIC_HOLD_WITHOUT_CONTACT
#define NNVSIC_PARAM_VSIC_GATE_N NNVSIC_PARAM_VSIC_HOLD_WITHOUT_CONTACT_N

/* Layout of the flat `diag` vector of the control cycle (docs/cycle.md):
 * NNVSIC_DIAG_<BLOCK> is the offset of a block, NNVSIC_DIAG_<BLOCK>_N its
 * length. */
#define NNVSIC_DIAG_SIZE 75
#define NNVSIC_DIAG_F_I 0 /**< [N] tracked internal force 1/2 sum_i n_i . f_Ii (compression > 0) */
#define NNVSIC_DIAG_F_I_N 1
#define NNVSIC_DIAG_F_E 1 /**< [N|N m] external wrench estimate on the object, {W} */
#define NNVSIC_DIAG_F_E_N 6
#define NNVSIC_DIAG_FI 7 /**< [N|N m] internal wrenches [f_I1; f_I2], {W} */
#define NNVSIC_DIAG_FI_N 12
#define NNVSIC_DIAG_FM 19 /**< [N|N m] motion wrenches [f_M1; f_M2], {W} */
#define NNVSIC_DIAG_FM_N 12
#define NNVSIC_DIAG_FNET 31 /**< [N|N m] net wrench G F on the object at its centre, {W} */
#define NNVSIC_DIAG_FNET_N 6
#define NNVSIC_DIAG_X_OM 37 /**< [m|rad] commanded object pose after this cycle */
#define NNVSIC_DIAG_X_OM_N 6
#define NNVSIC_DIAG_K1 43 /**< [N/m] reported stiffness of arm 1 on the squeeze axis */
#define NNVSIC_DIAG_K1_N 1
#define NNVSIC_DIAG_K2 44 /**< [N/m] reported stiffness of arm 2 */
#define NNVSIC_DIAG_K2_N 1
#define NNVSIC_DIAG_FHAT1 45 /**< [N] WNN output of arm 1 (NNVSIC; 0 otherwise) */
#define NNVSIC_DIAG_FHAT1_N 1
#define NNVSIC_DIAG_FHAT2 46 /**< [N] WNN output of arm 2 */
#define NNVSIC_DIAG_FHAT2_N 1
#define NNVSIC_DIAG_LYAP1 47 /**< [1/s] margin of the paper's Lyapunov condition for arm 1, min(alpha_1, alpha_2) (NNVSIC; 0 otherwise) */
#define NNVSIC_DIAG_LYAP1_N 1
#define NNVSIC_DIAG_LYAP2 48 /**< [1/s] the same for arm 2 */
#define NNVSIC_DIAG_LYAP2_N 1
#define NNVSIC_DIAG_E1 49 /**< [m] offset e_1 after this cycle */
#define NNVSIC_DIAG_E1_N 3
#define NNVSIC_DIAG_E2 52 /**< [m] offset e_2 after this cycle */
#define NNVSIC_DIAG_E2_N 3
#define NNVSIC_DIAG_DF1 55 /**< [N] force error df_1 (signed {O} axes) */
#define NNVSIC_DIAG_DF1_N 3
#define NNVSIC_DIAG_DF2 58 /**< [N] force error df_2 */
#define NNVSIC_DIAG_DF2_N 3
#define NNVSIC_DIAG_CONTACT1 61 /**< [-] 1 when tool 1 is in contact */
#define NNVSIC_DIAG_CONTACT1_N 1
#define NNVSIC_DIAG_CONTACT2 62 /**< [-] 1 when tool 2 is in contact */
#define NNVSIC_DIAG_CONTACT2_N 1
#define NNVSIC_DIAG_P_T1 63 /**< [m] measured tool point 1 (FK of q1), {W} */
#define NNVSIC_DIAG_P_T1_N 3
#define NNVSIC_DIAG_P_T2 66 /**< [m] measured tool point 2, {W} */
#define NNVSIC_DIAG_P_T2_N 3
#define NNVSIC_DIAG_P_CMD1 69 /**< [m] commanded tool point 1 (x_1m), {W} */
#define NNVSIC_DIAG_P_CMD1_N 3
#define NNVSIC_DIAG_P_CMD2 72 /**< [m] commanded tool point 2, {W} */
#define NNVSIC_DIAG_P_CMD2_N 3

/** Work sizes that fit every exported function (entries of arg, res, iw and w). */
#define NNVSIC_SZ_ARG_MAX 13
#define NNVSIC_SZ_RES_MAX 19
#define NNVSIC_SZ_IW_MAX 0
#define NNVSIC_SZ_W_MAX 126

#endif /* NNVSIC_MODEL_H */
