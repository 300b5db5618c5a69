"""Adaptive search for the critical stiffness: the same answer as the full grid.

Oracle: slip_regions on the full grid (every point evaluated), for synthetic curves (smooth,
non-monotonic, late excursions) and for real runs on a small grid.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import monoslip as ms
from monoslip.studies.regions import slip_regions
from monoslip.studies.search import excursion_margin, search_grid
from monoslip.studies.sweep import ScenarioSpec, sweep

GRID = np.logspace(5.0, 11.0, 61)
X = np.log10(GRID)


def _step(x, x0, width):
    return 1.0 / (1.0 + np.exp(-(x - x0) / width))


CURVES = {
    # smooth falls/rises onto a plateau at different stiffnesses
    "fall": lambda x: 2.0 - _step(x, 7.5, 0.3),
    "rise": lambda x: 0.3 + 0.7 * _step(x, 9.2, 0.25),
    # slip-like: decays to zero (absolute band)
    "m.slip.peak": lambda x: 1e-3 * (1.0 - _step(x, 8.0, 0.4)),
    # non-monotonic: a decaying oscillation in log k (slope changes sign several times),
    # crossing the 1 % band three times before it settles
    "wavy": lambda x: 1.0 + 0.2 * np.exp(-(x - 5.0) / 1.3) * np.cos(3.0 * (x - 5.0)),
    # a bump that leaves the band once more after the curve has settled once
    "bump": lambda x: 1.0 + 0.05 * np.exp(-(x - 6.0)) + 0.03 * np.exp(-(((x - 8.6) / 0.25) ** 2)),
}


def _columns(idx, names):
    k = GRID[idx]
    return {
        "connection_stiffness": k,
        "alpha_L": 1e-3 * np.sqrt(k),
        **{n: CURVES[n](np.log10(k)) for n in names},
    }


@pytest.mark.parametrize("slots", [1, 2, 3])
@pytest.mark.parametrize("tol", [0.01, 0.05])
@pytest.mark.parametrize(
    "names", [["fall"], ["rise"], ["m.slip.peak"], ["wavy"], ["bump"], list(CURVES)]
)
def test_search_equals_full_grid_on_synthetic_curves(names, tol, slots):
    full = slip_regions(_columns(np.arange(GRID.size), names), metrics=names, tol=tol)
    calls = []

    def evaluate(idx):
        calls.append(list(idx))
        return _columns(np.array(idx), names)

    _, found, rounds = search_grid(
        GRID, evaluate, lambda c: slip_regions(c, metrics=names, tol=tol), slots=slots
    )
    # filled rounds: every round but the last a whole number of waves of `slots` cases
    assert all(len(r) % slots == 0 for r in rounds[:-1]), [len(r) for r in rounds]
    for m in names + ["overall"]:
        a, b = full.critical_stiffness[m], found.critical_stiffness[m]
        assert a == b or (math.isnan(a) and math.isnan(b)), m
        assert full.alpha_L[m] == pytest.approx(found.alpha_L[m], rel=1e-14, nan_ok=True)
    # never rerun a point, fewer points than the grid, every round a batch of new points
    run = [i for r in rounds for i in r]
    assert len(run) == len(set(run)) < GRID.size
    assert all(rounds) and calls[-1] == sorted(run)
    assert max(excursion_margin(full, found).values(), default=0.0) < 1.0 or all(
        math.isnan(v) for v in excursion_margin(full, found).values()
    )


def _waves(rounds, slots):
    return sum(-(-len(r) // slots) for r in rounds)


def test_filling_rounds_never_costs_waves_on_the_synthetic_curves():
    # Filling idle slots with speculative points may add cases but must not add waves (the
    # wall time of a round is its number of waves); measured over every synthetic metric set.
    total = {1: 0, 2: 0}
    for names in [["fall"], ["rise"], ["m.slip.peak"], ["wavy"], ["bump"], list(CURVES)]:
        for tol in (0.01, 0.05):
            for slots in (1, 2):
                _, _, rounds = search_grid(
                    GRID,
                    lambda idx, names=names: _columns(np.array(idx), names),
                    lambda c, names=names, tol=tol: slip_regions(c, metrics=names, tol=tol),
                    slots=slots,
                )
                total[slots] += _waves(rounds, 2)
    assert total[2] <= total[1]


def test_wavy_metric_is_non_monotonic_and_crosses_the_band_repeatedly():
    # the synthetic fluctuating metric must really be one: slope sign changes and band exits
    y = CURVES["wavy"](X)
    assert np.count_nonzero(np.diff(np.sign(np.diff(y)))) >= 4
    within = np.abs(y - y[-1]) <= 0.01 * abs(y[-1])
    assert np.count_nonzero(np.diff(within.astype(int)) == 1) >= 3


def test_an_excursion_narrower_than_an_accepted_gap_is_what_the_search_can_miss():
    # The documented limit: a one-point spike deep in the plateau, between two points that sit
    # on the limit, is invisible to the search (it is to any method that does not run it).
    spike = 45  # between the coarse points 42 and 48, far above the crossing (index 15)
    y = 2.0 - _step(X, 6.5, 0.2)
    y[spike] += 0.05

    def cols(idx):
        return {"connection_stiffness": GRID[idx], "s": y[idx]}

    full = slip_regions(cols(np.arange(GRID.size)), metrics=["s"])
    _, found, rounds = search_grid(
        GRID, lambda idx: cols(np.array(idx)), lambda c: slip_regions(c, metrics=["s"])
    )
    assert spike not in {i for r in rounds for i in r}
    assert found.critical_stiffness["s"] < full.critical_stiffness["s"]
    assert excursion_margin(full, found)["s"] > 1.0  # and the margin measures it


def test_real_runs_small_grid_identical_and_resumable(tmp_path):
    # a cheap scenario (moving forces, coarse mesh) on a 9-point grid: search vs full grid
    spec = ScenarioSpec(
        moving_forces=((0.0, -1e5), (-8.0, -1e5)),
        elements_per_span=8,
        spans=(20.0,),
        tail=0.3,
        dt=2e-3,
        approach=2.0,
    )
    grid = np.logspace(6.0, 10.0, 9)
    metrics = ["beam.midspan.v.peak", "beam.left_support.slip.peak", "beam.midspan.v_acc.peak"]
    full = sweep(spec, connection_stiffness=grid, executor="serial", progress=False)
    reg_full = full.slip_regions(metrics=metrics)
    store = tmp_path / "store"
    sw = ms.slip_search(
        spec,
        stiffness=grid,
        metrics=metrics,
        coarse=3,
        store=store,
        executor="serial",
        progress=False,
    )
    reg = sw.slip_regions(metrics=metrics)
    for m in metrics + ["overall"]:
        a, b = reg_full.critical_stiffness[m], reg.critical_stiffness[m]
        assert a == b or (math.isnan(a) and math.isnan(b)), m
    # the cases it ran are the full grid's, bit for bit
    for i, k in enumerate(sw.params["connection_stiffness"]):
        j = int(np.nonzero(grid == k)[0][0])
        for m in metrics:
            assert sw.summary[m][i] == full.summary[m][j]
    assert sw.search["cases_run"] == len(sw) <= grid.size
    # a second search on the same store runs nothing and gives the same result
    again = ms.slip_search(
        spec,
        stiffness=grid,
        metrics=metrics,
        coarse=3,
        store=store,
        executor="serial",
        progress=False,
    )
    assert again.keys == sw.keys
    assert np.array_equal(again.seconds, sw.seconds)  # read from the store, not rerun


def test_search_checks_its_arguments():
    with pytest.raises(ValueError, match="stiffness"):
        ms.slip_search(stiffness=[1e9, 2e9])
    with pytest.raises(ValueError, match="coarse"):
        ms.slip_search(coarse=2)
    with pytest.raises(ValueError, match="quiet"):
        ms.slip_search(quiet=0.0)
