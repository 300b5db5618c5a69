/* Tyre-beam point contact: beam-surface rows and tyre forces (see contact.h). */
#include "contact.h"

#include <stddef.h>

void ms_contact_beam_shapes(const ms_section *s, double l, double xi, double *shapes)
{
    double *n = shapes;
    ms_shape_vwtz(s->kind, xi, l, n + MS_SH_V * MS_ELEM_NDOF, n + MS_SH_DV * MS_ELEM_NDOF,
                  n + MS_SH_W * MS_ELEM_NDOF, n + MS_SH_DW * MS_ELEM_NDOF,
                  n + MS_SH_TZ * MS_ELEM_NDOF, n + MS_SH_DTZ * MS_ELEM_NDOF);
}

void ms_contact_row_from_shapes(const ms_section *s, const double *shapes, double xp, double yp,
                                double nx, double ny, double *row, double *drow)
{
    const double *nv = shapes + MS_SH_V * MS_ELEM_NDOF, *dnv = shapes + MS_SH_DV * MS_ELEM_NDOF;
    const double *nw = shapes + MS_SH_W * MS_ELEM_NDOF, *dnw = shapes + MS_SH_DW * MS_ELEM_NDOF;
    const double *nt = shapes + MS_SH_TZ * MS_ELEM_NDOF, *dnt = shapes + MS_SH_DTZ * MS_ELEM_NDOF;
    /* twist lever of n . u: nx * (-(yp - y_ref)) + ny * (xp - x_ref) */
    const double arm = -nx * (yp - s->y_ref) + ny * (xp - s->x_ref);
    for (int i = 0; i < MS_ELEM_NDOF; ++i) {
        row[i] = nx * nw[i] + ny * nv[i] + arm * nt[i];
        if (drow)
            drow[i] = nx * dnw[i] + ny * dnv[i] + arm * dnt[i];
    }
}

void ms_contact_beam_row(const ms_section *s, double l, double xi, double xp, double yp, double nx,
                         double ny, double *row, double *drow)
{
    double shapes[MS_SH_N * MS_ELEM_NDOF];
    ms_contact_beam_shapes(s, l, xi, shapes);
    ms_contact_row_from_shapes(s, shapes, xp, yp, nx, ny, row, drow);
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
