"""LAPACK failures and run blow-ups reach Python as named exceptions carrying the offending
pivot, mode or step — and the exceptions stay catchable as ArithmeticError / RuntimeError."""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip import _core


def _band_diagonal(diag, kd=2):
    """Lower band storage (n, kd + 1) of diag(diag): row i holds K[i, i], K[i+1, i], ..."""
    kb = np.zeros((len(diag), kd + 1))
    kb[:, 0] = diag
    return kb


@pytest.mark.parametrize("bad", [0, 3, 6])
def test_band_solve_names_the_pivot(bad):
    diag = np.full(7, 2.0)
    diag[bad] = -1.0  # Cholesky of a diagonal matrix stops exactly at the first pivot <= 0
    with pytest.raises(ms.SingularMatrixError, match=rf"pivot {bad + 1} of 7") as info:
        _core.band_solve(_band_diagonal(diag), np.ones(7))
    assert info.value.matrix == "stiffness" and info.value.pivot == bad + 1
    assert isinstance(info.value, ArithmeticError)


@pytest.mark.parametrize("solver", ["dense", "banded"])
def test_eigensolver_names_the_mass_minor(solver):
    n, bad = 6, 4
    k = np.diag(np.arange(1.0, n + 1))
    m = np.eye(n)
    m[bad, bad] = 0.0  # the Cholesky factor of M stops at leading minor bad + 1

    def call():
        if solver == "dense":
            return _core.eig_dense(k, m, 2)
        return _core.eig_banded(_band_diagonal(np.diag(k), 1), _band_diagonal(np.diag(m), 1), 2)

    with pytest.raises(
        ms.SingularMatrixError, match="mass matrix is not positive definite"
    ) as info:
        call()
    assert info.value.matrix == "mass" and info.value.pivot == bad + 1


def test_a_beam_stiffness_with_a_dead_dof_names_pivot_one():
    # zeroing the first free DOF's row of the assembled K leaves a zero first pivot
    beam = ms.TrackBeam(
        spans=[30.0],
        section=ms.CompositeSection.reference(),
        connection=ms.Connection(1.3e9),
        elements_per_span=10,
    )
    kb = beam.Kb.copy()
    kb[0, 0] = 0.0  # remove the first free DOF's stiffness: pivot 1
    kb[0, 1:] = 0.0
    with pytest.raises(ms.SingularMatrixError) as info:
        _core.band_solve(kb, np.ones(beam.n_dof))
    assert info.value.pivot == 1


def test_runaway_error_is_exported_and_a_runtime_error():
    assert issubclass(ms.RunawayError, RuntimeError)
    assert issubclass(ms.SingularMatrixError, ArithmeticError)
    assert issubclass(ms.EigenproblemError, ArithmeticError)
    assert ms.RunawayError.__module__ == "monoslip._core"


def test_stepper_with_a_dof_without_stiffness_or_mass_names_the_effective_pivot():
    from monoslip.model.vehicle import Train
    from monoslip.verification.cases.harness import quarter_car, train_stepper

    beam = ms.TrackBeam(
        spans=[30.0],
        section=ms.CompositeSection.reference(),
        connection=ms.Connection(1.3e9),
        elements_per_span=6,
    )
    kb, mb = beam.Kb.copy(), beam.Mb.copy()
    bad = 5  # free DOF 5 gets no stiffness, mass or coupling: every effective matrix is
    for a in (kb, mb):  # singular there, and a banded Cholesky stops at pivot bad + 1
        a[bad, :] = 0.0
        for j in range(1, a.shape[1]):
            if bad - j >= 0:
                a[bad - j, j] = 0.0
    train = Train([quarter_car()])
    with pytest.raises(ms.SingularMatrixError, match="effective") as info:
        train_stepper(beam, train, 20.0, 1e-3, -5.0, Kb=kb, Mb=mb)
    assert info.value.matrix == "effective (coupled)"
    assert info.value.pivot == bad + 1


def test_an_eigenvalue_beyond_the_double_range_is_an_eigenproblem_error():
    # K = diag(-1e254, -1e254), M = diag(1e259, 1e-190): the lowest eigenvalue
    # -1e254 / 1e-190 = -1e444 is not representable, so the solver cannot deliver mode 1
    kb = np.array([[-1e254], [-1e254]])
    mb = np.array([[1e259], [1e-190]])
    with pytest.raises(ms.EigenproblemError, match="fewer than the 1 modes") as info:
        _core.eig_banded(kb, mb, 1)
    assert info.value.mode == 0
