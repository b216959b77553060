/**
 * @file nnsim_traj.c
 * @brief The desired object trajectory in C: PaperTrajectory.__call__ and
 *        PathTrajectory.__call__ of modelgen/sim/trajectories.py (the circle of Eq. 62, our
 *        rectangle, a user's path from its spline table), transcribed in the same order of
 *        operations.
 */
#include <math.h>

#include "nnsim.h"

#define NNSIM_PI 3.14159265358979323846

/* The corners of the rectangle's path, from the top middle round in the circle's direction. */
static const double VIAS[6][2] = {{0.0, 1.0}, {1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0},
                                  {-1.0, 1.0}, {0.0, 1.0}};

/* PaperTrajectory._rect_uv: (u, v) and its derivatives at tau in [0, period). */
static void rect_uv(const nnsim_traj *tr, double tau, double *uv, double *duv, double *dduv)
{
    const double tb = tr->blend;
    int k, j;
    for (k = 1; k < 5; ++k) {
        if (fabs(tau - tr->times[k]) < 0.5 * tb) {
            double s = tau - (tr->times[k] - 0.5 * tb);
            for (j = 0; j < 2; ++j) {
                double start = VIAS[k][j] - tr->vel[k - 1][j] * 0.5 * tb;
                double acc = (tr->vel[k][j] - tr->vel[k - 1][j]) / tb;
                uv[j] = start + tr->vel[k - 1][j] * s + 0.5 * acc * s * s;
                duv[j] = tr->vel[k - 1][j] + acc * s;
                dduv[j] = acc;
            }
            return;
        }
    }
    /* numpy.searchsorted(times, tau, side="right") - 1, clamped to the five edges */
    k = 0;
    while (k < 6 && tr->times[k] <= tau) {
        ++k;
    }
    k -= 1;
    k = k < 0 ? 0 : (k > 4 ? 4 : k);
    for (j = 0; j < 2; ++j) {
        uv[j] = VIAS[k][j] + tr->vel[k][j] * (tau - tr->times[k]);
        duv[j] = tr->vel[k][j];
        dduv[j] = 0.0;
    }
}

/* UserPath.__call__: the pose relative to pose0 at path time tau > 0, from the table. */
static void path_eval(const nnsim_traj *tr, double tau, double *x, double *dx, double *ddx)
{
    int lo = 0, hi = tr->n_seg, i;
    double s;
    if (tau >= tr->knot[tr->n_seg]) {
        for (i = 0; i < 6; ++i) {
            x[i] = tr->end[i];
            dx[i] = 0.0;
            ddx[i] = 0.0;
        }
        return;
    }
    /* numpy.searchsorted(knot, tau, side="right") - 1: the last k with knot[k] <= tau */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (tr->knot[mid] <= tau) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    s = tau - tr->knot[lo];
    for (i = 0; i < 6; ++i) {
        const double *c = tr->coef[lo][i];
        x[i] = ((((c[5] * s + c[4]) * s + c[3]) * s + c[2]) * s + c[1]) * s + c[0];
        dx[i] = (((5.0 * c[5] * s + 4.0 * c[4]) * s + 3.0 * c[3]) * s + 2.0 * c[2]) * s + c[1];
        ddx[i] = ((20.0 * c[5] * s + 12.0 * c[4]) * s + 6.0 * c[3]) * s + 2.0 * c[2];
    }
}

void nnsim_traj_eval(const nnsim_traj *tr, double t, double *x, double *dx, double *ddx)
{
    double tau = t - tr->t_start;
    double uv[2], duv[2], dduv[2], gu[6], gv[6];
    int i;
    if (tau < 0.0) {
        for (i = 0; i < 6; ++i) {
            x[i] = tr->pose0[i];
            dx[i] = 0.0;
            ddx[i] = 0.0;
        }
        return;
    }
    if (tr->kind == NNSIM_TRAJ_PATH) {
        double rel[6];
        if (tau <= 0.0) {
            for (i = 0; i < 6; ++i) {
                rel[i] = 0.0;
                dx[i] = 0.0;
                ddx[i] = 0.0;
            }
        } else {
            path_eval(tr, tau, rel, dx, ddx);
        }
        for (i = 0; i < 6; ++i) {
            x[i] = tr->pose0[i] + rel[i];
        }
        return;
    }
    tau = fmod(tau, tr->period);
    if (tr->kind == NNSIM_TRAJ_RECTANGLE) {
        rect_uv(tr, tau, uv, duv, dduv);
    } else {
        double om = 2.0 * NNSIM_PI / tr->period;
        double s = sin(om * tau), c = cos(om * tau);
        uv[0] = s;
        uv[1] = c;
        duv[0] = om * c;
        duv[1] = -om * s;
        dduv[0] = -om * om * s;
        dduv[1] = -om * om * c;
    }
    gu[0] = tr->amplitude[0];
    gu[1] = tr->amplitude[1];
    gu[2] = 0.0;
    gu[3] = tr->amplitude[3];
    gu[4] = 0.0;
    gu[5] = 0.0;
    for (i = 0; i < 6; ++i) {
        gv[i] = 0.0;
    }
    gv[2] = tr->amplitude[2];
    for (i = 0; i < 6; ++i) {
        x[i] = tr->pose0[i] + gu[i] * uv[0] + gv[i] * (uv[1] - 1.0);
        dx[i] = gu[i] * duv[0] + gv[i] * duv[1];
        ddx[i] = gu[i] * dduv[0] + gv[i] * dduv[1];
    }
}
