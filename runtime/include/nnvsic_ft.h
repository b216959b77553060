/**
 * @file nnvsic_ft.h
 * @brief The F/T front-end of one sensor: payload gravity compensation, tare, low-pass filter.
 *
 * Hand-written. nnvsic_step runs it on each raw sensor wrench after the input checks and
 * before the conversion to the wrench on the object (docs/runtime.md, step 5). In the sensor
 * frame S_i, for a raw reading w (N, N m):
 *
 *   1. gravity:  c = w - w_g(R_WS), w_g the payload's weight as the sensor reads it;
 *   2. tare:     u = c - b, b the bias; a tare window averages c over tare_cycles cycles
 *                and then replaces b (the filter state moves with it, so there is no step);
 *                a sample whose force |c_f| exceeds tare_max (a contact) ends the window
 *                without a new bias;
 *   3. low-pass: y += a (u - y), a = 1 - exp(-2 pi f_c dt) (first order, f_c = cutoff_hz;
 *                0: off, y = u); y starts at the first sample.
 *
 * No heap; the state lives in the caller's nnvsic_ctx.
 */
#ifndef NNVSIC_FT_H
#define NNVSIC_FT_H

#include <stdint.h>

#include "nnvsic_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** F/T sensor mounting and payload of one arm: the sensor frame S_i in the tool frame T_i. */
typedef struct {
    nnvsic_real R_ts[9];        /**< rotation of S_i in T_i, column-major (-) */
    nnvsic_real p_ts[3];        /**< origin of S_i in T_i (m) */
    nnvsic_real sign;           /**< +1: the sensor reports the wrench the robot exerts on the
                                     object; -1: the wrench the object exerts on the robot */
    nnvsic_real payload_mass;   /**< mass of what hangs beyond the sensor (tool) (kg; 0: none) */
    nnvsic_real payload_com[3]; /**< its centre of mass in S_i (m) */
} nnvsic_sensor;

/** Settings of the front-end, shared by both sensors (scene table [ft]). Their ranges, and
 *  those of the payloads, are entries of nnvsic_param_ranges (modelgen/param_ranges.py),
 *  checked with the rest of nnvsic_params by nnvsic_check_params. */
typedef struct {
    nnvsic_real cutoff_hz; /**< cut-off of the first-order low-pass (Hz); 0: no filter */
    int32_t tare_cycles;   /**< length of a tare window (cycles); 0: no tare */
    int32_t tare_at_reset; /**< 1: every reset asks for a tare window, which starts in IDLE
                                once the command stands (nnvsic.h, "Lifecycle"); 0: the bias
                                stays 0 until a GRASP or nnvsic_tare takes it */
    nnvsic_real tare_max;  /**< a tare sample with a force norm beyond this (after the gravity
                                compensation) is a contact: the window ends, the bias stays
                                (N; 0: no such check) */
} nnvsic_ft_params;

/** State of the front-end of one sensor (inside nnvsic_ctx). */
typedef struct {
    nnvsic_real bias[6]; /**< bias b subtracted after the gravity compensation, S_i (N, N m) */
    nnvsic_real sum[6];  /**< sum of the compensated samples of the running tare window */
    nnvsic_real y[6];    /**< low-pass state (the front-end's last output), S_i */
    int32_t tare_left;   /**< cycles left in the running tare window; 0: none runs */
    int32_t tare_count;  /**< samples in sum */
    int32_t have_y;      /**< 0 until the first sample */
} nnvsic_ft_state;

/** @brief State after a reset: bias 0, a tare window if p->tare_at_reset, filter empty. */
void nnvsic_ft_reset(nnvsic_ft_state *s, const nnvsic_ft_params *p);

/** @brief Start a tare window of p->tare_cycles cycles (restarts a running one). */
void nnvsic_ft_start_tare(nnvsic_ft_state *s, const nnvsic_ft_params *p);

/**
 * @brief The payload's weight as the sensor reads it, in S_i: sign * [-m g_S; -c x m g_S],
 *        g_S = R_WS^T (0, 0, -g) (the robot side holds the payload up).
 * @param sen    the sensor (payload mass and centre of mass, sign).
 * @param R_ws   orientation of S_i in {W}, column-major 9.
 * @param g      gravity acceleration along -z of {W} (m/s^2).
 * @param w_g    out: 6 (N, N m).
 */
void nnvsic_ft_gravity(const nnvsic_sensor *sen, const nnvsic_real *R_ws, nnvsic_real g,
                       nnvsic_real *w_g);

/**
 * @brief The low-pass gain a = 1 - exp(-2 pi f_c dt) of one cycle (0 < a <= 1; 1 when off).
 */
nnvsic_real nnvsic_ft_alpha(nnvsic_real cutoff_hz, nnvsic_real dt);

/**
 * @brief One cycle of the front-end of one sensor (gravity, tare, low-pass). Returns 1 when
 *        this cycle ended a tare window without a new bias (a sample beyond tare_max), else 0.
 * @param s      state, updated in place.
 * @param p      settings.
 * @param sen    the sensor.
 * @param R_wt   orientation of the tool frame T_i in {W}, column-major 9 (from the FK).
 * @param g      gravity (m/s^2).
 * @param dt     control period (s).
 * @param raw    raw reading [f; tau] in S_i, 6 (N, N m).
 * @param out    the front-end's output in S_i, 6 (may not alias raw).
 */
int nnvsic_ft_step(nnvsic_ft_state *s, const nnvsic_ft_params *p, const nnvsic_sensor *sen,
                   const nnvsic_real *R_wt, nnvsic_real g, nnvsic_real dt,
                   const nnvsic_real *raw, nnvsic_real *out);

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_FT_H */
