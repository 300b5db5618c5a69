"""Sweeps and runs describe themselves when exported (issue 25 B6).

Guards the sweep CSV (and its ``<path>.json``), JSON, ``SweepResult.to_xarray()`` and
``.to_pandas()`` and the new ``Result.to_pandas()`` / ``Result.to_xarray()``: each carries
the unit of every column or variable, the package version and the scenario with every
choice needed to rerun it (on main the ``attrs`` were empty and the files held numbers
only).  Oracles: the units are the catalogue's, read independently through
``Result.units`` of a run of the same case and ``foundation.parameters`` for the axes; the
recipe rebuilt from each export has the original spec's key (the SHA-256 of its canonical
description); a scenario rebuilt from a run's export reruns bit for bit.
"""

import json
import sys

import numpy as np
import pytest

import monoslip as ms
from monoslip.crossing.scenario import Scenario
from monoslip.foundation import parameters
from monoslip.foundation.describe import from_data
from monoslip.studies.sweep_result import spec_from_provenance

pd = pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")

SPEC = ms.ScenarioSpec(cars=1, spans=(12.0,), elements_per_span=6, tail=0.1, dt=2e-3)
K = [1e8, 1e9]
METRICS = ["beam.midspan.v.peak", "car0.aw_v", "tyres.guide.max_force", "alpha_L"]


@pytest.fixture(scope="module")
def grid():
    return ms.sweep(SPEC, connection_stiffness=K, speed=[15.0], executor="serial", progress=False)


@pytest.fixture(scope="module")
def one_run():
    """The first case run directly: its Result.units are the catalogue's units."""
    return ms.simulate(SPEC.with_values(connection_stiffness=K[0], speed=15.0).build())


def expected_units(res, axes) -> dict:
    units = {a: parameters.by_name(a).unit for a in axes}
    units.update({m: res.units[m] for m in METRICS})
    return units


def test_sweep_tables_carry_units_version_and_the_recipe(grid, one_run, tmp_path):
    want = expected_units(one_run, ["connection_stiffness", "speed"])
    assert want["connection_stiffness"] == "N/m^2" and want["beam.midspan.v.peak"] == "m"

    ds = grid.to_xarray(metrics=METRICS)
    assert {k: ds[k].attrs["units"] for k in want} == want
    df = grid.to_pandas(metrics=METRICS)
    assert df.attrs["units"] == want
    doc = json.loads(grid.to_json(tmp_path / "s.json", metrics=METRICS).read_text())
    assert doc["units"] == want
    csv = grid.to_csv(tmp_path / "s.csv", metrics=METRICS)
    beside = json.loads((tmp_path / "s.csv.json").read_text())
    assert beside["units"] == want
    # the CSV itself stays one header row and a row per case
    assert csv.read_text().count("\n") == 1 + len(K)

    for prov in (ds.attrs, df.attrs, doc["provenance"], beside):
        assert prov["monoslip_version"] == ms.__version__
        assert prov["recipe_key"] == SPEC.key()
        assert spec_from_provenance(prov).key() == SPEC.key()
        scenario = prov["scenario"]
        scenario = json.loads(scenario) if isinstance(scenario, str) else scenario
        assert scenario == json.loads(json.dumps(SPEC.describe()))
    # the axes and their values: enough to run the same sweep again
    axes = json.loads(ds.attrs["axes"])
    assert axes == {"connection_stiffness": K, "speed": [15.0]}
    again = ms.sweep(spec_from_provenance(ds.attrs), executor="serial", progress=False, **axes)
    assert again.keys == grid.keys
    for m in METRICS:
        np.testing.assert_array_equal(again[m], grid[m])


def test_a_recipe_of_model_objects_comes_back_with_its_key(tmp_path):
    """A recipe holding model objects (its own train with couplers, a viaduct's piers and
    bearings, studs, a fatigue check, a measured profile) is rebuilt exactly from the
    export: same key."""
    z = np.linspace(-30.0, 60.0, 91)
    spec = ms.ScenarioSpec(
        spans=(12.0, 12.0),
        elements_per_span=6,
        substructure=dict(piers=ms.Pier.reference(), bearings=(ms.Bearing.pot(), ms.Bearing())),
        train=ms.Train.hitachi_large(2, couplers=ms.Coupler()),
        irregularity=ms.Irregularity.from_samples(z, 3e-4 * np.sin(z)),
        studs=ms.Studs(0.022, 0.2),
        fatigue=ms.FatigueCheck(trains_per_day=90.0),
        speed=None,
        speed_profile=((0.0, 15.0), (2.0, 10.0)),
        stations=(("quarter", 3.0),),
    )
    prov = ms.SweepResult(spec, {}, (), {}, {}, [], np.zeros(0)).provenance()
    text = json.loads(json.dumps(prov))  # through a file's JSON text
    assert spec_from_provenance(text).key() == spec.key() == prov["recipe_key"]


def test_a_case_list_exports_its_cases(tmp_path):
    cases = [
        {"connection_stiffness": 1e8, "speed": 12.0},
        {"connection_stiffness": 1e9, "speed": 14.0},
    ]
    sw = ms.sweep(SPEC, cases=cases, executor="serial", progress=False)
    ds = sw.to_xarray(metrics=["alpha_L"])
    assert ds.attrs["shape"] == "null"
    assert ds["connection_stiffness"].attrs["units"] == "N/m^2"
    assert spec_from_provenance(ds.attrs).key() == SPEC.key()


def test_run_histories_export_with_units_and_rerun_bit_for_bit(tmp_path):
    sc = SPEC.with_values(connection_stiffness=1e9, speed=15.0).build()
    res = ms.simulate(sc)
    df = res.to_pandas()
    np.testing.assert_array_equal(df.index.to_numpy(), res.time)
    np.testing.assert_array_equal(df["beam.midspan.v"].to_numpy(), res.channel("beam.midspan.v"))
    f = res.channel("tyres.force")
    np.testing.assert_array_equal(df["tyres.force[3]"].to_numpy(), f[:, 3])
    assert df.attrs["units"]["tyres.force[3]"] == res.units["tyres.force"] == "N"
    assert df.attrs["units"]["beam.midspan.v_acc"] == res.units["beam.midspan.v_acc"]
    assert df.shape[1] == sum(int(np.prod(x.shape[1:])) for x in res.channels.values())

    ds = res.to_xarray()
    for name, x in res.channels.items():
        np.testing.assert_array_equal(ds[name].to_numpy(), x)
        assert ds[name].attrs["units"] == res.units[name]
    assert ds["tyres.force"].dims == ("time", "tyre")
    kinds = [t.kind for car in sc.train.cars for t in car.tyres]
    assert ds["tyre_kind"].to_numpy().tolist() == kinds
    assert ds.attrs["monoslip_version"] == ms.__version__ == df.attrs["monoslip_version"]
    # the scenario in the attrs reruns bit for bit
    again = ms.simulate(from_data(json.loads(ds.attrs["scenario"]), Scenario))
    for name, x in res.channels.items():
        np.testing.assert_array_equal(again.channels[name], x)
    assert json.loads(ds.attrs["meta"])["dt_s"] == sc.dt
    # a few channels, and a wrong name says which exist
    assert list(res.to_pandas(["beam.midspan.v"]).columns) == ["beam.midspan.v"]
    with pytest.raises(KeyError, match="beam.midspan.v"):
        res.to_xarray(["beam.midspan.vv"])


def test_without_pandas_the_error_names_the_extra(grid, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now fails
    with pytest.raises(ImportError, match=r"'test' extra"):
        grid.to_pandas()
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"Result.to_xarray\(\) needs xarray"):
        ms.simulate(SPEC.build()).to_xarray()
