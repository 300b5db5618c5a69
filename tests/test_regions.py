"""Slip-region analysis: exact critical values on synthetic curves with known plateaus, the
documented robustness rules, and a reduced study against partial-interaction theory."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import monoslip as ms
from monoslip.studies.regions import slip_regions
from monoslip.studies.sweep import ScenarioSpec, sweep

K = np.logspace(5.0, 11.0, 61)  # the default grid [N/m^2]
C_AL = 5.0e-4  # alpha L per sqrt(k) of the synthetic studies [m/N^0.5]


def _cols(**metrics):
    return {"connection_stiffness": K, "alpha_L": C_AL * np.sqrt(K), **metrics}


def test_plateau_found_exactly():
    k0 = K[37]
    # 1 + 0.5 k0/k below k0 (every point more than 1 % off), exactly 2.0 from k0 on
    y = np.where(K < k0, 2.0 * (1.0 + 0.5 * k0 / K), 2.0)
    reg = slip_regions(_cols(a=y), metrics=["a"], tol=0.01)
    assert reg.critical_stiffness["a"] == k0
    assert reg.limit["a"] == 2.0
    # alpha L = c sqrt(k) by construction of the alpha_L column
    assert reg.alpha_L["a"] == pytest.approx(C_AL * math.sqrt(k0), rel=1e-12)
    assert reg.critical_stiffness["overall"] == k0
    assert np.array_equal(reg.smooth("a"), K >= k0)
    assert np.array_equal(reg.fluctuating("a"), K < k0)


def test_band_edge_is_inclusive_and_exact():
    # deviation from the limit 1.0 is d(k) = 0.02 (k1 / k): inside the 1 % band from the
    # first grid point with k >= 2 k1 on; k1 chosen so 2 k1 is a grid point.
    k1 = K[20] / 2.0
    y = 1.0 + 0.02 * k1 / K
    y = y - (y[-1] - 1.0)  # make the stiffest value exactly the plateau
    reg = slip_regions(_cols(a=y), metrics=["a"], tol=0.01)
    # expected from the closed form: |y - y[-1]| = 0.02 k1 (1/k - 1/K[-1]) <= 0.01 y[-1]
    expect = K[np.nonzero(0.02 * k1 * (1 / K - 1 / K[-1]) <= 0.01 * y[-1] + 1e-15)[0][0]]
    assert reg.critical_stiffness["a"] == expect
    assert K[19] < expect <= K[20]


def test_reentry_does_not_count_and_late_excursion_moves_critical_up():
    k0 = K[40]
    y = np.where(K < k0, 3.0, 1.0)
    y[25:28] = 1.001  # wanders into the band early, then leaves again
    reg = slip_regions(_cols(a=y), metrics=["a"], tol=0.01)
    assert reg.critical_stiffness["a"] == k0
    y2 = y.copy()
    y2[50] = 1.05  # a late excursion out of the band
    reg2 = slip_regions(_cols(a=y2), metrics=["a"], tol=0.01)
    assert reg2.critical_stiffness["a"] == K[51]


def test_median_over_seeds_is_robust():
    rng = np.random.default_rng(7)
    k0 = K[33]
    seeds = 5
    kk = np.repeat(K, seeds)
    base = np.where(kk < k0, 1.5, 1.0)
    noise = rng.uniform(-0.004, 0.004, kk.size)  # inside the 1 % band around any median
    y = base + noise
    # one seed at one stiff point is an outlier far outside the band: the median ignores it
    y[45 * seeds + 2] = 1.3
    reg = slip_regions({"connection_stiffness": kk, "a": y}, metrics=["a"], tol=0.01)
    assert reg.critical_stiffness["a"] == k0
    lo, hi = reg.spread["a"]
    assert hi[45] == 1.3  # the envelope keeps it for the plots
    assert reg.curves["a"][45] == np.median(y[45 * seeds : 46 * seeds])


def test_slip_uses_absolute_tolerance():
    k0 = K[30]
    s0 = 2e-4
    # slip -> 0 as k -> infinity: s0 below k0, then 0.5 % of s0 decaying with 1/k
    y = np.where(K < k0, s0, 0.005 * s0 * k0 / K)
    name = "beam.left_support.slip.peak"
    reg = slip_regions(_cols(**{name: y}), metrics=[name], tol=0.01)
    assert reg.absolute[name]
    assert reg.band[name] == pytest.approx(0.01 * s0, rel=1e-15)
    assert reg.critical_stiffness[name] == k0
    # a relative band about the near-zero limit only holds the stiffest point: not settled
    rel = slip_regions(_cols(**{name: y}), metrics=[name], tol=0.01, absolute=[])
    assert not rel.absolute[name]
    assert math.isnan(rel.critical_stiffness[name])
    assert not rel.converged[name]
    assert math.isnan(rel.critical_stiffness["overall"])


def test_overall_is_max_and_table():
    ka, kb = K[20], K[44]
    cols = _cols(a=np.where(K < ka, 2.0, 1.0), b=np.where(K < kb, 0.5, 1.0))
    reg = slip_regions(cols, metrics=["a", "b"], tol=0.01)
    assert reg.critical_stiffness == {"a": ka, "b": kb, "overall": kb}
    t = reg.table
    assert list(t["metric"]) == ["a", "b", "overall"]
    assert list(t["critical_stiffness"]) == [ka, kb, kb]
    assert list(t["n_smooth"]) == [61 - 20, 61 - 44, 61 - 44]
    rows = reg.rows()
    assert rows[2]["alpha_L"] == pytest.approx(C_AL * math.sqrt(kb), rel=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="tol"):
        slip_regions(_cols(a=np.ones(61)), metrics=["a"], tol=0.0)
    with pytest.raises(ValueError, match="'nope'"):
        slip_regions(_cols(a=np.ones(61)), metrics=["nope"])
    with pytest.raises(ValueError, match="connection_stiffness"):
        slip_regions({"a": np.ones(3)}, metrics=["a"])
    with pytest.raises(ValueError, match="no finite value"):
        y = np.ones(61)
        y[4] = np.nan
        slip_regions(_cols(a=y), metrics=["a"])


# -- a reduced default-like study against partial-interaction theory ------------------------


def _newmark_ratio(aL, beta_c):
    """Midspan deflection under a midspan point load over its full-interaction value
    (Newmark partial interaction, docs/theory.md §3.3)."""
    return 1.0 + 12.0 * beta_c / aL**2 * (1.0 - 2.0 * np.tanh(aL / 2.0) / aL)


def test_reduced_study_critical_matches_partial_interaction_theory():
    """A moving 100 kN force at 10 m/s (quasi-static regime, speed parameter
    v / (2 f1 L) ~ 0.05) over the reference 30 m span, one smeared stud line (Newmark's
    model), 26 stiffnesses 1e6 - 1e11 N/m^2.  Theory: the static midspan deflection ratio
    r(alpha L) above; the deflection is within tol of its limit where
    r(alpha L) - r(alpha_max L) = tol r(alpha_max L)."""
    sec = ms.CompositeSection.reference()
    L = 30.0
    k = np.logspace(6.0, 11.0, 26)
    spec = ScenarioSpec(
        spans=(L,),
        elements_per_span=10,
        connection_lines=1,
        speed=10.0,
        dt=4e-3,
        tail=0.5,
        irregularity="none",
        approach=1.0,
        moving_forces=((0.0, -100e3),),
    )
    sw = sweep(spec, connection_stiffness=k, executor="threads", progress=False)
    tol = 0.01
    reg = slip_regions(sw, metrics=["beam.midspan.v.peak"], tol=tol)
    beta_c = sec.EA_star * sec.h**2 / sec.EI0
    aL = np.sqrt(k * (1.0 / sec.EA_star + sec.h**2 / sec.EI0)) * L
    assert reg.alpha_per_sqrt_k * np.sqrt(k) == pytest.approx(aL, rel=1e-12)
    r_max = _newmark_ratio(aL[-1], beta_c)
    aL_theory = brentq(lambda a: _newmark_ratio(a, beta_c) - (1 + tol) * r_max, 1.0, aL[-1])
    i_theory = int(np.nonzero(aL >= aL_theory)[0][0])
    i_found = reg.critical_index["beam.midspan.v.peak"]
    print(
        f"theory alpha L = {aL_theory:.2f} (grid {aL[i_theory]:.2f}), sweep alpha L = "
        f"{reg.alpha_L['beam.midspan.v.peak']:.2f}"
    )
    # one grid step (k x 1.58, alpha L x 1.26): the dynamic peak carries a small dynamic
    # amplification that shifts with the first frequency, and the FE and time grids add
    # errors of order 1e-3 of the deflection against the 1e-2 band
    assert abs(i_found - i_theory) <= 1
    # the deflection curve itself follows the theory's shape: ratio to the stiffest value
    y = reg.curves["beam.midspan.v.peak"]
    r = _newmark_ratio(aL, beta_c)
    assert np.allclose(y / y[-1], r / r[-1], rtol=0.03)
    # SweepResult.slip_regions is the same analysis of the same table, exactly
    same = sw.slip_regions(metrics=["beam.midspan.v.peak"], tol=tol)
    assert same.critical_stiffness == reg.critical_stiffness
    assert same.alpha_per_sqrt_k == reg.alpha_per_sqrt_k
    assert np.array_equal(same.curves["beam.midspan.v.peak"], y)


# -- figures -------------------------------------------------------------------------------


def test_slip_regions_figure_axes_and_alpha_L_axis():
    from monoslip.studies.figures import plot_slip_regions

    ka, kb = K[20], K[44]
    cols = _cols(
        **{
            "beam.midspan.v.peak": np.where(K < ka, 2e-3, 1e-3),
            "beam.left_support.slip.peak": np.where(K < kb, 1e-4, 0.0),
        }
    )
    reg = slip_regions(cols, metrics=list(cols)[2:], tol=0.01)
    fig = plot_slip_regions(reg)
    axes = [a for a in fig.axes if a.get_xscale() == "log" and a.get_ylabel()]
    assert len(axes) == 2
    assert axes[-1].get_xlabel() == "connection stiffness $k$ [N/m$^2$]"
    # SI prefixes from the data: 1-2 mm of deflection, 100 um of slip
    assert "[mm]" in axes[0].get_ylabel() and "[µm]" in axes[1].get_ylabel()
    # the plotted curve is the metric in mm
    line = axes[0].get_lines()[0]
    assert np.allclose(line.get_ydata(), reg.curves["beam.midspan.v.peak"] * 1e3)
    # the alpha L axis on top maps the stiffness limits through alpha L = c sqrt(k)
    sec = axes[0].child_axes[0]
    assert sec.get_xlabel() == r"$\alpha L$ [-]"
    lo, hi = axes[0].get_xlim()
    fig.canvas.draw()
    s_lo, s_hi = sec.get_xlim()
    assert s_lo == pytest.approx(C_AL * np.sqrt(lo), rel=1e-9)
    assert s_hi == pytest.approx(C_AL * np.sqrt(hi), rel=1e-9)
    # the overall critical value is drawn as the dashed line in every panel
    for a in axes:
        dashed = [
            ln for ln in a.get_lines() if ln.get_linestyle() == "--" and len(ln.get_xdata()) == 2
        ]
        assert dashed and dashed[0].get_xdata()[0] == kb
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_speed_envelope_figure():
    from monoslip.studies.figures import plot_speed_envelopes
    from monoslip.studies.sweep import ScenarioSpec, SweepResult

    v = np.repeat([10.0, 20.0, 30.0], 3)
    seed = np.tile([1, 2, 3], 3)
    rng = np.random.default_rng(0)
    sperling = 1.5 + 0.02 * v + rng.uniform(-0.1, 0.1, v.size)
    sw = SweepResult(
        ScenarioSpec(),
        {"speed": np.unique(v), "seed": np.array([1, 2, 3])},
        (3, 3),
        {"speed": v, "seed": seed},
        {"car0.sperling_v": sperling},
        [str(i) for i in range(9)],
        np.zeros(9),
    )
    fig = plot_speed_envelopes(sw, metrics=["car0.sperling_v"])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "speed [km/h]"
    assert "Sperling" in ax.get_ylabel() and "[-]" in ax.get_ylabel()
    med = ax.get_lines()[0]
    assert np.allclose(med.get_xdata(), [36.0, 72.0, 108.0])
    assert np.allclose(med.get_ydata(), np.median(sperling.reshape(3, 3), axis=1))
    with pytest.raises(ValueError, match="speed"):
        plot_speed_envelopes(
            SweepResult(
                ScenarioSpec(),
                {},
                None,
                {"seed": seed},
                {"car0.sperling_v": sperling},
                [],
                np.zeros(9),
            )
        )
    import matplotlib.pyplot as plt

    plt.close(fig)
