/* Generalised symmetric eigenproblems of the beam (lowest modes of K x = lambda M x), banded
 * and dense.  Pure C; LAPACK through the table (lapack.h). */
#ifndef MONOSLIP_EIGEN_H
#define MONOSLIP_EIGEN_H

#include "lapack.h"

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

/* Rayleigh quotient lam = x^T K x / x^T M x and residual r = K x - lam M x (n) of K, M
 * symmetric in lower band storage (ldab = kd + 1), with compensated products: as accurate as
 * twice the working precision (error ~ eps^2 |x|^T |K| |x|), where plain double loses
 * eps |x|^T |K| |x| to the cancellation of large stiffness entries in a smooth mode.  lam is
 * correctly rounded to within a few units; r is rounded once.  Returns 0 or MS_EIG_NOMEM. */
int ms_rayleigh_dd(int n, int kd, const double *kb, const double *mb, const double *x, double *lam,
                   double *r);

#endif
