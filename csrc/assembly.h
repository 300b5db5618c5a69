/* Assembly of element matrices into LAPACK symmetric band storage, and the banded and dense
 * linear algebra the beam needs (static solves, eigenproblems).  Pure C. */
#ifndef MONOSLIP_ASSEMBLY_H
#define MONOSLIP_ASSEMBLY_H

#include <stdint.h>

#include "element.h"
#include "lapack.h"

/* Lower band storage, column-major, ldab = kd + 1: A(i, j) (i >= j) at ab[(i - j) + j * ldab].
 * dofmap is n_elem x MS_ELEM_NDOF row-major: global free index of each local DOF, or -1 if the DOF
 * is held by a support. */

/* Half-bandwidth of the assembled matrices; -1 if an index is outside [-1, n_free). */
int64_t ms_band_kd(int64_t n_elem, const int64_t *dofmap, int64_t n_free);

/* Adds every element's K and M into Kb and Mb (both zeroed by the caller). */
void ms_assemble_banded(const ms_section *s, int64_t n_elem, const double *lengths,
                        const int64_t *dofmap, int inertia, int64_t kd, double *Kb, double *Mb);

/* Solve A X = B with A symmetric positive definite in band storage.  ab is overwritten by its
 * Cholesky factor, b (n x nrhs, column-major) by X.  Returns LAPACK's info (> 0: the leading
 * minor of that order is not positive definite). */
int ms_band_solve(const ms_lapack *la, int n, int kd, double *ab, int nrhs, double *b);

/* The two halves of ms_band_solve, for a factor reused at every time step. */
int ms_band_factor(const ms_lapack *la, int n, int kd, double *ab);
int ms_band_factored_solve(const ms_lapack *la, int n, int kd, const double *ab, int nrhs,
                           double *b);

/* y = A x for A symmetric in lower band storage. */
void ms_band_symv(int64_t n, int64_t kd, const double *ab, const double *x, double *y);

/* A band matrix cut into dense blocks of kd x kd: block-bidiagonal for a Cholesky factor,
 * block-tridiagonal (symmetric) for K or M.  Its solves and products are a few level-2 BLAS
 * calls per block instead of dtbsv/dsbmv's level-1 call per column, which dominate for
 * half-bandwidths of a few tens (measured 4x fewer instructions at kd = 31). */
typedef struct {
    int n, bs, nblk;
    double *diag; /* nblk blocks bs x bs, column-major, ld = bs */
    double *sub;  /* nblk - 1 blocks: rows of block k + 1 by columns of block k */
    double *work; /* bs */
} ms_block_band;

/* From lower band storage; symmetric fills both triangles of the diagonal blocks (for
 * products), otherwise only the lower (a Cholesky factor).  Returns 0 or -1 (memory). */
int ms_block_band_init(ms_block_band *bb, int n, int kd, const double *ab, int symmetric);
void ms_block_band_free(ms_block_band *bb);
/* Replace the factor's diagonal blocks by their inverses (LAPACK dtrtri), so that each block
 * step of ms_block_band_cholsolve is a dense product: one call whose inner loop runs the
 * whole block, where dtrsv works column by column.  Returns LAPACK's info. */
int ms_block_band_invert_diagonal(const ms_lapack *la, ms_block_band *L);
/* x <- (L L^T)^-1 x with L the factor in bb, diagonal blocks inverted. */
void ms_block_band_cholsolve(const ms_lapack *la, const ms_block_band *L, double *x);
/* y <- y + alpha A x for symmetric A in bb. */
void ms_block_band_symv(const ms_lapack *la, const ms_block_band *A, double alpha, const double *x,
                        double *y);

/* Failures of ms_eig_banded / ms_eig_dense besides LAPACK's own info. */
enum { MS_EIG_NOMEM = -1, MS_EIG_SHORT = -2 /* fewer eigenpairs found than asked for */ };

/* Lowest n_modes eigenpairs of K x = lambda M x.  Banded: kb, mb overwritten; dense: k, m
 * (n x n column-major) overwritten.  w (n_modes) ascending, z (n x n_modes column-major)
 * M-orthonormal.  Returns 0, MS_EIG_NOMEM, MS_EIG_SHORT, or LAPACK's info: 1..n means
 * eigenvectors failed to converge (*bad_mode = the first such mode, 1-based), > n means M is
 * not positive definite (leading minor info - n). */
int ms_eig_banded(const ms_lapack *la, int n, int kd, double *kb, double *mb, int n_modes,
                  double *w, double *z, int *bad_mode);
int ms_eig_dense(const ms_lapack *la, int n, double *k, double *m, int n_modes, double *w,
                 double *z, int *bad_mode);

#endif
