/* Timing of the compiled library, in ns per call.
 *   bench_c kin ROUNDS CALLS            FK + Jacobian of arm 1
 *   bench_c cycle METHOD ROUNDS CALLS   one control cycle (METHOD 0..3, NNVSIC_METHOD_*)
 * Prints one line per round: "<round> <ns per call>"; bench/run.py takes the medians.
 * The inputs vary from call to call (a slow joint sweep, the default params from argv[5] if
 * given, else zeros, which is a valid if idle case). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "nnvsic_cycle.h"
#include "nnvsic_kin.h"
#include "nnvsic_model.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static nnvsic_real params[NNVSIC_PARAM_SIZE];
static nnvsic_real state[NNVSIC_STATE_SIZE];

static int load(const char *path, nnvsic_real *v, int n)
{
    FILE *f = fopen(path, "r");
    int i;
    if (f == NULL) {
        return -1;
    }
    for (i = 0; i < n; ++i) {
        if (fscanf(f, "%lf", &v[i]) != 1) {
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    return 0;
}

int main(int argc, char **argv)
{
    int cycle = argc > 1 && strcmp(argv[1], "cycle") == 0;
    int method = cycle && argc > 2 ? atoi(argv[2]) : 0;
    int a = cycle ? 3 : 2;
    int rounds = argc > a ? atoi(argv[a]) : 15;
    int calls = argc > a + 1 ? atoi(argv[a + 1]) : 20000;
    nnvsic_real q1[NNVSIC_NQ1], q2[NNVSIC_NQ2], p[3], R[9], J[6 * NNVSIC_NQ_MAX];
    nnvsic_real F1[6] = {0, 20, 0, 0, 0, 0}, F2[6] = {0, -20, 0, 0, 0, 0};
    nnvsic_real xod[6] = {0, 0, 0.885, 0, 0, 0}, zero[6] = {0, 0, 0, 0, 0, 0};
    nnvsic_real qc1[NNVSIC_NQ1], qc2[NNVSIC_NQ2], snext[NNVSIC_STATE_SIZE];
    nnvsic_real diag[NNVSIC_DIAG_SIZE];
    nnvsic_cycle_in in;
    nnvsic_cycle_out out;
    double sink = 0.0;
    int r, k, i;

    if (cycle && (argc < 7 || load(argv[5], params, NNVSIC_PARAM_SIZE) != 0 ||
                  load(argv[6], state, NNVSIC_STATE_SIZE) != 0)) {
        fprintf(stderr, "usage: bench_c cycle METHOD ROUNDS CALLS PARAMS_FILE STATE_FILE\n");
        return 2;
    }
    in.q1 = q1;
    in.q2 = q2;
    in.F1 = F1;
    in.F2 = F2;
    in.xod = xod;
    in.dxod = zero;
    in.ddxod = zero;
    in.state = state;
    in.params = params;
    out.q_cmd1 = qc1;
    out.q_cmd2 = qc2;
    out.state_next = snext;
    out.diag = diag;
    for (r = 0; r < rounds; ++r) {
        double t0 = now_ns();
        for (k = 0; k < calls; ++k) {
            for (i = 0; i < NNVSIC_NQ1; ++i) {
                q1[i] = 0.001 * (double)((k + 7 * i) % 1000) - 0.5;
            }
            for (i = 0; i < NNVSIC_NQ2; ++i) {
                q2[i] = 0.001 * (double)((k + 5 * i) % 1000) - 0.5;
            }
            if (cycle) {
                if (nnvsic_cycle_eval(method, &in, &out) != NNVSIC_OK) {
                    return 1;
                }
                sink += qc1[0] + diag[0];
            } else {
                if (nnvsic_kin_tool_pose(1, q1, p, R, J) != NNVSIC_OK) {
                    return 1;
                }
                sink += p[0] + J[5];
            }
        }
        printf("%d %.2f\n", r, (now_ns() - t0) / (double)calls);
    }
    fprintf(stderr, "checksum %g\n", sink);
    return 0;
}
