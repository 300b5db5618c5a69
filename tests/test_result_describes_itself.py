"""A result describes itself: the summary is the run's (decimation thins only the stored
samples), every entry has a unit, meaningless entries are NaN with a reason, and the saved
scenario reruns bit for bit."""

import json
import math

import numpy as np
import pytest

import monoslip as ms


def scenario(**kw):
    beam = ms.TrackBeam(spans=[30.0], elements_per_span=10)
    base = dict(
        beam=beam,
        train=ms.Train.hitachi_large(2, couplers=ms.Coupler()),
        speed=20.0,
        tail=0.6,
        dt=2e-3,
        irregularity=ms.Irregularity.iso8608(seed=3),
    )
    base.update(kw)
    return ms.Scenario(**base)


@pytest.fixture(scope="module")
def full():
    return ms.simulate(scenario())


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def test_decimate_changes_no_index_and_no_peak(full):
    """decimate 10 thins the stored samples only: every summary entry (peaks, comfort
    indices, impact factors) equals the full-rate run's exactly (same run, same numbers)."""
    thin = ms.simulate(scenario(decimate=10))
    s1, s10 = full.summary(), thin.summary()
    assert s1.keys() == s10.keys()
    assert "car0.sperling_v" in s10 and not math.isnan(s10["car0.sperling_v"])
    assert all(same(s1[k], s10[k]) for k in s1)
    # and the stored samples are every 10th step of the full-rate run
    np.testing.assert_array_equal(thin.time, full.time[::10])
    np.testing.assert_array_equal(
        thin.channel("beam.midspan.v"), full.channel("beam.midspan.v")[::10]
    )
    # the thinned samples alone would have given a lower peak (what the summary avoids)
    key = "beam.midspan.v_acc"
    assert np.abs(thin.channel(key)).max() < s10[key + ".peak"]


def test_saved_scenario_reruns_bit_for_bit(full, tmp_path):
    full.save(tmp_path / "run")
    back = ms.Result.load(tmp_path / "run")
    again = ms.simulate(back.scenario())
    assert again.channels.keys() == full.channels.keys()
    for k in full.channels:
        np.testing.assert_array_equal(again.channels[k], full.channels[k])
    s, sb = full.summary(), back.summary()
    assert all(same(s[k], sb[k]) for k in s)
    assert back.nan_reasons == full.nan_reasons
    meta = json.loads((tmp_path / "run.json").read_text())["meta"]
    assert meta["monoslip_version"] == ms.__version__
    assert meta["irregularity"]["kind"] == "iso8608" and meta["irregularity"]["seed"] == 3
    assert meta["irregularity"]["g0_m3"] == 16e-6
    assert meta["load_case"] == ["hitachi_large_AW2"] * 2
    assert meta["damping"]["ratio"] == 0.02 and meta["mesh"]["elements_per_span"] == 10
    assert meta["section"]["h_m"] > 0 and "element" in meta


def test_every_summary_entry_and_channel_has_a_unit(full):
    units = full.units
    for k in list(full.summary()) + list(full.channels):
        assert isinstance(units[k], str) and units[k]
    assert units["beam.midspan.v.peak"] == "m"
    assert units["beam.midspan.v.impact_factor"] == "-"
    assert units["car0.aw_v"] == "m/s^2"
    assert units["car0.body.pitch.a"] == "rad/s^2"
    assert units["coupler0.force"] == "N"


def test_meaningless_entries_are_nan_with_a_reason(full):
    s, why = full.summary(), full.nan_reasons
    # a support holds v at zero: no peak to report
    assert math.isnan(s["beam.left_support.v.peak"])
    assert "support" in why["beam.left_support.v.peak"]
    # the steel axial force at a free end is ~0: its impact factor divides round-off
    key = "beam.left_support.N_steel.impact_factor"
    assert math.isnan(s[key]) and "reference" in why[key]
    # meaningful entries are numbers, and every NaN has its reason
    assert s["beam.midspan.v.impact_factor"] > 0
    assert {k for k, v in s.items() if isinstance(v, float) and math.isnan(v)} == set(why)


def test_short_run_comfort_indices_are_nan_with_the_reason():
    res = ms.simulate(scenario(tail=0.0, irregularity=None, speed=60.0))
    assert res.time[-1] < 2.5
    s, why = res.summary(), res.nan_reasons
    assert math.isnan(s["car0.sperling_v"]) and "2.5 s" in why["car0.sperling_v"]


def test_train_position_channel(full):
    """The front of the train moves at the speed from the start station z_ref0 (hand
    calculation; 1e-9 m: round-off of z_ref0 + V t)."""
    sc = scenario()
    x = full.channel("train.position")
    np.testing.assert_allclose(x, sc.z_ref0 + sc.speed * full.time, rtol=0, atol=1e-9)
    assert x[0] < 0.0 < x[-1]  # from the approach to past the beam
    assert full.units["train.position"] == "m"


def test_without_vehicle_dof_channels_the_summary_is_the_same(full):
    """vehicle_dofs=False (what sweeps run) leaves out the DOF channels only: every summary
    entry equals the full run's bit for bit."""
    lean = ms.simulate(scenario(vehicle_dofs=False))
    assert "car0.body.bounce.q" in full.channels and "car0.body.bounce.q" not in lean.channels
    assert "car0.floor.mid.ay" in lean.channels and "coupler0.force" in lean.channels
    s, s0 = full.summary(), lean.summary()
    assert s.keys() == s0.keys() and all(same(s[k], s0[k]) for k in s)


def test_saved_viaduct_run_reruns_bit_for_bit(tmp_path):
    """A run on a Viaduct (piers, pot bearings) saves its substructure in the scenario: the
    loaded scenario rebuilds the same viaduct and reruns bit for bit; its pier-top and
    bearing channels have units."""
    beam = ms.Viaduct(
        spans=[20.0, 20.0],
        elements_per_span=4,
        piers=ms.Pier(elements=2),
        bearings=(ms.Bearing.pot(), ms.Bearing.pot(guided=True)),
    )
    sc = ms.Scenario(
        beam=beam, train=ms.Train.hitachi_large(1), speed=20.0, tail=0.2, dt=2e-3, irregularity=None
    )
    res = ms.simulate(sc)
    res.save(tmp_path / "run")
    back = ms.Result.load(tmp_path / "run").scenario()
    assert type(back.beam) is ms.Viaduct and back.beam.piers == beam.piers
    assert back.beam.bearings == beam.bearings
    again = ms.simulate(back)
    for k in res.channels:
        np.testing.assert_array_equal(again.channels[k], res.channels[k])
    assert res.units["beam.pier1.ux"] == "m" and res.units["beam.bearing0.vertical"] == "N"
