/**
 * @file nnvsic_cycle.c
 * @brief Dispatch of one control cycle to the generated nnvsic_cycle_<method>.
 */
#include "nnvsic_cycle.h"

#include <stddef.h>

#include "nnvsic_model.h"

nnvsic_generated_fn nnvsic_cycle_function(int method)
{
    /* A build made with `nnvsic export --methods ...` holds only some of the cycles. */
    switch (method) {
#ifdef NNVSIC_HAVE_METHOD_CIC
    case NNVSIC_METHOD_CIC:
        return nnvsic_cycle_cic;
#endif
#ifdef NNVSIC_HAVE_METHOD_VDIC
    case NNVSIC_METHOD_VDIC:
        return nnvsic_cycle_vdic;
#endif
#ifdef NNVSIC_HAVE_METHOD_VSIC
    case NNVSIC_METHOD_VSIC:
        return nnvsic_cycle_vsic;
#endif
#ifdef NNVSIC_HAVE_METHOD_NNVSIC
    case NNVSIC_METHOD_NNVSIC:
        return nnvsic_cycle_nnvsic;
#endif
    default:
        return NULL;
    }
}

nnvsic_status nnvsic_cycle_eval(int method, const nnvsic_cycle_in *in, const nnvsic_cycle_out *out)
{
    const casadi_real *arg[NNVSIC_SZ_ARG_MAX + 1];
    casadi_real *res[NNVSIC_SZ_RES_MAX + 1];
    casadi_int iw[NNVSIC_SZ_IW_MAX + 1];
    casadi_real w[NNVSIC_SZ_W_MAX + 1];
    nnvsic_generated_fn f = nnvsic_cycle_function(method);

    if (f == NULL || in == NULL || out == NULL || in->q1 == NULL || in->q2 == NULL ||
        in->F1 == NULL || in->F2 == NULL || in->xod == NULL || in->dxod == NULL ||
        in->ddxod == NULL || in->state == NULL || in->params == NULL || out->q_cmd1 == NULL ||
        out->q_cmd2 == NULL || out->state_next == NULL || out->diag == NULL) {
        return NNVSIC_E_ARG;
    }
    arg[0] = in->q1;
    arg[1] = in->q2;
    arg[2] = in->F1;
    arg[3] = in->F2;
    arg[4] = in->xod;
    arg[5] = in->dxod;
    arg[6] = in->ddxod;
    arg[7] = in->state;
    arg[8] = in->params;
    res[0] = out->q_cmd1;
    res[1] = out->q_cmd2;
    res[2] = out->state_next;
    res[3] = out->diag;
    return f(arg, res, iw, w, 0) == 0 ? NNVSIC_OK : NNVSIC_E_EVAL;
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
