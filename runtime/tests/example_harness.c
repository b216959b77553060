/**
 * @file example_harness.c
 * @brief The generated example firmware (generated/example_main.c) on a simulated cell, for
 *        tests/test_example_main.py: its weak hardware stubs are replaced here by a plant (the
 *        joints follow the command with a 20 ms lag; a box of the estimated width, 4500 N/m a
 *        face, turned 10 times as stiff for a while, which trips the force limit) and an
 *        operator who presses buttons on a schedule.
 *
 * The example is compiled with -Dmain=example_main_unused (its endless loop is not run),
 * -Dnnvsic_step=harness_step and -Dnnvsic_command=harness_command, so each step and each
 * command it makes is logged: "s k status phase flags q1 q2 w1 w2 seq1 seq2 xod dxod ddxod f_I
 * q_cmd1 q_cmd2" (full precision) and "c k command status". The test replays the inputs and
 * the commands into the Python twin and compares.
 *
 * usage: example_harness CYCLES
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "nnvsic.h"
#include "nnvsic_kin.h"

void example_start(void);
void example_cycle(void);
nnvsic_status harness_command(nnvsic_ctx *ctx, int cmd);
nnvsic_status harness_step(nnvsic_ctx *ctx, const nnvsic_input *in, nnvsic_output *out);

/* The operator's schedule and the box (cycles). */
#define GRASP_AT 5
#define STIFF_FROM 400
#define STIFF_TO 420
#define ACK_AT 950
#define GRASP_AGAIN_AT 1000
#define RELEASE_AT 1300

static long k;
static nnvsic_real q[2][NNVSIC_NQ_MAX];
static int have_q;
static uint32_t seq[2];

nnvsic_status harness_command(nnvsic_ctx *ctx, int cmd)
{
    nnvsic_status st = nnvsic_command(ctx, cmd);
    printf("c %ld %d %d\n", k, cmd, (int)st);
    return st;
}

static void print_reals(const nnvsic_real *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        printf(" %.17g", (double)v[i]);
    }
}

nnvsic_status harness_step(nnvsic_ctx *ctx, const nnvsic_input *in, nnvsic_output *out)
{
    nnvsic_status st = nnvsic_step(ctx, in, out);
    printf("s %ld %d %d %lu", k, (int)st, (int)out->phase, (unsigned long)out->flags);
    print_reals(in->q1, NNVSIC_NQ1);
    print_reals(in->q2, NNVSIC_NQ2);
    print_reals(in->w1, 6);
    print_reals(in->w2, 6);
    printf(" %lu %lu", (unsigned long)in->seq1, (unsigned long)in->seq2);
    print_reals(in->xod, 6);
    print_reals(in->dxod, 6);
    print_reals(in->ddxod, 6);
    print_reals(out->diag + NNVSIC_DIAG_F_I, 1);
    print_reals(out->q_cmd1, NNVSIC_NQ1);
    print_reals(out->q_cmd2, NNVSIC_NQ2);
    printf("\n");
    return st;
}

void wait_for_tick(void)
{
    int i;
    if (!have_q) {
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            q[0][i] = nnvsic_default_params.cycle[NNVSIC_PARAM_ARM1_Q_REST + i];
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            q[1][i] = nnvsic_default_params.cycle[NNVSIC_PARAM_ARM2_Q_REST + i];
        }
        have_q = 1;
    }
}

void read_encoders(nnvsic_real q1[NNVSIC_NQ1], nnvsic_real q2[NNVSIC_NQ2])
{
    int i;
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        q1[i] = q[0][i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        q2[i] = q[1][i];
    }
}

/* The raw reading of a spring face along {W} y at the estimated surface. */
void read_ft_sensor(int arm, nnvsic_real w[6], uint32_t *s)
{
    const nnvsic_sensor *sen = &nnvsic_default_params.sensor[arm];
    const nnvsic_real *x0 = nnvsic_default_params.x_o0;
    const nnvsic_real half = -nnvsic_default_params.cycle[NNVSIC_PARAM_OBJECT_R1 + 1];
    nnvsic_real p[3], R[9], J[6 * NNVSIC_NQ_MAX], f[3], lever[3], tau[3], Rws[9];
    double sigma = arm == 0 ? 1.0 : -1.0, stiff = 4500.0, pen;
    int i, j, l;
    nnvsic_kin_tool_pose(arm + 1, q[arm], p, R, J);
    if (k >= STIFF_FROM && k < STIFF_TO) {
        stiff *= 10.0;
    }
    pen = sigma * ((double)p[1] - (double)x0[1]) + (double)half;
    pen = pen > 0 ? pen : 0;
    f[0] = f[2] = 0;
    f[1] = (nnvsic_real)(sigma * stiff * pen); /* on the object: inward */
    /* R_WS = R_T R_ts; w_S = sign [R_WS^T f; R_WS^T (-(R_T p_ts) x f)] */
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            nnvsic_real v = 0;
            for (l = 0; l < 3; ++l) {
                v += R[i + 3 * l] * sen->R_ts[l + 3 * j];
            }
            Rws[i + 3 * j] = v;
        }
        lever[i] = R[i] * sen->p_ts[0] + R[i + 3] * sen->p_ts[1] + R[i + 6] * sen->p_ts[2];
    }
    tau[0] = -(lever[1] * f[2] - lever[2] * f[1]);
    tau[1] = -(lever[2] * f[0] - lever[0] * f[2]);
    tau[2] = -(lever[0] * f[1] - lever[1] * f[0]);
    for (j = 0; j < 3; ++j) {
        w[j] = sen->sign * (Rws[3 * j] * f[0] + Rws[3 * j + 1] * f[1] + Rws[3 * j + 2] * f[2]);
        w[j + 3] =
            sen->sign * (Rws[3 * j] * tau[0] + Rws[3 * j + 1] * tau[1] + Rws[3 * j + 2] * tau[2]);
    }
    *s = ++seq[arm];
}

/* A slow lift of 1 cm, from the hold on. */
void plan_object_pose(uint32_t cycle, nnvsic_real xod[6], nnvsic_real dxod[6],
                      nnvsic_real ddxod[6])
{
    const double w = 2.0 * 3.14159265358979323846 * 0.5;
    double t = (double)cycle * (double)nnvsic_default_params.cycle[NNVSIC_PARAM_SCENE_DT];
    int i;
    for (i = 0; i < 6; ++i) {
        xod[i] = nnvsic_default_params.x_o0[i];
        dxod[i] = ddxod[i] = 0;
    }
    xod[2] += (nnvsic_real)(0.01 * sin(w * t));
    dxod[2] = (nnvsic_real)(0.01 * w * cos(w * t));
    ddxod[2] = (nnvsic_real)(-0.01 * w * w * sin(w * t));
}

static nnvsic_real q_cmd[2][NNVSIC_NQ_MAX];

void send_joint_commands(const nnvsic_real q1[NNVSIC_NQ1], const nnvsic_real q2[NNVSIC_NQ2])
{
    int i;
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        q_cmd[0][i] = q1[i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        q_cmd[1][i] = q2[i];
    }
}

int grasp_pressed(void)
{
    return k == GRASP_AT || k == GRASP_AGAIN_AT;
}

int release_pressed(void)
{
    return k == RELEASE_AT;
}

int fault_acknowledged(void)
{
    return k == ACK_AT;
}

void enter_safe_state(void)
{
    printf("safe state at %ld\n", k);
    exit(1);
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 1600;
    double alpha;
    int i;
    alpha = 1.0 - exp(-(double)nnvsic_default_params.cycle[NNVSIC_PARAM_SCENE_DT] / 0.02);
    example_start();
    for (k = 0; k < n; ++k) {
        example_cycle();
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            q[0][i] = (nnvsic_real)((double)q[0][i] + alpha * (double)(q_cmd[0][i] - q[0][i]));
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            q[1][i] = (nnvsic_real)((double)q[1][i] + alpha * (double)(q_cmd[1][i] - q[1][i]));
        }
    }
    return 0;
}
