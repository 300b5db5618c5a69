"""Eigen-numerics of the band matrices of a beam: static condensation of massless DOFs,
K^-1 through the band Cholesky factor, shift-invert Lanczos and the refinement of an
eigenvalue to ~1e-16 relative (docs/theory.md §5).  What the modes mean (their kinds, the
beam's first vertical frequency) is :mod:`monoslip.model.beam`'s."""

from __future__ import annotations

import numpy as np

from .. import _core


def condensed_modes(K: np.ndarray, M: np.ndarray, massless: np.ndarray, n: int):
    """Modes with the massless DOFs condensed out: K_red = K_rr - K_rm K_mm^-1 K_mr."""
    import scipy.linalg as sla

    r, m = ~massless, massless
    Krm = K[np.ix_(r, m)]
    Kmm_inv_Kmr = sla.solve(K[np.ix_(m, m)], Krm.T, assume_a="pos")
    Kred = K[np.ix_(r, r)] - Krm @ Kmm_inv_Kmr
    Kred = np.ascontiguousarray(0.5 * (Kred + Kred.T))
    n = min(n, int(np.count_nonzero(r)))
    lam, zr = _core.eig_dense(Kred, np.ascontiguousarray(M[np.ix_(r, r)]), n)
    shapes = np.zeros((n, K.shape[0]))
    shapes[:, r] = zr
    shapes[:, m] = -(Kmm_inv_Kmr @ zr.T).T
    return lam, shapes


def stiffness_inverse(Kb: np.ndarray):
    """K^-1 as a LinearOperator through the band Cholesky factor of K (band storage)."""
    import scipy.sparse.linalg as spla
    from scipy.linalg import lapack

    factor, info = lapack.dpbtrf(np.asfortranarray(Kb.T), lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(
            f"stiffness matrix not positive definite (dpbtrf info "
            f"{info}): a rigid-body motion is not held"
        )

    def solve(x):
        return lapack.dpbtrs(factor, x, lower=1)[0]

    return spla.LinearOperator((Kb.shape[0],) * 2, dtype=np.float64, matvec=solve)


def lanczos_lowest(K_inv, M, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n`` eigenpairs of K x = lam M x (K positive definite, given by ``K_inv`` from
    :func:`stiffness_inverse`; M sparse, positive semi-definite) by shift-invert Lanczos at
    shift 0: ARPACK iterates with K^-1 M, each step one band Cholesky solve.  The start
    vector is fixed (seeded), so every run gives the same result; tol=0 asks for machine
    precision.  Shapes are M-normalised, sorted by eigenvalue, largest component positive."""
    import scipy.sparse.linalg as spla

    n_dof = K_inv.shape[0]
    v0 = np.random.default_rng(20240601).standard_normal(n_dof)
    lam, vec = spla.eigsh(K_inv, k=n, M=M, sigma=0.0, which="LM", OPinv=K_inv, v0=v0, tol=0.0)
    order = np.argsort(lam)
    lam, shapes = lam[order], vec[:, order].T
    shapes /= np.sqrt(np.einsum("mi,im->m", shapes, M @ shapes.T))[:, None]
    big = np.argmax(np.abs(shapes), axis=1)
    shapes *= np.sign(shapes[np.arange(n), big])[:, None]
    return lam, np.ascontiguousarray(shapes)


REFINE_STEPS = 4  # iterative-refinement steps of refined_eigenvalue, at most


def refined_eigenvalue(Kb, Mb, M, K_inv, x: np.ndarray, lower: np.ndarray) -> float:
    """Eigenvalue [1/s^2] of the pair (lam, x) of K x = lam M x, refined to ~1e-16 relative.

    A float64 eigensolver places lam to eps |x|^T |K| |x| / x^T K x or worse (the large
    stiffness entries of the layers and the connection cancel in a smooth mode: ~1e-10 for
    Lanczos, ~1e-9 for dsygvx on the default beam).  Here the Rayleigh quotient and the
    residual r = K x - lam M x are formed with compensated products (``_core.rayleigh_dd``,
    error ~ eps^2 |x|^T |K| |x|), and one step of iterative refinement x <- x - K^-1 r (the
    double Cholesky factor of K suffices: the correction is small, so its own relative
    error does not matter) with ``lower`` projected out M-orthogonally (the modes below, whose
    components K^-1 M would amplify) precedes the next Rayleigh quotient, whose error is
    second order in the error of x; steps repeat (at most ``REFINE_STEPS``) until the
    quotient moves by <= 4 eps (one step on the beams measured: the solvers' vectors are
    already good to second order; a poor start, such as dsygvx's on a viaduct on soft
    bearings, 2e-7 off, takes two).

    Parameters
    ----------
    Kb, Mb : ndarray
        Stiffness [N/m] and mass [kg] in lower band storage (n_dof, kd + 1).
    M : sparse matrix
        The mass, from :func:`~monoslip.model.band.band_to_sparse` [kg].
    K_inv : LinearOperator
        K^-1 from :func:`stiffness_inverse` [m/N].
    x : ndarray
        Approximate eigenvector (n_dof,) [m or rad].
    lower : ndarray
        M-orthonormal approximate eigenvectors of the modes below, (j, n_dof) [m or rad].
    """
    lam, r = _core.rayleigh_dd(Kb, Mb, np.ascontiguousarray(x))
    for _ in range(REFINE_STEPS):
        x = x - K_inv.matvec(r)
        if len(lower):
            x = x - lower.T @ (lower @ (M @ x))
        prev, (lam, r) = lam, _core.rayleigh_dd(Kb, Mb, np.ascontiguousarray(x))
        if abs(lam - prev) <= 4 * np.finfo(float).eps * abs(lam):
            break
    return lam
