#include "assembly.h"

#include <stdlib.h>
#include <string.h>

int64_t ms_band_kd(int64_t n_elem, const int64_t *dofmap, int64_t n_free)
{
    int64_t kd = 0;
    for (int64_t e = 0; e < n_elem; ++e) {
        const int64_t *map = dofmap + e * MS_ELEM_NDOF;
        int64_t lo = n_free, hi = -1;
        for (int a = 0; a < MS_ELEM_NDOF; ++a) {
            if (map[a] < -1 || map[a] >= n_free)
                return -1;
            if (map[a] < 0)
                continue;
            lo = map[a] < lo ? map[a] : lo;
            hi = map[a] > hi ? map[a] : hi;
        }
        if (hi >= 0 && hi - lo > kd)
            kd = hi - lo;
    }
    return kd;
}

void ms_assemble_banded(const ms_section *s, int64_t n_elem, const double *lengths,
                        const int64_t *dofmap, int inertia, int64_t kd, double *Kb, double *Mb)
{
    double Ke[MS_ELEM_NDOF * MS_ELEM_NDOF], Me[MS_ELEM_NDOF * MS_ELEM_NDOF];
    const int64_t ldab = kd + 1;
    for (int64_t e = 0; e < n_elem; ++e) {
        const int64_t *map = dofmap + e * MS_ELEM_NDOF;
        ms_element_matrices(s, lengths[e], inertia, Ke, Me);
        for (int a = 0; a < MS_ELEM_NDOF; ++a) {
            const int64_t i = map[a];
            if (i < 0)
                continue;
            for (int b = 0; b < MS_ELEM_NDOF; ++b) {
                const int64_t j = map[b];
                if (j < 0 || j > i)
                    continue;
                Kb[(i - j) + j * ldab] += Ke[a * MS_ELEM_NDOF + b];
                Mb[(i - j) + j * ldab] += Me[a * MS_ELEM_NDOF + b];
            }
        }
    }
}

int ms_band_solve(const ms_lapack *la, int n, int kd, double *ab, int nrhs, double *b)
{
    int info = ms_band_factor(la, n, kd, ab);
    return info ? info : ms_band_factored_solve(la, n, kd, ab, nrhs, b);
}

int ms_band_factor(const ms_lapack *la, int n, int kd, double *ab)
{
    char uplo = 'L';
    int ldab = kd + 1, info = 0;
    la->dpbtrf(&uplo, &n, &kd, ab, &ldab, &info);
    return info;
}

int ms_band_factored_solve(const ms_lapack *la, int n, int kd, const double *ab, int nrhs,
                           double *b)
{
    char uplo = 'L';
    int ldab = kd + 1, ldb = n, info = 0;
    /* dpbtrs does not write ab; its prototype is not const-qualified */
    la->dpbtrs(&uplo, &n, &kd, &nrhs, (double *)ab, &ldab, b, &ldb, &info);
    return info;
}

void ms_band_symv(int64_t n, int64_t kd, const double *ab, const double *x, double *y)
{
    const int64_t ldab = kd + 1;
    for (int64_t i = 0; i < n; ++i)
        y[i] = 0.0;
    for (int64_t j = 0; j < n; ++j) {
        const double *col = ab + j * ldab;
        const int64_t last = j + kd < n - 1 ? j + kd : n - 1;
        double acc = col[0] * x[j];
        const double xj = x[j];
        for (int64_t i = j + 1; i <= last; ++i) {
            const double a = col[i - j];
            y[i] += a * xj;
            acc += a * x[i];
        }
        y[j] += acc;
    }
}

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

static int block_rows(const ms_block_band *bb, int k)
{
    const int left = bb->n - k * bb->bs;
    return left < bb->bs ? left : bb->bs;
}

int ms_block_band_init(ms_block_band *bb, int n, int kd, const double *ab, int symmetric)
{
    const int bs = kd > 0 ? kd : 1, nblk = (n + bs - 1) / bs, ldab = kd + 1;
    const size_t blk = (size_t)bs * (size_t)bs;
    memset(bb, 0, sizeof(*bb));
    bb->n = n;
    bb->bs = bs;
    bb->nblk = nblk;
    bb->diag = calloc((size_t)nblk * blk, sizeof(double));
    bb->sub = calloc((size_t)(nblk > 1 ? nblk - 1 : 1) * blk, sizeof(double));
    bb->work = calloc((size_t)bs, sizeof(double));
    if (!bb->diag || !bb->sub || !bb->work) {
        ms_block_band_free(bb);
        return -1;
    }
    for (int j = 0; j < n; ++j) {
        const int last = j + kd < n - 1 ? j + kd : n - 1;
        for (int i = j; i <= last; ++i) {
            const double a = ab[(size_t)(i - j) + (size_t)j * ldab];
            const int bi = i / bs, bj = j / bs, r = i - bi * bs, c = j - bj * bs;
            if (bi == bj) {
                bb->diag[bi * blk + (size_t)c * bs + r] = a;
                if (symmetric)
                    bb->diag[bi * blk + (size_t)r * bs + c] = a;
            } else { /* bi == bj + 1 because i - j <= kd = bs */
                bb->sub[bj * blk + (size_t)c * bs + r] = a;
            }
        }
    }
    return 0;
}

void ms_block_band_free(ms_block_band *bb)
{
    free(bb->diag);
    free(bb->sub);
    free(bb->work);
    bb->diag = bb->sub = bb->work = NULL;
}

int ms_block_band_invert_diagonal(const ms_lapack *la, ms_block_band *L)
{
    char lo = 'L', nonunit = 'N';
    int bs = L->bs, info = 0;
    const size_t blk = (size_t)bs * (size_t)bs;
    for (int k = 0; k < L->nblk && !info; ++k) {
        int m = block_rows(L, k);
        la->dtrtri(&lo, &nonunit, &m, L->diag + k * blk, &bs, &info);
    }
    return info;
}

void ms_block_band_cholsolve(const ms_lapack *la, const ms_block_band *L, double *x)
{
    ms_block_band_cholsolve_part(la, L, x, L->n);
}

/* The blocks that hold the first n rows (at least one block when n > 0). */
static int leading_blocks(const ms_block_band *b, int n)
{
    const int k = (n + b->bs - 1) / b->bs;
    return k < b->nblk ? k : b->nblk;
}

void ms_block_band_cholsolve_part(const ms_lapack *la, const ms_block_band *L, double *x, int n)
{
    char no = 'N', tr = 'T';
    int bs = L->bs, inc = 1;
    double one = 1.0, minus = -1.0, zero = 0.0;
    const size_t blk = (size_t)bs * (size_t)bs;
    double *w = L->work;
    const int nblk = leading_blocks(L, n);
    for (int k = 0; k < nblk; ++k) { /* L y = b */
        int m = block_rows(L, k);
        double *xk = x + (size_t)k * bs;
        if (k > 0) {
            int mc = bs;
            la->dgemv(&no, &m, &mc, &minus, L->sub + (k - 1) * blk, &bs, xk - bs, &inc, &one, xk,
                      &inc);
        }
        la->dgemv(&no, &m, &m, &one, L->diag + k * blk, &bs, xk, &inc, &zero, w, &inc);
        memcpy(xk, w, (size_t)m * sizeof(double));
    }
    for (int k = nblk - 1; k >= 0; --k) { /* L^T x = y */
        int m = block_rows(L, k);
        double *xk = x + (size_t)k * bs;
        if (k < nblk - 1) {
            int mr = block_rows(L, k + 1), mc = bs;
            la->dgemv(&tr, &mr, &mc, &minus, L->sub + k * blk, &bs, xk + bs, &inc, &one, xk, &inc);
        }
        la->dgemv(&tr, &m, &m, &one, L->diag + k * blk, &bs, xk, &inc, &zero, w, &inc);
        memcpy(xk, w, (size_t)m * sizeof(double));
    }
}

void ms_block_band_symv(const ms_lapack *la, const ms_block_band *A, double alpha, const double *x,
                        double *y)
{
    ms_block_band_symv_part(la, A, alpha, x, y, A->n);
}

void ms_block_band_symv_part(const ms_lapack *la, const ms_block_band *A, double alpha,
                             const double *x, double *y, int n)
{
    char no = 'N', tr = 'T';
    int bs = A->bs, inc = 1;
    double one = 1.0;
    const size_t blk = (size_t)bs * (size_t)bs;
    const int nblk = leading_blocks(A, n);
    for (int k = 0; k < nblk; ++k) {
        int m = block_rows(A, k);
        const double *xk = x + (size_t)k * bs;
        double *yk = y + (size_t)k * bs;
        la->dgemv(&no, &m, &m, &alpha, A->diag + k * blk, &bs, (double *)xk, &inc, &one, yk, &inc);
        if (k + 1 < nblk) {
            int mr = block_rows(A, k + 1), mc = bs;
            /* y_{k+1} += S_k x_k, y_k += S_k^T x_{k+1} */
            la->dgemv(&no, &mr, &mc, &alpha, A->sub + k * blk, &bs, (double *)xk, &inc, &one,
                      yk + bs, &inc);
            la->dgemv(&tr, &mr, &mc, &alpha, A->sub + k * blk, &bs, (double *)(xk + bs), &inc, &one,
                      yk, &inc);
        }
    }
}
