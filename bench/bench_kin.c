/* Timing of the compiled tool kinematics (FK + Jacobian of one arm), in ns per call.
 * Prints one line per round: "<round> <ns per call>"; bench/run.py takes the median. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "nnvsic_kin.h"
#include "nnvsic_model.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int rounds = argc > 1 ? atoi(argv[1]) : 15;
    int calls = argc > 2 ? atoi(argv[2]) : 20000;
    nnvsic_real q[NNVSIC_NQ1], p[3], R[9], J[6 * NNVSIC_NQ1];
    double sink = 0.0;
    int r, k, i;
    for (r = 0; r < rounds; ++r) {
        double t0 = now_ns();
        for (k = 0; k < calls; ++k) {
            for (i = 0; i < NNVSIC_NQ1; ++i) {
                q[i] = 0.001 * (double)((k + 7 * i) % 1000) - 0.5;
            }
            if (nnvsic_kin_tool_pose(1, q, p, R, J) != NNVSIC_OK) {
                return 1;
            }
            sink += p[0] + J[5];
        }
        printf("%d %.2f\n", r, (now_ns() - t0) / (double)calls);
    }
    fprintf(stderr, "checksum %g\n", sink);
    return 0;
}
