/* Coupled train-beam stepper (see stepper.h for the method). */
#include "stepper.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "assembly.h"
#include "contact.h"

#define MAX_ACTIVE_SET_ITER 50
#define RESYNC_STEPS 16
#define GUARD_STEPS 64 /* steps between full scans of the state by the run guard */

/* A tyre's beam rows compressed to the free DOFs they touch. */
typedef struct {
    int on_beam, seg, nnz, elem;
    double xi;
    int idx[MS_ELEM_NDOF];
    double b[MS_ELEM_NDOF], g[MS_ELEM_NDOF];
    double gc[MS_ELEM_NDOF]; /* k b + c V b': the rows seen by a quasi-static displacement */
} contact_rows;

struct ms_stepper {
    ms_lapack la;
    int nb, kd, n_elem, nv, nt, nl, n_seg, quasi_static;
    ms_section sec;
    double *Kb, *Mb, *Kfac, a0, a1;
    ms_block_band Lblk, Mblk, Kblk; /* factor of Kb^, M and K in dense blocks */
    double *elem_start, *elem_length;
    int64_t *elem_dofs, *elem_seg, *seg_range;
    double **Z; /* dense inverse of Kb^ per independent beam */
    double *Mv, *Kv, *Cv, *Fv, *Kv_eff, *Kv_lu, *X, *W;
    int *ipiv_v;
    double *tyre, *A, *load;
    int *active;
    double *prof_samples;
    ms_profile_grid grid;
    double dt, gamma, beta, speed, z_ref0, c1, c2, t;
    /* state */
    double *qb, *vb, *ab, *qv, *vv, *av, *f;
    /* workspace */
    double *Rb, *Rb2, *Rtot, *hvb, *hab, *tmpb, *Rv, *hvv, *hav, *qv0;
    /* M and K times the beam state, carried by Newmark's own recurrence so that a step needs
     * one band product (M q) instead of two: K q follows from Kb^ q = R_tot. */
    double *mq, *mv, *ma, *kq, *kv, *ka;
    double *kappa, *ftil, *psi, *S, *H, *rhs, *prof_r, *prof_dr;
    int *J, *ipiv_s, *mirror, *chan_base, *chan_mirror;
    /* channels of the exact step: beam rows and up to two member tyres with coefficients
     * (b_i = sum_c T_ic beta_c); split pairs of running tyres use v and theta_z rows */
    int *split, *chan_m1, *chan_m2;
    double *chan_t1, *chan_t2;
    const contact_rows **chan_rows;
    contact_rows *split_rows;
    double *Xc, *kappa_c;
    contact_rows *rows;
    int nC, static_solve;
    /* options */
    int method, allow_on_beam, genalpha;
    double alpha_m, alpha_f, c2e; /* c2e = c2 (1 - am) / (1 - af): mass coefficient of Kb^ */
    double *Fcur, *Fprev, *Rv_extra;
    /* modal */
    int nm, static_corr;
    double *Phi; /* nb x nm row-major */
    double *w2, *khat, *cmod, *eta, *deta, *ddeta, *heta_v, *heta_a, *eta0, *fm, *fm_prev;
    double *bPhi, *gPhi; /* nt x nm: rows of each tyre on the beam times Phi */
    double **R;          /* residual flexibility per independent beam, n x n row-major */
    double *HR;          /* nt x nt, R part of the channel compliance (column-major) */
    double *gcRF;        /* per channel: gc . R F_moving */
    int *dof_seg, *chan_of, *chan_sign;
    int n_sl, n_ml; /* sparse beam load at t_{n+1}: moving loads first, then tyre channels */
    int *sl_idx;
    double *sl_val;
    /* partitioned */
    double tol, omega_aitken;
    int max_iter;
    double *fk, *fr, *fr_prev;
    int part_on_beam;   /* the last partitioned solve had tyres on the beam */
    int *a_nnz, *a_idx; /* the vehicle rows A compressed: nonzero DOFs of each tyre's row */
    double *a_val;
    ms_stepper_stats stats;
    double *probe_phi, *probe_r; /* modal outputs during a run: row Phi, row R per probe */
    double *T;                   /* nt x nb: compliance columns of the channels */
    double *rkhat;               /* 1 / khat */
    double *phimax;              /* largest |Phi_ik| of each mode (run guard) */
    double bound_q;              /* run guard: largest |displacement| [m or rad] */
    ms_blowup blowup;            /* what stopped the last run with MS_STEP_BLOWUP */
};

static int solve_active_set(ms_stepper *st, double t1, ms_stepper_output *o, int64_t n,
                            int *detail);
static void moving_loads_sparse(ms_stepper *st, double t);
static int run_steps(ms_stepper *st, int64_t n_steps, ms_stepper_output *o, int64_t *k_outp,
                     int *detail);

static void *xcalloc(size_t n, size_t size, int *ok)
{
    void *p = calloc(n ? n : 1, size);
    if (!p)
        *ok = 0;
    return p;
}

static double *dup(const double *src, size_t n, int *ok)
{
    double *p = xcalloc(n, sizeof(double), ok);
    if (p && src)
        memcpy(p, src, n * sizeof(double));
    return p;
}

void ms_stepper_free(ms_stepper *st)
{
    if (!st)
        return;
    if (st->Z)
        for (int s = 0; s < st->n_seg; ++s)
            free(st->Z[s]);
    if (st->R)
        for (int s = 0; s < st->n_seg; ++s)
            free(st->R[s]);
    free(st->R);
    free(st->dof_seg);
    free(st->chan_of);
    free(st->chan_sign);
    free(st->sl_idx);
    free(st->a_nnz);
    free(st->a_idx);
    free(st->a_val);
    double *arrays[] = {
        st->Kb,    st->Mb,     st->Kfac,     st->elem_start, st->elem_length,  st->Mv,
        st->Kv,    st->Cv,     st->Fv,       st->Kv_eff,     st->Kv_lu,        st->X,
        st->W,     st->tyre,   st->A,        st->load,       st->prof_samples, st->qb,
        st->vb,    st->ab,     st->qv,       st->vv,         st->av,           st->f,
        st->Rb,    st->Rb2,    st->Rtot,     st->mq,         st->mv,           st->ma,
        st->kq,    st->kv,     st->ka,       st->hvb,        st->hab,          st->tmpb,
        st->Rv,    st->hvv,    st->hav,      st->qv0,        st->kappa,        st->ftil,
        st->psi,   st->S,      st->H,        st->rhs,        st->prof_r,       st->prof_dr,
        st->Fcur,  st->Fprev,  st->Rv_extra, st->Phi,        st->w2,           st->khat,
        st->cmod,  st->eta,    st->deta,     st->ddeta,      st->heta_v,       st->heta_a,
        st->eta0,  st->fm,     st->fm_prev,  st->bPhi,       st->gPhi,         st->HR,
        st->gcRF,  st->sl_val, st->fk,       st->fr,         st->fr_prev,      st->T,
        st->rkhat, st->phimax};
    for (size_t i = 0; i < sizeof(arrays) / sizeof(arrays[0]); ++i)
        free(arrays[i]);
    free(st->Z);
    free(st->elem_dofs);
    free(st->elem_seg);
    free(st->seg_range);
    free(st->ipiv_v);
    free(st->active);
    free(st->J);
    free(st->ipiv_s);
    free(st->mirror);
    free(st->chan_base);
    free(st->split);
    free(st->chan_m1);
    free(st->chan_m2);
    free(st->chan_t1);
    free(st->chan_t2);
    free((void *)st->chan_rows);
    free(st->split_rows);
    free(st->chan_mirror);
    free(st->Xc);
    free(st->kappa_c);
    free(st->rows);
    ms_block_band_free(&st->Lblk);
    ms_block_band_free(&st->Mblk);
    ms_block_band_free(&st->Kblk);
    free(st);
}

/* Dense LU of an n x n matrix (column-major or symmetric) via the table. */
static int lu(const ms_lapack *la, int n, double *a, int *ipiv)
{
    int info = 0;
    if (n == 0)
        return 0;
    la->dgetrf(&n, &n, a, &n, ipiv, &info);
    return info;
}

static int lu_solve(const ms_lapack *la, int n, const double *a, const int *ipiv, int nrhs,
                    double *b)
{
    char trans = 'N';
    int info = 0;
    if (n == 0 || nrhs == 0)
        return 0;
    la->dgetrs(&trans, &n, &nrhs, (double *)a, &n, (int *)ipiv, b, &n, &info);
    return info;
}

/* Kv' = Kv^ + sum_active d_i a_i a_i^T, its LU, X = Kv'^-1 A^T, W = I - D A X. */
static int refresh_vehicle(ms_stepper *st, double c1)
{
    const int nv = st->nv, nt = st->nt;
    memcpy(st->Kv_lu, st->Kv_eff, (size_t)nv * nv * sizeof(double));
    for (int i = 0; i < nt; ++i) {
        if (!st->active[i])
            continue;
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double d = t[MS_T_K] + c1 * t[MS_T_C];
        const double *a = st->A + (size_t)i * nv;
        for (int r = 0; r < nv; ++r)
            for (int c = 0; c < nv; ++c)
                st->Kv_lu[(size_t)c * nv + r] += d * a[r] * a[c];
    }
    int info = lu(&st->la, nv, st->Kv_lu, st->ipiv_v);
    if (info)
        return info;
    /* X (nv x nt, column i = Kv'^-1 a_i) */
    for (int i = 0; i < nt; ++i)
        memcpy(st->X + (size_t)i * nv, st->A + (size_t)i * nv, (size_t)nv * sizeof(double));
    info = lu_solve(&st->la, nv, st->Kv_lu, st->ipiv_v, nt, st->X);
    if (info)
        return info;
    for (int i = 0; i < nt; ++i) {
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double d = st->active[i] ? t[MS_T_K] + c1 * t[MS_T_C] : 0.0;
        const double *a = st->A + (size_t)i * nv;
        for (int j = 0; j < nt; ++j) {
            const double *x = st->X + (size_t)j * nv;
            double s = 0.0;
            for (int r = 0; r < nv; ++r)
                s += a[r] * x[r];
            st->W[(size_t)i * nt + j] = (i == j ? 1.0 : 0.0) - d * s;
        }
    }
    return 0;
}

static int locate(const ms_stepper *st, double z, double *xi)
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

static double probe_value(const ms_stepper *st, int64_t e, const double *row, const double *x)
{
    const int64_t *dofs = st->elem_dofs + e * MS_ELEM_NDOF;
    double s = 0.0;
    for (int a = 0; a < MS_ELEM_NDOF; ++a)
        if (dofs[a] >= 0)
            s += row[a] * x[dofs[a]];
    return s;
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

static void tyre_rows(ms_stepper *st, int i, double z)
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
    ms_contact_beam_row(&st->sec, st->elem_length[e], xi, t[MS_T_X], t[MS_T_Y], t[MS_T_NX],
                        t[MS_T_NY], row, drow);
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

/* Residual flexibility R(i, j) of two free DOFs (0 across independent beams). */
static inline double rflex(const ms_stepper *st, int i, int j)
{
    const int s = st->dof_seg[i];
    if (s != st->dof_seg[j])
        return 0.0;
    const int64_t b0 = st->seg_range[2 * s], n = st->seg_range[2 * s + 1] - b0;
    return st->R[s][(i - b0) * n + (j - b0)];
}

/* (R F)_i for the current sparse beam load F (modal static correction at DOF i). */
static double rflex_load(const ms_stepper *st, int i, int from, int to)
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
static double modal_value(const ms_stepper *st, int i, int src)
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

static double sparse_dot(const int *idx, const double *v, int nnz, const double *x)
{
    double s = 0.0;
    for (int a = 0; a < nnz; ++a)
        s += v[a] * x[idx[a]];
    return s;
}

/* a_i . x and y += alpha a_i over the nonzero entries of tyre i's vehicle row. */
static inline double adot(const ms_stepper *st, int i, const double *x)
{
    const int *idx = st->a_idx + (size_t)i * st->nv;
    const double *v = st->a_val + (size_t)i * st->nv;
    double s = 0.0;
    for (int k = 0; k < st->a_nnz[i]; ++k)
        s += v[k] * x[idx[k]];
    return s;
}

static inline void aaxpy(const ms_stepper *st, int i, double alpha, double *y)
{
    const int *idx = st->a_idx + (size_t)i * st->nv;
    const double *v = st->a_val + (size_t)i * st->nv;
    for (int k = 0; k < st->a_nnz[i]; ++k)
        y[idx[k]] += alpha * v[k];
}

/* Loads and profiles at time t: the beam load vector into F (zeroed here). */
/* Row of moving load l at time t (its element's DOFs, scaled by its force); returns the
 * element, or -1 while the load is off the beam. */
static int load_row(const ms_stepper *st, int l, double t, double *row)
{
    const double *p = st->load + (size_t)l * MS_STEP_LOAD_NPROP;
    double xi = 0.0;
    const double z = st->z_ref0 + p[MS_L_Z] + st->speed * t;
    int e = locate(st, z, &xi);
    if (e < 0)
        return -1;
    ms_contact_beam_row(&st->sec, st->elem_length[e], xi, p[MS_L_X], p[MS_L_Y], p[MS_L_NX],
                        p[MS_L_NY], row, NULL);
    for (int a = 0; a < MS_ELEM_NDOF; ++a)
        row[a] *= p[MS_L_F];
    return e;
}

static void moving_loads(const ms_stepper *st, double t, double *F)
{
    memset(F, 0, (size_t)st->nb * sizeof(double));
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

static void profile_at(ms_stepper *st, int i, double z, double *r, double *dr)
{
    const int p = (int)st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_PROFILE];
    *r = *dr = 0.0;
    if (p < 0 || p >= st->grid.n_prof || st->grid.n < 4)
        return;
    ms_profile_eval(&st->grid, z, st->prof_r, st->prof_dr);
    *r = st->prof_r[p];
    *dr = st->prof_dr[p];
}

/* Train static equilibrium on the rigid approach: (Kv + sum k a a^T) q = Fv + sum a (f0 + k r). */
static int initial_state(ms_stepper *st, int *detail)
{
    const int nv = st->nv, nt = st->nt;
    for (int i = 0; i < nt; ++i) {
        const double z = st->z_ref0 + st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_Z];
        double xi;
        if (locate(st, z, &xi) >= 0) {
            *detail = i;
            return MS_STEP_NOT_OFF_BEAM;
        }
    }
    if (nv == 0)
        return MS_STEP_OK;
    double *K = st->Kv_lu; /* borrowed as scratch; refresh_vehicle rebuilds it */
    memcpy(K, st->Kv, (size_t)nv * nv * sizeof(double));
    memcpy(st->qv, st->Fv, (size_t)nv * sizeof(double));
    for (int i = 0; i < nt; ++i) {
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double *a = st->A + (size_t)i * nv;
        double r, dr;
        profile_at(st, i, st->z_ref0 + t[MS_T_Z], &r, &dr);
        for (int p = 0; p < nv; ++p) {
            st->qv[p] += a[p] * (t[MS_T_PRELOAD] + t[MS_T_K] * r);
            for (int c = 0; c < nv; ++c)
                K[(size_t)c * nv + p] += t[MS_T_K] * a[p] * a[c];
        }
    }
    /* A DOF with no static stiffness at all (a surge without longitudinal tyre or coupler
     * stiffness) is decoupled: it stays at rest instead of making K singular. */
    for (int p = 0; p < nv; ++p) {
        int free_dof = 1;
        for (int c = 0; c < nv && free_dof; ++c)
            free_dof = K[(size_t)c * nv + p] == 0.0;
        if (free_dof && st->qv[p] == 0.0)
            K[(size_t)p * nv + p] = 1.0;
    }
    int info = lu(&st->la, nv, K, st->ipiv_v);
    if (!info)
        info = lu_solve(&st->la, nv, K, st->ipiv_v, 1, st->qv);
    if (info) {
        *detail = info;
        return MS_STEP_LAPACK;
    }
    for (int i = 0; i < nt; ++i) {
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double *a = st->A + (size_t)i * nv;
        double r, dr, s = 0.0;
        profile_at(st, i, st->z_ref0 + t[MS_T_Z], &r, &dr);
        for (int p = 0; p < nv; ++p)
            s += a[p] * st->qv[p];
        st->f[i] = t[MS_T_PRELOAD] + t[MS_T_K] * (r - s);
    }
    return MS_STEP_OK;
}

/* Tyre j mirrors tyre i when both sit at one station with the same stiffness and damping and
 * j's beam row is exactly -i's: opposite normals and opposite twist lever arms. */
static void find_mirrors(ms_stepper *st)
{
    const int nt = st->nt;
    for (int i = 0; i < nt; ++i)
        st->mirror[i] = -1;
    for (int i = 0; i < nt; ++i) {
        const double *a = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double arm_a =
            -a[MS_T_NX] * (a[MS_T_Y] - st->sec.y_ref) + a[MS_T_NY] * (a[MS_T_X] - st->sec.x_ref);
        for (int j = i + 1; j < nt && st->mirror[i] < 0; ++j) {
            const double *b = st->tyre + (size_t)j * MS_STEP_TYRE_NPROP;
            const double arm_b = -b[MS_T_NX] * (b[MS_T_Y] - st->sec.y_ref) +
                                 b[MS_T_NY] * (b[MS_T_X] - st->sec.x_ref);
            if (st->mirror[j] < 0 && a[MS_T_Z] == b[MS_T_Z] && a[MS_T_NX] == -b[MS_T_NX] &&
                a[MS_T_NY] == -b[MS_T_NY] && arm_a == -arm_b && a[MS_T_K] == b[MS_T_K] &&
                a[MS_T_C] == b[MS_T_C]) {
                st->mirror[i] = j;
                st->mirror[j] = i;
            }
        }
    }
}

/* Kfac = ck K + cm M, its band Cholesky factor in Lblk, and (want_inverse) the dense inverse
 * per independent beam into blocks[s] (n x n row-major).  Returns MS_STEP_*. */
static int beam_solver(ms_stepper *st, double ck, double cm, double **blocks, int *detail)
{
    const int nb = st->nb, kd = st->kd;
    const size_t band = (size_t)nb * (size_t)(kd + 1);
    for (size_t i = 0; i < band; ++i)
        st->Kfac[i] = ck * st->Kb[i] + cm * st->Mb[i];
    int info = ms_band_factor(&st->la, nb, kd, st->Kfac);
    if (info) {
        *detail = info;
        return MS_STEP_LAPACK;
    }
    ms_block_band_free(&st->Lblk);
    if (ms_block_band_init(&st->Lblk, nb, kd, st->Kfac, 0))
        return MS_STEP_NOMEM;
    info = ms_block_band_invert_diagonal(&st->la, &st->Lblk);
    if (info) {
        *detail = info;
        return MS_STEP_LAPACK;
    }
    if (!blocks)
        return MS_STEP_OK;
    for (int s = 0; s < st->n_seg; ++s) {
        const int64_t b0 = st->seg_range[2 * s], n = st->seg_range[2 * s + 1] - b0;
        free(blocks[s]);
        blocks[s] = malloc((size_t)n * (size_t)nb * sizeof(double));
        if (!blocks[s])
            return MS_STEP_NOMEM;
        double *cols = blocks[s];
        memset(cols, 0, (size_t)n * (size_t)nb * sizeof(double));
        for (int64_t j = 0; j < n; ++j)
            cols[j * nb + b0 + j] = 1.0;
        info = ms_band_factored_solve(&st->la, nb, kd, st->Kfac, (int)n, cols);
        if (info) {
            *detail = info;
            return MS_STEP_LAPACK;
        }
        /* keep the n x n block of the segment, row-major */
        for (int64_t j = 0; j < n; ++j)
            memmove(cols + j * n, cols + j * nb + b0, (size_t)n * sizeof(double));
        double *shrunk = realloc(cols, (size_t)(n ? n * n : 1) * sizeof(double));
        if (shrunk)
            blocks[s] = shrunk;
    }
    return MS_STEP_OK;
}

/* Coupled static equilibrium at t = 0 with tyres on the beam: the step's Schur complement
 * with c1 = c2 = 0 (Kb^ = K, Kv^ = Kv, no dashpots), no history, the active set made
 * consistent.  Needs the static inverse in st->Z. */
static int static_on_beam(ms_stepper *st, int *detail)
{
    const int nv = st->nv, nt = st->nt;
    const double c1 = st->c1, c2 = st->c2, c2e = st->c2e;
    const int genalpha = st->genalpha;
    st->static_solve = 1;
    st->c1 = st->c2 = st->c2e = 0.0;
    st->genalpha = 0;
    memcpy(st->Kv_eff, st->Kv, (size_t)nv * nv * sizeof(double));
    /* a DOF with no static stiffness (surge without longitudinal stiffness) and no load stays
     * at rest instead of making Kv' singular */
    for (int p = 0; p < nv; ++p) {
        int free_dof = st->Fv[p] == 0.0;
        for (int c = 0; c < nv && free_dof; ++c) {
            double k = st->Kv[(size_t)c * nv + p];
            for (int i = 0; i < nt; ++i)
                k += st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_K] * st->A[(size_t)i * nv + p] *
                     st->A[(size_t)i * nv + c];
            free_dof = k == 0.0;
        }
        if (free_dof)
            st->Kv_eff[(size_t)p * nv + p] = 1.0;
    }
    int status = MS_STEP_OK, info = refresh_vehicle(st, 0.0);
    if (info) {
        *detail = info;
        status = MS_STEP_LAPACK;
    } else {
        moving_loads(st, 0.0, st->Rb);
        status = solve_active_set(st, 0.0, NULL, 0, detail);
    }
    st->static_solve = 0;
    st->c1 = c1;
    st->c2 = c2;
    st->c2e = c2e;
    st->genalpha = genalpha;
    return status;
}

static double lever_arm(const ms_stepper *st, const double *t)
{
    return -t[MS_T_NX] * (t[MS_T_Y] - st->sec.y_ref) + t[MS_T_NY] * (t[MS_T_X] - st->sec.x_ref);
}

/* Running tyres i, j at one station with one normal (0, ny) and equal stiffness and damping
 * but different lever arms span the rows ny N_v and N_tz: split[i] = j, split[j] = i.  Their
 * two channels then carry the v row (6 nonzeros) and the theta_z row (4) instead of two
 * 10-nonzero rows, which cuts the channel compliance per step. */
static void find_splits(ms_stepper *st)
{
    const int nt = st->nt;
    for (int i = 0; i < nt; ++i)
        st->split[i] = -1;
    for (int i = 0; i < nt; ++i) {
        const double *a = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        if (st->mirror[i] >= 0 || st->split[i] >= 0 || a[MS_T_NX] != 0.0)
            continue;
        for (int j = i + 1; j < nt; ++j) {
            const double *b = st->tyre + (size_t)j * MS_STEP_TYRE_NPROP;
            if (st->mirror[j] < 0 && st->split[j] < 0 && b[MS_T_NX] == 0.0 &&
                a[MS_T_Z] == b[MS_T_Z] && a[MS_T_NY] == b[MS_T_NY] && a[MS_T_K] == b[MS_T_K] &&
                a[MS_T_C] == b[MS_T_C] && lever_arm(st, a) != lever_arm(st, b)) {
                st->split[i] = j;
                st->split[j] = i;
                break;
            }
        }
    }
}

/* The v (which = 0, times ny) or theta_z (which = 1) rows of a split pair at tyre i's
 * station, compressed to free DOFs like contact_rows. */
static void split_channel_rows(ms_stepper *st, int i, int which, contact_rows *out)
{
    const contact_rows *cr = &st->rows[i];
    const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
    const int e = cr->elem;
    double row[MS_ELEM_NDOF], drow[MS_ELEM_NDOF];
    if (which == 0) {
        ms_shape_v(cr->xi, st->elem_length[e], row, drow, NULL);
        for (int a = 0; a < MS_ELEM_NDOF; ++a) {
            row[a] *= t[MS_T_NY];
            drow[a] *= t[MS_T_NY];
        }
    } else {
        ms_shape_tz(st->sec.kind, cr->xi, st->elem_length[e], row, drow, NULL);
    }
    compress_rows(st, t, e, cr->xi, row, drow, out);
}

int ms_stepper_create(const ms_stepper_desc *d, const ms_lapack *la, ms_stepper **out, int *detail)
{
    int ok = 1, status = MS_STEP_NOMEM;
    *out = NULL;
    *detail = 0;
    ms_stepper *st = calloc(1, sizeof(*st));
    if (!st)
        return MS_STEP_NOMEM;
    const int nb = d->nb, kd = d->kd, nv = d->nv, nt = d->nt;
    const int nm = d->method == MS_METHOD_MODAL ? d->n_modes : 0;
    const size_t band = (size_t)nb * (size_t)(kd + 1);
    st->la = *la;
    st->nb = nb;
    st->kd = kd;
    st->n_elem = d->n_elem;
    st->nv = nv;
    st->nt = nt;
    st->nl = d->nl;
    st->n_seg = d->n_seg;
    st->quasi_static = d->quasi_static;
    st->sec = *d->section;
    st->a0 = d->a0;
    st->a1 = d->a1;
    st->dt = d->dt;
    st->gamma = d->gamma;
    st->beta = d->beta;
    st->speed = d->speed;
    st->z_ref0 = d->z_ref0;
    st->method = d->quasi_static ? MS_METHOD_EXACT : d->method;
    st->nm = nm;
    st->static_corr = d->static_correction;
    st->tol = d->tol;
    st->max_iter = d->max_iter < 1 ? 1 : d->max_iter;
    st->alpha_m = d->quasi_static ? 0.0 : d->alpha_m;
    st->alpha_f = d->quasi_static ? 0.0 : d->alpha_f;
    st->genalpha = st->alpha_m != 0.0 || st->alpha_f != 0.0;
    st->allow_on_beam = d->allow_on_beam;
    st->c1 = d->quasi_static ? 0.0 : d->gamma / (d->beta * d->dt);
    st->c2 = d->quasi_static ? 0.0 : 1.0 / (d->beta * d->dt * d->dt);
    st->c2e = st->c2 * (1.0 - st->alpha_m) / (1.0 - st->alpha_f);
    st->Kb = dup(d->Kb, band, &ok);
    st->Mb = dup(d->Mb, band, &ok);
    st->Kfac = dup(NULL, band, &ok);
    st->elem_start = dup(d->elem_start, (size_t)d->n_elem, &ok);
    st->elem_length = dup(d->elem_length, (size_t)d->n_elem, &ok);
    /* run guard bound: 1e3 x the beam length (see scan_state) */
    st->bound_q = d->n_elem > 0 ? 1e3 * fabs(d->elem_start[d->n_elem - 1] +
                                             d->elem_length[d->n_elem - 1] - d->elem_start[0])
                                : HUGE_VAL;
    st->elem_dofs = xcalloc((size_t)d->n_elem * MS_ELEM_NDOF, sizeof(int64_t), &ok);
    st->elem_seg = xcalloc((size_t)d->n_elem, sizeof(int64_t), &ok);
    st->seg_range = xcalloc((size_t)d->n_seg * 2, sizeof(int64_t), &ok);
    st->Z = xcalloc((size_t)d->n_seg, sizeof(double *), &ok);
    st->R = xcalloc((size_t)d->n_seg, sizeof(double *), &ok);
    st->Mv = dup(d->Mv, (size_t)nv * nv, &ok);
    st->Kv = dup(d->Kv, (size_t)nv * nv, &ok);
    st->Cv = dup(d->Cv, (size_t)nv * nv, &ok);
    st->Fv = dup(d->Fv, (size_t)nv, &ok);
    st->Kv_eff = dup(NULL, (size_t)nv * nv, &ok);
    st->Kv_lu = dup(NULL, (size_t)nv * nv, &ok);
    st->X = dup(NULL, (size_t)nv * nt, &ok);
    st->W = dup(NULL, (size_t)nt * nt, &ok);
    st->ipiv_v = xcalloc((size_t)nv, sizeof(int), &ok);
    st->tyre = dup(d->tyre, (size_t)nt * MS_STEP_TYRE_NPROP, &ok);
    st->A = dup(d->tyre_row, (size_t)nt * nv, &ok);
    st->load = dup(d->load, (size_t)d->nl * MS_STEP_LOAD_NPROP, &ok);
    st->active = xcalloc((size_t)nt, sizeof(int), &ok);
    st->grid = d->profiles;
    st->prof_samples = dup(d->profiles.samples, (size_t)d->profiles.n * d->profiles.n_prof, &ok);
    st->grid.samples = st->prof_samples;
    st->prof_r = dup(NULL, (size_t)d->profiles.n_prof, &ok);
    st->prof_dr = dup(NULL, (size_t)d->profiles.n_prof, &ok);
    double **vecs_b[] = {&st->qb,  &st->vb,  &st->ab,   &st->Rb,   &st->Rb2,  &st->Rtot,
                         &st->hvb, &st->hab, &st->tmpb, &st->mq,   &st->mv,   &st->ma,
                         &st->kq,  &st->kv,  &st->ka,   &st->Fcur, &st->Fprev};
    for (size_t i = 0; i < sizeof(vecs_b) / sizeof(vecs_b[0]); ++i)
        *vecs_b[i] = dup(NULL, (size_t)nb, &ok);
    double **vecs_v[] = {&st->qv,  &st->vv,  &st->av,  &st->Rv,
                         &st->hvv, &st->hav, &st->qv0, &st->Rv_extra};
    for (size_t i = 0; i < sizeof(vecs_v) / sizeof(vecs_v[0]); ++i)
        *vecs_v[i] = dup(NULL, (size_t)nv, &ok);
    double **vecs_t[] = {&st->f,    &st->kappa, &st->ftil, &st->psi,    &st->rhs,
                         &st->gcRF, &st->fk,    &st->fr,   &st->fr_prev};
    for (size_t i = 0; i < sizeof(vecs_t) / sizeof(vecs_t[0]); ++i)
        *vecs_t[i] = dup(NULL, (size_t)nt, &ok);
    double **vecs_m[] = {&st->w2,     &st->khat,   &st->cmod, &st->eta, &st->deta,   &st->ddeta,
                         &st->heta_v, &st->heta_a, &st->eta0, &st->fm,  &st->fm_prev};
    for (size_t i = 0; i < sizeof(vecs_m) / sizeof(vecs_m[0]); ++i)
        *vecs_m[i] = dup(NULL, (size_t)nm, &ok);
    st->Phi = dup(NULL, (size_t)nb * nm, &ok);
    st->bPhi = dup(NULL, (size_t)nt * nm, &ok);
    st->gPhi = dup(NULL, (size_t)nt * nm, &ok);
    st->HR = dup(NULL, (size_t)nt * nt, &ok);
    st->rkhat = dup(NULL, (size_t)nm, &ok);
    st->phimax = dup(NULL, (size_t)nm, &ok);
    st->sl_val = dup(NULL, (size_t)(d->nl + nt) * MS_ELEM_NDOF, &ok);
    st->sl_idx = xcalloc((size_t)(d->nl + nt) * MS_ELEM_NDOF, sizeof(int), &ok);
    st->dof_seg = xcalloc((size_t)nb, sizeof(int), &ok);
    st->chan_of = xcalloc((size_t)nt, sizeof(int), &ok);
    st->chan_sign = xcalloc((size_t)nt, sizeof(int), &ok);
    st->S = dup(NULL, (size_t)nt * nt, &ok);
    st->H = dup(NULL, (size_t)nt * nt, &ok);
    st->Xc = dup(NULL, (size_t)nt * nt, &ok);
    st->kappa_c = dup(NULL, (size_t)nt, &ok);
    st->mirror = xcalloc((size_t)nt, sizeof(int), &ok);
    st->chan_base = xcalloc((size_t)nt, sizeof(int), &ok);
    st->split = xcalloc((size_t)nt, sizeof(int), &ok);
    st->chan_m1 = xcalloc((size_t)nt, sizeof(int), &ok);
    st->chan_m2 = xcalloc((size_t)nt, sizeof(int), &ok);
    st->chan_t1 = xcalloc((size_t)nt, sizeof(double), &ok);
    st->chan_t2 = xcalloc((size_t)nt, sizeof(double), &ok);
    st->chan_rows = xcalloc((size_t)nt, sizeof(contact_rows *), &ok);
    st->split_rows = xcalloc((size_t)nt, sizeof(contact_rows), &ok);
    st->chan_mirror = xcalloc((size_t)nt, sizeof(int), &ok);
    st->J = xcalloc((size_t)nt, sizeof(int), &ok);
    st->ipiv_s = xcalloc((size_t)nt, sizeof(int), &ok);
    st->rows = xcalloc((size_t)nt, sizeof(contact_rows), &ok);
    if (!ok)
        goto fail;
    memcpy(st->elem_dofs, d->elem_dofs, (size_t)d->n_elem * MS_ELEM_NDOF * sizeof(int64_t));
    memcpy(st->elem_seg, d->elem_seg, (size_t)d->n_elem * sizeof(int64_t));
    memcpy(st->seg_range, d->seg_range, (size_t)d->n_seg * 2 * sizeof(int64_t));
    for (int s = 0; s < st->n_seg; ++s)
        for (int64_t i = st->seg_range[2 * s]; i < st->seg_range[2 * s + 1]; ++i)
            st->dof_seg[i] = s;
    for (int i = 0; i < nt; ++i)
        st->active[i] = 1;
    find_mirrors(st);
    find_splits(st);
    st->a_nnz = xcalloc((size_t)nt, sizeof(int), &ok);
    st->a_idx = xcalloc((size_t)nt * nv, sizeof(int), &ok);
    st->a_val = dup(NULL, (size_t)nt * nv, &ok);
    if (!ok)
        goto fail;
    for (int i = 0; i < nt; ++i)
        for (int c = 0; c < nv; ++c) {
            const double a = st->A[(size_t)i * nv + c];
            if (a != 0.0) {
                st->a_idx[(size_t)i * nv + st->a_nnz[i]] = c;
                st->a_val[(size_t)i * nv + st->a_nnz[i]] = a;
                st->a_nnz[i]++;
            }
        }
    if (ms_block_band_init(&st->Mblk, nb, kd, st->Mb, 1) ||
        ms_block_band_init(&st->Kblk, nb, kd, st->Kb, 1))
        goto fail;
    /* modal data: Phi (nb x nm), Khat and damping per mode */
    for (int k = 0; k < nm; ++k) {
        for (int i = 0; i < nb; ++i) {
            st->Phi[(size_t)i * nm + k] = d->modes[(size_t)k * nb + i];
            st->phimax[k] = fmax(st->phimax[k], fabs(d->modes[(size_t)k * nb + i]));
        }
        st->w2[k] = d->omega2[k];
        st->cmod[k] = st->a0 + st->a1 * st->w2[k];
        st->khat[k] = (1.0 + st->c1 * st->a1) * st->w2[k] + st->c2e + st->c1 * st->a0;
        st->rkhat[k] = 1.0 / st->khat[k];
    }
    int on_beam = 0;
    for (int i = 0; i < nt && !on_beam; ++i) {
        const double z = st->z_ref0 + st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_Z];
        double xi;
        on_beam = locate(st, z, &xi) >= 0;
    }
    /* moving loads already on the beam at t = 0 (allowed only with allow_on_beam): the
     * start is their static equilibrium too, not a suddenly applied load */
    if (!on_beam && st->allow_on_beam && st->nl > 0 && !st->quasi_static) {
        moving_loads(st, 0.0, st->Rb);
        for (int i = 0; i < nb && !on_beam; ++i)
            on_beam = st->Rb[i] != 0.0;
    }
    const int need_static_inverse = on_beam || (nm > 0 && st->static_corr);
    if (on_beam && !st->allow_on_beam) {
        status = initial_state(st, detail); /* reports the tyre */
        goto fail;
    }
    if (need_static_inverse) {
        status = beam_solver(st, 1.0, 0.0, st->Z, detail);
        if (status != MS_STEP_OK)
            goto fail;
    }
    if (on_beam) {
        status = static_on_beam(st, detail);
        if (status != MS_STEP_OK)
            goto fail;
        ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->qb, st->mq);
        ms_block_band_symv(&st->la, &st->Kblk, 1.0, st->qb, st->kq);
    }
    if (nm > 0) {
        /* eta = Phi^T M q_b (the static state is in the span of the modes plus R F) */
        for (int k = 0; k < nm; ++k) {
            double s = 0.0;
            for (int i = 0; i < nb; ++i)
                s += st->Phi[(size_t)i * nm + k] * st->mq[i];
            st->eta[k] = s;
        }
        if (st->static_corr) { /* R = K^-1 - Phi Omega^-2 Phi^T per independent beam */
            for (int s = 0; s < st->n_seg; ++s) {
                const int64_t b0 = st->seg_range[2 * s], n = st->seg_range[2 * s + 1] - b0;
                double *R = st->Z[s];
                for (int64_t i = 0; i < n; ++i)
                    for (int64_t j = 0; j < n; ++j) {
                        const double *pi = st->Phi + (size_t)(b0 + i) * nm;
                        const double *pj = st->Phi + (size_t)(b0 + j) * nm;
                        double c = 0.0;
                        for (int k = 0; k < nm; ++k)
                            c += pi[k] * pj[k] / st->w2[k];
                        R[i * n + j] -= c;
                    }
                st->R[s] = R;
                st->Z[s] = NULL;
            }
        }
        /* the beam load at t = 0 for the static correction, and the modal rows */
        if (st->nl > 0)
            moving_loads_sparse(st, 0.0);
        int n = st->n_ml;
        for (int i = 0; i < nt; ++i) {
            const double z = st->z_ref0 + st->tyre[(size_t)i * MS_STEP_TYRE_NPROP + MS_T_Z];
            tyre_rows(st, i, z);
            const contact_rows *cr = &st->rows[i];
            for (int a = 0; a < cr->nnz && st->f[i] != 0.0; ++a) {
                st->sl_idx[n] = cr->idx[a];
                st->sl_val[n] = -cr->b[a] * st->f[i];
                n++;
            }
        }
        st->n_sl = n;
    }
    /* the dynamic effective matrix Kb^ = (1 + c1 a1) K + (c2e + c1 a0) M, factored once, with
     * its dense inverse per independent beam for the exact method */
    {
        const double ck = 1.0 + st->c1 * st->a1, cm = st->c2e + st->c1 * st->a0;
        const int want_inverse = st->method == MS_METHOD_EXACT && nt > 0;
        status = beam_solver(st, ck, cm, want_inverse ? st->Z : NULL, detail);
        if (status != MS_STEP_OK)
            goto fail;
    }
    if (st->quasi_static && st->nl > 0) { /* K q = F(0): loads already on the beam at entry */
        moving_loads(st, 0.0, st->qb);
        ms_block_band_cholsolve(&st->la, &st->Lblk, st->qb);
    }
    status = MS_STEP_NOMEM;
    /* Kv^ = Kv + c1 Cv + c2e Mv */
    for (size_t i = 0; i < (size_t)nv * nv; ++i)
        st->Kv_eff[i] = st->Kv[i] + st->c1 * st->Cv[i] + st->c2e * st->Mv[i];
    if (!on_beam) {
        status = initial_state(st, detail);
        if (status != MS_STEP_OK)
            goto fail;
    }
    if (nv > 0 || nt > 0) {
        int info = refresh_vehicle(st, st->c1);
        if (info) {
            status = MS_STEP_LAPACK;
            *detail = info;
            goto fail;
        }
    }
    /* initial accelerations: at static equilibrium and rest, the loads at t = 0 act on the
     * beam only (moving loads), so M_b a_b = F_b(0); a start on the beam is in equilibrium */
    int loaded = 0;
    if (st->nl > 0 && !st->quasi_static && !on_beam) {
        moving_loads(st, 0.0, st->Rb);
        for (int i = 0; i < nb && !loaded; ++i)
            loaded = st->Rb[i] != 0.0;
        memcpy(st->Fprev, st->Rb, (size_t)nb * sizeof(double));
    }
    status = MS_STEP_NOMEM;
    if (loaded && nm > 0) { /* modal: eta'' = Phi^T F(0) */
        for (int k = 0; k < nm; ++k) {
            for (int s = 0; s < st->n_ml; ++s)
                st->ddeta[k] += st->Phi[(size_t)st->sl_idx[s] * nm + k] * st->sl_val[s];
            st->fm_prev[k] = st->ddeta[k];
        }
    } else if (loaded) {
        /* no load on the beam at t = 0 (the usual start off the beam): a_b = 0 exactly, and
         * M_b, singular with massless DOFs (axial inertia off), is not factored.  M_b a = F: a
         * banded factor of M_b */
        double *mf = dup(st->Mb, band, &ok);
        if (!ok)
            goto fail;
        int info = ms_band_factor(la, nb, kd, mf);
        if (!info)
            info = ms_band_factored_solve(la, nb, kd, mf, 1, st->Rb);
        free(mf);
        if (info) {
            status = MS_STEP_LAPACK;
            *detail = info;
            goto fail;
        }
        memcpy(st->ab, st->Rb, (size_t)nb * sizeof(double));
        ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->ab, st->ma);
        ms_block_band_symv(&st->la, &st->Kblk, 1.0, st->ab, st->ka);
    }
    if (on_beam && st->genalpha && st->nl > 0)
        moving_loads(st, 0.0, st->Fprev);
    if (on_beam && st->genalpha && nm > 0)
        for (int k = 0; k < nm; ++k)
            for (int s = 0; s < st->n_ml; ++s)
                st->fm_prev[k] += st->Phi[(size_t)st->sl_idx[s] * nm + k] * st->sl_val[s];
    *out = st;
    return MS_STEP_OK;
fail:
    ms_stepper_free(st);
    return status;
}

double ms_stepper_time(const ms_stepper *st)
{
    return st->t;
}

void ms_stepper_state(const ms_stepper *st, double *qb, double *vb, double *ab, double *qv,
                      double *vv, double *av, double *f)
{
    const size_t nb = (size_t)st->nb * sizeof(double), nv = (size_t)st->nv * sizeof(double);
    if (st->method == MS_METHOD_MODAL) {
        for (int i = 0; i < st->nb; ++i) {
            qb[i] = modal_value(st, i, MS_SRC_DISP);
            vb[i] = modal_value(st, i, MS_SRC_VEL);
            ab[i] = modal_value(st, i, MS_SRC_ACC);
        }
    } else {
        memcpy(qb, st->qb, nb);
        memcpy(vb, st->vb, nb);
        memcpy(ab, st->ab, nb);
    }
    memcpy(qv, st->qv, nv);
    memcpy(vv, st->vv, nv);
    memcpy(av, st->av, nv);
    memcpy(f, st->f, (size_t)st->nt * sizeof(double));
}

static void write_output(const ms_stepper *st, ms_stepper_output *o, int64_t k)
{
    o->time[k] = st->t;
    if (st->method == MS_METHOD_MODAL && st->probe_phi) {
        /* probe p: (row Phi) . eta (or eta', eta'') + (row R) . F for displacements */
        const int nm = st->nm;
        for (int p = 0; p < o->n_beam; ++p) {
            const double *rp = st->probe_phi + (size_t)p * nm;
            const int src = (int)o->beam_src[p];
            const double *x = src == MS_SRC_DISP  ? st->eta
                              : src == MS_SRC_VEL ? st->deta
                                                  : st->ddeta;
            double s = 0.0;
            for (int m = 0; m < nm; ++m)
                s += rp[m] * x[m];
            if (src == MS_SRC_DISP && st->static_corr) {
                const double *rr = st->probe_r + (size_t)p * st->nb;
                for (int q = 0; q < st->n_sl; ++q)
                    s += rr[st->sl_idx[q]] * st->sl_val[q];
            }
            o->beam_out[k * o->n_beam + p] = s;
        }
    }
    for (int p = 0; p < o->n_beam && st->method != MS_METHOD_MODAL; ++p) {
        const double *src = o->beam_src[p] == MS_SRC_DISP  ? st->qb
                            : o->beam_src[p] == MS_SRC_VEL ? st->vb
                                                           : st->ab;
        o->beam_out[k * o->n_beam + p] =
            probe_value(st, o->beam_elem[p], o->beam_row + (size_t)p * MS_ELEM_NDOF, src);
    }
    for (int p = 0; p < o->n_veh; ++p) {
        const double *src = o->veh_src[p] == MS_SRC_DISP  ? st->qv
                            : o->veh_src[p] == MS_SRC_VEL ? st->vv
                                                          : st->av;
        const double *row = o->veh_row + (size_t)p * st->nv;
        double s = 0.0;
        for (int c = 0; c < st->nv; ++c)
            s += row[c] * src[c];
        o->veh_out[k * o->n_veh + p] = s;
    }
    if (o->tyre_forces)
        memcpy(o->force_out + k * st->nt, st->f, (size_t)st->nt * sizeof(double));
}

/* Sparse moving-load entries at time t (modal): sl[0, n_ml). */
static void moving_loads_sparse(ms_stepper *st, double t)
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

/* Channel compliance through a dense block inverse per independent beam:
 * H[q nC + p] = w_p . B b_q with w = g (exact, B = Kb^-1) or gc (modal, B = R).  (Forming
 * B b_q over the DOF range the channels touch and reading it at each channel costs more: the
 * train spans the whole beam, measured 1.5x the instructions of these pairwise sums.) */
static void channel_compliance(ms_stepper *st, double *const *blocks, int use_gc, int nC, double *H)
{
    /* B is symmetric, so each entry B[i_a, j_c] read for H_pq = w_p . B b_q also gives
     * H_qp = w_q . B b_p: one pass over the pairs p <= q, half the indexed reads. */
    for (int q = 0; q < nC; ++q) {
        const contact_rows *cj = st->chan_rows[q];
        const double *wq = use_gc ? cj->gc : cj->g;
        for (int p = 0; p <= q; ++p) {
            const contact_rows *ci = st->chan_rows[p];
            const double *wp = use_gc ? ci->gc : ci->g;
            double h_pq = 0.0, h_qp = 0.0;
            if (ci->seg == cj->seg) {
                const int64_t b0 = st->seg_range[2 * ci->seg];
                const int64_t n = st->seg_range[2 * ci->seg + 1] - b0;
                const double *B = blocks[ci->seg];
                for (int a = 0; a < ci->nnz; ++a) {
                    const double *brow = B + (ci->idx[a] - b0) * n - b0;
                    double sb = 0.0, sw = 0.0;
                    for (int c = 0; c < cj->nnz; ++c) {
                        const double z = brow[cj->idx[c]];
                        sb += z * cj->b[c];
                        sw += z * wq[c];
                    }
                    h_pq += wp[a] * sb;
                    h_qp += ci->b[a] * sw;
                }
            }
            H[(size_t)q * nC + p] = h_pq;
            if (p != q)
                H[(size_t)p * nC + q] = h_qp;
        }
    }
}

/* Shared start of a step at t1: tyre rows, kappa (the known part of each active tyre's
 * force), the list J of active tyres on the beam, the vehicle right side and
 * q_v0 = Kv'^-1 (R_v + A^T kappa).  Returns nJ, or -1 with the LAPACK info in *detail. */
static int step_prologue(ms_stepper *st, double t1, int *detail)
{
    const int nv = st->nv, nt = st->nt, modal = st->method == MS_METHOD_MODAL;
    for (int r = 0; r < nv; ++r) {
        double s = st->Fv[r];
        for (int c = 0; c < nv; ++c)
            s -= st->Mv[(size_t)c * nv + r] * st->hav[c] + st->Cv[(size_t)c * nv + r] * st->hvv[c];
        st->Rv[r] = st->genalpha ? s + st->Rv_extra[r] : s;
    }
    int nJ = 0;
    for (int i = 0; i < nt; ++i) {
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double z = st->z_ref0 + t[MS_T_Z] + st->speed * t1;
        double r, dr;
        tyre_rows(st, i, z);
        profile_at(st, i, z, &r, &dr);
        contact_rows *cr = &st->rows[i];
        if (!st->active[i]) {
            st->kappa[i] = 0.0;
            continue;
        }
        const double ahv = adot(st, i, st->hvv);
        double bhv = 0.0;
        if (cr->on_beam && modal) {
            const double *bp = st->bPhi + (size_t)i * st->nm;
            for (int k = 0; k < st->nm; ++k)
                bhv += bp[k] * st->heta_v[k];
        } else if (cr->on_beam) {
            bhv = sparse_dot(cr->idx, cr->b, cr->nnz, st->hvb);
        }
        st->kappa[i] = t[MS_T_PRELOAD] + t[MS_T_K] * r + t[MS_T_C] * (bhv + st->speed * dr - ahv);
        if (cr->on_beam)
            st->J[nJ++] = i;
    }
    memcpy(st->qv0, st->Rv, (size_t)nv * sizeof(double));
    for (int i = 0; i < nt; ++i)
        if (st->kappa[i] != 0.0)
            aaxpy(st, i, st->kappa[i], st->qv0);
    int info = lu_solve(&st->la, nv, st->Kv_lu, st->ipiv_v, 1, st->qv0);
    if (info) {
        *detail = info;
        return -1;
    }
    return nJ;
}

/* Shared end of a step: q_v = q_v0 + X_J psi_J and every active tyre's force, given
 * psi_p = g_p . q_b for the tyres on the beam (in st->psi, indexed like J). */
static void step_epilogue(ms_stepper *st, int nJ)
{
    const int nv = st->nv, nt = st->nt;
    memcpy(st->qv, st->qv0, (size_t)nv * sizeof(double));
    for (int p = 0; p < nJ; ++p) {
        const double *x = st->X + (size_t)st->J[p] * nv;
        for (int c = 0; c < nv; ++c)
            st->qv[c] += x[c] * st->psi[p];
    }
    memset(st->f, 0, (size_t)nt * sizeof(double));
    for (int p = 0; p < nJ; ++p)
        st->f[st->J[p]] = st->psi[p];
    for (int i = 0; i < nt; ++i) {
        if (!st->active[i])
            continue;
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double d = t[MS_T_K] + st->c1 * t[MS_T_C];
        st->f[i] += st->kappa[i] - d * adot(st, i, st->qv);
    }
}

/* One coupled step from t to t + dt with the current active set, exact or modal beam; fills
 * qb (or eta and the sparse beam load), qv, f. */
static int coupled_solve(ms_stepper *st, double t1, int *detail)
{
    const int nb = st->nb, nt = st->nt, nm = st->nm;
    const int modal = st->method == MS_METHOD_MODAL && !st->static_solve;
    const ms_lapack *la = &st->la;
    const int nJ = step_prologue(st, t1, detail);
    if (nJ < 0)
        return MS_STEP_LAPACK;
    /* q_b0 = Kb^-1 R_b (exact); modal: eta0 was formed by the caller */
    if (!modal) {
        memcpy(st->Rb2, st->Rb, (size_t)nb * sizeof(double));
        ms_block_band_cholsolve(la, &st->Lblk, st->Rb2);
    }
    for (int i = 0; i < nt; ++i) {
        const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
        const double d = st->active[i] ? t[MS_T_K] + st->c1 * t[MS_T_C] : 0.0;
        st->ftil[i] = d != 0.0 ? st->kappa[i] - d * adot(st, i, st->qv0) : st->kappa[i];
    }
    /* Channels: a tyre and its mirror on the beam (same station and stiffness, negated
     * beam row: the left/right guide and stabilizing pairs) load the beam along one row, so
     * the contact system is written over channels c with force F_c = f_base - f_mirror:
     *   (I + X Hc) F = X Psi0 + Ftil,  Hc = gamma_c . Kb^-1 beta_c',
     *   X_cc' = sum_{i in c, j in c'} s_i s_j W_ij. */
    int nC = 0, n_split = 0;
    for (int p = 0; p < nJ; ++p) {
        const int i = st->J[p], m = st->mirror[i], sp = st->split[i];
        const int m_on = m >= 0 && st->active[m] && st->rows[m].on_beam;
        const int s_on = !modal && sp >= 0 && st->active[sp] && st->rows[sp].on_beam;
        if ((m_on && m < i) || (s_on && sp < i))
            continue; /* counted with its base */
        if (s_on) {
            const double ai = lever_arm(st, st->tyre + (size_t)i * MS_STEP_TYRE_NPROP);
            const double aj = lever_arm(st, st->tyre + (size_t)sp * MS_STEP_TYRE_NPROP);
            for (int which = 0; which < 2; ++which) {
                contact_rows *r = &st->split_rows[n_split++];
                split_channel_rows(st, i, which, r);
                st->chan_base[nC] = i;
                st->chan_mirror[nC] = -1;
                st->chan_rows[nC] = r;
                st->chan_m1[nC] = i;
                st->chan_m2[nC] = sp;
                st->chan_t1[nC] = which == 0 ? 1.0 : ai;
                st->chan_t2[nC] = which == 0 ? 1.0 : aj;
                nC++;
            }
            continue;
        }
        st->chan_base[nC] = i;
        st->chan_mirror[nC] = m_on ? m : -1;
        st->chan_rows[nC] = &st->rows[i];
        st->chan_m1[nC] = i;
        st->chan_m2[nC] = m_on ? m : -1;
        st->chan_t1[nC] = 1.0;
        st->chan_t2[nC] = -1.0;
        st->chan_of[i] = nC;
        st->chan_sign[i] = 1;
        if (m_on) {
            st->chan_of[m] = nC;
            st->chan_sign[m] = -1;
        }
        nC++;
    }
    st->nC = nC;
    double *H = st->H, *X = st->Xc; /* column-major nC x nC */
    if (!modal) {
        for (int c = 0; c < nC; ++c) {
            const contact_rows *ci = st->chan_rows[c];
            st->psi[c] = sparse_dot(ci->idx, ci->g, ci->nnz, st->Rb2);
        }
        channel_compliance(st, st->Z, 0, nC, H);
    } else {
        /* psi0_c = g Phi eta0 + gc R F_moving;  H = (g Phi) Khat^-1 (b Phi)^T + gc R b^T */
        for (int c = 0; c < nC; ++c) {
            const int i = st->chan_base[c];
            const contact_rows *ci = &st->rows[i];
            const double *gp = st->gPhi + (size_t)i * nm;
            double s = 0.0, r = 0.0;
            for (int k = 0; k < nm; ++k)
                s += gp[k] * st->eta0[k];
            if (st->static_corr)
                for (int a = 0; a < ci->nnz; ++a)
                    r += ci->gc[a] * rflex_load(st, ci->idx[a], 0, st->n_ml);
            st->gcRF[c] = r;
            st->psi[c] = s + r;
        }
        if (st->static_corr)
            channel_compliance(st, st->R, 1, nC, st->HR);
        else
            memset(st->HR, 0, (size_t)nC * nC * sizeof(double));
        for (int q = 0; q < nC; ++q) {
            const double *bq = st->bPhi + (size_t)st->chan_base[q] * nm;
            for (int p = 0; p < nC; ++p) {
                const double *gp = st->gPhi + (size_t)st->chan_base[p] * nm;
                double h = 0.0;
                for (int k = 0; k < nm; ++k)
                    h += gp[k] * bq[k] * st->rkhat[k];
                H[(size_t)q * nC + p] = h + st->HR[(size_t)q * nC + p];
            }
        }
    }
    for (int p = 0; p < nC; ++p) {
        const int ip = st->chan_m1[p], mp = st->chan_m2[p];
        const double tp = st->chan_t1[p], up = st->chan_t2[p];
        const double *w = st->W + (size_t)ip * nt, *wm = mp >= 0 ? st->W + (size_t)mp * nt : NULL;
        for (int q = 0; q < nC; ++q) {
            const int iq = st->chan_m1[q], mq = st->chan_m2[q];
            const double tq = st->chan_t1[q], uq = st->chan_t2[q];
            double x = tp * (tq * w[iq] + (mq >= 0 ? uq * w[mq] : 0.0));
            if (wm)
                x += up * (tq * wm[iq] + (mq >= 0 ? uq * wm[mq] : 0.0));
            X[(size_t)q * nC + p] = x;
        }
        st->rhs[p] = tp * st->ftil[ip] + (mp >= 0 ? up * st->ftil[mp] : 0.0);
    }
    for (int p = 0; p < nC; ++p) {
        double s = st->rhs[p];
        for (int q = 0; q < nC; ++q)
            s += X[(size_t)q * nC + p] * st->psi[q];
        st->kappa_c[p] = s;
    }
    /* S = I + X H (BLAS dgemm, all column-major nC x nC) */
    memset(st->S, 0, (size_t)nC * nC * sizeof(double));
    for (int p = 0; p < nC; ++p)
        st->S[(size_t)p * nC + p] = 1.0;
    if (nC > 0) {
        char no = 'N';
        double one = 1.0;
        la->dgemm(&no, &no, &nC, &nC, &nC, &one, X, &nC, H, &nC, &one, st->S, &nC);
    }
    int info = lu(la, nC, st->S, st->ipiv_s);
    if (!info)
        info = lu_solve(la, nC, st->S, st->ipiv_s, 1, st->kappa_c);
    if (info) {
        *detail = info;
        return MS_STEP_LAPACK;
    }
    if (!modal) {
        /* q_b = Kb^-1 (R_b - sum_c beta_c F_c); with no tyre on the beam that is q_b0 */
        if (nC == 0) {
            memcpy(st->qb, st->Rb2, (size_t)nb * sizeof(double));
            memcpy(st->Rtot, st->Rb, (size_t)nb * sizeof(double));
        } else {
            memcpy(st->Rtot, st->Rb, (size_t)nb * sizeof(double));
            for (int c = 0; c < nC; ++c) {
                const contact_rows *cj = st->chan_rows[c];
                for (int a = 0; a < cj->nnz; ++a)
                    st->Rtot[cj->idx[a]] -= cj->b[a] * st->kappa_c[c];
            }
            memcpy(st->qb, st->Rtot, (size_t)nb * sizeof(double));
            ms_block_band_cholsolve(la, &st->Lblk, st->qb);
        }
        for (int p = 0; p < nJ; ++p) {
            const contact_rows *cj = &st->rows[st->J[p]];
            st->psi[p] = sparse_dot(cj->idx, cj->g, cj->nnz, st->qb);
        }
    } else {
        /* eta = eta0 - Khat^-1 sum_c (b Phi)_c F_c; the beam load for the static correction;
         * u_c = g Phi eta + gc R F = g Phi eta + gc R F_moving - sum_c' HR_cc' F_c' */
        memcpy(st->eta, st->eta0, (size_t)nm * sizeof(double));
        int n = st->n_ml;
        for (int c = 0; c < nC; ++c) {
            const int j = st->chan_base[c];
            const double *bq = st->bPhi + (size_t)j * nm, F = st->kappa_c[c];
            for (int k = 0; k < nm; ++k)
                st->eta[k] -= bq[k] * F / st->khat[k];
            const contact_rows *cj = &st->rows[j];
            for (int a = 0; a < cj->nnz; ++a) {
                st->sl_idx[n] = cj->idx[a];
                st->sl_val[n] = -cj->b[a] * F;
                n++;
            }
        }
        st->n_sl = n;
        for (int c = 0; c < nC; ++c) {
            const double *gp = st->gPhi + (size_t)st->chan_base[c] * nm;
            double u = st->gcRF[c];
            for (int k = 0; k < nm; ++k)
                u += gp[k] * st->eta[k];
            for (int q = 0; q < nC; ++q)
                u -= st->HR[(size_t)q * nC + c] * st->kappa_c[q];
            st->rhs[c] = u;
        }
        for (int p = 0; p < nJ; ++p) {
            const int i = st->J[p];
            st->psi[p] = st->chan_sign[i] * st->rhs[st->chan_of[i]];
        }
    }
    step_epilogue(st, nJ);
    return MS_STEP_OK;
}

/* Partitioned step: beam solve with given tyre forces <-> vehicle solve with given beam
 * displacements, Aitken-relaxed on the forces of the tyres on the beam. */
static int partitioned_solve(ms_stepper *st, double t1, int *detail)
{
    const int nb = st->nb, nt = st->nt;
    const int nJ = step_prologue(st, t1, detail);
    if (nJ < 0)
        return MS_STEP_LAPACK;
    for (int p = 0; p < nJ; ++p)
        st->fk[p] = st->f[st->J[p]]; /* predictor: the forces of the last step */
    int it = 0;
    double res = 0.0, omega = 1.0;
    for (;;) {
        memcpy(st->Rtot, st->Rb, (size_t)nb * sizeof(double));
        for (int p = 0; p < nJ; ++p) {
            const contact_rows *cj = &st->rows[st->J[p]];
            for (int a = 0; a < cj->nnz; ++a)
                st->Rtot[cj->idx[a]] -= cj->b[a] * st->fk[p];
        }
        memcpy(st->qb, st->Rtot, (size_t)nb * sizeof(double));
        ms_block_band_cholsolve(&st->la, &st->Lblk, st->qb);
        for (int p = 0; p < nJ; ++p) {
            const contact_rows *cj = &st->rows[st->J[p]];
            st->psi[p] = sparse_dot(cj->idx, cj->g, cj->nnz, st->qb);
        }
        step_epilogue(st, nJ);
        it++;
        double fmax = 1.0, rmax = 0.0;
        for (int p = 0; p < nJ; ++p) {
            const double fn = st->f[st->J[p]];
            st->fr[p] = fn - st->fk[p];
            fmax = fmax > fabs(fn) ? fmax : fabs(fn);
            rmax = rmax > fabs(st->fr[p]) ? rmax : fabs(st->fr[p]);
        }
        res = rmax / fmax;
        if (nJ == 0 || res <= st->tol || it >= st->max_iter)
            break;
        if (it > 1) { /* Aitken: omega <- -omega r_prev.(r - r_prev) / |r - r_prev|^2 */
            double num = 0.0, den = 0.0;
            for (int p = 0; p < nJ; ++p) {
                const double dr = st->fr[p] - st->fr_prev[p];
                num += st->fr_prev[p] * dr;
                den += dr * dr;
            }
            if (den > 0.0)
                omega = -omega * num / den;
        }
        for (int p = 0; p < nJ; ++p) {
            st->fk[p] += omega * st->fr[p];
            st->fr_prev[p] = st->fr[p];
        }
    }
    (void)nt;
    st->part_on_beam = nJ > 0;
    if (nJ == 0)
        return MS_STEP_OK; /* no interface: one pass is the exact step, not counted */
    st->stats.iterations += it;
    if (it > st->stats.max_iterations)
        st->stats.max_iterations = it;
    if (res > st->stats.max_residual)
        st->stats.max_residual = res;
    if (res > st->tol && nJ > 0)
        st->stats.unconverged++;
    return MS_STEP_OK;
}

/* Force a lost unilateral tyre would carry if it were in contact at the solved state. */
static double trial_force(ms_stepper *st, int i, double t1)
{
    const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
    const int nv = st->nv;
    const double z = st->z_ref0 + t[MS_T_Z] + st->speed * t1;
    double r, dr;
    profile_at(st, i, z, &r, &dr);
    const contact_rows *cr = &st->rows[i];
    const double *a = st->A + (size_t)i * nv;
    double aq = 0.0, ahv = 0.0;
    for (int c = 0; c < nv; ++c) {
        aq += a[c] * st->qv[c];
        ahv += a[c] * (st->c1 * st->qv[c] + st->hvv[c]);
    }
    double bq = 0.0, bv = 0.0, dbq = 0.0;
    if (cr->on_beam && st->method == MS_METHOD_MODAL && !st->static_solve) {
        const double cv = st->static_solve ? 0.0 : t[MS_T_C] * st->speed;
        const double *bp = st->bPhi + (size_t)i * st->nm;
        for (int k = 0; k < st->nm; ++k)
            bv += bp[k] * (st->c1 * st->eta[k] + st->heta_v[k]);
        for (int k = 0; k < cr->nnz; ++k) {
            const double qb = modal_value(st, cr->idx[k], MS_SRC_DISP);
            bq += cr->b[k] * qb;
            if (cv != 0.0) /* gc = k b + cV b' recovers b' */
                dbq += (cr->gc[k] - t[MS_T_K] * cr->b[k]) / cv * qb;
        }
    } else if (cr->on_beam) {
        const double d = t[MS_T_K] + st->c1 * t[MS_T_C];
        const double cv = st->static_solve ? 0.0 : t[MS_T_C] * st->speed;
        for (int k = 0; k < cr->nnz; ++k) {
            const double b = cr->b[k], qb = st->qb[cr->idx[k]];
            bq += b * qb;
            bv += b * (st->c1 * qb + st->hvb[cr->idx[k]]);
            /* g = d b + cV b' recovers b' */
            if (cv != 0.0)
                dbq += (cr->g[k] - d * b) / cv * qb;
        }
    }
    const double delta = bq - aq + r;
    const double V = st->static_solve ? 0.0 : st->speed;
    const double ddelta = st->static_solve ? 0.0 : bv + V * dbq - ahv + V * dr;
    return t[MS_T_PRELOAD] + t[MS_T_K] * delta + t[MS_T_C] * ddelta;
}

/* The coupled solve at t1 with the active set made consistent (unilateral tyres leave and
 * re-enter until no force changes sign).  n is the step index for the error detail. */
static int solve_active_set(ms_stepper *st, double t1, ms_stepper_output *o, int64_t n, int *detail)
{
    int iter = 0;
    for (;;) {
        int status = st->method == MS_METHOD_PARTITIONED && !st->static_solve
                         ? partitioned_solve(st, t1, detail)
                         : coupled_solve(st, t1, detail);
        if (status != MS_STEP_OK)
            return status;
        int changed = 0;
        for (int i = 0; i < st->nt; ++i) {
            const double *t = st->tyre + (size_t)i * MS_STEP_TYRE_NPROP;
            if (t[MS_T_UNILATERAL] == 0.0) {
                if (st->f[i] < 0.0 && o && o->tension_count)
                    o->tension_count[i] += (iter == 0);
                continue;
            }
            if (st->active[i] && st->f[i] < 0.0) {
                st->active[i] = 0;
                changed = 1;
                if (o && o->loss_count)
                    o->loss_count[i]++;
            } else if (!st->active[i] && trial_force(st, i, t1) > 0.0) {
                st->active[i] = 1;
                changed = 1;
            }
        }
        if (!changed)
            return MS_STEP_OK;
        if (++iter > MAX_ACTIVE_SET_ITER) {
            *detail = (int)n;
            return MS_STEP_CYCLING;
        }
        int info = refresh_vehicle(st, st->c1);
        if (info) {
            *detail = info;
            return MS_STEP_LAPACK;
        }
    }
}

/* Generalised-alpha: the known parts of the alpha-point equations, divided by 1 - af:
 * beam (exact) into Rb, modal into eta0, vehicle into Rv_extra. */
static void genalpha_terms(ms_stepper *st, double rf, double ra, double rm1)
{
    const int nv = st->nv, nt = st->nt;
    for (int r = 0; r < nv; ++r) {
        double s = rf * st->Fv[r];
        for (int c = 0; c < nv; ++c) {
            const size_t k = (size_t)c * nv + r;
            s -= rm1 * st->Mv[k] * st->hav[c] + ra * st->Mv[k] * st->av[c] +
                 rf * (st->Cv[k] * st->vv[c] + st->Kv[k] * st->qv[c]);
        }
        st->Rv_extra[r] = s;
    }
    for (int i = 0; i < nt; ++i) {
        if (st->f[i] == 0.0)
            continue;
        const double *a = st->A + (size_t)i * nv;
        for (int c = 0; c < nv; ++c)
            st->Rv_extra[c] += rf * a[c] * st->f[i];
        const contact_rows *cr = &st->rows[i]; /* rows of t_n */
        if (!cr->on_beam)
            continue;
        if (st->method == MS_METHOD_MODAL) {
            const double *bp = st->bPhi + (size_t)i * st->nm;
            for (int k = 0; k < st->nm; ++k)
                st->eta0[k] -= rf * bp[k] * st->f[i];
        } else {
            for (int a2 = 0; a2 < cr->nnz; ++a2)
                st->Rb[cr->idx[a2]] -= rf * cr->b[a2] * st->f[i];
        }
    }
}

int ms_stepper_run(ms_stepper *st, int64_t n_steps, ms_stepper_output *o, int *detail)
{
    const int nb = st->nb, nm = st->nm, modal = st->method == MS_METHOD_MODAL;
    int64_t k_out = 0;
    *detail = 0;
    if (o->decimate < 1)
        o->decimate = 1;
    if (modal) {
        st->probe_phi = calloc((size_t)(o->n_beam ? o->n_beam : 1) * nm, sizeof(double));
        st->probe_r = calloc((size_t)(o->n_beam ? o->n_beam : 1) * nb, sizeof(double));
        if (!st->probe_phi || !st->probe_r) {
            free(st->probe_phi);
            free(st->probe_r);
            st->probe_phi = st->probe_r = NULL;
            return MS_STEP_NOMEM;
        }
        for (int p = 0; p < o->n_beam; ++p) {
            const int64_t *dofs = st->elem_dofs + o->beam_elem[p] * MS_ELEM_NDOF;
            const double *row = o->beam_row + (size_t)p * MS_ELEM_NDOF;
            double *rp = st->probe_phi + (size_t)p * nm, *rr = st->probe_r + (size_t)p * nb;
            for (int a = 0; a < MS_ELEM_NDOF; ++a) {
                if (dofs[a] < 0 || row[a] == 0.0)
                    continue;
                const double *phi = st->Phi + (size_t)dofs[a] * nm;
                for (int m = 0; m < nm; ++m)
                    rp[m] += row[a] * phi[m];
                if (st->static_corr)
                    for (int j = 0; j < nb; ++j)
                        rr[j] += row[a] * rflex(st, (int)dofs[a], j);
            }
        }
    }
    const int status = run_steps(st, n_steps, o, &k_out, detail);
    free(st->probe_phi);
    free(st->probe_r);
    st->probe_phi = st->probe_r = NULL;
    return status;
}

/* Run guard: every entry of the state must be finite and bounded.  Displacements and
 * rotations [m, rad] by 1e3 x the beam length (a physical deflection is below 1e-2 of it,
 * a rotation below 1 rad, so the bound is ~1e5 times any real state yet 1e190 times below
 * the 1e200s a runaway would write); velocities by that bound / dt and accelerations by
 * bound / dt^2 (the same displacement in one step).  A modal coordinate eta_k is bounded
 * through its largest mode-shape entry: |eta_k| max_i |Phi_ik| <= bound.  Returns 1 and
 * fills st->blowup with the first offending entry. */
static int scan_state(ms_stepper *st, int64_t n)
{
    const int modal = st->method == MS_METHOD_MODAL;
    const double bq = st->bound_q, bv = bq / st->dt, ba = bq / (st->dt * st->dt);
    const struct {
        const double *x;
        int n;
        const double *scale;
        int quantity;
        double bound;
    } blk[] = {
        {modal ? st->eta : st->qb, modal ? st->nm : st->nb, modal ? st->phimax : NULL,
         modal ? MS_Q_MODAL_DISP : MS_Q_BEAM_DISP, bq},
        {modal ? st->deta : st->vb, modal ? st->nm : st->nb, modal ? st->phimax : NULL,
         modal ? MS_Q_MODAL_VEL : MS_Q_BEAM_VEL, bv},
        {modal ? st->ddeta : st->ab, modal ? st->nm : st->nb, modal ? st->phimax : NULL,
         modal ? MS_Q_MODAL_ACC : MS_Q_BEAM_ACC, ba},
        {st->qv, st->nv, NULL, MS_Q_VEH_DISP, bq},
        {st->vv, st->nv, NULL, MS_Q_VEH_VEL, bv},
        {st->av, st->nv, NULL, MS_Q_VEH_ACC, ba},
    };
    for (size_t b = 0; b < sizeof(blk) / sizeof(blk[0]); ++b)
        for (int i = 0; i < blk[b].n; ++i) {
            const double s = blk[b].scale ? blk[b].scale[i] : 1.0;
            if (!(fabs(blk[b].x[i]) * s <= blk[b].bound)) {
                st->blowup = (ms_blowup){.step = n,
                                         .t = st->t,
                                         .quantity = blk[b].quantity,
                                         .index = i,
                                         .value = blk[b].x[i],
                                         .bound = s > 0.0 ? blk[b].bound / s : blk[b].bound};
                return 1;
            }
        }
    return 0;
}

void ms_stepper_get_blowup(const ms_stepper *st, ms_blowup *b)
{
    *b = st->blowup;
}

static int run_steps(ms_stepper *st, int64_t n_steps, ms_stepper_output *o, int64_t *k_outp,
                     int *detail)
{
    const int nb = st->nb, nv = st->nv, nm = st->nm, modal = st->method == MS_METHOD_MODAL;
    const double g = st->gamma, b = st->beta, dt = st->dt;
    const double af = st->alpha_f, am = st->alpha_m;
    /* alpha-point weights divided by 1 - af: rm = (1 - am)/(1 - af), ra = am/(1 - af),
     * rf = af/(1 - af); Newmark: 1, 0, 0 */
    const double rm = (1.0 - am) / (1.0 - af), ra = am / (1.0 - af), rf = af / (1.0 - af);
    int64_t k_out = *k_outp;
    write_output(st, o, k_out++);
    for (int64_t n = 1; n <= n_steps; ++n) {
        const double t1 = st->t + dt;
        if (st->quasi_static) {
            moving_loads(st, t1, st->qb);
            ms_block_band_cholsolve(&st->la, &st->Lblk, st->qb);
        } else {
            /* Newmark: q' = c1 q + hv, q'' = c2 q + ha at t1, hv = h1 q + h2 v + h3 a,
             * ha = g1 q + g2 v + g3 a */
            const double h1 = -st->c1, h2 = -(g / b - 1.0), h3 = -dt * (g / (2.0 * b) - 1.0);
            const double g1 = -st->c2, g2 = -1.0 / (b * dt), g3 = -(1.0 / (2.0 * b) - 1.0);
            if (modal) {
                /* eta0 = Khat^-1 [Phi^T F_a - rm ha - ra a - c hv - rf (c v + w2 eta)] */
                if (st->nl > 0)
                    moving_loads_sparse(st, t1);
                memset(st->fm, 0, (size_t)nm * sizeof(double));
                for (int s = 0; s < st->n_ml; ++s) {
                    const double *phi = st->Phi + (size_t)st->sl_idx[s] * nm;
                    for (int k = 0; k < nm; ++k)
                        st->fm[k] += phi[k] * st->sl_val[s];
                }
                for (int k = 0; k < nm; ++k) {
                    st->heta_v[k] = h1 * st->eta[k] + h2 * st->deta[k] + h3 * st->ddeta[k];
                    st->heta_a[k] = g1 * st->eta[k] + g2 * st->deta[k] + g3 * st->ddeta[k];
                    st->eta0[k] = st->fm[k] + rf * st->fm_prev[k] - rm * st->heta_a[k] -
                                  ra * st->ddeta[k] - st->cmod[k] * st->heta_v[k] -
                                  rf * (st->cmod[k] * st->deta[k] + st->w2[k] * st->eta[k]);
                }
            } else {
                double *F = st->genalpha ? st->Fcur : st->Rb;
                moving_loads(st, t1, F);
                for (int i = 0; i < nb; ++i) {
                    st->hvb[i] = h1 * st->qb[i] + h2 * st->vb[i] + h3 * st->ab[i];
                    st->hab[i] = g1 * st->qb[i] + g2 * st->vb[i] + g3 * st->ab[i];
                    /* R_b = F(t1) - M (ha + a0 hv) - a1 K hv */
                    const double mhv = h1 * st->mq[i] + h2 * st->mv[i] + h3 * st->ma[i];
                    const double mha = g1 * st->mq[i] + g2 * st->mv[i] + g3 * st->ma[i];
                    const double khv = h1 * st->kq[i] + h2 * st->kv[i] + h3 * st->ka[i];
                    if (st->genalpha)
                        st->Rb[i] = F[i] + rf * st->Fprev[i] - rm * mha - ra * st->ma[i] -
                                    st->a0 * mhv - st->a1 * khv -
                                    rf * (st->a0 * st->mv[i] + st->a1 * st->kv[i] + st->kq[i]);
                    else
                        st->Rb[i] -= mha + st->a0 * mhv + st->a1 * khv;
                }
            }
            for (int i = 0; i < nv; ++i) {
                st->hvv[i] = h1 * st->qv[i] + h2 * st->vv[i] + h3 * st->av[i];
                st->hav[i] = g1 * st->qv[i] + g2 * st->vv[i] + g3 * st->av[i];
            }
            if (st->genalpha)
                genalpha_terms(st, rf, ra, rm - 1.0);
            if (modal)
                for (int k = 0; k < nm; ++k)
                    st->eta0[k] /= st->khat[k];
            int status = solve_active_set(st, t1, o, n, detail);
            if (status != MS_STEP_OK)
                return status;
            if (st->method == MS_METHOD_PARTITIONED && st->part_on_beam)
                st->stats.steps++;
            if (modal) {
                for (int k = 0; k < nm; ++k) {
                    st->deta[k] = st->c1 * st->eta[k] + st->heta_v[k];
                    st->ddeta[k] = st->c2 * st->eta[k] + st->heta_a[k];
                }
                if (st->genalpha)
                    memcpy(st->fm_prev, st->fm, (size_t)nm * sizeof(double));
            } else {
                /* M q' by one band product; K q' from Kb^ q' = R_tot.  The carried M v, M a,
                 * K v, K a obey a recurrence with a double eigenvalue -1, so round-off in them
                 * grows linearly: every RESYNC_STEPS steps they are recomputed from v and a. */
                memset(st->tmpb, 0, (size_t)nb * sizeof(double));
                ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->qb, st->tmpb);
                const double alpha_k = 1.0 + st->c1 * st->a1, alpha_m = st->c2e + st->c1 * st->a0;
                for (int i = 0; i < nb; ++i) {
                    const double mhv = h1 * st->mq[i] + h2 * st->mv[i] + h3 * st->ma[i];
                    const double mha = g1 * st->mq[i] + g2 * st->mv[i] + g3 * st->ma[i];
                    const double khv = h1 * st->kq[i] + h2 * st->kv[i] + h3 * st->ka[i];
                    const double kha = g1 * st->kq[i] + g2 * st->kv[i] + g3 * st->ka[i];
                    st->mq[i] = st->tmpb[i];
                    st->kq[i] = (st->Rtot[i] - alpha_m * st->mq[i]) / alpha_k;
                    st->mv[i] = st->c1 * st->mq[i] + mhv;
                    st->ma[i] = st->c2 * st->mq[i] + mha;
                    st->kv[i] = st->c1 * st->kq[i] + khv;
                    st->ka[i] = st->c2 * st->kq[i] + kha;
                    st->vb[i] = st->c1 * st->qb[i] + st->hvb[i];
                    st->ab[i] = st->c2 * st->qb[i] + st->hab[i];
                }
                if (n % RESYNC_STEPS == 0) {
                    memset(st->mv, 0, (size_t)nb * sizeof(double));
                    memset(st->ma, 0, (size_t)nb * sizeof(double));
                    memset(st->kv, 0, (size_t)nb * sizeof(double));
                    memset(st->ka, 0, (size_t)nb * sizeof(double));
                    ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->vb, st->mv);
                    ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->ab, st->ma);
                    ms_block_band_symv(&st->la, &st->Kblk, 1.0, st->vb, st->kv);
                    ms_block_band_symv(&st->la, &st->Kblk, 1.0, st->ab, st->ka);
                }
                if (st->genalpha)
                    memcpy(st->Fprev, st->Fcur, (size_t)nb * sizeof(double));
            }
            for (int i = 0; i < nv; ++i) {
                st->vv[i] = st->c1 * st->qv[i] + st->hvv[i];
                st->av[i] = st->c2 * st->qv[i] + st->hav[i];
            }
        }
        st->t = t1;
        /* guard: a few entries every step, the whole state every GUARD_STEPS steps */
        const double bq = st->bound_q;
        const int cheap_bad =
            (modal ? !(fabs(st->eta[nm - 1]) * st->phimax[nm - 1] <= bq) || !isfinite(st->ddeta[0])
                   : !(fabs(st->qb[nb - 1]) <= bq)) ||
            (nv > 0 && !(fabs(st->qv[nv - 1]) <= bq));
        if ((cheap_bad || n % GUARD_STEPS == 0) && scan_state(st, n)) {
            *detail = (int)(n > INT_MAX ? INT_MAX : n);
            return MS_STEP_BLOWUP;
        }
        if (n % o->decimate == 0)
            write_output(st, o, k_out++);
    }
    *k_outp = k_out;
    return MS_STEP_OK;
}

void ms_stepper_get_stats(const ms_stepper *st, ms_stepper_stats *s)
{
    *s = st->stats;
}

void ms_stepper_set_velocity(ms_stepper *st, const double *vb, const double *vv)
{
    const int nb = st->nb;
    memcpy(st->vb, vb, (size_t)nb * sizeof(double));
    memcpy(st->vv, vv, (size_t)st->nv * sizeof(double));
    memset(st->mv, 0, (size_t)nb * sizeof(double));
    memset(st->kv, 0, (size_t)nb * sizeof(double));
    ms_block_band_symv(&st->la, &st->Mblk, 1.0, st->vb, st->mv);
    ms_block_band_symv(&st->la, &st->Kblk, 1.0, st->vb, st->kv);
    if (st->method == MS_METHOD_MODAL)
        for (int k = 0; k < st->nm; ++k) {
            double s = 0.0;
            for (int i = 0; i < nb; ++i)
                s += st->Phi[(size_t)i * st->nm + k] * st->mv[i];
            st->deta[k] = s;
        }
}
