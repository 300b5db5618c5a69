/* One table of LAPACK (and a few BLAS) entry points.  The module fills it at import from SciPy's
 * scipy.linalg.cython_lapack and cython_blas capsules, so the process uses a single LAPACK/BLAS
 * and the package builds without one.  Kernels receive the table as an argument; nothing
 * global. */
#ifndef MONOSLIP_LAPACK_H
#define MONOSLIP_LAPACK_H

typedef void (*ms_dpbtrf_fn)(char *uplo, int *n, int *kd, double *ab, int *ldab, int *info);
typedef void (*ms_dpbtrs_fn)(char *uplo, int *n, int *kd, int *nrhs, double *ab, int *ldab,
                             double *b, int *ldb, int *info);
typedef void (*ms_dsygvx_fn)(int *itype, char *jobz, char *range, char *uplo, int *n, double *a,
                             int *lda, double *b, int *ldb, double *vl, double *vu, int *il,
                             int *iu, double *abstol, int *m, double *w, double *z, int *ldz,
                             double *work, int *lwork, int *iwork, int *ifail, int *info);
typedef void (*ms_dsbgvx_fn)(char *jobz, char *range, char *uplo, int *n, int *ka, int *kb,
                             double *ab, int *ldab, double *bb, int *ldbb, double *q, int *ldq,
                             double *vl, double *vu, int *il, int *iu, double *abstol, int *m,
                             double *w, double *z, int *ldz, double *work, int *iwork, int *ifail,
                             int *info);
typedef void (*ms_dgetrf_fn)(int *m, int *n, double *a, int *lda, int *ipiv, int *info);
typedef void (*ms_dgetrs_fn)(char *trans, int *n, int *nrhs, double *a, int *lda, int *ipiv,
                             double *b, int *ldb, int *info);

typedef void (*ms_dtrtri_fn)(char *uplo, char *diag, int *n, double *a, int *lda, int *info);
typedef void (*ms_dgemv_fn)(char *trans, int *m, int *n, double *alpha, double *a, int *lda,
                            double *x, int *incx, double *beta, double *y, int *incy);

typedef void (*ms_dgemm_fn)(char *ta, char *tb, int *m, int *n, int *k, double *alpha, double *a,
                            int *lda, double *b, int *ldb, double *beta, double *c, int *ldc);

/* The table, once: X(name, library) for each routine, library lapack or blas (SciPy's
 * scipy.linalg.cython_<library> capsule), its function type ms_<name>_fn above.  The struct,
 * the module's lookup and _core._lapack_names are all generated from this list. */
#define MS_LAPACK_TABLE(X)                                                                         \
    X(dpbtrf, lapack)                                                                              \
    X(dpbtrs, lapack)                                                                              \
    X(dsygvx, lapack)                                                                              \
    X(dsbgvx, lapack)                                                                              \
    X(dgetrf, lapack)                                                                              \
    X(dgetrs, lapack)                                                                              \
    X(dtrtri, lapack)                                                                              \
    X(dgemv, blas)                                                                                 \
    X(dgemm, blas)

typedef struct {
#define MS_LAPACK_FIELD(name, library) ms_##name##_fn name;
    MS_LAPACK_TABLE(MS_LAPACK_FIELD)
#undef MS_LAPACK_FIELD
} ms_lapack;

#endif
