"""Symmetric matrices in LAPACK lower band storage ab[j, d] = A[j + d, j] (the layout of
the beam's K and M, ``TrackBeam.Kb`` / ``TrackBeam.Mb``) as SciPy sparse or dense
matrices."""

from __future__ import annotations

import numpy as np


def band_to_sparse(ab: np.ndarray):
    """scipy.sparse CSR symmetric matrix from lower band storage ab[j, d] = A[j + d, j]."""
    import scipy.sparse as sp

    n, kd1 = ab.shape
    diags = [ab[: n - d, d] for d in range(kd1)]
    lower = sp.diags(diags, [-d for d in range(kd1)], shape=(n, n), format="csr")
    return (lower + sp.diags(diags[1:], list(range(1, kd1)), shape=(n, n), format="csr")).tocsr()


def band_to_dense(ab: np.ndarray) -> np.ndarray:
    """Dense symmetric matrix from lower band storage ab[j, d] = A[j + d, j]."""
    n, kd1 = ab.shape
    A = np.zeros((n, n))
    for d in range(kd1):
        idx = np.arange(n - d)
        A[idx + d, idx] = ab[: n - d, d]
        if d:
            A[idx, idx + d] = ab[: n - d, d]
    return A
