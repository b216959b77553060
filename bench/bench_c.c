/* Timing of the compiled library, in ns per call.
 *   bench_c kin ROUNDS CALLS            FK + Jacobian of arm 1 (nnvsic_kin_tool_pose)
 *   bench_c cycle METHOD ROUNDS CALLS   the generated cycle alone (nnvsic_cycle_eval)
 *   bench_c step METHOD ROUNDS CALLS    the full firmware call (nnvsic_step: checks, wrench
 *                                       conversion, cycle, force and command limits)
 * METHOD is 0..3 (NNVSIC_METHOD_*). Prints one line per round: "<round> <ns per call>".
 * The joints sweep slowly inside their limits, each tool feels a 20 N squeeze. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "nnvsic.h"
#include "nnvsic_cycle.h"
#include "nnvsic_kin.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static nnvsic_ctx ctx;
static nnvsic_params params;

int main(int argc, char **argv)
{
    const char *mode = argc > 1 ? argv[1] : "kin";
    int has_method = strcmp(mode, "kin") != 0;
    int method = has_method && argc > 2 ? atoi(argv[2]) : 0;
    int a = has_method ? 3 : 2;
    int rounds = argc > a ? atoi(argv[a]) : 15;
    int calls = argc > a + 1 ? atoi(argv[a + 1]) : 20000;
    nnvsic_real p[3], R[9], J[6 * NNVSIC_NQ_MAX], state[NNVSIC_STATE_SIZE];
    nnvsic_real F1[6] = {0, 20, 0, 0, 0, 0}, F2[6] = {0, -20, 0, 0, 0, 0};
    nnvsic_real zero[6] = {0, 0, 0, 0, 0, 0};
    nnvsic_real qc1[NNVSIC_NQ1], qc2[NNVSIC_NQ2], snext[NNVSIC_STATE_SIZE];
    nnvsic_real diag[NNVSIC_DIAG_SIZE];
    nnvsic_input in;
    nnvsic_output out;
    nnvsic_cycle_in cin;
    nnvsic_cycle_out cout;
    double sink = 0.0;
    int r, k, i;

    params = nnvsic_default_params;
    if (nnvsic_init(&ctx, &params, method) != NNVSIC_OK) {
        return 2;
    }
    memcpy(state, nnvsic_state(&ctx), sizeof state);
    memset(&in, 0, sizeof in);
    for (i = 0; i < 6; ++i) {
        in.xod[i] = params.x_o0[i];
    }
    in.w1[2] = 20;
    in.w2[2] = 20;
    cin.q1 = in.q1;
    cin.q2 = in.q2;
    cin.F1 = F1;
    cin.F2 = F2;
    cin.xod = in.xod;
    cin.dxod = zero;
    cin.ddxod = zero;
    cin.state = state;
    cin.params = params.cycle;
    cout.q_cmd1 = qc1;
    cout.q_cmd2 = qc2;
    cout.state_next = snext;
    cout.diag = diag;
    for (r = 0; r < rounds; ++r) {
        double t0 = now_ns();
        for (k = 0; k < calls; ++k) {
            for (i = 0; i < NNVSIC_NQ1; ++i) {
                in.q1[i] = params.cycle[NNVSIC_PARAM_ARM1_Q_REST + i] +
                           (nnvsic_real)(0.0001 * (double)((k + 7 * i) % 1000) - 0.05);
            }
            for (i = 0; i < NNVSIC_NQ2; ++i) {
                in.q2[i] = params.cycle[NNVSIC_PARAM_ARM2_Q_REST + i] +
                           (nnvsic_real)(0.0001 * (double)((k + 5 * i) % 1000) - 0.05);
            }
            in.seq1 = in.seq2 = (uint32_t)(r * calls + k + 1);
            if (mode[0] == 's') {
                if (nnvsic_step(&ctx, &in, &out) < 0) {
                    fprintf(stderr, "step: %s\n", nnvsic_status_name(out.status));
                    return 1;
                }
                sink += (double)(out.q_cmd1[0] + out.diag[0]);
            } else if (mode[0] == 'c') {
                if (nnvsic_cycle_eval(method, &cin, &cout) != NNVSIC_OK) {
                    return 1;
                }
                sink += (double)(qc1[0] + diag[0]);
            } else {
                if (nnvsic_kin_tool_pose(1, in.q1, p, R, J) != NNVSIC_OK) {
                    return 1;
                }
                sink += (double)(p[0] + J[5]);
            }
        }
        printf("%d %.2f\n", r, (now_ns() - t0) / (double)calls);
    }
    fprintf(stderr, "checksum %g\n", sink);
    return 0;
}
