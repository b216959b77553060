/**
 * @file sim_loop.c
 * @brief A closed loop of nnvsic_step on a simple plant, for the soak test and the float32
 *        budget: joints follow the command with a 20 ms lag, the object is a spring box
 *        (0.20 m, 4500 N/m) that moves with the desired circle of Eq. 62, pushed along z
 *        every 40 s.
 *
 * usage: sim_loop CYCLES PRINT_EVERY [METHOD]
 * prints "t f_I q1[0] q2[0] theta_max" every PRINT_EVERY cycles, then a summary line
 * "summary cycles=N faults=N warnings=N nonfinite=N theta_max=X f_I_last=X".
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "nnvsic.h"
#include "nnvsic_kin.h"

static nnvsic_ctx ctx;
static nnvsic_params params;

static void circle(double t, nnvsic_real *x, nnvsic_real *dx, nnvsic_real *ddx)
{
    const double w = 3.14159265358979323846 / 40.0;
    double s = sin(w * t), c = cos(w * t);
    int i;
    for (i = 0; i < 6; ++i) {
        x[i] = dx[i] = ddx[i] = 0;
    }
    x[0] = (nnvsic_real)(0.1 * s);
    x[1] = (nnvsic_real)(0.15 * s);
    x[2] = (nnvsic_real)(0.735 + 0.15 * c);
    x[3] = (nnvsic_real)(0.2 * s);
    dx[0] = (nnvsic_real)(0.1 * w * c);
    dx[1] = (nnvsic_real)(0.15 * w * c);
    dx[2] = (nnvsic_real)(-0.15 * w * s);
    dx[3] = (nnvsic_real)(0.2 * w * c);
    ddx[0] = (nnvsic_real)(-0.1 * w * w * s);
    ddx[1] = (nnvsic_real)(-0.15 * w * w * s);
    ddx[2] = (nnvsic_real)(-0.15 * w * w * c);
    ddx[3] = (nnvsic_real)(-0.2 * w * w * s);
}

/* Sensor wrench (identity mount, sign +1) of a unilateral spring along the object's y. */
static void contact(const nnvsic_real *x_o, int arm, const nnvsic_real *q, nnvsic_real *w,
                    double push)
{
    nnvsic_real p[3], R[9], J[6 * NNVSIC_NQ_MAX];
    double cr = cos((double)x_o[3]), sr = sin((double)x_o[3]);
    double ny[3], d[3], pen, f[3];
    double sigma = arm == 1 ? 1.0 : -1.0;
    int i;
    nnvsic_kin_tool_pose(arm, q, p, R, J);
    /* y axis of the object (roll only): (0, cr, sr) */
    ny[0] = 0.0;
    ny[1] = cr;
    ny[2] = sr;
    for (i = 0; i < 3; ++i) {
        d[i] = (double)p[i] - (double)x_o[i];
    }
    /* surface of arm 1 at y_O = -0.10, arm 2 at +0.10; penetration along the inward normal */
    pen = sigma * (d[0] * ny[0] + d[1] * ny[1] + d[2] * ny[2]) + 0.10;
    if (pen < 0) {
        pen = 0;
    }
    for (i = 0; i < 3; ++i) {
        f[i] = sigma * 4500.0 * pen * ny[i];
    }
    f[2] += 0.5 * push;
    /* w_S = R^T f (sensor frame = tool frame) */
    for (i = 0; i < 3; ++i) {
        w[i] = (nnvsic_real)((double)R[3 * i] * f[0] + (double)R[3 * i + 1] * f[1] +
                             (double)R[3 * i + 2] * f[2]);
        w[i + 3] = 0;
    }
}

int main(int argc, char **argv)
{
    long cycles = argc > 1 ? atol(argv[1]) : 4000;
    long every = argc > 2 ? atol(argv[2]) : 0;
    int method = argc > 3 ? atoi(argv[3]) : NNVSIC_METHOD_NNVSIC;
    nnvsic_input in;
    nnvsic_output out;
    double dt, alpha, theta_max = 0.0;
    long k, nonfinite = 0;
    uint32_t n_cycles, n_faults, n_warnings;
    int i;

    params = nnvsic_default_params;
    if (nnvsic_init(&ctx, &params, method) != NNVSIC_OK) {
        fprintf(stderr, "init failed\n");
        return 2;
    }
    dt = (double)params.cycle[NNVSIC_PARAM_SCENE_DT];
    alpha = 1.0 - exp(-dt / 0.02);
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        in.q1[i] = params.cycle[NNVSIC_PARAM_ARM1_Q_REST + i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        in.q2[i] = params.cycle[NNVSIC_PARAM_ARM2_Q_REST + i];
    }
    for (k = 0; k < cycles; ++k) {
        double t = (double)k * dt, tt = fmod(t, 80.0);
        double push = (tt > 35.0 && tt < 36.0) ? 20.0 : 0.0;
        nnvsic_real xo[6], dxo[6], ddxo[6];
        const nnvsic_real *st;
        circle(t, xo, dxo, ddxo);
        for (i = 0; i < 6; ++i) {
            in.xod[i] = xo[i];
            in.dxod[i] = dxo[i];
            in.ddxod[i] = ddxo[i];
        }
        contact(xo, 1, in.q1, in.w1, push);
        contact(xo, 2, in.q2, in.w2, push);
        in.seq1 = (uint32_t)k;
        in.seq2 = (uint32_t)k;
        if (k == 0) {
            (void)nnvsic_command(&ctx, NNVSIC_CMD_GRASP); /* grasp at t = 0 */
        }
        nnvsic_step(&ctx, &in, &out);
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            in.q1[i] = (nnvsic_real)((double)in.q1[i] +
                                     alpha * (double)(out.q_cmd1[i] - in.q1[i]));
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            in.q2[i] = (nnvsic_real)((double)in.q2[i] +
                                     alpha * (double)(out.q_cmd2[i] - in.q2[i]));
        }
        st = nnvsic_state(&ctx);
        for (i = 0; i < NNVSIC_STATE_SIZE; ++i) {
            if (!isfinite(st[i])) {
                nonfinite++;
                break;
            }
        }
        for (i = 0; i < 2 * NNVSIC_WNN_NTHETA; ++i) {
            double v = fabs((double)st[NNVSIC_STATE_THETA1 + i]);
            if (v > theta_max) {
                theta_max = v;
            }
        }
        if (every > 0 && k % every == 0) {
            printf("%.3f %.9g %.9g %.9g %.6g\n", t, (double)out.diag[NNVSIC_DIAG_F_I],
                   (double)out.q_cmd1[0], (double)out.q_cmd2[0], theta_max);
        }
    }
    nnvsic_counters(&ctx, &n_cycles, &n_faults, &n_warnings);
    printf("summary cycles=%lu faults=%lu warnings=%lu nonfinite=%ld theta_max=%.6g "
           "f_I_last=%.6g\n", (unsigned long)n_cycles, (unsigned long)n_faults,
           (unsigned long)n_warnings, nonfinite, theta_max, (double)out.diag[NNVSIC_DIAG_F_I]);
    return nonfinite == 0 ? 0 : 1;
}
