/* Tyre-beam point contact: beam-surface rows and tyre forces (see contact.h). */
#include "contact.h"

#include <stddef.h>

void ms_contact_beam_row(const ms_section *s, double l, double xi, double xp, double yp, double nx,
                         double ny, double *row, double *drow)
{
    double nv[MS_ELEM_NDOF], dnv[MS_ELEM_NDOF];
    double nw[MS_ELEM_NDOF], dnw[MS_ELEM_NDOF];
    double nt[MS_ELEM_NDOF], dnt[MS_ELEM_NDOF];
    ms_shape_v(xi, l, nv, dnv, NULL);
    ms_shape_w(xi, l, nw, dnw, NULL);
    ms_shape_tz(s->kind, xi, l, nt, dnt, NULL);
    /* twist lever of n . u: nx * (-(yp - y_ref)) + ny * (xp - x_ref) */
    const double arm = -nx * (yp - s->y_ref) + ny * (xp - s->x_ref);
    for (int i = 0; i < MS_ELEM_NDOF; ++i) {
        row[i] = nx * nw[i] + ny * nv[i] + arm * nt[i];
        if (drow)
            drow[i] = nx * dnw[i] + ny * dnv[i] + arm * dnt[i];
    }
}

int ms_tyre_forces(int n, const double *k, const double *c, const double *preload,
                   const int64_t *unilateral, const double *delta, const double *ddelta, double *f,
                   int64_t *lost)
{
    int n_lost = 0;
    for (int i = 0; i < n; ++i) {
        const double fi = preload[i] + k[i] * delta[i] + c[i] * ddelta[i];
        lost[i] = fi < 0.0;
        n_lost += fi < 0.0;
        f[i] = (fi < 0.0 && unilateral[i]) ? 0.0 : fi;
    }
    return n_lost;
}
