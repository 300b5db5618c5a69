#include "eigen.h"

#include <stdlib.h>

int ms_eig_banded(const ms_lapack *la, int n, int kd, double *kb, double *mb, int n_modes,
                  double *w, double *z, int *bad_mode)
{
    char jobz = 'V', range = 'I', uplo = 'L';
    int ldab = kd + 1, ldq = n, il = 1, iu = n_modes, m = 0, ldz = n, info = 0;
    double vl = 0.0, vu = 0.0, abstol = 0.0;
    int status = MS_EIG_NOMEM;
    *bad_mode = 0;
    double *q = malloc((size_t)n * (size_t)n * sizeof(double));
    double *work = malloc((size_t)7 * (size_t)n * sizeof(double));
    double *wall = malloc((size_t)n * sizeof(double));
    int *iwork = malloc((size_t)5 * (size_t)n * sizeof(int));
    int *ifail = malloc((size_t)n * sizeof(int));
    if (!q || !work || !wall || !iwork || !ifail)
        goto fail;
    la->dsbgvx(&jobz, &range, &uplo, &n, &kd, &kd, kb, &ldab, mb, &ldab, q, &ldq, &vl, &vu, &il,
               &iu, &abstol, &m, wall, z, &ldz, work, iwork, ifail, &info);
    if (info > 0 && info <= n)
        *bad_mode = ifail[0];
    for (int i = 0; info == 0 && i < n_modes; ++i)
        w[i] = wall[i];
    status = info == 0 && m != n_modes ? MS_EIG_SHORT : info;
fail:
    free(q);
    free(work);
    free(wall);
    free(iwork);
    free(ifail);
    return status;
}

int ms_eig_dense(const ms_lapack *la, int n, double *k, double *m, int n_modes, double *w,
                 double *z, int *bad_mode)
{
    int itype = 1, lda = n, il = 1, iu = n_modes, found = 0, ldz = n, lwork = -1, info = 0;
    char jobz = 'V', range = 'I', uplo = 'L';
    double vl = 0.0, vu = 0.0, abstol = 0.0, query = 0.0;
    int status = MS_EIG_NOMEM;
    *bad_mode = 0;
    double *work = NULL, *wall = malloc((size_t)n * sizeof(double));
    int *iwork = malloc((size_t)5 * (size_t)n * sizeof(int));
    int *ifail = malloc((size_t)n * sizeof(int));
    if (!wall || !iwork || !ifail)
        goto fail;
    la->dsygvx(&itype, &jobz, &range, &uplo, &n, k, &lda, m, &lda, &vl, &vu, &il, &iu, &abstol,
               &found, wall, z, &ldz, &query, &lwork, iwork, ifail, &info);
    if (info != 0) {
        status = info;
        goto fail;
    }
    lwork = (int)query;
    work = malloc((size_t)lwork * sizeof(double));
    if (!work)
        goto fail;
    la->dsygvx(&itype, &jobz, &range, &uplo, &n, k, &lda, m, &lda, &vl, &vu, &il, &iu, &abstol,
               &found, wall, z, &ldz, work, &lwork, iwork, ifail, &info);
    if (info > 0 && info <= n)
        *bad_mode = ifail[0];
    for (int i = 0; info == 0 && i < n_modes; ++i)
        w[i] = wall[i];
    status = info == 0 && found != n_modes ? MS_EIG_SHORT : info;
fail:
    free(work);
    free(wall);
    free(iwork);
    free(ifail);
    return status;
}

/* ---- compensated products for eigenpair refinement --------------------------------------- */

/* Dekker's exact product p + e = a b (53-bit doubles, no FMA: the build compiles ISO C with
 * floating-point contraction off) from the halves of a and b (split), and Knuth's exact sum
 * s + e = a + b. */
static void split(double a, double *hi, double *lo)
{
    double c = 134217729.0 * a; /* 2^27 + 1 */
    *hi = c - (c - a);
    *lo = a - *hi;
}

static void two_prod_split(double a, double ah, double al, double b, double bh, double bl,
                           double *p, double *e)
{
    double x = a * b;
    *p = x;
    *e = ((ah * bh - x) + ah * bl + al * bh) + al * bl;
}

static void two_prod(double a, double b, double *p, double *e)
{
    double ah, al, bh, bl;
    split(a, &ah, &al);
    split(b, &bh, &bl);
    two_prod_split(a, ah, al, b, bh, bl, p, e);
}

static void two_sum(double a, double b, double *s, double *e)
{
    double x = a + b, z = x - a;
    *s = x;
    *e = (a - (x - z)) + (b - z);
}

/* hi[i] + lo[i] += p + e, carrying the rounding error of the sum in lo. */
static void add_dd(double *hi, double *lo, double p, double e)
{
    double s, t;
    two_sum(*hi, p, &s, &t);
    *hi = s;
    *lo += t + e;
}

/* y = A x as hi + lo, A symmetric in lower band storage: every product exact, the sums
 * carried with their errors (Ogita, Rump and Oishi's Dot2, in column order); zero entries
 * are skipped (exact: x is finite).  xs: 2 n work (the halves of x). */
static void band_symv_dd(int n, int kd, const double *ab, const double *x, double *xs, double *hi,
                         double *lo)
{
    int ldab = kd + 1;
    for (int i = 0; i < n; ++i) {
        hi[i] = lo[i] = 0.0;
        split(x[i], xs + i, xs + n + i);
    }
    const double *xh = xs, *xl = xs + n;
    for (int j = 0; j < n; ++j) {
        const double *col = ab + (size_t)j * (size_t)ldab;
        int m = kd < n - 1 - j ? kd : n - 1 - j;
        double p, e, ah, al;
        split(col[0], &ah, &al);
        two_prod_split(col[0], ah, al, x[j], xh[j], xl[j], &p, &e);
        add_dd(hi + j, lo + j, p, e);
        for (int d = 1; d <= m; ++d) {
            if (col[d] == 0.0)
                continue; /* 70-85 % of the band is zero (the DOF groups do not couple) */
            split(col[d], &ah, &al);
            /* A[j + d, j] x[j] into row j + d, A[j, j + d] x[j + d] into row j */
            two_prod_split(col[d], ah, al, x[j], xh[j], xl[j], &p, &e);
            add_dd(hi + j + d, lo + j + d, p, e);
            two_prod_split(col[d], ah, al, x[j + d], xh[j + d], xl[j + d], &p, &e);
            add_dd(hi + j, lo + j, p, e);
        }
    }
}

/* x^T (hi + lo) as a pair (*sh + *sl), compensated. */
static void dot_dd(int n, const double *x, const double *hi, const double *lo, double *sh,
                   double *sl)
{
    double s = 0.0, c = 0.0;
    for (int i = 0; i < n; ++i) {
        double p, e, t;
        two_prod(x[i], hi[i], &p, &e);
        two_sum(s, p, &s, &t);
        c += t + e + x[i] * lo[i];
    }
    two_sum(s, c, sh, sl);
}

int ms_rayleigh_dd(int n, int kd, const double *kb, const double *mb, const double *x, double *lam,
                   double *r)
{
    int status = MS_EIG_NOMEM;
    double *w = malloc((size_t)6 * (size_t)n * sizeof(double));
    if (!w)
        goto fail;
    double *kh = w, *kl = w + n, *mh = w + 2 * (size_t)n, *ml = w + 3 * (size_t)n;
    band_symv_dd(n, kd, kb, x, w + 4 * (size_t)n, kh, kl);
    band_symv_dd(n, kd, mb, x, w + 4 * (size_t)n, mh, ml);
    double nh, nl, dh, dl;
    dot_dd(n, x, kh, kl, &nh, &nl);
    dot_dd(n, x, mh, ml, &dh, &dl);
    /* (nh + nl) / (dh + dl) to first order in the low parts */
    double q = nh / dh, p, e;
    two_prod(q, dh, &p, &e);
    *lam = q + ((nh - p) - e + nl - q * dl) / dh;
    for (int i = 0; i < n; ++i) {
        double s, t;
        two_prod(*lam, mh[i], &p, &e);
        two_sum(kh[i], -p, &s, &t);
        r[i] = s + (t + kl[i] - e - *lam * ml[i]);
    }
    status = 0;
fail:
    free(w);
    return status;
}
