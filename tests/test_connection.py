"""The shear connection (python/monoslip/model/connection.py): the stiffness is the fact,
checked once, and the stud spacing derived from it; the inputs it refuses."""

from __future__ import annotations

import numpy as np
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


# -- defaults declared once (issue 23) -------------------------------------------------------


def _signature_defaults():
    import monoslip.model.beam as beam
    import monoslip.model.substructure as sub

    beam_rows = (
        "spans",
        "elements_per_span",
        "damping_ratio",
        "damping_frequency",
        "continuous",
        "nonstructural_mass",
        "axial_inertia",
        "rotary_inertia",
        "element",
    )
    irr_rows = ("g0", "seed", "wavelengths", "alignment_g0", "n_harmonics")
    yield from ((beam.TrackBeam.__init__, name, name) for name in beam_rows)
    yield sub.Viaduct.__init__, "spans", "spans"
    yield from ((ms.Irregularity.iso8608, name, name) for name in irr_rows)
    yield ms.Train.hitachi_large, "cars", "cars"
    yield ms.Train.hitachi_large, "load", "load"
    yield ms.Car.hitachi_large, "load", "load"


def test_model_defaults_are_the_table_rows():
    """Guards issue 23: the model signatures' defaults are the rows of
    foundation/parameters.py themselves (the same objects), not copies that could drift
    (on main TrackBeam, Irregularity.iso8608 and the presets wrote their own literals)."""
    import inspect

    from monoslip.foundation import parameters

    for fn, arg, row in _signature_defaults():
        default = inspect.signature(fn).parameters[arg].default
        assert default is parameters.by_name(row).default, (fn.__qualname__, arg)
    for cls, name in ((ms.Connection, "stiffness"), (ms.Connection, "lines"), (ms.Studs, "lines")):
        row = "connection_stiffness" if name == "stiffness" else "connection_lines"
        field = cls.__dataclass_fields__[name]
        assert field.default is parameters.by_name(row).default, (cls.__name__, name)


def test_scenario_file_defaults_are_the_dataclass_fields():
    """Guards issue 23: the [fatigue] and [substructure] keys that set a model field take
    its default from that field (FatigueCheck, Studs, Pier, PierSection, the elastomeric
    preset), so the file and the model cannot disagree (on main KEYS wrote literals)."""
    import inspect

    from monoslip.interfaces.scenario_file import KEYS

    fatigue = {
        "studs_per_row": (ms.Studs, "per_row"),
        "stud_stiffness": (ms.Studs, "stud_stiffness"),
        "stud_fu": (ms.Studs, "fu"),
        **{
            name: (ms.FatigueCheck, name)
            for name in (
                "trains_per_day",
                "years",
                "bottom_flange_category",
                "top_flange_category",
                "stud_category",
                "gamma_Ff",
                "gamma_Mf",
                "gamma_Mf_s",
                "response",
            )
        },
    }
    substructure = {
        "pier_height": (ms.Pier, "height"),
        "pier_elements": (ms.Pier, "elements"),
        "pier_shape": (ms.PierSection, "shape"),
        "pier_width": (ms.PierSection, "width"),
        "pier_depth": (ms.PierSection, "depth"),
    }
    for section, table in (("fatigue", fatigue), ("substructure", substructure)):
        for key, (cls, name) in table.items():
            assert KEYS[section][key].default is cls.__dataclass_fields__[name].default, key
    elastomeric = inspect.signature(ms.Bearing.elastomeric).parameters
    for key, arg in (
        ("bearing_loss_factor", "loss_factor"),
        ("bearing_damping_frequency", "frequency"),
    ):
        assert KEYS["substructure"][key].default is elastomeric[arg].default, key


# -- k = 0 refused, the no-interaction limit at a tiny k (issue 25 A4) -----------------------


def test_zero_stiffness_is_refused_naming_the_key(tmp_path):
    """Guards issue 25 A4: k = 0 leaves the slab's axial translation a mechanism (the slab is
    held along the beam only by the studs; tests/test_element.py counts the seventh zero
    mode), so the factorisation succeeded or failed on rounding (a 25 m span: numpy
    LinAlgError, no key named).  It is refused up front, naming the key and the range."""
    from monoslip.interfaces import scenario_file

    for make in (
        lambda: ms.Connection(0.0),
        lambda: ms.Connection(stiffness=0.0, lines=1),
        lambda: ms.TrackBeam(connection=ms.Connection(-0.0)),
    ):
        with pytest.raises(ValueError, match=r"Connection.stiffness \[N/m\^2\].*> 0"):
            make()
    with pytest.raises(ValueError, match=r"ScenarioSpec.connection_stiffness.*> 0"):
        ScenarioSpec(connection_stiffness=0.0)
    with pytest.raises(ValueError, match=r"stiffness\[0\] \[N/m\^2\] must be > 0"):
        ms.slip_study(_spec(), stiffness=[0.0, 1e9], executor="serial", progress=False)
    path = tmp_path / "k0.toml"
    path.write_text("[beam]\nconnection_stiffness = 0.0\n")
    with pytest.raises(ValueError, match="connection_stiffness"):
        scenario_file.load(path)
    path.write_text("[sweep]\nstiffness = [0.0, 1e9]\n")
    with pytest.raises(ValueError, match=r"\[sweep\] stiffness.*> 0"):
        scenario_file.load(path)


@pytest.mark.parametrize("lines", [1, 2])
def test_tiny_stiffness_is_the_no_interaction_limit(lines):
    """The no-interaction limit the refusal points to: at k = 1e-2 N/m^2 the two layers bend
    apart, midspan deflection P L^3 / (48 (E1I1 + E2I2)) of a simply supported span under a
    midspan point load (closed form, EI0 from the layers' own bending stiffnesses).  The
    interaction term is O((alpha L)^2) ~ 1e-11 here; tolerance 1e-8 covers the rounding of
    the ill-conditioned solve (measured 1.1e-10 on one line, 1.7e-9 on two)."""
    sec = ms.CompositeSection.reference()
    P, L = 1e5, 30.0
    ei0 = sec.concrete.EI_x + sec.steel.EI_x
    beam = ms.TrackBeam(spans=[L], connection=ms.Connection(1e-2, lines))
    v = -beam.static(point_loads=[(L / 2, -P)]).deflection(L / 2)
    assert v == pytest.approx(P * L**3 / (48 * ei0), rel=1e-8)


def test_sweep_checks_every_case_before_the_first_runs(tmp_path):
    """Guards issue 25 A4: a bad case in a list aborts the sweep before anything is computed
    (nothing in the store), and the error names the case.  On main a recipe error gave no
    case, and an error of the model (here an approach past the beam's length, a relation
    only the built Scenario knows) came from a worker after the cases before it ran."""
    base = _spec(tail=0.0)
    for bad, match in (
        ({"connection_stiffness": 0.0}, r"sweep case 1 \(connection_stiffness=0\.0\).*> 0"),
        ({"connection_stiffness": 1e9, "approach": -1e3}, r"sweep case 1 \(.*approach=-1000"),
    ):
        first = {"connection_stiffness": 1e9} | ({"approach": 0.0} if len(bad) == 2 else {})
        store = tmp_path / f"store{len(bad)}"
        with pytest.raises(ValueError, match=match):
            ms.sweep(base, cases=[first, bad], store=store, executor="serial", progress=False)
        assert not list(store.glob("cases/*.json"))


# -- the integers 1 or 2 (issue 25 C19) -------------------------------------------------------


@pytest.mark.parametrize("bad", [True, False, complex(2, 0), np.array([2.0]), 2.0, "2"])
def test_lines_are_the_integers_one_or_two(bad):
    """Guards issue 25 C19: ``lines`` is the integer 1 or 2 (on main True, complex(2, 0) and
    np.array([2.0]) passed, since each compares equal to a choice of 1 or 2); the error
    names the parameter."""
    for make, name in (
        (lambda: ms.Connection(lines=bad), "Connection.lines"),
        (lambda: ms.Studs(0.022, 0.3, lines=bad), "Studs.lines"),
        (lambda: ScenarioSpec(connection_lines=bad), "ScenarioSpec.connection_lines"),
    ):
        with pytest.raises((TypeError, ValueError), match=name):
            make()
    with pytest.raises(ValueError, match=r"Connection.lines \[-\] = 3 .*\[1, 2\]"):
        ms.Connection(lines=3)


def test_lines_of_a_numpy_integer_are_stored_as_int():
    """A NumPy integer is an integer: accepted, stored as the int it equals."""
    assert type(ms.Connection(lines=np.int64(1)).lines) is int
    assert ms.Studs(0.022, 0.3, lines=np.int32(2)) == ms.Studs(0.022, 0.3, lines=2)


@pytest.mark.parametrize("bad", [True, np.True_])
def test_stiffness_refuses_bools(bad):
    """Issue 25 C19: a stiffness is a real number, not a bool (True would be 1 N/m^2).
    Already refused on main; kept as a guard with the rule's new lower bound."""
    with pytest.raises(TypeError, match=r"Connection.stiffness \[N/m\^2\] must be a real"):
        ms.Connection(stiffness=bad)
    with pytest.raises(TypeError, match="ScenarioSpec.connection_stiffness"):
        ScenarioSpec(connection_stiffness=bad)
    with pytest.raises(TypeError, match="stiffness"):
        ms.Studs(0.022, 0.3).spacing_for(bad)
