/**
 * @file nnsim_effects.c
 * @brief The plant-independent effects (modelgen/sim/plants/effects.py, function by function).
 */
#include <math.h>
#include <string.h>

#include "nnsim_effects.h"

int32_t nnsim_jitter_cycles(double u, int32_t jitter)
{
    int32_t j;
    if (jitter <= 0) {
        return 0;
    }
    j = (int32_t)floor(u * (double)(jitter + 1));
    return j < jitter ? j : jitter;
}

/* DelayLine._prefill: x sent in each of the len last periods. */
static void prefill(nnsim_delay *d, const double *x, int32_t m)
{
    int32_t j;
    for (j = 0; j < d->len; ++j) {
        memcpy(d->x[j], x, (size_t)m * sizeof(double));
        d->seq[j] = d->k - d->len + j;
        d->jit[j] = 0;
    }
    d->head = 0;
    d->started = 1;
}

void nnsim_delay_init(nnsim_delay *d, int32_t cycles, int32_t jitter, const double *initial,
                      int32_t m)
{
    memset(d, 0, sizeof(*d));
    d->len = cycles + jitter + 1;
    if (initial != NULL) {
        prefill(d, initial, m);
    }
}

void nnsim_delay_send(nnsim_delay *d, int32_t cycles, int32_t jitter, const double *x,
                      int32_t m, double u, double *out)
{
    int32_t k = d->k, slot, best = -1, best_seq = 0, j;
    if (!d->started) { /* the stream before the start: this sample, already arrived */
        prefill(d, x, m);
    }
    slot = d->head;
    memcpy(d->x[slot], x, (size_t)m * sizeof(double));
    d->seq[slot] = k;
    d->jit[slot] = nnsim_jitter_cycles(u, jitter);
    d->head = (slot + 1) % d->len;
    for (j = 0; j < d->len; ++j) { /* the oldest always qualifies */
        int32_t s = d->seq[j];
        if (s + cycles + d->jit[j] <= k && (best < 0 || s > best_seq)) {
            best = j;
            best_seq = s;
        }
    }
    d->k = k + 1;
    memcpy(out, d->x[best], (size_t)m * sizeof(double));
}

void nnsim_filter_update(double *y, const double *x, double beta, int32_t m)
{
    int32_t j;
    for (j = 0; j < m; ++j) {
        y[j] = y[j] + beta * (x[j] - y[j]);
    }
}
