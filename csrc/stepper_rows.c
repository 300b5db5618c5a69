/* Where the tyres and the moving loads touch the beam: element search, beam rows compressed
 * to free DOFs, moving-load vectors, irregularity profiles and the modal beam values. */
#include "stepper_internal.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"

int locate(const ms_stepper *st, double z, double *xi)
{
    const int n = st->n_elem;
    const double end = st->elem_start[n - 1] + st->elem_length[n - 1];
    if (z < st->elem_start[0] || z > end)
        return -1;
    int lo = 0, hi = n - 1;
    while (lo < hi) { /* last element with start <= z */
        int mid = (lo + hi + 1) / 2;
        if (st->elem_start[mid] <= z)
            lo = mid;
        else
            hi = mid - 1;
    }
    double x = 2.0 * (z - st->elem_start[lo]) / st->elem_length[lo] - 1.0;
    *xi = x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x);
    return lo;
}

/* Beam rows of tyre i at station z (time t): fills st->rows[i]. */
/* Element rows of a tyre (row, its z-derivative drow) compressed to the free DOFs they touch:
 * b = row, g = d row + c V drow (d = k + c1 c), gc = k row + c V drow. */
static void compress_rows(const ms_stepper *st, const double *t, int e, double xi,
                          const double *row, const double *drow, contact_rows *cr)
{
    const double d = st->quasi_static ? t[MS_T_K] : t[MS_T_K] + st->c1 * t[MS_T_C];
    const double cv = st->quasi_static || st->static_solve ? 0.0 : t[MS_T_C] * st->speed;
    const int64_t *dofs = st->elem_dofs + (size_t)e * MS_ELEM_NDOF;
    cr->nnz = 0;
    for (int a = 0; a < MS_ELEM_NDOF; ++a) {
        if (dofs[a] < 0 || (row[a] == 0.0 && drow[a] == 0.0))
            continue;
        cr->idx[cr->nnz] = (int)dofs[a];
        cr->b[cr->nnz] = row[a];
        cr->g[cr->nnz] = d * row[a] + cv * drow[a];
        cr->gc[cr->nnz] = t[MS_T_K] * row[a] + cv * drow[a];
        cr->nnz++;
    }
    cr->on_beam = cr->nnz > 0;
    cr->seg = (int)st->elem_seg[e];
    cr->elem = e;
    cr->xi = xi;
}

void tyre_rows(ms_stepper *st, int i, double z)
{
    contact_rows *cr = &st->rows[i];
    const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
    double xi = 0.0;
    int e = locate(st, z, &xi);
    cr->on_beam = 0;
    cr->nnz = 0;
    if (e < 0)
        return;
    double row[MS_ELEM_NDOF], drow[MS_ELEM_NDOF];
    /* the shape rows at this station: those the last station evaluated if it is this one (the
     * tyres of a mirrored or split pair come one after the other), else evaluated into the
     * tyre's own slot; the same numbers either way */
    int k = st->sh_last;
    if (k < 0 || st->shp_e[k] != e || st->shp_xi[k] != xi) {
        k = i;
        ms_contact_beam_shapes(&st->sec, st->elem_length[e], xi,
                               st->shp + (size_t)k * MS_SH_N * MS_ELEM_NDOF);
        st->shp_e[k] = e;
        st->shp_xi[k] = xi;
        st->sh_last = k;
    }
    st->shp_of[i] = k;
    ms_contact_row_from_shapes(&st->sec, st->shp + (size_t)k * MS_SH_N * MS_ELEM_NDOF, t[MS_T_X],
                               t[MS_T_Y], t[MS_T_NX], t[MS_T_NY], row, drow);
    compress_rows(st, t, e, xi, row, drow, cr);
    if (st->method == MS_METHOD_MODAL && cr->on_beam && !st->static_solve) {
        const int nm = st->nm;
        double *bp = st->bPhi + (size_t)i * nm, *gp = st->gPhi + (size_t)i * nm;
        memset(bp, 0, (size_t)nm * sizeof(double));
        memset(gp, 0, (size_t)nm * sizeof(double));
        for (int a = 0; a < cr->nnz; ++a) {
            const double *phi = st->Phi + (size_t)cr->idx[a] * nm;
            const double b = cr->b[a], g = cr->g[a];
            for (int k = 0; k < nm; ++k) {
                bp[k] += b * phi[k];
                gp[k] += g * phi[k];
            }
        }
    }
}

/* The v (which = 0, times ny) or theta_z (which = 1) rows of a split pair at tyre i's
 * station, compressed to free DOFs like contact_rows. */
void split_channel_rows(ms_stepper *st, int i, int which, contact_rows *out)
{
    const contact_rows *cr = &st->rows[i];
    const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
    const int e = cr->elem;
    double row[MS_ELEM_NDOF], drow[MS_ELEM_NDOF];
    /* the shape rows of tyre_rows at this station (re-evaluated if its slot was reused) */
    const int k = st->shp_of[i];
    const double *sh = st->shp + (size_t)k * MS_SH_N * MS_ELEM_NDOF;
    const int cached = st->shp_e[k] == e && st->shp_xi[k] == cr->xi;
    if (which == 0) {
        if (cached) {
            memcpy(row, sh + MS_SH_V * MS_ELEM_NDOF, sizeof row);
            memcpy(drow, sh + MS_SH_DV * MS_ELEM_NDOF, sizeof drow);
        } else {
            ms_shape_v(cr->xi, st->elem_length[e], row, drow, NULL);
        }
        for (int a = 0; a < MS_ELEM_NDOF; ++a) {
            row[a] *= t[MS_T_NY];
            drow[a] *= t[MS_T_NY];
        }
    } else if (cached) {
        memcpy(row, sh + MS_SH_TZ * MS_ELEM_NDOF, sizeof row);
        memcpy(drow, sh + MS_SH_DTZ * MS_ELEM_NDOF, sizeof drow);
    } else {
        ms_shape_tz(st->sec.kind, cr->xi, st->elem_length[e], row, drow, NULL);
    }
    compress_rows(st, t, e, cr->xi, row, drow, out);
}

/* (R F)_i for the current sparse beam load F (modal static correction at DOF i). */
double rflex_load(const ms_stepper *st, int i, int from, int to)
{
    double s = 0.0;
    if (!st->static_corr)
        return 0.0;
    for (int k = from; k < to; ++k)
        s += rflex(st, i, st->sl_idx[k]) * st->sl_val[k];
    return s;
}

/* Modal beam displacement, velocity and acceleration at free DOF i (static correction in the
 * displacement only). */
double modal_value(const ms_stepper *st, int i, int src)
{
    const double *phi = st->Phi + (size_t)i * st->nm;
    const double *x = src == MS_SRC_DISP ? st->eta : src == MS_SRC_VEL ? st->deta : st->ddeta;
    double s = 0.0;
    for (int k = 0; k < st->nm; ++k)
        s += phi[k] * x[k];
    if (src == MS_SRC_DISP)
        s += rflex_load(st, i, 0, st->n_sl);
    return s;
}

/* Loads and profiles at time t: the beam load vector into F (zeroed here). */
/* Row of moving load l at time t (its element's DOFs, scaled by its force); returns the
 * element, or -1 while the load is off the beam. */
static int load_row(const ms_stepper *st, int l, double t, double *row)
{
    const double *p = st->load + (size_t)l * MS_STEP_LOAD_NPROP;
    double xi = 0.0;
    const double z = st->z_ref0 + p[MS_L_Z] + front_travel(st, t);
    int e = locate(st, z, &xi);
    if (e < 0)
        return -1;
    ms_contact_beam_row(&st->sec, st->elem_length[e], xi, p[MS_L_X], p[MS_L_Y], p[MS_L_NX],
                        p[MS_L_NY], row, NULL);
    for (int a = 0; a < MS_ELEM_NDOF; ++a)
        row[a] *= p[MS_L_F];
    return e;
}

void moving_loads(const ms_stepper *st, double t, double *F)
{
    moving_loads_part(st, t, F, st->nb);
}

/* moving_loads zeroing only F[0, n): the loads at t lie there and F beyond is already 0. */
void moving_loads_part(const ms_stepper *st, double t, double *F, int n)
{
    memset(F, 0, (size_t)n * sizeof(double));
    for (int l = 0; l < st->nl; ++l) {
        double row[MS_ELEM_NDOF];
        const int e = load_row(st, l, t, row);
        if (e < 0)
            continue;
        const int64_t *dofs = st->elem_dofs + (size_t)e * MS_ELEM_NDOF;
        for (int a = 0; a < MS_ELEM_NDOF; ++a)
            if (dofs[a] >= 0)
                F[dofs[a]] += row[a];
    }
}

/* Sparse moving-load entries at time t (modal): sl[0, n_ml). */
void moving_loads_sparse(ms_stepper *st, double t)
{
    int n = 0;
    for (int l = 0; l < st->nl; ++l) {
        double row[MS_ELEM_NDOF];
        const int e = load_row(st, l, t, row);
        if (e < 0)
            continue;
        const int64_t *dofs = st->elem_dofs + (size_t)e * MS_ELEM_NDOF;
        for (int a = 0; a < MS_ELEM_NDOF; ++a)
            if (dofs[a] >= 0 && row[a] != 0.0) {
                st->sl_idx[n] = (int)dofs[a];
                st->sl_val[n] = row[a];
                n++;
            }
    }
    st->n_ml = st->n_sl = n;
}

void profile_at(ms_stepper *st, int i, double z, double *r, double *dr)
{
    const int p = (int)st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_PROFILE];
    *r = *dr = 0.0;
    if (p < 0 || p >= st->grid.n_prof || st->grid.n < 4)
        return;
    ms_profile_eval_one(&st->grid, p, z, r, dr); /* the tyre's profile alone */
}
