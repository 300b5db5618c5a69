"""Rayleigh damping: the modal damping ratio of the assembled pencil at every anchor choice,
and the Lanczos first frequency against the dense eigensolver."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import monoslip as ms
from monoslip.beam import rayleigh_pair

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


# Bound 1e-6 relative: scipy's dense eigh and the package's Lanczos each place omega_1 to
# ~1e-8 relative (eps * lambda_max / lambda_1 for this pencil, measured 1.2e-8 against a
# mixed-precision refined eigenpair), and zeta(omega) moves by less than its slope times that.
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


# Lanczos against dense dsygvx: both carry ~1e-8 relative round-off on omega_1 (the dense
# one measured 1.2e-8 off a mixed-precision refined eigenpair, Lanczos 1.5e-10), so the
# bound is 1e-7 relative; the damping coefficients follow to the same order.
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
    f_dense = beam.first_vertical_frequency(method="dense")
    f_lanczos = beam.first_vertical_frequency(method="lanczos")
    assert f_lanczos == pytest.approx(f_dense, rel=1e-7)
    md, ml = beam.modes(6, method="dense"), beam.modes(6, method="lanczos")
    assert np.allclose(ml.frequencies, md.frequencies, rtol=1e-7, atol=0.0)
    assert ml.kind == md.kind
    M = beam.matrices()[0]
    assert np.allclose(ml.shapes @ M @ ml.shapes.T, np.eye(6), atol=1e-8)


def test_lanczos_is_deterministic():
    beam = ms.TrackBeam()
    runs = {ms.TrackBeam().first_vertical_frequency() for _ in range(3)}
    assert len(runs) == 1 and beam.first_vertical_frequency() in runs
