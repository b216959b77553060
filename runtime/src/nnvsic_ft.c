/**
 * @file nnvsic_ft.c
 * @brief The F/T front-end of nnvsic_ft.h: payload gravity compensation, tare, low-pass.
 */
#include "nnvsic_ft.h"

#include <math.h>
#include <stddef.h>

#ifdef NNVSIC_FLOAT32
#define R_EXP expf
#else
#define R_EXP exp
#endif

#define TWO_PI NNVSIC_R(6.283185307179586)

void nnvsic_ft_start_tare(nnvsic_ft_state *s, const nnvsic_ft_params *p)
{
    int k;
    for (k = 0; k < 6; ++k) {
        s->sum[k] = 0;
    }
    s->tare_count = 0;
    s->tare_left = p->tare_cycles > 0 ? p->tare_cycles : 0;
}

void nnvsic_ft_reset(nnvsic_ft_state *s, const nnvsic_ft_params *p)
{
    int k;
    for (k = 0; k < 6; ++k) {
        s->bias[k] = 0;
        s->y[k] = 0;
    }
    s->have_y = 0;
    nnvsic_ft_start_tare(s, p);
    if (!p->tare_at_reset) {
        s->tare_left = 0;
    }
}

void nnvsic_ft_gravity(const nnvsic_sensor *sen, const nnvsic_real *R_ws, nnvsic_real g,
                       nnvsic_real *w_g)
{
    /* g_S = R_WS^T (0, 0, -g): the third row of R_WS (column-major: R[2], R[5], R[8]) */
    const nnvsic_real m = sen->payload_mass, sg = sen->sign;
    const nnvsic_real *c = sen->payload_com;
    nnvsic_real f[3];
    f[0] = -m * (-g * R_ws[2]);
    f[1] = -m * (-g * R_ws[5]);
    f[2] = -m * (-g * R_ws[8]);
    w_g[0] = sg * f[0];
    w_g[1] = sg * f[1];
    w_g[2] = sg * f[2];
    w_g[3] = sg * (c[1] * f[2] - c[2] * f[1]);
    w_g[4] = sg * (c[2] * f[0] - c[0] * f[2]);
    w_g[5] = sg * (c[0] * f[1] - c[1] * f[0]);
}

nnvsic_real nnvsic_ft_alpha(nnvsic_real cutoff_hz, nnvsic_real dt)
{
    if (!(cutoff_hz > 0)) {
        return NNVSIC_R(1.0);
    }
    return NNVSIC_R(1.0) - R_EXP(-TWO_PI * cutoff_hz * dt);
}

int nnvsic_ft_step(nnvsic_ft_state *s, const nnvsic_ft_params *p, const nnvsic_sensor *sen,
                   const nnvsic_real *R_wt, nnvsic_real g, nnvsic_real dt,
                   const nnvsic_real *raw, nnvsic_real *out)
{
    nnvsic_real R_ws[9], w_g[6], c[6];
    const nnvsic_real a = nnvsic_ft_alpha(p->cutoff_hz, dt);
    int r, k, aborted = 0;
    /* R_WS = R_WT R_TS (column-major) */
    for (k = 0; k < 3; ++k) {
        for (r = 0; r < 3; ++r) {
            R_ws[3 * k + r] = R_wt[r] * sen->R_ts[3 * k] + R_wt[3 + r] * sen->R_ts[3 * k + 1] +
                              R_wt[6 + r] * sen->R_ts[3 * k + 2];
        }
    }
    /* 1. gravity compensation */
    nnvsic_ft_gravity(sen, R_ws, g, w_g);
    for (k = 0; k < 6; ++k) {
        c[k] = raw[k] - w_g[k];
    }
    /* 2. tare: the window's mean replaces the bias at its last sample; a sample of a contact
     * (force beyond tare_max) ends the window, the bias stays */
    if (s->tare_left > 0 && p->tare_max > 0 &&
        c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > p->tare_max * p->tare_max) {
        s->tare_left = 0;
        aborted = 1;
    }
    if (s->tare_left > 0) {
        for (k = 0; k < 6; ++k) {
            s->sum[k] += c[k];
        }
        s->tare_count++;
        s->tare_left--;
        if (s->tare_left == 0) {
            for (k = 0; k < 6; ++k) {
                nnvsic_real b = s->sum[k] / (nnvsic_real)s->tare_count;
                s->y[k] -= b - s->bias[k];
                s->bias[k] = b;
            }
        }
    }
    /* 3. low-pass */
    for (k = 0; k < 6; ++k) {
        nnvsic_real u = c[k] - s->bias[k];
        s->y[k] = s->have_y ? s->y[k] + a * (u - s->y[k]) : u;
        out[k] = s->y[k];
    }
    s->have_y = 1;
    return aborted;
}
