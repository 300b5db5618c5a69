#include "band.h"

#include <stdlib.h>
#include <string.h>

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

/* The blocks that hold the first n rows. */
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
