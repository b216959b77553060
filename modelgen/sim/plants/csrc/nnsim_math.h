/**
 * @file nnsim_math.h
 * @brief Small vector and 3x3 matrix helpers of the simulation code (row-major, double).
 *
 * Internal to modelgen/sim/plants/csrc. Each helper evaluates in the order numpy's expression in
 * plant.py reads (left to right), so the two plants round alike wherever numpy does not call
 * BLAS.
 */
#ifndef NNSIM_MATH_H
#define NNSIM_MATH_H

#include <string.h>

/** c = a @ b (3x3). c may not alias a or b. */
static inline void m3_mul(const double *a, const double *b, double *c)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
}

/** c = a.T @ b (3x3). */
static inline void m3_tmul(const double *a, const double *b, double *c)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            c[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
        }
    }
}

/** c = a @ b.T (3x3). */
static inline void m3_mult(const double *a, const double *b, double *c)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            c[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1]
                           + a[3 * i + 2] * b[3 * j + 2];
        }
    }
}

/** y = a @ x (3x3 times 3). */
static inline void m3_vec(const double *a, const double *x, double *y)
{
    int i;
    for (i = 0; i < 3; ++i) {
        y[i] = a[3 * i] * x[0] + a[3 * i + 1] * x[1] + a[3 * i + 2] * x[2];
    }
}

/** y = a.T @ x. */
static inline void m3_tvec(const double *a, const double *x, double *y)
{
    int i;
    for (i = 0; i < 3; ++i) {
        y[i] = a[i] * x[0] + a[3 + i] * x[1] + a[6 + i] * x[2];
    }
}

/** a . b (3). */
static inline double v3_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/** c = a x b, in the order of plant.py's _skew_cross and numpy's cross. */
static inline void v3_cross(const double *a, const double *b, double *c)
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    c[0] = x;
    c[1] = y;
    c[2] = z;
}

static inline void v3_copy(const double *a, double *b)
{
    memcpy(b, a, 3 * sizeof(double));
}

static inline void m3_copy(const double *a, double *b)
{
    memcpy(b, a, 9 * sizeof(double));
}

static inline void m3_eye(double *a)
{
    int i;
    for (i = 0; i < 9; ++i) {
        a[i] = (i % 4 == 0) ? 1.0 : 0.0;
    }
}

#endif /* NNSIM_MATH_H */
