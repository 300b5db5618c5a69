"""Shared test helpers.

The closed-form oracles of the beam tests (Newmark's partial interaction, Benscoter torsion)
live in ``monoslip.verification.oracles`` (section "beam oracles", with their derivation),
where ``monoslip verify`` uses the same functions; the tests import them from there.
"""

import pytest


@pytest.fixture(params=["conforming", "paper"])
def element(request):
    """Both element layouts (``TrackBeam(element=...)``): a test that takes this fixture runs
    its oracle against the conforming element and against the paper's."""
    return request.param
