/**
 * @file nnsim_effects.h
 * @brief Effects that sit around any plant's dynamics (modelgen/sim/plants/effects.py in C): a delay
 *        line with per-sample jitter for commands and readings, and the F/T sensor's own
 *        first-order low-pass filter.
 */
#ifndef NNSIM_EFFECTS_H
#define NNSIM_EFFECTS_H

#include "nnsim.h"

/** effects.jitter_cycles: the extra delay (periods) of one sample from a uniform u in [0, 1). */
int32_t nnsim_jitter_cycles(double u, int32_t jitter);

/** DelayLine(cycles, jitter, initial): a line of cycles + jitter + 1 samples, filled with
 *  initial (m values) or, with initial NULL, with the first sample sent. */
void nnsim_delay_init(nnsim_delay *d, int32_t cycles, int32_t jitter, const double *initial,
                      int32_t m);

/**
 * DelayLine.send: send this period's sample x (m values) with the jitter draw u; copy the
 * sample the receiver uses this period (the newest that has arrived) into out (m values).
 */
void nnsim_delay_send(nnsim_delay *d, int32_t cycles, int32_t jitter, const double *x,
                      int32_t m, double u, double *out);

/** SensorFilter.update: y <- y + beta (x - y) on m values. */
void nnsim_filter_update(double *y, const double *x, double beta, int32_t m);

#endif /* NNSIM_EFFECTS_H */
