/**
 * @file fuzz_step.c
 * @brief Fuzz target of nnvsic_init + nnvsic_step: arbitrary bytes become a method, parameter
 *        overrides, a few cycles of inputs and sequence numbers.
 *
 * Built as a libFuzzer target with clang (-DNNVSIC_LIBFUZZER -fsanitize=fuzzer,address,
 * undefined), or with any compiler as a seeded random-bytes driver (the default main below),
 * which `make runtime-tests` runs under -fsanitize=address,undefined. A contract violation
 * (a status outside the enum, non-finite outputs on success, a state that changed on a fault)
 * aborts, so the sanitizer or the driver reports it.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nnvsic.h"

/* Status histogram of the driver (index status + 10), to show which paths were reached. */
static long status_count[16];

typedef struct {
    const uint8_t *data;
    size_t size, pos;
    int sane; /* 1: only small perturbations (reaches the cycle); 0: any value */
} reader;

static uint8_t take_byte(reader *r)
{
    return r->pos < r->size ? r->data[r->pos++] : 0;
}

/* A real from the bytes: often a small perturbation, sometimes any bit pattern (NaN, Inf). */
static nnvsic_real take_real(reader *r, nnvsic_real around)
{
    uint8_t kind = take_byte(r);
    nnvsic_real v;
    if (r->sane) {
        kind = (uint8_t)(kind % 160);
    }
    if (kind < 160) {
        int8_t d = (int8_t)take_byte(r);
        return around + (nnvsic_real)d * NNVSIC_R(0.001) * (nnvsic_real)(1 + (kind & 7));
    }
    if (kind < 250) {
        int16_t d = (int16_t)(take_byte(r) | (take_byte(r) << 8));
        return (nnvsic_real)d * NNVSIC_R(0.05);
    }
    memset(&v, 0, sizeof v);
    {
        size_t i;
        uint8_t *p = (uint8_t *)&v;
        for (i = 0; i < sizeof v; ++i) {
            p[i] = take_byte(r);
        }
    }
    return v;
}

static void fail(const char *what)
{
    fprintf(stderr, "contract violation: %s\n", what);
    abort();
}

static int finite_all(const nnvsic_real *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static nnvsic_ctx ctx;
    static nnvsic_params params;
    static nnvsic_real before[NNVSIC_STATE_SIZE];
    reader r = {data, size, 0, 0};
    nnvsic_input in;
    nnvsic_output out;
    int method = take_byte(&r) % 5; /* 4 is invalid on purpose */
    int n_over = take_byte(&r) % 8, n_cycles = 1 + take_byte(&r) % 8, i, k;
    nnvsic_status st;

    params = nnvsic_default_params;
    r.sane = take_byte(&r) < 128;
    for (i = 0; i < n_over; ++i) {
        int which = take_byte(&r) | (take_byte(&r) << 8);
        int idx = which % NNVSIC_PARAM_SIZE;
        params.cycle[idx] = take_real(&r, params.cycle[idx]);
        if (which & 0x8000) {
            params.safety.qd_max = take_real(&r, params.safety.qd_max);
            params.ft.cutoff_hz = take_real(&r, params.ft.cutoff_hz);
            params.sensor[which & 1].payload_mass =
                take_real(&r, params.sensor[which & 1].payload_mass);
        }
    }
    r.sane = 0;
    st = nnvsic_init(&ctx, &params, method);
    if (st != NNVSIC_OK) {
        if (st != NNVSIC_E_ARG && st != NNVSIC_E_PARAMS &&
            !(st == NNVSIC_E_METHOD && method < NNVSIC_N_METHODS &&
              !nnvsic_cycle_has_method(method))) {
            fail("init status");
        }
        return 0;
    }
    memset(&in, 0, sizeof in);
    for (k = 0; k < n_cycles; ++k) {
        r.sane = take_byte(&r) < 200;
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            in.q1[i] = take_real(&r, params.cycle[NNVSIC_PARAM_Q_REST1 + i]);
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            in.q2[i] = take_real(&r, params.cycle[NNVSIC_PARAM_Q_REST2 + i]);
        }
        for (i = 0; i < 6; ++i) {
            in.w1[i] = take_real(&r, i == 2 ? NNVSIC_R(30.0) : NNVSIC_R(0.0));
            in.w2[i] = take_real(&r, i == 2 ? NNVSIC_R(30.0) : NNVSIC_R(0.0));
            in.xod[i] = take_real(&r, params.x_o0[i]);
            in.dxod[i] = take_real(&r, 0);
            in.ddxod[i] = take_real(&r, 0);
        }
        in.seq1 = (uint32_t)(k + (take_byte(&r) < 16 ? 0 : 1));
        in.seq2 = (uint32_t)k + 1u;
        memcpy(before, nnvsic_state(&ctx), sizeof before);
        st = nnvsic_step(&ctx, &in, &out);
        if (st >= -10 && st <= 5) {
            status_count[st + 10]++;
        }
        if (st < NNVSIC_E_NOT_INIT || st > NNVSIC_W_TRACKING || st == NNVSIC_E_PARAMS) {
            fail("step status");
        }
        if (out.status != (int32_t)st) {
            fail("out.status");
        }
        if (st >= 0) {
            if (!finite_all(out.q_cmd1, NNVSIC_NQ1) || !finite_all(out.q_cmd2, NNVSIC_NQ2) ||
                !finite_all(nnvsic_state(&ctx), NNVSIC_STATE_SIZE)) {
                fail("non-finite output on success");
            }
        } else if (memcmp(before, nnvsic_state(&ctx), sizeof before) != 0) {
            fail("state changed on a fault");
        }
    }
    return 0;
}

#ifndef NNVSIC_LIBFUZZER
/* Seeded random-bytes driver: fuzz_step [EXECUTIONS] [SEED]. */
int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 10000, k;
    unsigned long seed = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    static uint8_t buf[4096];
    for (k = 0; k < n; ++k) {
        size_t len, i;
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        len = (size_t)((seed >> 33) % sizeof buf);
        for (i = 0; i < len; ++i) {
            seed = seed * 6364136223846793005UL + 1442695040888963407UL;
            buf[i] = (uint8_t)(seed >> 56);
        }
        LLVMFuzzerTestOneInput(buf, len);
    }
    printf("fuzz: %ld executions, 0 contract violations; step statuses:", n);
    for (k = 0; k < 16; ++k) {
        if (status_count[k] > 0) {
            printf(" %s=%ld", nnvsic_status_name((int)k - 10), status_count[k]);
        }
    }
    printf("\n");
    return 0;
}
#endif
