/**
 * @file nnvsic_kin.c
 * @brief Tool kinematics of both arms over the generated functions nnvsic_fk_arm1/2.
 */
#include "nnvsic_kin.h"

#include <stddef.h>

#include "nnvsic_model.h"

typedef int (*fk_fn)(const casadi_real **arg, casadi_real **res, casadi_int *iw,
                     casadi_real *w, int mem);

nnvsic_status nnvsic_kin_tool_pose(int arm, const nnvsic_real *q, nnvsic_real *p,
                                   nnvsic_real *R, nnvsic_real *J)
{
    const casadi_real *arg[NNVSIC_SZ_ARG_MAX + 1];
    casadi_real *res[NNVSIC_SZ_RES_MAX + 1];
    casadi_int iw[NNVSIC_SZ_IW_MAX + 1];
    casadi_real w[NNVSIC_SZ_W_MAX + 1];
    fk_fn f;

    if (q == NULL || p == NULL || R == NULL || J == NULL) {
        return NNVSIC_E_ARG;
    }
    if (arm == 1) {
        f = nnvsic_fk_arm1;
    } else if (arm == 2) {
        f = nnvsic_fk_arm2;
    } else {
        return NNVSIC_E_ARG;
    }
    arg[0] = q;
    res[0] = p;
    res[1] = R;
    res[2] = J;
    return f(arg, res, iw, w, 0) == 0 ? NNVSIC_OK : NNVSIC_E_EVAL;
}

int nnvsic_kin_nq(int arm)
{
    return arm == 1 ? NNVSIC_NQ1 : (arm == 2 ? NNVSIC_NQ2 : 0);
}

const char *nnvsic_model_digest(void)
{
    return NNVSIC_MODEL_DIGEST;
}
