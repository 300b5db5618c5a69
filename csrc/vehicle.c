/* Rigid multi-body vehicle: matrices from energies (see vehicle.h). */
#include "vehicle.h"

#include <math.h>
#include <string.h>

/* Axis (0 = x, 1 = y, 2 = z) of the translation of DOF j and of the rotation of DOF 3 + j:
 * surge/roll along/about z, sway/pitch x, bounce/yaw y. */
static const int AXIS[3] = {2, 0, 1};

/* Inertia tensor of a body row as a symmetric 3 x 3 matrix in (x, y, z). */
static void inertia_tensor(const double *b, double I[3][3])
{
    I[0][0] = b[4];
    I[1][1] = b[5];
    I[2][2] = b[6];
    I[0][1] = I[1][0] = b[7];
    I[1][2] = I[2][1] = b[8];
    I[0][2] = I[2][0] = b[9];
}

/* Sylvester's criterion on the leading minors. */
static int positive_definite3(double I[3][3])
{
    const double m1 = I[0][0];
    const double m2 = I[0][0] * I[1][1] - I[0][1] * I[1][0];
    const double m3 = I[0][0] * (I[1][1] * I[2][2] - I[1][2] * I[2][1]) -
                      I[0][1] * (I[1][0] * I[2][2] - I[1][2] * I[2][0]) +
                      I[0][2] * (I[1][0] * I[2][1] - I[1][1] * I[2][0]);
    return m1 > 0.0 && m2 > 0.0 && m3 > 0.0;
}

static int unit_vector(const double *n)
{
    const double s = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    return fabs(s - 1.0) <= 1e-9;
}

int ms_vehicle_check(const ms_vehicle *v, const int64_t *keep, int *item)
{
    *item = 0;
    for (int b = 0; b < v->n_body; ++b) {
        const double *p = v->body + b * MS_BODY_NPROP;
        double I[3][3];
        *item = b;
        if (!(p[0] > 0.0))
            return MS_VEH_BAD_MASS;
        inertia_tensor(p, I);
        if (!positive_definite3(I))
            return MS_VEH_BAD_INERTIA;
    }
    for (int s = 0; s < v->n_spring; ++s) {
        const int64_t a = v->spring_bodies[2 * s], b = v->spring_bodies[2 * s + 1];
        const double *p = v->spring + s * MS_SPRING_NPROP;
        *item = s;
        if (a < 0 || a >= v->n_body || b < -1 || b >= v->n_body || a == b)
            return MS_VEH_BAD_BODY;
        if (!unit_vector(p + 3))
            return MS_VEH_BAD_NORMAL;
        if (!(p[6] >= 0.0) || !(p[7] >= 0.0))
            return MS_VEH_BAD_STIFF;
    }
    for (int t = 0; t < v->n_tyre; ++t) {
        const int64_t b = v->tyre_body[t];
        const double *p = v->tyre + t * MS_TYRE_NPROP;
        *item = v->n_spring + t;
        if (b < 0 || b >= v->n_body)
            return MS_VEH_BAD_BODY;
        if (!unit_vector(p + 3))
            return MS_VEH_BAD_NORMAL;
        if (!(p[6] >= 0.0) || !(p[7] >= 0.0))
            return MS_VEH_BAD_STIFF;
    }
    if (keep) {
        for (int i = 0; i < MS_BODY_NDOF * v->n_body; ++i) {
            *item = i;
            if (keep[i] != 0 && keep[i] != 1)
                return MS_VEH_BAD_MASK;
        }
    }
    *item = 0;
    return MS_VEH_OK;
}

int ms_vehicle_ndof(const ms_vehicle *v, const int64_t *keep)
{
    const int nf = MS_BODY_NDOF * v->n_body;
    if (!keep)
        return nf;
    int nd = 0;
    for (int i = 0; i < nf; ++i)
        nd += keep[i] != 0;
    return nd;
}

/* Row (length 6 n_body, zeroed first) giving n . D(P) of body `body` in terms of all DOFs. */
static void ms_vehicle_point_row(const ms_vehicle *v, int body, const double p[3],
                                 const double n[3], double *row)
{
    const double *g = v->body + body * MS_BODY_NPROP + 1;
    const double d[3] = {p[0] - g[0], p[1] - g[1], p[2] - g[2]};
    /* n . (w x d) = w . (d x n) */
    const double dxn[3] = {d[1] * n[2] - d[2] * n[1], d[2] * n[0] - d[0] * n[2],
                           d[0] * n[1] - d[1] * n[0]};
    memset(row, 0, (size_t)(MS_BODY_NDOF * v->n_body) * sizeof(double));
    double *r = row + MS_BODY_NDOF * body;
    for (int j = 0; j < 3; ++j) {
        r[j] = n[AXIS[j]];
        r[3 + j] = dxn[AXIS[j]];
    }
}

/* Compact a full-length row onto the kept DOFs. */
static void compact(const double *full, int nf, const int64_t *keep, double *out)
{
    int k = 0;
    for (int i = 0; i < nf; ++i)
        if (!keep || keep[i])
            out[k++] = full[i];
}

/* A += c r r^T (nd x nd, row-major), bitwise symmetric: c (r_i r_j) is the same for (i, j)
 * and (j, i). */
static void add_outer(double *A, int nd, double c, const double *r)
{
    if (!A || c == 0.0)
        return;
    for (int i = 0; i < nd; ++i) {
        if (r[i] == 0.0)
            continue;
        double *Ai = A + (size_t)i * nd;
        for (int j = 0; j < nd; ++j)
            Ai[j] += c * (r[i] * r[j]);
    }
}

static void zero(double *a, size_t n)
{
    if (a)
        memset(a, 0, n * sizeof(double));
}

int ms_vehicle_matrices(const ms_vehicle *v, const int64_t *keep, double *work, double *M,
                        double *K, double *C, double *Kt, double *Ct, double *g, double *rows,
                        double *srows)
{
    const int nf = MS_BODY_NDOF * v->n_body;
    const int nd = ms_vehicle_ndof(v, keep);
    const size_t nn = (size_t)nd * (size_t)nd;
    double *full = work, *row = work + nf, *tmp;
    zero(M, nn);
    zero(K, nn);
    zero(C, nn);
    zero(Kt, nn);
    zero(Ct, nn);
    zero(g, (size_t)nd);

    /* Kinetic energy: diagonal translations, inertia tensor on the rotations.  Built on the
     * full DOFs in `full` one body row at a time, then compacted. */
    for (int b = 0; b < v->n_body; ++b) {
        const double *p = v->body + b * MS_BODY_NPROP;
        double I[3][3];
        inertia_tensor(p, I);
        for (int j = 0; j < MS_BODY_NDOF; ++j) {
            memset(full, 0, (size_t)nf * sizeof(double));
            const int gi = MS_BODY_NDOF * b + j;
            if (j < 3) {
                full[gi] = p[0];
            } else {
                for (int k = 0; k < 3; ++k)
                    full[MS_BODY_NDOF * b + 3 + k] = I[AXIS[j - 3]][AXIS[k]];
            }
            if (keep && !keep[gi])
                continue;
            /* index of gi among the kept DOFs */
            int ki = 0;
            for (int i = 0; i < gi; ++i)
                ki += !keep || keep[i];
            compact(full, nf, keep, row);
            memcpy(M + (size_t)ki * nd, row, (size_t)nd * sizeof(double));
            if (g && j == MS_BOUNCE)
                g[ki] = -p[0];
        }
    }

    /* Suspension: relative displacement of the two ends along n. */
    for (int s = 0; s < v->n_spring; ++s) {
        const double *p = v->spring + s * MS_SPRING_NPROP;
        const int a = (int)v->spring_bodies[2 * s], b = (int)v->spring_bodies[2 * s + 1];
        ms_vehicle_point_row(v, a, p, p + 3, full);
        if (b >= 0) {
            tmp = row; /* use row as scratch for body b's row, then subtract */
            ms_vehicle_point_row(v, b, p, p + 3, tmp);
            for (int i = 0; i < nf; ++i)
                full[i] -= tmp[i];
        }
        compact(full, nf, keep, row);
        add_outer(K, nd, p[6], row);
        add_outer(C, nd, p[7], row);
        if (srows)
            memcpy(srows + (size_t)s * nd, row, (size_t)nd * sizeof(double));
    }

    /* Tyres against a rigid ground. */
    for (int t = 0; t < v->n_tyre; ++t) {
        const double *p = v->tyre + t * MS_TYRE_NPROP;
        ms_vehicle_point_row(v, (int)v->tyre_body[t], p, p + 3, full);
        compact(full, nf, keep, row);
        add_outer(Kt, nd, p[6], row);
        add_outer(Ct, nd, p[7], row);
        if (rows)
            memcpy(rows + (size_t)t * nd, row, (size_t)nd * sizeof(double));
    }
    return 0;
}
