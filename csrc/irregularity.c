/* Cubic interpolation of sampled irregularity profiles (see irregularity.h). */
#include "irregularity.h"

#include <math.h>

/* Stencil and Lagrange weights at s = (z - z0) / dz inside the grid: first node, w, dw. */
static int stencil(const ms_profile_grid *g, double s, double *w, double *dw)
{
    /* stencil i0 .. i0 + 3 around the interval holding s, shifted inwards at the ends */
    int i0 = (int)floor(s) - 1;
    if (i0 < 0)
        i0 = 0;
    if (i0 > g->n - 4)
        i0 = g->n - 4;
    const double t = s - i0; /* in [0, 3] */
    const double a = t, b = t - 1.0, c = t - 2.0, d = t - 3.0;
    /* Lagrange weights on nodes 0..3 and their t-derivatives */
    w[0] = -b * c * d / 6.0;
    w[1] = a * c * d / 2.0;
    w[2] = -a * b * d / 2.0;
    w[3] = a * b * c / 6.0;
    dw[0] = -(c * d + b * d + b * c) / 6.0;
    dw[1] = (c * d + a * d + a * c) / 2.0;
    dw[2] = -(b * d + a * d + a * b) / 2.0;
    dw[3] = (b * c + a * c + a * b) / 6.0;
    return i0;
}

int ms_profile_eval(const ms_profile_grid *g, double z, double *r, double *dr)
{
    const double s = (z - g->z0) / g->dz;
    if (!(s >= 0.0) || s > (double)(g->n - 1)) {
        const int i = s > 0.0 ? g->n - 1 : 0;
        for (int p = 0; p < g->n_prof; ++p) {
            r[p] = g->samples[(long)p * g->n + i];
            if (dr)
                dr[p] = 0.0;
        }
        return 1;
    }
    double w[4], dw[4];
    const int i0 = stencil(g, s, w, dw);
    for (int p = 0; p < g->n_prof; ++p) {
        const double *y = g->samples + (long)p * g->n + i0;
        r[p] = w[0] * y[0] + w[1] * y[1] + w[2] * y[2] + w[3] * y[3];
        if (dr)
            dr[p] = (dw[0] * y[0] + dw[1] * y[1] + dw[2] * y[2] + dw[3] * y[3]) / g->dz;
    }
    return 0;
}

int ms_profile_eval_one(const ms_profile_grid *g, int p, double z, double *r, double *dr)
{
    const double s = (z - g->z0) / g->dz;
    if (!(s >= 0.0) || s > (double)(g->n - 1)) {
        const int i = s > 0.0 ? g->n - 1 : 0;
        *r = g->samples[(long)p * g->n + i];
        *dr = 0.0;
        return 1;
    }
    double w[4], dw[4];
    const int i0 = stencil(g, s, w, dw);
    const double *y = g->samples + (long)p * g->n + i0;
    *r = w[0] * y[0] + w[1] * y[1] + w[2] * y[2] + w[3] * y[3];
    *dr = (dw[0] * y[0] + dw[1] * y[1] + dw[2] * y[2] + dw[3] * y[3]) / g->dz;
    return 0;
}
