"""Natural frequencies of the composite beam against closed forms (Newmark partial interaction, docs/theory.md §3.3)."""

from __future__ import annotations

import numpy as np
import pytest

import monoslip as ms
from monoslip.verification.oracles import (
    euler_bernoulli_frequencies,
    newmark_constants,
    newmark_frequencies,
    vertical_mode_indices,
)

L = 30.0
SEC = ms.CompositeSection.reference()
STIFFNESSES = np.logspace(3, 12, 13)  # N/m^2
ZS = np.linspace(0.0, L, 121)


def beam(k, n=30, **kw):
    return ms.TrackBeam(
        spans=[L],
        section=SEC,
        connection=ms.Connection(stiffness=k, lines=1),
        elements_per_span=n,
        **kw,
    )


def vertical_modes(modes, count=3, min_mac=0.99):
    """Indices of the modes shaped sin(n pi z / L), n = 1..count (by MAC, not by the
    package's classification)."""
    return vertical_mode_indices(modes, L, count, min_mac)


def test_vertical_frequencies_match_closed_form(element):
    """First three vertical bending frequencies, no axial or rotary inertia (the closed
    form's assumptions), 30 elements, 13 stiffnesses 1e3..1e12 N/m^2.  Tolerance 1e-3
    (spec); measured < 3e-8 (the sine is the exact mode shape, and the element converges
    at O(h^6), see test_frequency_convergence_order)."""
    worst = 0.0
    for k in STIFFNESSES:
        m = beam(k, axial_inertia=False, rotary_inertia=False, element=element).modes(12)
        idx = vertical_modes(m)
        assert [m.kind[i] for i in idx] == ["vertical bending"] * 3
        f_ref = newmark_frequencies(SEC, k, L, 3, SEC.mass_per_length)
        err = np.abs(m.frequencies[idx] - f_ref) / f_ref
        worst = max(worst, err.max())
        assert np.all(err < 1e-3), (k, err)
    print(f"\nvertical frequencies, worst rel err over 13 stiffnesses: {worst:.1e}")


def test_axial_inertia_lowers_vertical_frequencies():
    """With the layers' axial inertia the composite action has to accelerate the slab and
    girder along z, so the bending frequencies drop (Rayleigh: more kinetic energy for the
    same shape).  Mode 3 (~40 Hz at full interaction) sits next to the first axial mode of
    the beam (~35 Hz, steel held at one end only), and the two mix; only modes 1 and 2 are
    asserted, mode 3's pair is printed."""
    print("\nk [N/m^2], (f_axial - f_closed)/f_closed for vertical modes 1, 2, 3")
    for k in (1e6, 1e8, 1.3e9, 1e10, 1e12):
        m = beam(k, axial_inertia=True).modes(14)
        idx = vertical_modes(m, 2)
        f_ref = newmark_frequencies(SEC, k, L, 3, SEC.mass_per_length)
        diff = (m.frequencies[idx] - f_ref[:2]) / f_ref[:2]
        # the shift is physical, not noise: it is at least 1e-9 below and grows with k
        assert np.all(diff < 1e-9), (k, diff)
        third = [
            f
            for i, f in enumerate(m.frequencies)
            if abs(m.field(i, ZS, "v") @ np.sin(3 * np.pi * ZS / L))
            > 0.5 * np.linalg.norm(m.field(i, ZS, "v")) * np.linalg.norm(np.sin(3 * np.pi * ZS / L))
        ]
        print(
            f"  {k:.1e}  {diff[0]:+.2e}  {diff[1]:+.2e}   mode-3 family {np.round(third, 3)} Hz vs closed form {f_ref[2]:.3f} Hz"
        )
    # at full interaction the drop of mode 1 is 0.2 %, of mode 2 0.9 % (measured); the
    # drop must be real and bounded by the axial-to-bending mass ratio effect
    m = beam(1e12, axial_inertia=True).modes(6)
    idx = vertical_modes(m, 2)
    f_ref = newmark_frequencies(SEC, 1e12, L, 2, SEC.mass_per_length)
    diff = (m.frequencies[idx] - f_ref) / f_ref
    assert -0.02 < diff[0] < -1e-3 and -0.05 < diff[1] < -1e-3


def test_frequency_limits(element):
    """k -> 0: two layers bending independently, f_n with EI0; k -> inf: one composite
    Euler-Bernoulli beam, f_n with EI_inf.  At k = 1e-2 and 1e14 N/m^2 the closed form is
    within 1e-5 of its limit; tolerance 1e-5."""
    _, ei0, ei_inf, _, _, _ = newmark_constants(SEC, 1.0)
    for k, ei in ((1e-2, ei0), (1e14, ei_inf)):
        m = beam(k, axial_inertia=False, element=element).modes(12)
        idx = vertical_modes(m)
        f = euler_bernoulli_frequencies(ei, L, 3, SEC.mass_per_length)
        assert np.allclose(m.frequencies[idx], f, rtol=1e-5, atol=0.0), (k, m.frequencies[idx], f)


def test_frequency_convergence_order():
    """First vertical frequency, k = 1e8 N/m^2: error ~ n^-p with p = 6 expected (eigenvalue
    error ~ energy-norm error squared, O(h^3)^2 from the cubic axial fields).  Fitted on
    n = 4..8 above the eigen-solver floor (~1e-9); accepted 5.5 <= p <= 6.8."""
    k = 1e8
    ns = np.array([4, 6, 8])
    f_ref = newmark_frequencies(SEC, k, L, 1, SEC.mass_per_length)[0]
    err = []
    for n in ns:
        m = beam(k, n=int(n), axial_inertia=False).modes(4)
        err.append(abs(m.frequencies[vertical_modes(m, 1)[0]] - f_ref) / f_ref)
    p = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    print("\nfrequency error", err, f"observed order {p:.2f}")
    assert 5.5 <= p <= 6.8


def test_dense_and_banded_agree_and_shapes_are_mass_normalised(element):
    # Oracle: scipy.linalg.eigh on the dense pencil.  The package runs LAPACK on one BLAS
    # thread, scipy here on the default count (and the kernel differs by CPU), so the blocked
    # reductions round differently by up to eps * lambda_max / lambda_k on mode k: the bound
    # ROUNDOFF below, computed from the pencil (2.5e-7 on mode 1 of the conforming element,
    # lambda_max / lambda_1 = 1.1e9; measured 2.5e-8 with 2 threads against 1).  dense
    # (dsygvx) is held to max(1e-8, ROUNDOFF) relative, banded (dsbgvx: split-Cholesky band
    # reduction, abstol = 0) to max(1e-7, ROUNDOFF) (measured 9e-9 on mode 2).
    import scipy.linalg as sla

    b = beam(1.3e9, axial_inertia=True, element=element)
    md, mb = b.modes(10, method="dense"), b.modes(10, method="banded")
    M, K, _ = b.matrices()
    lam = sla.eigh(K, M, eigvals_only=True, subset_by_index=[0, 9])
    n = K.shape[0]
    lam_max = sla.eigh(K, M, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0]
    roundoff = np.finfo(float).eps * lam_max / lam  # relative, of lambda_k (2x that of f_k)
    f_ref = np.sqrt(lam) / (2 * np.pi)
    assert np.all(np.abs(md.frequencies - f_ref) <= np.maximum(1e-8, roundoff) * f_ref)
    assert np.all(np.abs(mb.frequencies - f_ref) <= np.maximum(1e-7, roundoff) * f_ref)
    Zs = md.shapes
    assert np.allclose(Zs @ M @ Zs.T, np.eye(10), atol=1e-8)
    assert np.allclose(
        Zs @ K @ Zs.T, np.diag(md.omega**2), rtol=1e-8, atol=1e-6 * md.omega[-1] ** 2
    )
    # and they solve the generalised problem K z = omega^2 M z
    res = K @ Zs.T - M @ Zs.T * md.omega**2
    assert np.linalg.norm(res) < 1e-8 * np.linalg.norm(K @ Zs.T)


def test_rayleigh_damping_ratio():
    # C = a0 M + a1 K gives zeta(w) = a0/(2w) + a1 w/2: equal to damping_ratio at the first
    # vertical frequency and at 20 Hz (docs/theory.md §5).  f1 here is modes()' unrefined
    # dense one, the coefficients use the refined f1: the two differ by up to ~2e-8 relative
    # (dsygvx's round-off on this pencil, tests/test_rayleigh.py), which moves zeta(f1) by
    # about as much: bound 1e-6.  The refined f1 itself: tests/test_rayleigh.py (1e-12).
    b = beam(1.3e9, damping_ratio=0.02)
    a0, a1 = b.rayleigh_coefficients()
    f1 = b.modes(6).frequencies[vertical_modes(b.modes(6), 1)[0]]
    for f in (f1, 20.0):
        w = 2 * np.pi * f
        assert a0 / (2 * w) + a1 * w / 2 == pytest.approx(0.02, rel=1e-6)
