"""Shared test helpers.

The closed-form oracles of the beam tests (Newmark's partial interaction, Benscoter torsion)
live in ``monoslip.verification.oracles`` (section "beam oracles", with their derivation),
where ``monoslip verify`` uses the same functions; the tests import them from there.
"""
