/*
 * nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
 * file:      nnvsic_params.c (nnvsic_default_params: every parameter of the config, for nnvsic_init)
 * made by:   template templates/nnvsic_params.c.j2
 * generator: nnvsic 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
 * model:     scene 'default' from default.toml
 * digest:    sha256(config, URDFs) = 52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e
 */
/**
 * @file nnvsic_params.c
 * @brief nnvsic_default_params: every parameter of scene 'default' from default.toml.
 *
 * Copy it into a caller-owned nnvsic_params and change fields to tune: no regeneration.
 * nnvsic_param_ranges: what each parameter may be (modelgen/param_ranges.py), checked by
 * nnvsic_check_params at nnvsic_init and nnvsic_set_params.
 */
#include <math.h>
#include <stddef.h>

#include "nnvsic.h"

const nnvsic_params nnvsic_default_params = {
    .cycle = {
        /* scene_dt [s]: control period */
        NNVSIC_R(0.005),
        /* scene_t_ref [s]: sample period of the per-sample gains sigma, lambda */
        NNVSIC_R(0.005),
        /* scene_gravity [m/s^2]: gravity acceleration */
        NNVSIC_R(9.81),
        /* object_mass_estimate [kg]: estimated object mass */
        NNVSIC_R(0.3),
        /* hic_M [kg|kg m^2]: object-level inertia per axis */
        NNVSIC_R(300.0), NNVSIC_R(300.0), NNVSIC_R(300.0), NNVSIC_R(300.0), NNVSIC_R(300.0), NNVSIC_R(300.0),
        /* hic_B [N s/m|N m s]: object-level damping per axis */
        NNVSIC_R(500.0), NNVSIC_R(500.0), NNVSIC_R(500.0), NNVSIC_R(500.0), NNVSIC_R(500.0), NNVSIC_R(500.0),
        /* hic_K [N/m|N m]: object-level stiffness per axis */
        NNVSIC_R(700.0), NNVSIC_R(700.0), NNVSIC_R(700.0), NNVSIC_R(700.0), NNVSIC_R(700.0), NNVSIC_R(700.0),
        /* hic_mu_x [-]: position-mode selector */
        NNVSIC_R(1.0),
        /* hic_mu_f [-]: force-mode selector */
        NNVSIC_R(0.0),
        /* hic_f_ed [N|N m]: desired external wrench (force mode) */
        NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0),
        /* split_fe_deadband_force [N]: dead band of the force components of f_e */
        NNVSIC_R(2.0),
        /* split_fe_deadband_torque [N m]: dead band of the torque components of f_e */
        NNVSIC_R(0.2),
        /* split_fe_accel [-]: 1: add m xdd_od to f_e; 0: not */
        NNVSIC_R(0.0),
        /* object_r1 [m]: grasp offset of tool 1 in {O} (estimated geometry) */
        NNVSIC_R(0.0), NNVSIC_R(-0.11), NNVSIC_R(0.0),
        /* object_r2 [m]: grasp offset of tool 2 in {O} */
        NNVSIC_R(0.0), NNVSIC_R(0.11), NNVSIC_R(0.0),
        /* object_rot1 [-]: grasp orientation of tool 1 in {O}, column-major */
        NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(-0.0), NNVSIC_R(-0.0), NNVSIC_R(2.220446049250313e-16), NNVSIC_R(-1.0), NNVSIC_R(0.0), NNVSIC_R(1.0), NNVSIC_R(2.220446049250313e-16),
        /* object_rot2 [-]: grasp orientation of tool 2 in {O}, column-major */
        NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(2.220446049250313e-16), NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(-1.0), NNVSIC_R(2.220446049250313e-16),
        /* force_f_d [N]: desired internal force */
        NNVSIC_R(40.0),
        /* force_f_contact [N]: normal force of contact (adaptation gate) */
        NNVSIC_R(1.0),
        /* force_e_max [m]: bound on each component of e_i */
        NNVSIC_R(0.1),
        /* force_tangential_K [N/m]: stiffness of the tangential axes of every method */
        NNVSIC_R(4000.0),
        /* cic_M [kg]: CIC inertia */
        NNVSIC_R(200.0),
        /* cic_B [N s/m]: CIC damping */
        NNVSIC_R(3000.0),
        /* cic_K [N/m]: CIC stiffness */
        NNVSIC_R(0.0),
        /* vdic_M [kg]: VDIC inertia */
        NNVSIC_R(200.0),
        /* vdic_B [N s/m]: VDIC damping */
        NNVSIC_R(3500.0),
        /* vdic_sigma [-]: VDIC update rate per t_ref */
        NNVSIC_R(0.08),
        /* vdic_phi_max [m/s]: VDIC bound on |Phi| */
        NNVSIC_R(0.02),
        /* vdic_hold_without_contact [-]: 1: hold Phi without contact */
        NNVSIC_R(1.0),
        /* vdic_tau [s]: time base of sigma: M/B (impedance) or t_ref (sample) */
        NNVSIC_R(0.05714285714285714),
        /* vsic_M [kg]: VSIC inertia */
        NNVSIC_R(200.0),
        /* vsic_B [N s/m]: VSIC damping */
        NNVSIC_R(3300.0),
        /* vsic_lam [1/m]: VSIC update rate per t_ref */
        NNVSIC_R(0.05),
        /* vsic_K_max [N/m]: VSIC bound on K */
        NNVSIC_R(20000.0),
        /* vsic_sign [-]: -1: K falls with df (descent); +1: K grows (printed) */
        NNVSIC_R(1.0),
        /* vsic_hold_without_contact [-]: 1: hold K without contact */
        NNVSIC_R(0.0),
        /* vsic_target [-]: 1: K pulls e towards vsic_depth against -f (law target) */
        NNVSIC_R(1.0),
        /* vsic_depth [m]: depth of the target behind the estimated surface */
        NNVSIC_R(0.1),
        /* nnvsic_M [kg]: NNVSIC inertia */
        NNVSIC_R(200.0),
        /* nnvsic_B [N s/m]: NNVSIC damping */
        NNVSIC_R(4600.0),
        /* nnvsic_beta1 [1/s]: leakage gain */
        NNVSIC_R(0.25),
        /* nnvsic_beta2 [-]: force-error gain */
        NNVSIC_R(1.2),
        /* nnvsic_sign [-]: sign of the beta2 term: -1 descent, +1 as printed */
        NNVSIC_R(-1.0),
        /* nnvsic_leak0 [-]: 1: leak towards theta0; 0: towards 0 (as printed) */
        NNVSIC_R(1.0),
        /* nnvsic_project [-]: 1: project theta into its bounds; 0: not */
        NNVSIC_R(1.0),
        /* nnvsic_inv_mass [-]: 1: scale the Gamma e' term by 1/M */
        NNVSIC_R(0.0),
        /* nnvsic_error_term [-]: 1: the Gamma term takes e instead of e' (error_term offset); 0: e' (rate) */
        NNVSIC_R(0.0),
        /* nnvsic_output [-]: 1: the WNN output is K(t), the law's term K e (output stiffness) */
        NNVSIC_R(0.0),
        /* nnvsic_rate_c [-]: adaptation rate of the centres c (multiplies their rows) */
        NNVSIC_R(0.001),
        /* nnvsic_rate_b [-]: adaptation rate of the widths b */
        NNVSIC_R(0.001),
        /* nnvsic_rate_w [-]: adaptation rate of the weights W */
        NNVSIC_R(0.1),
        /* nnvsic_hold_without_contact [-]: 1: hold theta without contact */
        NNVSIC_R(0.0),
        /* nnvsic_e_scale [m]: e_s */
        NNVSIC_R(0.05),
        /* nnvsic_f_scale [N]: f_s */
        NNVSIC_R(40.0),
        /* nnvsic_b_min [-]: projection: lower bound of b */
        NNVSIC_R(0.05),
        /* nnvsic_w_max [N]: projection: bound on |W| */
        NNVSIC_R(1000.0),
        /* nnvsic_c_max [-]: projection: bound on |c| */
        NNVSIC_R(2.0),
        /* nnvsic_k_eps [m]: guard of the reported stiffness */
        NNVSIC_R(0.001),
        /* nnvsic_theta0 [mixed]: initial WNN parameters (and leakage target) */
        NNVSIC_R(-1.0), NNVSIC_R(-1.0), NNVSIC_R(-1.0), NNVSIC_R(1.0), NNVSIC_R(-0.33333333333333337), NNVSIC_R(-1.0), NNVSIC_R(-0.33333333333333337), NNVSIC_R(1.0), NNVSIC_R(0.33333333333333326), NNVSIC_R(-1.0), NNVSIC_R(0.33333333333333326), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(-1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(1.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0), NNVSIC_R(10.0),
        /* ik_damping [-]: DLS damping lambda */
        NNVSIC_R(0.05),
        /* ik_gain [-]: fraction of the pose error removed per cycle */
        NNVSIC_R(1.0),
        /* ik_k_null [-]: null-space pull towards q_rest */
        NNVSIC_R(0.05),
        /* arm1_q_rest [rad|m]: rest posture of arm 1 */
        NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.1491), NNVSIC_R(0.0), NNVSIC_R(1.3468), NNVSIC_R(0.0), NNVSIC_R(-0.9251), NNVSIC_R(0.0),
        /* ik_q_lo1 [rad|m]: lowest command of arm 1 (limit + margin) */
        NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-2.9471), NNVSIC_R(-2.598), NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-3.0343),
        /* ik_q_hi1 [rad|m]: highest command of arm 1 (limit - margin) */
        NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(2.9471), NNVSIC_R(2.598), NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(3.0343),
        /* arm2_q_rest [rad|m]: rest posture of arm 2 */
        NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.1491), NNVSIC_R(0.0), NNVSIC_R(1.3468), NNVSIC_R(0.0), NNVSIC_R(-0.9251), NNVSIC_R(0.0),
        /* ik_q_lo2 [rad|m]: lowest command of arm 2 */
        NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-2.9471), NNVSIC_R(-2.598), NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-2.9471), NNVSIC_R(-2.0744), NNVSIC_R(-3.0343),
        /* ik_q_hi2 [rad|m]: highest command of arm 2 */
        NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(2.9471), NNVSIC_R(2.598), NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(2.9471), NNVSIC_R(2.0744), NNVSIC_R(3.0343),
    },
    .x_o0 = { NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.885), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0) },
    .vsic_K0 = NNVSIC_R(0.0),
    .sensor = {
        { .R_ts = { NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.0) },
          .p_ts = { NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0) },
          .sign = NNVSIC_R(1.0),
          .payload_mass = NNVSIC_R(0.0),
          .payload_com = { NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0) } },
        { .R_ts = { NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(1.0) },
          .p_ts = { NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0) },
          .sign = NNVSIC_R(1.0),
          .payload_mass = NNVSIC_R(0.0),
          .payload_com = { NNVSIC_R(0.0), NNVSIC_R(0.0), NNVSIC_R(0.0) } },
    },
    .safety = {
        .q_lower1 = { NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-2.9671), NNVSIC_R(-2.618), NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-3.0543) },
        .q_upper1 = { NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(2.9671), NNVSIC_R(2.618), NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(3.0543) },
        .q_lower2 = { NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-2.9671), NNVSIC_R(-2.618), NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-2.9671), NNVSIC_R(-2.0944), NNVSIC_R(-3.0543) },
        .q_upper2 = { NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(2.9671), NNVSIC_R(2.618), NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(2.9671), NNVSIC_R(2.0944), NNVSIC_R(3.0543) },
        .q_fault_margin = NNVSIC_R(0.05),
        .force_range = NNVSIC_R(500.0),
        .torque_range = NNVSIC_R(50.0),
        .f_internal_max = NNVSIC_R(150.0),
        .retreat_speed = NNVSIC_R(0.02),
        .retreat_distance = NNVSIC_R(0.05),
        .qd_max = NNVSIC_R(4.0),
        .v_tool_max = NNVSIC_R(0.5),
        .track_warn = NNVSIC_R(0.03),
        .track_time = NNVSIC_R(0.5),
        .stale_cycles = 10,
    },
    .ft = {
        .cutoff_hz = NNVSIC_R(0.0),
        .tare_cycles = 40,
        .tare_at_reset = 1,
        .tare_max = NNVSIC_R(5.0),
    },
    .lifecycle = {
        .standoff = NNVSIC_R(0.02),
        .approach_speed = NNVSIC_R(0.05),
        .ramp_time = NNVSIC_R(0.5),
    },
};

/* The byte offsets of the table are int16_t: a params struct beyond 32767 B fails here. */
typedef char nnvsic_params_offsets_fit_int16[sizeof(nnvsic_params) <= 32767 ? 1 : -1];

const nnvsic_param_range nnvsic_param_ranges[] = {
    /* scene_dt: 1e-05 <= x <= 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SCENE_DT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-05), NNVSIC_R(1.0)},
    /* scene_t_ref: 1e-05 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SCENE_T_REF) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-05), NNVSIC_R(1000000000.0)},
    /* scene_gravity: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SCENE_GRAVITY) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* object_mass_estimate: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_OBJECT_MASS_ESTIMATE) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* hic_M: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_M) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(6),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* hic_B: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(6),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* hic_K: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_K) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(6),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* hic_mu_x: 0 <= x <= 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_MU_X) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1.0)},
    /* hic_mu_f: 0 <= x <= 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_MU_F) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1.0)},
    /* hic_f_ed: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_HIC_F_ED) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(6),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* split_fe_deadband_force: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SPLIT_FE_DEADBAND_FORCE) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* split_fe_deadband_torque: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SPLIT_FE_DEADBAND_TORQUE) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* split_fe_accel: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_SPLIT_FE_ACCEL) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* object_r1: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_OBJECT_R1) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* object_r2: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_OBJECT_R2) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* object_rot1: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_OBJECT_ROT1) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* object_rot2: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_OBJECT_ROT2) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* force_f_d: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_FORCE_F_D) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* force_f_contact: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_FORCE_F_CONTACT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* force_e_max: 0.0001 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_FORCE_E_MAX) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0001), NNVSIC_R(1000000000.0)},
    /* force_tangential_K: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_FORCE_TANGENTIAL_K) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* cic_M: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_CIC_M) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* cic_B: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_CIC_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* cic_K: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_CIC_K) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vdic_M: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_M) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* vdic_B: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* vdic_sigma: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_SIGMA) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vdic_phi_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_PHI_MAX) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vdic_hold_without_contact: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_HOLD_WITHOUT_CONTACT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* vdic_tau: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VDIC_TAU) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* vsic_M: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_M) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* vsic_B: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vsic_lam: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_LAM) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vsic_K_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_K_MAX) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* vsic_sign: +1 or -1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_SIGN) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_SIGN, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* vsic_hold_without_contact: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_HOLD_WITHOUT_CONTACT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* vsic_target: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_TARGET) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* vsic_depth: 1e-06 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_VSIC_DEPTH) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-06), NNVSIC_R(1000000000.0)},
    /* nnvsic_M: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_M) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* nnvsic_B: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_beta1: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_BETA1) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_beta2: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_BETA2) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_sign: +1 or -1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_SIGN) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_SIGN, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_leak0: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_LEAK0) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_project: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_PROJECT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_inv_mass: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_INV_MASS) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_error_term: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_ERROR_TERM) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_output: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_OUTPUT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_rate_c: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_RATE_C) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_rate_b: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_RATE_B) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_rate_w: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_RATE_W) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_hold_without_contact: 0 or 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_HOLD_WITHOUT_CONTACT) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_FLAG, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_e_scale: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_E_SCALE) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* nnvsic_f_scale: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_F_SCALE) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* nnvsic_b_min: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_B_MIN) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* nnvsic_w_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_W_MAX) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_c_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_C_MAX) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_k_eps: 1e-12 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_K_EPS) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-12), NNVSIC_R(1000000000.0)},
    /* nnvsic_theta0:c: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_THETA0) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(16),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* nnvsic_theta0:b: 1e-06 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_THETA0 + 16) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(16),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-06), NNVSIC_R(1000000000.0)},
    /* nnvsic_theta0:w: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_NNVSIC_THETA0 + 32) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(8),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* ik_damping: 1e-06 <= x */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_DAMPING) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-06), NNVSIC_R(1000000000.0)},
    /* ik_gain: 0 <= x <= 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_GAIN) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1.0)},
    /* ik_k_null: 0 <= x <= 1 */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_K_NULL) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1.0)},
    /* arm1_q_rest: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_ARM1_Q_REST) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* ik_q_lo1: finite, <= `ik_q_hi1` */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_LO1) * sizeof(nnvsic_real)), (int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_HI1) * sizeof(nnvsic_real)), (int16_t)(9),
     NNVSIC_RANGE_ORDER, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* ik_q_hi1: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_HI1) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* arm2_q_rest: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_ARM2_Q_REST) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* ik_q_lo2: finite, <= `ik_q_hi2` */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_LO2) * sizeof(nnvsic_real)), (int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_HI2) * sizeof(nnvsic_real)), (int16_t)(9),
     NNVSIC_RANGE_ORDER, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* ik_q_hi2: finite */
    {(int16_t)(offsetof(nnvsic_params, cycle) + (NNVSIC_PARAM_IK_Q_HI2) * sizeof(nnvsic_real)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* x_o0: finite */
    {(int16_t)(offsetof(nnvsic_params, x_o0)), (int16_t)(0), (int16_t)(6),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* vsic_K0: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, vsic_K0)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* sensor.R_ts: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 0 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, R_ts)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.R_ts: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 1 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, R_ts)), (int16_t)(0), (int16_t)(9),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.p_ts: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 0 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, p_ts)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.p_ts: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 1 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, p_ts)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.sign: +1 or -1 */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 0 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, sign)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_SIGN, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.sign: +1 or -1 */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 1 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, sign)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_SIGN, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* safety.q_lower1: finite, <= `safety.q_upper1` */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_lower1)), (int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_upper1)), (int16_t)(NNVSIC_NQ1),
     NNVSIC_RANGE_ORDER, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* safety.q_upper1: finite */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_upper1)), (int16_t)(0), (int16_t)(NNVSIC_NQ1),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* safety.q_lower2: finite, <= `safety.q_upper2` */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_lower2)), (int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_upper2)), (int16_t)(NNVSIC_NQ2),
     NNVSIC_RANGE_ORDER, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* safety.q_upper2: finite */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_upper2)), (int16_t)(0), (int16_t)(NNVSIC_NQ2),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* safety.q_fault_margin: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, q_fault_margin)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.force_range: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, force_range)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.torque_range: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, torque_range)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.f_internal_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, f_internal_max)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.retreat_speed: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, retreat_speed)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.retreat_distance: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, retreat_distance)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.qd_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, qd_max)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.v_tool_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, v_tool_max)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.track_warn: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, track_warn)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.track_time: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, track_time)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* safety.stale_cycles: 1 <= x <= 2.14748e+09 */
    {(int16_t)(offsetof(nnvsic_params, safety) + offsetof(nnvsic_safety, stale_cycles)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_INT, NNVSIC_R(1.0), NNVSIC_R(2147483647.0)},
    /* ft.cutoff_hz: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, ft) + offsetof(nnvsic_ft_params, cutoff_hz)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* ft.tare_max: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, ft) + offsetof(nnvsic_ft_params, tare_max)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* ft.tare_cycles: 0 <= x <= 2.14748e+09 */
    {(int16_t)(offsetof(nnvsic_params, ft) + offsetof(nnvsic_ft_params, tare_cycles)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_INT, NNVSIC_R(0.0), NNVSIC_R(2147483647.0)},
    /* ft.tare_at_reset: 0 <= x <= 1, <= `ft.tare_cycles` */
    {(int16_t)(offsetof(nnvsic_params, ft) + offsetof(nnvsic_ft_params, tare_at_reset)), (int16_t)(offsetof(nnvsic_params, ft) + offsetof(nnvsic_ft_params, tare_cycles)), (int16_t)(1),
     NNVSIC_RANGE_INT_ORDER, NNVSIC_R(0.0), NNVSIC_R(1.0)},
    /* sensor.payload_com: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 0 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, payload_com)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.payload_com: finite */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 1 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, payload_com)), (int16_t)(0), (int16_t)(3),
     NNVSIC_RANGE_REAL, NNVSIC_R(-1000000000.0), NNVSIC_R(1000000000.0)},
    /* sensor.payload_mass: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 0 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, payload_mass)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* sensor.payload_mass: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, sensor) + 1 * sizeof(nnvsic_sensor) + offsetof(nnvsic_sensor, payload_mass)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* lifecycle.standoff: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, lifecycle) + offsetof(nnvsic_lifecycle, standoff)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
    /* lifecycle.approach_speed: 1e-09 <= x */
    {(int16_t)(offsetof(nnvsic_params, lifecycle) + offsetof(nnvsic_lifecycle, approach_speed)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(1e-09), NNVSIC_R(1000000000.0)},
    /* lifecycle.ramp_time: 0 <= x */
    {(int16_t)(offsetof(nnvsic_params, lifecycle) + offsetof(nnvsic_lifecycle, ramp_time)), (int16_t)(0), (int16_t)(1),
     NNVSIC_RANGE_REAL, NNVSIC_R(0.0), NNVSIC_R(1000000000.0)},
};

const int32_t nnvsic_n_param_ranges =
    (int32_t)(sizeof nnvsic_param_ranges / sizeof nnvsic_param_ranges[0]);
