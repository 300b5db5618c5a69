"""The beam oracles that no other test exercises (monoslip.verification.oracles)."""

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


def test_euler_bernoulli_frequencies_are_newmark_limits():
    # Closed form against closed form: EI_eff,n tends to EI0 as k -> 0 and to EI_inf as
    # k -> inf, the gap being O((alpha L)^2) resp. O((n pi / alpha L)^2); at k = 1e-6 and
    # 1e18 N/m^2 both are < 1e-10 for n <= 3, so 1e-9 is rounding plus that gap.
    _, ei0, ei_inf, _, _, _ = newmark_constants(SEC, 1.0)
    m = SEC.mass_per_length
    for k, ei in ((1e-6, ei0), (1e18, ei_inf)):
        assert np.allclose(
            newmark_frequencies(SEC, k, L, 3, m),
            euler_bernoulli_frequencies(ei, L, 3, m),
            rtol=1e-9,
            atol=0.0,
        )
    # f_n grows as n^2 (exact for the Euler-Bernoulli form)
    f = euler_bernoulli_frequencies(ei0, L, 4, m)
    assert np.allclose(f / f[0], np.arange(1, 5) ** 2, rtol=1e-14)


def test_vertical_mode_indices_refuses_a_missing_shape():
    # Two modes of a beam cannot hold the first five vertical shapes: the picker says so
    # instead of returning a mode of another shape.
    modes = ms.TrackBeam(
        spans=[L],
        section=SEC,
        connection=ms.Connection(stiffness=1.3e9),
        elements_per_span=10,
        axial_inertia=False,
    ).modes(2)
    with pytest.raises(RuntimeError, match="sin"):
        vertical_mode_indices(modes, L, 5)
