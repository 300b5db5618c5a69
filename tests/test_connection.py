"""The shear connection (python/monoslip/model/connection.py): the stiffness is the fact,
checked once, and the stud spacing derived from it; the inputs it refuses."""

from __future__ import annotations

import pytest

import monoslip as ms
from monoslip.foundation import validate
from monoslip.studies.recipe import ScenarioSpec


def _spec(**kw) -> ScenarioSpec:
    return ScenarioSpec(spans=(10.0,), elements_per_span=4, cars=1, irregularity="none", **kw)


def test_recipe_checks_the_stiffness_once(monkeypatch):
    """Guards issue 23: the recipe's connection stiffness k is checked when the recipe is made
    and then passed, not re-checked, to the connection (on main ``build`` checked it again in
    ``Connection`` and round-tripped k -> stud spacing -> k through a 1e-12 comparison).  The
    float reaching the stud-line table is k times the line's share (1/2 for the reference
    section's two web lines: an exact halving), and the studs' spacing is derived from k."""
    stud = ms.Studs(diameter=0.019, spacing=1.0, per_row=3)
    spec = _spec(connection_stiffness=6e8, studs=stud)
    seen = []
    real_param = validate.param

    def counting(key, value, name=None):
        seen.append(key)
        return real_param(key, value, name)

    monkeypatch.setattr(validate, "param", counting)
    beam = spec.build().beam
    assert seen.count("connection_stiffness") == 0
    assert beam.connection.stiffness == 6e8
    assert list(beam.lines[:, 0]) == [3e8, 3e8]
    # by hand: spacing = lines per_row k_sc / k = 2 * 3 * 1e8 / 6e8 = 1 m (one rounding)
    assert beam.connection.studs.spacing == pytest.approx(1.0, rel=1e-15)
