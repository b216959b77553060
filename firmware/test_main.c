/**
 * @file test_main.c
 * @brief QEMU test image: the reference vectors (build/fw/vectors.h, firmware/make_vectors.py)
 *        through nnvsic_step, outputs printed over semihosting for tests/test_firmware.py.
 *
 * The whole run happens before any output: the stack below main is painted first, every cycle
 * is stepped and its outputs stored, then the painted area is scanned for the deepest word
 * written, which measures the stack use of nnvsic_step and everything it calls (libm
 * included) on these vectors. Output, one record per line:
 *   nnvsic-fw-test begin <n> <sizeof(nnvsic_real)>
 *   c <cycle> <status> <f_I> <q_cmd1 ...> <q_cmd2 ...>   (%.17g: every value exactly)
 *   stack <bytes>
 *   maxdiff <q_cmd1> <q_cmd2> <f_I> <status mismatches>   (against the header's expectation)
 *   nnvsic-fw-test end
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nnvsic.h"
#include "vectors.h"

#define PAINT 0xA5C3A5C3u

extern void initialise_monitor_handles(void);
extern uint32_t __stack_limit__;

static nnvsic_ctx ctx;
static nnvsic_params params;
static nnvsic_real q_out1[NNVSIC_VEC_N][NNVSIC_NQ1];
static nnvsic_real q_out2[NNVSIC_VEC_N][NNVSIC_NQ2];
static nnvsic_real f_i_out[NNVSIC_VEC_N];
static int32_t status_out[NNVSIC_VEC_N];

static double max_abs(double a, double b)
{
    return a > b ? a : b;
}

int main(void)
{
    nnvsic_output out;
    uint32_t sp, *p, *lowest;
    double d_q1 = 0, d_q2 = 0, d_f = 0;
    int i, j, mismatches = 0;
    nnvsic_status st;

    initialise_monitor_handles();
    if (strcmp(NNVSIC_MODEL_DIGEST, NNVSIC_VEC_DIGEST) != 0) {
        printf("nnvsic-fw-test error: vectors made for another model\n");
        return 2;
    }
    params = nnvsic_default_params;
    st = nnvsic_init(&ctx, &params, NNVSIC_VEC_METHOD);
    if (st != NNVSIC_OK) {
        printf("nnvsic-fw-test error: nnvsic_init returned %s\n", nnvsic_status_name(st));
        return 3;
    }
    /* the grasp of the vectors (firmware/make_vectors.py): from cycle 0 */
    st = nnvsic_command(&ctx, NNVSIC_CMD_GRASP);
    if (st != NNVSIC_OK) {
        printf("nnvsic-fw-test error: nnvsic_command returned %s\n", nnvsic_status_name(st));
        return 3;
    }

    /* paint the stack below the current frame (no interrupts run here) */
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (p = &__stack_limit__; (uintptr_t)p < sp - 8u; ++p) {
        *p = PAINT;
    }
    for (i = 0; i < NNVSIC_VEC_N; ++i) {
        status_out[i] = (int32_t)nnvsic_step(&ctx, &nnvsic_vec_in[i], &out);
        for (j = 0; j < NNVSIC_NQ1; ++j) {
            q_out1[i][j] = out.q_cmd1[j];
        }
        for (j = 0; j < NNVSIC_NQ2; ++j) {
            q_out2[i][j] = out.q_cmd2[j];
        }
        f_i_out[i] = out.diag[NNVSIC_DIAG_F_I];
    }
    for (lowest = &__stack_limit__; (uintptr_t)lowest < sp && *lowest == PAINT; ++lowest) {
    }

    printf("nnvsic-fw-test begin %d %d\n", NNVSIC_VEC_N, (int)sizeof(nnvsic_real));
    for (i = 0; i < NNVSIC_VEC_N; ++i) {
        printf("c %d %ld %.17g", i, (long)status_out[i], (double)f_i_out[i]);
        for (j = 0; j < NNVSIC_NQ1; ++j) {
            printf(" %.17g", (double)q_out1[i][j]);
            d_q1 = max_abs(d_q1, fabs((double)q_out1[i][j] - nnvsic_vec_q_cmd1[i][j]));
        }
        for (j = 0; j < NNVSIC_NQ2; ++j) {
            printf(" %.17g", (double)q_out2[i][j]);
            d_q2 = max_abs(d_q2, fabs((double)q_out2[i][j] - nnvsic_vec_q_cmd2[i][j]));
        }
        printf("\n");
        d_f = max_abs(d_f, fabs((double)f_i_out[i] - nnvsic_vec_f_I[i]));
        mismatches += status_out[i] != nnvsic_vec_status[i];
    }
    printf("stack %lu\n", (unsigned long)(sp - (uint32_t)(uintptr_t)lowest));
    printf("maxdiff %.3g %.3g %.3g %d\n", d_q1, d_q2, d_f, mismatches);
    printf("nnvsic-fw-test end\n");
    return 0;
}
