"""Sizes are checked before anything is allocated (issue 25, C15).

Each test guards a refusal that today's main reaches only after allocating gigabytes (or
never): the allocating step is replaced by one that fails the test, so the assertions hold
without allocating anything large, and tracemalloc bounds what the refusal itself used.
"""

from __future__ import annotations

import tracemalloc

import pytest

import monoslip as ms
from monoslip.crossing import stepper as door
from monoslip.interfaces import scenario_file
from monoslip.model import vehicle

# a refusal that builds no matrix and no list of cars uses well under this (the 300-car
# matrices alone are 3 x 5400^2 x 8 B = 700 MB; 10^9 list slots are 8 GB)
SMALL_PEAK = 20e6  # bytes


def _peak(call) -> float:
    tracemalloc.start()
    try:
        call()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return peak


def _fail(*_a, **_k):
    raise AssertionError("allocated before the size check")


def test_train_too_large_is_refused_before_its_matrices(monkeypatch):
    """Train([car] * 300) took 67 s and 3.6 GB to reach the stepper's "model too large"."""
    monkeypatch.setattr(vehicle, "_flatten", _fail)
    car = ms.Car.hitachi_large()
    # by hand: 3 bodies (car body, 2 bogies) x 6 DOFs = 18 per car; 300 cars = 5400 > 5000
    with pytest.raises(ValueError, match=r"5400 DOFs.*at most 5000 vehicle DOFs"):
        ms.Train([car] * 300)


def test_cars_count_checked_before_the_list_of_cars():
    """cars = 1e9 with couplers built an 8 GB list before the range check."""

    def parse():
        with pytest.raises(ValueError, match=r"cars .*\[1, 100\]"):
            scenario_file.parse({"train": {"cars": 10**9, "couplers": True}}, "big.toml")

    assert _peak(parse) < SMALL_PEAK


def test_stiffness_list_has_a_length_cap():
    """An explicit [sweep] stiffness list (or slip_study(stiffness=)) had no length cap."""
    with pytest.raises(ValueError, match=r"\[sweep\] stiffness .*10001 values.*at most 10000"):
        scenario_file.parse({"sweep": {"stiffness": [1e9] * 10001}}, "big.toml")
    with pytest.raises(ValueError, match=r"stiffness .*10001 values.*at most 10000"):
        ms.slip_study(stiffness=[1e9] * 10001)


def test_run_too_large_for_memory_is_refused_before_stepping(monkeypatch):
    """tail = 45000 s (45e6 steps) ended in a MemoryError deep in the run, after the
    kinematics and the profile grid had been allocated."""
    monkeypatch.setattr(door, "build", _fail)
    monkeypatch.setattr(door, "kinematics_of", _fail)
    sc = ms.ScenarioSpec(tail=45000.0).build()
    # by hand: >= 45e6 steps x (time + 1 beam channel) x 8 B = 720 MB, so a 100 MB limit
    # must refuse it whatever the channel count
    monkeypatch.setenv("MONOSLIP_MAX_OUTPUT_BYTES", "1e8")

    def run():
        with pytest.raises(MemoryError, match=r"tail \(45000 s\).*dt \(0.001 s\)") as info:
            ms.simulate(sc)
        assert "0.1 GB" in str(info.value)

    assert _peak(run) < SMALL_PEAK


def test_output_limit_variable_is_checked(monkeypatch):
    """A limit that is not a positive number of bytes is named, not ignored."""
    from monoslip.crossing.run import output_limit

    for bad in ("lots", "inf", "nan", "-5"):  # inf overflowed int() past the check before
        monkeypatch.setenv("MONOSLIP_MAX_OUTPUT_BYTES", bad)
        with pytest.raises(ValueError, match="MONOSLIP_MAX_OUTPUT_BYTES"):
            output_limit()
    monkeypatch.setenv("MONOSLIP_MAX_OUTPUT_BYTES", "2e9")
    assert output_limit() == 2_000_000_000
