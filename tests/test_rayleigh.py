"""Rayleigh damping: the modal damping ratio of the assembled pencil at every anchor choice,
and the refined first frequency against a 40-digit oracle and between eigensolvers."""

from __future__ import annotations

import math
import os
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
import scipy.linalg as sla

import monoslip as ms
from monoslip import _core
from monoslip.model.beam import rayleigh_pair

ZETA = 0.02


def modal_ratios(beam: ms.TrackBeam, n: int = 16):
    """(omega [rad/s], zeta [-], vertical share [-]) of the lowest n modes of the assembled
    dense (K, M, C), from scipy's eigh (an eigensolver the package does not use):
    zeta_i = phi_i^T C phi_i / (2 omega_i) with phi_i M-normalised.  The vertical share is the
    kinetic energy in the vertical DOFs (v, theta_x)."""
    M, K, C = beam.matrices()
    lam, phi = sla.eigh(K, M, subset_by_index=[0, n - 1])
    omega = np.sqrt(lam)
    zeta = np.einsum("im,ij,jm->m", phi, C, phi) / (2 * omega)
    vert = np.where(beam._dof_group == 0, phi.T, 0.0)
    share = np.einsum("mi,ij,mj->m", vert, M, vert)  # phi^T M phi = 1
    return omega, zeta, share


def first_vertical(omega, share):
    return int(np.nonzero(share > 0.5)[0][0])


# Bound 1e-6 relative: the ratios here use scipy's dense eigh, unrefined, which places omega_1
# to ~1e-9 relative (eps |x|^T |K| |x| / x^T K x and worse for this pencil: the large layer
# and connection stiffness entries cancel in a smooth mode), and zeta(omega) moves by less
# than its slope times that.  The package's f1 itself is refined to ~1e-16 (tests below).
@pytest.mark.parametrize("where", ["above", "below", "equal", "second_vertical"])
@pytest.mark.parametrize("zeta", [ZETA, 0.05])
def test_mode1_and_second_anchor_have_the_requested_ratio(where, zeta):
    base = ms.TrackBeam(damping_ratio=zeta)
    omega, _, share = modal_ratios(base)
    i1 = first_vertical(omega, share)
    f1 = base.first_vertical_frequency()
    anchor = {
        "above": 20.0,
        "below": 1.0,
        "equal": f1,
        "second_vertical": omega[np.nonzero(share > 0.5)[0][1]] / (2 * np.pi),
    }[where]
    beam = ms.TrackBeam(damping_ratio=zeta, damping_frequency=anchor)
    omega, ratio, share = modal_ratios(beam)
    assert ratio[i1] == pytest.approx(zeta, rel=1e-6)
    a0, a1 = beam.rayleigh_coefficients()
    if where == "equal":
        # mass-proportional at zeta: a0 = 2 zeta omega_1, a1 = 0, so zeta_i omega_i = a0 / 2
        assert a1 == 0.0
        assert np.allclose(ratio * omega, zeta * omega[i1], rtol=1e-6)
    elif where == "second_vertical":
        i2 = np.nonzero(share > 0.5)[0][1]
        assert ratio[i2] == pytest.approx(zeta, rel=1e-6)
    # the second anchor itself, also when it is not a mode: zeta(w2) = a0/(2 w2) + a1 w2/2
    w2 = 2 * np.pi * anchor
    assert a0 / (2 * w2) + a1 * w2 / 2 == pytest.approx(zeta, rel=1e-12)


def test_anchor_next_to_f1_is_continuous_in_mode1():
    # f2 = f1 (1 + 1e-6) is the two-point formula, f2 = f1 the mass-proportional one: both
    # give mode 1 the requested ratio (the bug gave it half).
    f1 = ms.TrackBeam().first_vertical_frequency()
    for f2 in (f1, f1 * (1 + 1e-6)):
        beam = ms.TrackBeam(damping_ratio=ZETA, damping_frequency=f2)
        omega, ratio, share = modal_ratios(beam)
        assert ratio[first_vertical(omega, share)] == pytest.approx(ZETA, rel=1e-6)


def test_rayleigh_pair_closed_form():
    # zeta(w) = a0/(2w) + a1 w/2 at both anchors, in either order; exact zero damping
    for w1, w2 in ((10.0, 100.0), (100.0, 10.0)):
        a0, a1 = rayleigh_pair(0.03, w1, w2)
        for w in (w1, w2):
            assert a0 / (2 * w) + a1 * w / 2 == pytest.approx(0.03, rel=1e-14)
    assert rayleigh_pair(0.03, 10.0, 10.0) == (0.6, 0.0)
    assert ms.TrackBeam(damping_ratio=0.0).rayleigh_coefficients() == (0.0, 0.0)


def _inertia_det(Kb, Mb, sigma):
    """(number of negative pivots, determinant) of K - sigma M by LDL^T in mp arithmetic on
    the band storage (no pivoting; at 40 digits the growth of an indefinite factorisation
    leaves 20+ digits to spare).  The count is the number of eigenvalues below sigma
    (Sylvester's law of inertia)."""
    n, kd1 = Kb.shape
    A = [
        [mp.mpf(float(Kb[i, d])) - sigma * mp.mpf(float(Mb[i, d])) for d in range(kd1)]
        for i in range(n)
    ]
    neg, det = 0, mp.mpf(1)
    for j in range(n):
        col = A[j]
        neg += col[0] < 0
        det *= col[0]
        m = min(kd1 - 1, n - 1 - j)
        for b in range(1, m + 1):
            if col[b]:
                f = col[b] / col[0]
                below = A[j + b]
                for a in range(b, m + 1):
                    below[a - b] -= f * col[a]
    return neg, det


def mp_eigenvalue(beam: ms.TrackBeam, estimate: float, rel: float = 1e-6, dps: int = 40):
    """The eigenvalue of the stored pencil (K, M) [1/s^2] in [estimate (1 - rel),
    estimate (1 + rel)], to ``dps - 8`` digits, and its index: the inertia counts at the two
    ends certify that exactly one eigenvalue lies between them, then the Illinois variant of
    regula falsi on det(K - sigma M) closes in on it (each step one mp LDL^T)."""
    with mp.workdps(dps):
        lo, hi = mp.mpf(estimate) * (1 - mp.mpf(rel)), mp.mpf(estimate) * (1 + mp.mpf(rel))
        (n_lo, f_lo), (n_hi, f_hi) = (_inertia_det(beam.Kb, beam.Mb, s) for s in (lo, hi))
        assert n_hi - n_lo == 1, (n_lo, n_hi)
        side, tol = 0, mp.mpf(10) ** (8 - dps)
        for _ in range(100):
            if hi - lo <= tol * hi:
                return (lo + hi) / 2, n_lo
            c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            n_c, f_c = _inertia_det(beam.Kb, beam.Mb, c)
            if n_c == n_lo:
                lo, f_lo = c, f_c
                f_hi = f_hi / 2 if side == -1 else f_hi
                side = -1
            else:
                hi, f_hi = c, f_c
                f_lo = f_lo / 2 if side == 1 else f_lo
                side = 1
        raise AssertionError("regula falsi did not converge")


# Refined f1 against the 40-digit eigenvalue of the same stored (K, M), on beams small enough
# for mp arithmetic (51-99 DOFs, ~1 s each): the default connection, a stiff one (1e11 N/m^2,
# the worst cancellation), massless axial DOFs (M singular), two continuous spans (the
# vertical mode third) and a span on soft bearings (a poor dense start vector).  Bound 1e-12 relative, the claim of issue 15 for the damping
# coefficients; the refinement leaves ~eps^2 |x|^T |K| |x| / x^T K x (< 1e-20) plus the
# final rounding of lam and of sqrt (a few 1e-16), measured <= 6.7e-17 here; on these small
# beams the unrefined Lanczos f1 is off by 5e-17 .. 9e-13 and dsygvx by 2e-11 .. 9e-9.
def soft_viaduct():
    """A span on soft vertical bearings (1e5 N/m), the vertical mode a bounce at 0.36 Hz:
    dsygvx's vector is poor there (its f1 2e-7 off), and the refinement takes two steps."""
    from monoslip.model.substructure import Bearing, Viaduct

    return Viaduct(
        spans=(30.0,),
        connection=ms.Connection(1e9, lines=1),
        elements_per_span=4,
        axial_inertia=False,
        bearings=(Bearing(vertical=1e5, longitudinal=math.inf), Bearing(vertical=1e5)),
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda: ms.TrackBeam(elements_per_span=4),
        lambda: ms.TrackBeam(elements_per_span=4, connection=ms.Connection(1e11, lines=1)),
        lambda: ms.TrackBeam(elements_per_span=3, axial_inertia=False),
        lambda: ms.TrackBeam(elements_per_span=2, spans=[30.0, 30.0], continuous=True),
        soft_viaduct,
    ],
    ids=["default", "stiff connection", "no axial inertia", "two continuous", "soft bearings"],
)
def test_refined_first_frequency_matches_mp_oracle(make):
    beam = make()
    m = beam.modes(8, method="dense")
    j = m.kind.index("vertical bending")
    lam, index = mp_eigenvalue(beam, (2 * np.pi * m.frequencies[j]) ** 2)
    assert index == j  # the same mode, counted from below by the oracle
    with mp.workdps(40):
        f_ref = mp.sqrt(lam) / (2 * mp.pi)
        for method in ("lanczos", "dense"):
            f = beam.first_vertical_frequency(method=method)
            assert abs(float((mp.mpf(f) - f_ref) / f_ref)) < 1e-12, method


# The same on the full-size beams (723-1440 DOFs, 8-40 s each in mp), where the solvers'
# own error shows: measured <= 1.4e-16 refined, against 5.8e-11 .. 1.8e-10 for the unrefined
# Lanczos f1 and 6.6e-9 .. 2.3e-8 for dsygvx.  Opt-in, MONOSLIP_LONG_REPROS=1 (4.3 min on a
# loaded machine, 35 s of it the default beam); what always runs on these
# beams is the bit-for-bit agreement of refined Lanczos and refined dense below, which the
# unrefined solvers miss by 1e-8.
_LONG = pytest.mark.skipif(
    not os.environ.get("MONOSLIP_LONG_REPROS"),
    reason="full-size mp oracle (minutes): set MONOSLIP_LONG_REPROS=1",
)


@pytest.mark.parametrize(
    "kw",
    [
        pytest.param({}, marks=_LONG),
        pytest.param({"connection": ms.Connection(1e11, lines=1)}, marks=_LONG),
        pytest.param({"connection": ms.Connection(1e5)}, marks=_LONG),
        pytest.param({"axial_inertia": False}, marks=_LONG),
        pytest.param({"spans": [30.0, 30.0], "continuous": True}, marks=_LONG),
    ],
)
def test_refined_first_frequency_matches_mp_oracle_full_size(kw):
    test_refined_first_frequency_matches_mp_oracle(lambda: ms.TrackBeam(**kw))


def test_rayleigh_dd_keeps_what_float64_cancels():
    # K = big [[1, -1], [-1, 1]] + I, x = (1, 1 + h): x^T K x = big h^2 + x1^2 + x2^2, where
    # float64 loses the small terms to the cancellation of the big entries.  Oracle: the
    # same quotient and residual in exact rationals (fractions.Fraction of the stored doubles).
    big, h = 2.0**40, 2.0**-20
    Kb = np.array([[big + 1.0, -big], [big + 1.0, 0.0]])
    Mb = np.array([[1.0, 0.0], [1.0, 0.0]])
    x = np.array([1.0, 1.0 + h])
    K = [[Fraction(big + 1.0), Fraction(-big)], [Fraction(-big), Fraction(big + 1.0)]]
    X = [Fraction(v) for v in x]
    KX = [sum(K[i][j] * X[j] for j in range(2)) for i in range(2)]
    lam_exact = sum(a * b for a, b in zip(X, KX)) / sum(v * v for v in X)
    lam, r = _core.rayleigh_dd(Kb, Mb, x)
    assert abs(Fraction(lam) / lam_exact - 1) < 4 * 2.0**-53
    r_exact = [float(KX[i] - Fraction(lam) * X[i]) for i in range(2)]
    assert np.allclose(r, r_exact, rtol=1e-15, atol=0.0)
    Kd = np.array([[big + 1.0, -big], [-big, big + 1.0]])
    plain = x @ (Kd @ x) / (x @ x)
    assert abs(plain / float(lam_exact) - 1) > 1e-9  # what the compensated products replace


# Refined Lanczos against refined dense dsygvx and dsbgvx on the default-size beams: the two
# start from different vectors (the dense ones carry ~1e-9 error on lam) and end on the same
# Rayleigh quotient, measured equal to the last bit on all six.  Bound 1e-12 (issue 15), with
# margin for the final rounding on other machines and BLAS kernels: the refined f1 came out
# bit for bit the same under OPENBLAS_CORETYPE Haswell (= Zen), Sandybridge, Nehalem and
# Prescott (Katmai kernels), where the unrefined Lanczos f1 spreads by 2.5e-11 and dsygvx's by
# 3.7e-8 (SkylakeX needs AVX-512, absent on the machine measured).  modes() itself is not
# refined: its frequencies keep the solvers' own ~1e-9, bound 1e-7.
@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"spans": [30.0, 25.0, 30.0]},
        {"spans": [30.0, 30.0], "continuous": True},
        {"axial_inertia": False},
        {"connection": ms.Connection(1e5)},
        {"connection": ms.Connection(1e11, lines=1)},
    ],
)
def test_lanczos_first_frequency_matches_dense(kw):
    beam = ms.TrackBeam(**kw)
    f_lanczos = beam.first_vertical_frequency(method="lanczos")
    f_dense = beam.first_vertical_frequency(method="dense")
    assert f_lanczos == pytest.approx(f_dense, rel=1e-12)
    if len(beam.spans) == 1:  # dsbgvx forms the full reduction matrix: 30 s on three spans
        assert f_lanczos == pytest.approx(beam.first_vertical_frequency("banded"), rel=1e-12)
    md, ml = beam.modes(6, method="dense"), beam.modes(6, method="lanczos")
    assert np.allclose(ml.frequencies, md.frequencies, rtol=1e-7, atol=0.0)
    assert ml.kind == md.kind
    M = beam.matrices()[0]
    assert np.allclose(ml.shapes @ M @ ml.shapes.T, np.eye(6), atol=1e-8)
    # the damping coefficients follow f1: the same bound
    a0, a1 = beam.rayleigh_coefficients()
    b0, b1 = rayleigh_pair(
        beam.damping_ratio, 2 * np.pi * f_dense, 2 * np.pi * beam.damping_frequency
    )
    assert a0 == pytest.approx(b0, rel=1e-12) and a1 == pytest.approx(b1, rel=1e-12)


def test_lanczos_is_deterministic():
    beam = ms.TrackBeam()
    runs = {ms.TrackBeam().first_vertical_frequency() for _ in range(3)}
    assert len(runs) == 1 and beam.first_vertical_frequency() in runs
