/**
 * @file nnvsic_cycle.c
 * @brief One control cycle as generated stages: object stage, the method's law stage per arm,
 *        the joint stage per arm (docs/cycle.md, "Stages").
 */
#include "nnvsic_cycle.h"

#include <stddef.h>

#include "nnvsic_model.h"

#if NNVSIC_JOINT_ARM2_IS_ARM1
#define JOINT_ARM2 nnvsic_joint_arm1
#else
#define JOINT_ARM2 nnvsic_joint_arm2
#endif

/* Grasp side sigma_i of each arm (docs/cycle.md): D_i = diag(1, sigma_i, 1). */
static const nnvsic_real SIGMA[2] = {NNVSIC_R(1.0), NNVSIC_R(-1.0)};

/* Offsets of each arm's blocks in state, diag and params. */
static const int STATE_E[2] = {NNVSIC_STATE_E1, NNVSIC_STATE_E2};
static const int STATE_DE[2] = {NNVSIC_STATE_DE1, NNVSIC_STATE_DE2};
static const int STATE_THETA[2] = {NNVSIC_STATE_THETA1, NNVSIC_STATE_THETA2};
static const int STATE_PHI[2] = {NNVSIC_STATE_PHI1, NNVSIC_STATE_PHI2};
static const int STATE_K[2] = {NNVSIC_STATE_K1, NNVSIC_STATE_K2};
static const int DIAG_DF[2] = {NNVSIC_DIAG_DF1, NNVSIC_DIAG_DF2};
static const int DIAG_CONTACT[2] = {NNVSIC_DIAG_CONTACT1, NNVSIC_DIAG_CONTACT2};
static const int DIAG_E[2] = {NNVSIC_DIAG_E1, NNVSIC_DIAG_E2};
static const int DIAG_K[2] = {NNVSIC_DIAG_K1, NNVSIC_DIAG_K2};
static const int DIAG_FHAT[2] = {NNVSIC_DIAG_FHAT1, NNVSIC_DIAG_FHAT2};
static const int DIAG_LYAP[2] = {NNVSIC_DIAG_LYAP1, NNVSIC_DIAG_LYAP2};
static const int DIAG_P_CMD[2] = {NNVSIC_DIAG_P_CMD1, NNVSIC_DIAG_P_CMD2};
static const int PARAM_Q_REST[2] = {NNVSIC_PARAM_ARM1_Q_REST, NNVSIC_PARAM_ARM2_Q_REST};
static const int PARAM_Q_LO[2] = {NNVSIC_PARAM_IK_Q_LO1, NNVSIC_PARAM_IK_Q_LO2};
static const int PARAM_Q_HI[2] = {NNVSIC_PARAM_IK_Q_HI1, NNVSIC_PARAM_IK_Q_HI2};

nnvsic_generated_fn nnvsic_law_function(int method)
{
    /* A build made with `nnvsic export --methods ...` holds only some of the cycles. */
    switch (method) {
#ifdef NNVSIC_HAS_METHOD_CIC
    case NNVSIC_METHOD_CIC:
        return nnvsic_law_cic;
#endif
#ifdef NNVSIC_HAS_METHOD_VDIC
    case NNVSIC_METHOD_VDIC:
        return nnvsic_law_vdic;
#endif
#ifdef NNVSIC_HAS_METHOD_VSIC
    case NNVSIC_METHOD_VSIC:
        return nnvsic_law_vsic;
#endif
#ifdef NNVSIC_HAS_METHOD_NNVSIC
    case NNVSIC_METHOD_NNVSIC:
        return nnvsic_law_nnvsic;
#endif
    default:
        return NULL;
    }
}

int nnvsic_cycle_has_method(int method)
{
    return nnvsic_law_function(method) != NULL;
}

/* NNVSIC_E_ARG for a method outside 0..NNVSIC_N_METHODS-1, else NNVSIC_E_METHOD. */
static nnvsic_status missing_method(int method)
{
    return (method >= 0 && method < NNVSIC_N_METHODS) ? NNVSIC_E_METHOD : NNVSIC_E_ARG;
}

nnvsic_status nnvsic_joint_step(int arm, const nnvsic_cycle_kin *kin, const nnvsic_real *p_ref,
                                const nnvsic_real *R_ref, const nnvsic_real *R_o,
                                const nnvsic_real *e, const nnvsic_real *params,
                                nnvsic_real *p_cmd, nnvsic_real *q_cmd, nnvsic_cycle_work *work)
{
    const casadi_real **arg = work->arg;
    casadi_real **res = work->res;
    arg[NNVSIC_JOINT_IN_Q] = kin->q[arm];
    arg[NNVSIC_JOINT_IN_P_T] = kin->p[arm];
    arg[NNVSIC_JOINT_IN_R_T] = kin->R[arm];
    arg[NNVSIC_JOINT_IN_J] = kin->J[arm];
    arg[NNVSIC_JOINT_IN_P_REF] = p_ref;
    arg[NNVSIC_JOINT_IN_R_REF] = R_ref;
    arg[NNVSIC_JOINT_IN_R_O] = R_o;
    arg[NNVSIC_JOINT_IN_E] = e;
    arg[NNVSIC_JOINT_IN_SIGMA] = &SIGMA[arm];
    arg[NNVSIC_JOINT_IN_Q_REST] = params + PARAM_Q_REST[arm];
    arg[NNVSIC_JOINT_IN_Q_LO] = params + PARAM_Q_LO[arm];
    arg[NNVSIC_JOINT_IN_Q_HI] = params + PARAM_Q_HI[arm];
    arg[NNVSIC_JOINT_IN_PARAMS] = params;
    res[NNVSIC_JOINT_OUT_P_CMD] = p_cmd;
    res[NNVSIC_JOINT_OUT_Q_CMD] = q_cmd;
    if ((arm == 0 ? nnvsic_joint_arm1 : JOINT_ARM2)(arg, res, work->iw, work->w, 0) != 0) {
        return NNVSIC_E_EVAL;
    }
    return NNVSIC_OK;
}

nnvsic_status nnvsic_cycle_stages(int method, const nnvsic_cycle_kin *kin,
                                  const nnvsic_real *F1, const nnvsic_real *F2,
                                  const nnvsic_real *xod, const nnvsic_real *dxod,
                                  const nnvsic_real *ddxod, const nnvsic_real *state,
                                  const nnvsic_real *params, const nnvsic_cycle_out *out,
                                  nnvsic_cycle_work *work)
{
    const casadi_real **arg = work->arg;
    casadi_real **res = work->res;
    nnvsic_real *sn = out->state_next, *dg = out->diag;
    nnvsic_generated_fn law = nnvsic_law_function(method);
    int a;

    if (law == NULL) {
        return missing_method(method);
    }
    /* the object stage: §2-5 */
    arg[NNVSIC_OBJECT_IN_P_T1] = kin->p[0];
    arg[NNVSIC_OBJECT_IN_P_T2] = kin->p[1];
    arg[NNVSIC_OBJECT_IN_F1] = F1;
    arg[NNVSIC_OBJECT_IN_F2] = F2;
    arg[NNVSIC_OBJECT_IN_XOD] = xod;
    arg[NNVSIC_OBJECT_IN_DXOD] = dxod;
    arg[NNVSIC_OBJECT_IN_DDXOD] = ddxod;
    arg[NNVSIC_OBJECT_IN_X_OM] = state + NNVSIC_STATE_X_OM;
    arg[NNVSIC_OBJECT_IN_DX_OM] = state + NNVSIC_STATE_DX_OM;
    arg[NNVSIC_OBJECT_IN_PARAMS] = params;
    res[NNVSIC_OBJECT_OUT_X_OM_NEXT] = sn + NNVSIC_STATE_X_OM;
    res[NNVSIC_OBJECT_OUT_DX_OM_NEXT] = sn + NNVSIC_STATE_DX_OM;
    res[NNVSIC_OBJECT_OUT_R_O] = work->R_o;
    res[NNVSIC_OBJECT_OUT_P_REF1] = work->p_ref[0];
    res[NNVSIC_OBJECT_OUT_R_REF1] = work->R_ref[0];
    res[NNVSIC_OBJECT_OUT_P_REF2] = work->p_ref[1];
    res[NNVSIC_OBJECT_OUT_R_REF2] = work->R_ref[1];
    res[NNVSIC_OBJECT_OUT_DF1] = dg + NNVSIC_DIAG_DF1;
    res[NNVSIC_OBJECT_OUT_DF2] = dg + NNVSIC_DIAG_DF2;
    res[NNVSIC_OBJECT_OUT_CONTACT1] = dg + NNVSIC_DIAG_CONTACT1;
    res[NNVSIC_OBJECT_OUT_CONTACT2] = dg + NNVSIC_DIAG_CONTACT2;
    res[NNVSIC_OBJECT_OUT_F_I] = dg + NNVSIC_DIAG_F_I;
    res[NNVSIC_OBJECT_OUT_F_E] = dg + NNVSIC_DIAG_F_E;
    res[NNVSIC_OBJECT_OUT_FI] = dg + NNVSIC_DIAG_FI;
    res[NNVSIC_OBJECT_OUT_FM] = dg + NNVSIC_DIAG_FM;
    res[NNVSIC_OBJECT_OUT_FNET] = dg + NNVSIC_DIAG_FNET;
    res[NNVSIC_OBJECT_OUT_DIAG_X_OM] = dg + NNVSIC_DIAG_X_OM;
    res[NNVSIC_OBJECT_OUT_DIAG_P_T1] = dg + NNVSIC_DIAG_P_T1;
    res[NNVSIC_OBJECT_OUT_DIAG_P_T2] = dg + NNVSIC_DIAG_P_T2;
    if (nnvsic_object(arg, res, work->iw, work->w, 0) != 0) {
        return NNVSIC_E_EVAL;
    }
    for (a = 0; a < 2; ++a) {
        /* the law stage of this arm: §6 */
        arg[NNVSIC_LAW_IN_E] = state + STATE_E[a];
        arg[NNVSIC_LAW_IN_DE] = state + STATE_DE[a];
        arg[NNVSIC_LAW_IN_DF] = dg + DIAG_DF[a];
        arg[NNVSIC_LAW_IN_CONTACT] = dg + DIAG_CONTACT[a];
        arg[NNVSIC_LAW_IN_THETA] = state + STATE_THETA[a];
        arg[NNVSIC_LAW_IN_PHI] = state + STATE_PHI[a];
        arg[NNVSIC_LAW_IN_K] = state + STATE_K[a];
        arg[NNVSIC_LAW_IN_PARAMS] = params;
        res[NNVSIC_LAW_OUT_E_NEXT] = sn + STATE_E[a];
        res[NNVSIC_LAW_OUT_DE_NEXT] = sn + STATE_DE[a];
        res[NNVSIC_LAW_OUT_DIAG_E] = dg + DIAG_E[a];
        res[NNVSIC_LAW_OUT_K] = dg + DIAG_K[a];
        res[NNVSIC_LAW_OUT_FHAT] = dg + DIAG_FHAT[a];
        res[NNVSIC_LAW_OUT_THETA_NEXT] = sn + STATE_THETA[a];
        res[NNVSIC_LAW_OUT_PHI_NEXT] = sn + STATE_PHI[a];
        res[NNVSIC_LAW_OUT_K_NEXT] = sn + STATE_K[a];
        /* the margin of the paper's Lyapunov condition (docs/paper.md; 0 without a WNN) */
        res[NNVSIC_LAW_OUT_LYAP] = dg + DIAG_LYAP[a];
        if (law(arg, res, work->iw, work->w, 0) != 0) {
            return NNVSIC_E_EVAL;
        }
        /* the joint stage of this arm: §7-8 */
        if (nnvsic_joint_step(a, kin, work->p_ref[a], work->R_ref[a], work->R_o, sn + STATE_E[a],
                              params, dg + DIAG_P_CMD[a], a == 0 ? out->q_cmd1 : out->q_cmd2,
                              work) != NNVSIC_OK) {
            return NNVSIC_E_EVAL;
        }
    }
    return NNVSIC_OK;
}

nnvsic_status nnvsic_cycle_eval(int method, const nnvsic_cycle_in *in, const nnvsic_cycle_out *out)
{
    nnvsic_cycle_work work;
    nnvsic_real p[2][3], R[2][9], J1[6 * NNVSIC_NQ1], J2[6 * NNVSIC_NQ2];
    nnvsic_cycle_kin kin;

    if (in == NULL || out == NULL || in->q1 == NULL || in->q2 == NULL || in->F1 == NULL ||
        in->F2 == NULL || in->xod == NULL || in->dxod == NULL || in->ddxod == NULL ||
        in->state == NULL || in->params == NULL || out->q_cmd1 == NULL ||
        out->q_cmd2 == NULL || out->state_next == NULL || out->diag == NULL) {
        return NNVSIC_E_ARG;
    }
    if (nnvsic_law_function(method) == NULL) {
        return missing_method(method);
    }
    /* 1. kinematics */
    if (nnvsic_kin_tool_pose(1, in->q1, p[0], R[0], J1) != NNVSIC_OK ||
        nnvsic_kin_tool_pose(2, in->q2, p[1], R[1], J2) != NNVSIC_OK) {
        return NNVSIC_E_EVAL;
    }
    kin.q[0] = in->q1;
    kin.q[1] = in->q2;
    kin.p[0] = p[0];
    kin.p[1] = p[1];
    kin.R[0] = R[0];
    kin.R[1] = R[1];
    kin.J[0] = J1;
    kin.J[1] = J2;
    return nnvsic_cycle_stages(method, &kin, in->F1, in->F2, in->xod, in->dxod, in->ddxod,
                               in->state, in->params, out, &work);
}

void nnvsic_cycle_sizes(int *state_size, int *params_size, int *diag_size)
{
    if (state_size != NULL) {
        *state_size = NNVSIC_STATE_SIZE;
    }
    if (params_size != NULL) {
        *params_size = NNVSIC_PARAM_SIZE;
    }
    if (diag_size != NULL) {
        *diag_size = NNVSIC_DIAG_SIZE;
    }
}
