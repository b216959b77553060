/**
 * @file nnsim_loop.c
 * @brief The closed-loop driver: every control period read the plant's encoders and F/T
 *        sensors, evaluate x_od, call the public nnvsic_step, write the trace row, send the
 *        commands and advance the plant (modelgen.sim.loop.simulate, period by period).
 */
#include <math.h>
#include <string.h>

#include "nnsim.h"
#include "nnsim_plant.h"

/* The plant is double precision; so must the controller's interface be. */
typedef char nnsim_needs_double_real[(sizeof(nnvsic_real) == sizeof(double)) ? 1 : -1];

static const char TRACE_NAMES[] =
    "t,f_I,f_d,K,K1,K2,Fhat1,Fhat2,lyap,f_true,N1,N2,pen1,pen2,width,e1_y,e2_y,contact1,contact2,"
    "status,push_z,released,obj_x,obj_y,obj_z,obj_roll,obj_pitch,obj_yaw,des_x,des_y,des_z,"
    "des_roll,des_pitch,des_yaw,cmd_x,cmd_y,cmd_z,cmd_roll,cmd_pitch,cmd_yaw,fe_fx,fe_fy,"
    "fe_fz,fe_tx,fe_ty,fe_tz,tool1_x,tool1_y,tool1_z,tool2_x,tool2_y,tool2_z,cmdtool1_x,"
    "cmdtool1_y,cmdtool1_z,cmdtool2_x,cmdtool2_y,cmdtool2_z,flags,track_err1,track_err2,"
    "sat_joint1,sat_joint2,phase";

const char *nnsim_trace_names(void)
{
    return TRACE_NAMES;
}

int32_t nnsim_trace_cols(void)
{
    return NNSIM_TRACE_COLS;
}

void nnsim_struct_sizes(int32_t *loop, int32_t *scenario, int32_t *plant_state, int32_t *arm)
{
    *loop = (int32_t)sizeof(nnsim_loop);
    *scenario = (int32_t)sizeof(nnsim_scenario);
    *plant_state = (int32_t)sizeof(nnsim_plant_state);
    *arm = (int32_t)sizeof(nnsim_arm);
}

const nnvsic_ctx *nnsim_loop_ctx(const nnsim_loop *loop)
{
    return loop == NULL ? NULL : &loop->ctx;
}

void nnsim_dims(int32_t *nq_max, int32_t *queue_max, int32_t *push_max, int32_t *path_max)
{
    *nq_max = NNVSIC_NQ_MAX;
    *queue_max = NNSIM_QUEUE_MAX;
    *push_max = NNSIM_PUSH_MAX;
    *path_max = NNSIM_PATH_MAX;
}

/* A trajectory the evaluation can run: a known kind; a path's table within its size. */
static int traj_ok(const nnsim_traj *tr)
{
    int k;
    if (tr->kind == NNSIM_TRAJ_CIRCLE || tr->kind == NNSIM_TRAJ_RECTANGLE) {
        return tr->period > 0.0;
    }
    if (tr->kind != NNSIM_TRAJ_PATH || tr->n_seg < 1 || tr->n_seg > NNSIM_PATH_MAX
        || tr->knot[0] != 0.0) {
        return 0;
    }
    for (k = 0; k < tr->n_seg; ++k) {
        if (!(tr->knot[k + 1] > tr->knot[k])) {
            return 0;
        }
    }
    return 1;
}

static int arm_ok(const nnsim_arm *arm, int n)
{
    int j;
    if (arm->n_chain < 0 || arm->n_chain > NNVSIC_NQ_MAX) {
        return 0;
    }
    for (j = 0; j < arm->n_chain; ++j) {
        if (arm->iq[j] < 0 || arm->iq[j] >= n || arm->kind[j] < NNSIM_JOINT_RX
            || arm->kind[j] > NNSIM_JOINT_P) {
            return 0;
        }
    }
    return 1;
}

int nnsim_init(nnsim_loop *loop, const nnvsic_params *params, int method,
               const nnsim_scenario *sc)
{
    const nnsim_plant_params *p;
    nnvsic_status st;
    int k;
    if (loop == NULL || params == NULL || sc == NULL) {
        return NNSIM_E_ARG;
    }
    loop->initialised = 0;
    p = &sc->plant;
    if (p->n1 != NNVSIC_NQ1 || p->n2 != NNVSIC_NQ2 || p->delay_cycles < 0
        || p->delay_cycles >= NNSIM_QUEUE_MAX || p->n_push < 0 || p->n_push > NNSIM_PUSH_MAX
        || p->n_sub < 1 || !(p->h > 0.0) || !arm_ok(&p->arm[0], p->n1)
        || !arm_ok(&p->arm[1], p->n2) || !traj_ok(&sc->traj)) {
        return NNSIM_E_RANGE;
    }
    for (k = 0; k < NNSIM_LINKS; ++k) {
        if (p->link_cycles[k] < 0 || p->link_jitter[k] < 0
            || p->link_cycles[k] > NNSIM_QUEUE_MAX - 1 - p->link_jitter[k]) {
            return NNSIM_E_RANGE;
        }
    }
    st = nnvsic_init(&loop->ctx, params, method);
    if (st != NNVSIC_OK) {
        return (int)st;
    }
    nnsim_plant_init(&loop->plant, p);
    loop->sc = sc;
    loop->k = 0;
    loop->initialised = 1;
    return NNSIM_OK;
}

/* One trace row at the control instant t (modelgen.sim.loop.simulate). */
static void trace_row(const nnsim_loop *loop, double t, int status, const nnvsic_input *in,
                      const nnvsic_output *out, double *row)
{
    const nnsim_plant_params *p = &loop->sc->plant;
    const nnsim_plant_state *s = &loop->plant;
    const nnvsic_real *d = out->diag;
    double k1 = d[NNVSIC_DIAG_K1], k2 = d[NNVSIC_DIAG_K2];
    int c = 0, i;
    row[c++] = t;
    row[c++] = d[NNVSIC_DIAG_F_I];
    row[c++] = loop->sc->f_d;
    row[c++] = 0.5 * (k1 + k2);
    row[c++] = k1;
    row[c++] = k2;
    row[c++] = d[NNVSIC_DIAG_FHAT1];
    row[c++] = d[NNVSIC_DIAG_FHAT2];
    row[c++] = fmin(d[NNVSIC_DIAG_LYAP1], d[NNVSIC_DIAG_LYAP2]);
    row[c++] = 0.5 * (s->normal[0] + s->normal[1]);
    row[c++] = s->normal[0];
    row[c++] = s->normal[1];
    row[c++] = s->penetration[0];
    row[c++] = s->penetration[1];
    row[c++] = nnsim_plant_width(p, s->t);
    row[c++] = d[NNVSIC_DIAG_E1 + 1];
    row[c++] = d[NNVSIC_DIAG_E2 + 1];
    row[c++] = d[NNVSIC_DIAG_CONTACT1];
    row[c++] = d[NNVSIC_DIAG_CONTACT2];
    row[c++] = (double)status;
    row[c++] = nnsim_push_force(p, t);
    row[c++] = (double)s->released;
    nnsim_plant_object_pose(s, row + c);
    c += 6;
    for (i = 0; i < 6; ++i) {
        row[c++] = in->xod[i];
    }
    for (i = 0; i < 6; ++i) {
        row[c++] = d[NNVSIC_DIAG_X_OM + i];
    }
    for (i = 0; i < 6; ++i) {
        row[c++] = d[NNVSIC_DIAG_F_E + i];
    }
    for (i = 0; i < 3; ++i) {
        row[c++] = s->p_T[0][i];
    }
    for (i = 0; i < 3; ++i) {
        row[c++] = s->p_T[1][i];
    }
    for (i = 0; i < 3; ++i) {
        row[c++] = d[NNVSIC_DIAG_P_CMD1 + i];
    }
    for (i = 0; i < 3; ++i) {
        row[c++] = d[NNVSIC_DIAG_P_CMD2 + i];
    }
    row[c++] = (double)out->flags;
    row[c++] = out->track_err[0];
    row[c++] = out->track_err[1];
    row[c++] = (double)out->sat_joint[0];
    row[c++] = (double)out->sat_joint[1];
    row[c++] = (double)out->phase;
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        row[c++] = in->q1[i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        row[c++] = in->q2[i];
    }
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        row[c++] = out->q_cmd1[i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        row[c++] = out->q_cmd2[i];
    }
}

int nnsim_run(nnsim_loop *loop, int32_t count, const double *noise, double *trace,
              nnsim_plant_state *states)
{
    const nnsim_plant_params *p;
    nnvsic_input in;
    nnvsic_output out;
    int32_t m;
    if (loop == NULL || noise == NULL || trace == NULL || count < 0) {
        return NNSIM_E_ARG;
    }
    if (!loop->initialised) {
        return NNSIM_E_NOT_INIT;
    }
    p = &loop->sc->plant;
    memset(&in, 0, sizeof(in));
    for (m = 0; m < count; ++m) {
        int k = loop->k;
        double t = (double)k * p->dt;
        int status;
        memcpy(in.q1, loop->plant.q[0], sizeof(in.q1));
        memcpy(in.q2, loop->plant.q[1], sizeof(in.q2));
        nnsim_plant_read_sensors(&loop->plant, p, noise + (size_t)m * NNSIM_NOISE_PER_PERIOD,
                                 in.w1, in.w2);
        nnsim_traj_eval(&loop->sc->traj, t, in.xod, in.dxod, in.ddxod);
        in.seq1 = (uint32_t)(k + 1);
        in.seq2 = (uint32_t)(k + 1);
        if (k == 1) { /* one cycle in IDLE, then GRASP (modelgen.sim.loop.GRASP_PERIOD) */
            (void)nnvsic_command(&loop->ctx, NNVSIC_CMD_GRASP);
        }
        if (k == loop->sc->release_k) { /* --release-at; E_PHASE unless it may release */
            (void)nnvsic_command(&loop->ctx, NNVSIC_CMD_RELEASE);
        }
        status = (int)nnvsic_step(&loop->ctx, &in, &out);
        trace_row(loop, t, status, &in, &out, trace + (size_t)m * NNSIM_TRACE_COLS);
        nnsim_plant_command(&loop->plant, p, out.q_cmd1, out.q_cmd2,
                            noise + (size_t)m * NNSIM_NOISE_PER_PERIOD + 14);
        nnsim_plant_advance(&loop->plant, p);
        if (states != NULL) {
            states[m] = loop->plant;
        }
        loop->k = k + 1;
    }
    return NNSIM_OK;
}
