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
