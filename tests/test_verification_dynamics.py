"""The dynamic oracles of monoslip.verification.oracles against limits and second methods
(the stepper tests compare the package against them; these check the oracles themselves)."""

from __future__ import annotations

import numpy as np
import scipy.integrate

import monoslip as ms
from monoslip.verification import oracles

L = 30.0


def test_sdof_harmonic_matches_numerical_integration():
    # damped, undamped off resonance and undamped at exact resonance, forced then free
    w = np.array([[10.0], [10.0], [7.0]])
    zeta = np.array([[0.05], [0.0], [0.0]])
    Om = np.array([[6.0], [13.0], [7.0]])
    F0, T = np.full((3, 1), 2.0), 1.7
    t = np.linspace(-0.2, 4.0, 211)
    q = oracles.sdof_harmonic(t, w, zeta, Om, F0, T)
    for i in range(3):

        def rhs(tt, y, i=i):
            f = F0[i, 0] * np.sin(Om[i, 0] * tt) if tt <= T else 0.0
            return [y[1], f - 2 * zeta[i, 0] * w[i, 0] * y[1] - w[i, 0] ** 2 * y[0]]

        ref, y0 = np.zeros_like(t), np.zeros(2)
        for a, b in ((0.0, T), (T, t[-1])):  # the forcing stops at T: a kink
            sel = (t >= a) & (t <= b)
            sol = scipy.integrate.solve_ivp(
                rhs, (a, b), y0, rtol=1e-12, atol=1e-14, method="DOP853", dense_output=True
            )
            ref[sel] = sol.sol(t[sel])[0]
            y0 = sol.y[:, -1]
        # DOP853 at rtol 1e-12 over ~40 rad: ~1e-10 of the amplitude
        assert np.max(np.abs(q[i] - ref)) < 1e-8 * np.max(np.abs(ref))
    assert np.all(q[:, t < 0] == 0.0)


def test_fryba_series_quasi_static_limit_is_the_influence_line():
    """A force crawling at alpha = 1e-6: the series is the static influence line of the
    full-interaction beam, P a (3 L^2 - 4 a^2) / (48 EI_inf) for the force at a <= L/2."""
    beam = ms.TrackBeam(
        spans=[L], connection=ms.Connection(1e12, lines=1), elements_per_span=2, axial_inertia=False
    )
    sec, P = beam.section, -1e5
    f1 = float(oracles.ss_bending_omega(sec, 1e12, L, [1.0])[0]) / (2 * np.pi)
    speed = 1e-6 * 2 * f1 * L
    a = np.array([3.0, 9.0, 15.0])
    v = oracles.fryba_midspan(sec, 1e12, L, P, speed, a / speed)
    ref = P * a * (3 * L**2 - 4 * a**2) / (48 * sec.EI_inf)
    # EI_eff of the low modes is within 3e-5 of EI_inf at k = 1e12 N/m^2; the free
    # vibration left by the crawling force is ~alpha = 1e-6 of the static value; the
    # series tail ~2e-8 (measured 3.6e-5)
    assert np.max(np.abs(v - ref)) < 1e-4 * np.max(np.abs(ref))


def test_modal_vehicle_ode_integrators_agree():
    """The oracle's default LSODA against DOP853 on a sprung mass entering the span."""
    beam = ms.TrackBeam(
        spans=[L],
        connection=ms.Connection(1e12, lines=1),
        elements_per_span=2,
        damping_ratio=0.02,
        axial_inertia=False,
    )
    m, g = 1e4, 9.81
    t = np.linspace(0.0, 0.6, 121)
    args = (
        beam.section,
        1e12,
        L,
        beam.rayleigh_coefficients(),
        [[m]],
        [[0.0]],
        [[0.0]],
        [-m * g],
        [[1.0]],
        [-1.0],
        [3.55e6],
        [1.2e4],
        25.0,
        t,
    )
    out = [oracles.modal_vehicle_ode(*args, n_modes=6, method=meth) for meth in ("LSODA", "DOP853")]
    for x, y in zip(*out):
        # both at rtol 1e-10: measured 1e-11 (deflection, force) to 8e-10 (acceleration)
        assert np.max(np.abs(x - y)) < 1e-8 * np.max(np.abs(y))
    v, acc, f = out[0]
    assert np.all(v[t < 0.04] == 0.0)  # the tyre reaches the span at t = 0.04 s
    assert np.allclose(f[t < 0.04], m * g, rtol=1e-12)  # static on the rigid ground
    assert np.max(np.abs(v)) > 1e-3  # and the crossing loads the beam
