/**
 * @file nnsim_traj.c
 * @brief The desired object trajectory in C: PaperTrajectory.__call__ of
 *        modelgen/sim/trajectories.py (the circle of Eq. 62 and our rectangle), transcribed
 *        in the same order of operations.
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
    tau = fmod(tau, tr->period);
    if (tr->rectangle) {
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
