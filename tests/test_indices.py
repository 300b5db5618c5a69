"""Tests of monoslip.indices against tabulated values, closed forms and a peer."""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest
from scipy import signal

from monoslip.assessment import indices as ix
from monoslip.verification.published import SPERLING_CASES, WD_10HZ_PRINTED, iso2631_table3
from monoslip.verification.published import sperling_by_hand as _w_by_hand

FS = 1000.0  # realistic simulator output rate [Hz] (dt = 1 ms)
DT = 1.0 / FS


@pytest.mark.parametrize("name,f,printed", iso2631_table3())
def test_weighting_magnitude_matches_iso2631_table3(name, f, printed):
    got = 1000.0 * ix.iso2631_weight_magnitude(name, f)
    # The table is given to 3 significant figures (4 at and above 1000), at the
    # nominal band frequencies; rounding alone allows ±0.5 unit of the last
    # printed digit. Two printed entries (Wk 1.25 Hz and 16 Hz) sit 0.55 and
    # 0.70 unit from the exact Annex A value, so the tolerance is one unit of
    # the last digit: 0.1 %–1 % relative, far below what a wrong corner or Q
    # would cause (several units).
    unit = 10.0 ** Decimal(printed).as_tuple().exponent
    if name == "Wd" and f == 10.0 and printed == WD_10HZ_PRINTED:
        assert abs(got - 202.0) <= 1.0  # the value the Annex A formula and the neighbours give
        assert abs(got - 212.0) > 9.0  # and the printed one is off by ~10 units
        return
    assert abs(got - float(printed)) <= unit, (name, f, got, printed)


def test_weighting_magnitude_special_values():
    # DC is blocked by the band-limiting high-pass; Hs has gain (f5/f6)² at DC
    # but the high-pass (∝ f²) dominates: |W| ~ (f/f1)² · (f5/f6)² for f → 0.
    f = np.array([0.0, 1e-4])
    wk = ix.iso2631_weight_magnitude("Wk", f)
    assert wk[0] == 0.0
    # closed-form asymptote; the neglected terms are O(f/f1) = 2.5e-4 relative
    assert wk[1] == pytest.approx((1e-4 / 0.4) ** 2 * (2.37 / 3.35) ** 2, rel=1e-3)
    wd = ix.iso2631_weight_magnitude("Wd", 1e-4)
    assert wd == pytest.approx((1e-4 / 0.4) ** 2, rel=1e-3)
    assert ix.iso2631_weight_magnitude("Wk", np.ones((2, 3))).shape == (2, 3)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_filter_response_against_analog(name):
    sos = ix.iso2631_weighting(name, FS)
    f = np.logspace(-1, 2, 400)
    _, h = signal.sosfreqz(sos, worN=f, fs=FS)
    rel = np.abs(np.abs(h) / ix.iso2631_weight_magnitude(name, f) - 1.0)
    # Bilinear warping bound: the digital response at f is the analog one at
    # ≈ f(1 + (πf/fs)²/3), and |d ln|W| / d ln f| ≤ 2 in the roll-offs, so the
    # error is below 2·(πf/fs)²/3 ≈ 0.65 % at 31.5 Hz and 6.6 % at 100 Hz;
    # the measured values are 0.33 % and 3.3 %, the bounds documented in
    # iso2631_weighting.
    assert np.max(rel[f <= 31.5]) < 0.0035
    assert np.max(rel) < 0.034
    # and the error shrinks as fs grows (second order in 1/fs)
    _, h2 = signal.sosfreqz(ix.iso2631_weighting(name, 4 * FS), worN=f, fs=4 * FS)
    rel2 = np.abs(np.abs(h2) / ix.iso2631_weight_magnitude(name, f) - 1.0)
    assert np.max(rel2) < np.max(rel) / 12.0  # 16× in theory, margin for the corner terms


@pytest.mark.parametrize("name", ["Wk", "Wd"])
@pytest.mark.parametrize("f", [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5])
def test_weighted_rms_of_sinusoid(name, f):
    amp = 1.7  # m/s²
    t = np.arange(int(30 * FS)) * DT
    acc = amp * np.sin(2 * np.pi * f * t)
    # skip 10 s: the slowest pole pair (0.4 Hz, Q = 1/√2) decays as
    # exp(-2π·0.4·t/√2) = 2e-8 by then; the remaining 20 s hold whole cycles.
    aw = ix.weighted_rms(acc, DT, name, skip=10.0)
    expected = ix.iso2631_weight_magnitude(name, f) * amp / math.sqrt(2.0)
    # bilinear warping (πf/fs)²/3 (see above) + 1e-4 for the residual of the
    # step section's pre-warped corners at low f (measured 4e-5)
    tol = (math.pi * f / FS) ** 2 / 3.0 + 1e-4
    assert aw == pytest.approx(expected, rel=tol)


def test_weighted_rms_unweighted_and_sos():
    t = np.arange(4000) * DT
    acc = 0.3 * np.sin(2 * np.pi * 5.0 * t)  # 20 whole cycles
    # A/√2 exactly for whole cycles (sample mean of sin² over full periods)
    assert ix.weighted_rms(acc, DT, None) == pytest.approx(0.3 / math.sqrt(2), rel=1e-12)
    sos = ix.iso2631_weighting("Wd", FS)
    assert ix.weighted_rms(acc, DT, sos) == ix.weighted_rms(acc, DT, "Wd")


# ---------------------------------------------------------------------------
# Sperling
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("direction,f,corr", SPERLING_CASES)
@pytest.mark.parametrize("method", ["fft", "filter"])
def test_sperling_single_sinusoid(direction, f, corr, method):
    amp = 0.8  # m/s² = 80 cm/s²
    t = np.arange(int(10 * FS)) * DT  # 10 s: every test frequency on an FFT bin (0.1 Hz)
    acc = amp * np.sin(2 * np.pi * f * t + 0.3)
    w = ix.sperling(acc, DT, direction, method)
    # an on-bin tone is exact up to FFT round-off
    assert w == pytest.approx(_w_by_hand(80.0, f, corr), rel=1e-10)


def test_sperling_sum_of_sinusoids():
    t = np.arange(int(10 * FS)) * DT
    comps = [
        (0.5, 1.0, 0.325 * 1.0),
        (0.3, 4.0, 0.325 * 16.0),
        (0.2, 12.0, 400.0 / 144.0),
        (0.1, 25.0, 1.0),
    ]
    acc = sum(a * np.cos(2 * np.pi * f * t + k) for k, (a, f, _) in enumerate(comps))
    # out-of-band content is ignored: 0.3 Hz (< 0.5 Hz) and 45 Hz (> 40 Hz);
    # 0.3 Hz makes 3 whole cycles in 10 s so it stays in its own bin
    acc = acc + 0.7 * np.sin(2 * np.pi * 0.3 * t) + 0.4 * np.sin(2 * np.pi * 45.0 * t)
    w_i = [_w_by_hand(100.0 * a, f, c) for a, f, c in comps]
    expected_fft = sum(w**10 for w in w_i) ** 0.1
    assert ix.sperling(acc, DT, "vertical", "fft") == pytest.approx(expected_fft, rel=1e-10)
    # spectral-filter variant: W = (√2·a_B)^0.3 with a_B² = Σ (A_i B_i)²/2 and
    # (A_i B_i)³ = W_i^10, i.e. W = (Σ W_i^(20/3))^0.15
    expected_filter = sum(w ** (20.0 / 3.0) for w in w_i) ** 0.15
    assert ix.sperling(acc, DT, "vertical", "filter") == pytest.approx(expected_filter, rel=1e-10)
    # the 2-norm of the vector (A_i B_i) exceeds its 3-norm: the variants differ
    assert expected_filter > expected_fft * 1.01


def test_sperling_band_and_zero():
    t = np.arange(int(10 * FS)) * DT
    assert ix.sperling(np.zeros_like(t), DT) == 0.0
    acc = np.sin(2 * np.pi * 30.0 * t)
    # out of band: only FFT round-off (~1e-13 of the amplitude per bin) is left,
    # which the power 0.1 lifts to ~1e-4; the in-band value is 2.54
    assert ix.sperling(acc, DT, "vertical", band=(0.5, 25.0)) < 1e-3
    assert ix.sperling(acc, DT, "vertical") == pytest.approx(
        _w_by_hand(100.0, 30.0, 1.0), rel=1e-10
    )
    assert ix.sperling_correction([0.2, 0.5], "vertical").tolist() == [0.0, 0.325 * 0.25]


# ---------------------------------------------------------------------------
# running r.m.s., MTVV, VDV
# ---------------------------------------------------------------------------


def test_running_rms_linear_sinusoid_closed_form():
    amp, f, tau = 2.0, 1.3, 1.0  # 1.3 cycles per τ: the running value ripples
    t = np.arange(int(6 * FS) + 1) * DT
    acc = amp * np.sin(2 * np.pi * f * t)
    w = 2 * np.pi * f
    ms = np.where(
        t >= tau,
        amp**2 / 2 - amp**2 * (np.sin(2 * w * t) - np.sin(2 * w * (t - tau))) / (4 * w * tau),
        amp**2 * (t / 2 - np.sin(2 * w * t) / (4 * w)) / tau,
    )
    got = ix.running_rms(acc, DT, tau)
    # trapezoidal rule (Euler–Maclaurin leading term): error of the mean square
    # = dt²/12 · |g'(t) − g'(t−τ)| / τ with g = a², |g'| ≤ ωA², so ≤ dt²ωA²/(6τ)
    # = 5.4e-6 m²/s⁴ (measured 5.2e-6); 2 % margin for the O(dt⁴) terms
    bound = DT**2 * w * amp**2 / (6 * tau)
    assert np.max(np.abs(got**2 - ms)) < 1.02 * bound
    # whole cycles in the window: constant A/√2 (g' is τ-periodic, so the
    # leading trapezoid term vanishes; 1e-9 covers round-off of the cumsum)
    acc2 = amp * np.sin(2 * np.pi * 2.0 * t)
    flat = ix.running_rms(acc2, DT, tau)[t >= tau]
    assert np.max(np.abs(flat - amp / math.sqrt(2))) < 1e-9


def test_running_rms_exponential_closed_form():
    amp, f, tau = 1.0, 0.7, 1.0
    t = np.arange(int(8 * FS)) * DT
    acc = amp * np.sin(2 * np.pi * f * t)
    big_w, wt = 4 * np.pi * f, 4 * np.pi * f * tau
    # (1/τ)∫_0^t A² sin²(ωs) e^{(s−t)/τ} ds, evaluated by hand
    decay = np.exp(-t / tau)
    ms = (
        amp**2
        / 2
        * (1 - decay - (np.cos(big_w * t) + wt * np.sin(big_w * t) - decay) / (1 + wt**2))
    )
    got = ix.running_rms(acc, DT, tau, mode="exponential")
    # trapezoid discretisation of τy' + y = x: error O(dt²/τ²) ≈ 1e-6 of A²
    assert np.max(np.abs(got**2 - ms)) < 1e-6


def test_mtvv_of_burst():
    # A 0.5 s burst of a 4 Hz sinusoid (2 whole cycles) in a quiet record: the
    # 1 s window that contains it holds A²/2·0.5 s → MTVV = A/√2·√0.5.
    amp = 1.2
    t = np.arange(int(5 * FS)) * DT
    acc = np.where((t >= 2.0) & (t < 2.5), amp * np.sin(2 * np.pi * 4.0 * (t - 2.0)), 0.0)
    # trapezoid vs exact integral of a² over the burst: relative O(dt²f²) ≈ 1e-5
    assert ix.mtvv(acc, DT, None) == pytest.approx(amp / math.sqrt(2) * math.sqrt(0.5), rel=1e-4)


def test_vdv_of_sinusoid():
    amp, f, dur = 1.5, 3.0, 8.0
    t = np.arange(int(dur * FS)) * DT
    acc = amp * np.sin(2 * np.pi * f * t)
    # ∫_0^T A⁴ sin⁴ dt = 3A⁴T/8 for whole cycles; the sample sum of sin⁴ over
    # whole cycles equals the integral exactly (aliasing-free for > 4 samples/cycle)
    assert ix.vdv(acc, DT, None) == pytest.approx(amp * (3 * dur / 8) ** 0.25, rel=1e-12)
    # weighted: after settling the weighted signal is |W(f)|·A·sin(...)
    long_t = np.arange(int(30 * FS)) * DT
    acc = amp * np.sin(2 * np.pi * f * long_t)
    expected = ix.iso2631_weight_magnitude("Wk", f) * amp * (3 * 20.0 / 8) ** 0.25
    # bilinear warping (πf/fs)²/3 + 1e-4 as in test_weighted_rms_of_sinusoid
    assert ix.vdv(acc, DT, "Wk", skip=10.0) == pytest.approx(
        expected, rel=1e-4 + (math.pi * f / FS) ** 2 / 3
    )


def test_point_total_impact_unloading():
    assert ix.point_vibration_total(0.1, 0.2, 0.3) == pytest.approx(
        math.sqrt(0.14**2 + 0.28**2 + 0.3**2), rel=1e-15
    )
    assert ix.point_vibration_total(0.1, 0.2, 0.3, k=(1, 1, 1)) == pytest.approx(
        math.sqrt(0.14), rel=1e-15
    )
    static = -np.sin(np.linspace(0, np.pi, 101)) * 0.01  # m
    dynamic = 1.25 * static  # peak 1.25× the quasi-static one
    assert ix.impact_factor(dynamic, static) == pytest.approx(0.25, rel=1e-12)
    forces = np.array([[30e3, 20e3], [15e3, 25e3], [45e3, 5e3]])  # N
    assert ix.unloading_margin(forces, [30e3, 20e3]) == pytest.approx(0.25)
    assert ix.unloading_margin(forces, 25e3) == pytest.approx(0.2)


def test_comfort_summary_keys_and_values():
    t = np.arange(int(12 * FS)) * DT
    av = 0.3 * np.sin(2 * np.pi * 2.0 * t)
    al = 0.2 * np.sin(2 * np.pi * 1.0 * t)
    s = ix.comfort_summary(av, al, DT, skip=4.0)
    assert set(s) == {
        "sperling_v",
        "sperling_l",
        "aw_v",
        "aw_l",
        "av",
        "vdv_v",
        "vdv_l",
        "mtvv_v",
        "mtvv_l",
    }
    assert all(isinstance(v, float) for v in s.values())
    # every entry against its oracle: Sperling by hand (on-bin tones, exact),
    # a_w = |W|A/√2 (tolerance as in test_weighted_rms_of_sinusoid)
    assert s["sperling_v"] == pytest.approx(_w_by_hand(30.0, 2.0, 0.325 * 4.0), rel=1e-10)
    assert s["sperling_l"] == pytest.approx(_w_by_hand(20.0, 1.0, 0.8), rel=1e-10)
    awv = ix.iso2631_weight_magnitude("Wk", 2.0) * 0.3 / math.sqrt(2)
    awl = ix.iso2631_weight_magnitude("Wd", 1.0) * 0.2 / math.sqrt(2)
    assert s["aw_v"] == pytest.approx(awv, rel=2e-4)
    assert s["aw_l"] == pytest.approx(awl, rel=2e-4)
    assert s["av"] == pytest.approx(math.hypot(awv, awl), rel=2e-4)  # k = (1, 1, 1)
    # MTVV includes the start-up transient, so it is at least the settled value
    assert s["mtvv_v"] >= awv * (1 - 2e-4)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------

GOOD = np.sin(np.arange(5000) * DT * 2 * np.pi * 3.0)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: ix.sperling(GOOD, 0.0), r"dt \[s\].*> 0"),
        (lambda: ix.sperling(GOOD, -1e-3), r"dt \[s\]"),
        (lambda: ix.sperling(GOOD, float("nan")), r"dt \[s\]"),
        (lambda: ix.sperling(GOOD.reshape(50, 100), DT), r"acc \[m/s²\].*1-D"),
        (lambda: ix.sperling(np.r_[GOOD[:-1], np.nan], DT), r"acc \[m/s²\].*finite"),
        (lambda: ix.sperling(GOOD[:1000], DT), r"too short.*≥ 2 s"),
        (lambda: ix.sperling(GOOD, 0.02), r"dt \[s\].*too coarse"),
        (lambda: ix.sperling(GOOD, DT, "sideways"), r"direction"),
        (lambda: ix.sperling(GOOD, DT, method="welch"), r"method"),
        (lambda: ix.sperling(GOOD, DT, band=(0.1, 40)), r"band \[Hz\]"),
        (lambda: ix.iso2631_weighting("Wz", FS), r"weighting name"),
        (lambda: ix.iso2631_weighting("Wk", 150.0), r"fs \[Hz\].*> 200"),
        (lambda: ix.iso2631_weight_magnitude("Wk", -1.0), r"f \[Hz\]"),
        (lambda: ix.weighted_rms(GOOD[:2000], DT, "Wk"), r"too short.*≥ 2.5 s"),
        (lambda: ix.weighted_rms(GOOD, DT, "Wk", skip=10.0), r"skip \[s\]"),
        (lambda: ix.weighted_rms(GOOD, DT, np.ones((2, 5))), r"sos"),
        (lambda: ix.running_rms(GOOD, DT, tau=0.0), r"tau \[s\]"),
        (lambda: ix.running_rms(GOOD, DT, mode="peak"), r"mode"),
        (lambda: ix.vdv(GOOD, 0.0), r"dt \[s\]"),
        (lambda: ix.point_vibration_total(-0.1, 0, 0), r"awx \[m/s²\]"),
        (lambda: ix.point_vibration_total(0.1, 0, 0, k=(1, 1)), r"k \[dimensionless\]"),
        (lambda: ix.impact_factor([1.0], [0.0]), r"static.*non-zero"),
        (lambda: ix.impact_factor([np.nan], [1.0]), r"dynamic"),
        (lambda: ix.unloading_margin([1.0, 2.0], 0.0), r"preload \[N\].*> 0"),
        (lambda: ix.unloading_margin(np.ones((3, 2)), [1.0, 1.0, 1.0]), r"preload \[N\].*shape"),
        (lambda: ix.comfort_summary(GOOD, GOOD[:-1], DT), r"same length"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_non_numeric_input_raises_type_error():
    with pytest.raises(TypeError, match=r"dt \[s\]"):
        ix.sperling(GOOD, "fast")
    with pytest.raises(TypeError, match=r"acc \[m/s²\]"):
        ix.weighted_rms(["a", "b"], DT, None)


# ---------------------------------------------------------------------------
# peer cross-check: phonometry (ISO 8041-1 / ISO 2631-1, independent code).
# phonometry ≥ 3 requires Python ≥ 3.13; on older interpreters this is skipped.
# ---------------------------------------------------------------------------


def _peer():
    return pytest.importorskip("phonometry.vibration.human_vibration")


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_peer_phonometry_weighting_magnitude(name):
    hv = _peer()
    f = np.logspace(-2, math.log10(400.0), 300)
    # both evaluate the same closed-form analog cascade: round-off only
    np.testing.assert_allclose(
        ix.iso2631_weight_magnitude(name, f), hv.weighting_factors(name, f), rtol=1e-12
    )


def test_peer_phonometry_time_domain_metrics():
    hv = _peer()
    rng = np.random.default_rng(7)
    n = int(20 * FS)
    raw = signal.sosfilt(signal.butter(4, 20.0, fs=FS, output="sos"), rng.standard_normal(n))
    # The peer weights in the frequency domain with the exact analog response
    # (circular); our filter is the causal bilinear one. Compare a_w away from
    # the ends; content is below ~25 Hz where the warping error is < 0.25 %,
    # plus the different start-up / wrap-around handling over the first 5 s.
    # Measured: 7.5e-5 (Wk), 6.1e-5 (Wd); 1e-3 leaves room for the warping
    # bound of the band's upper edge without hiding a wrong weighting (Wk and
    # Wd a_w differ by a factor ~2 on this signal).
    sl = slice(int(5 * FS), int(18 * FS))
    for name in ("Wk", "Wd"):
        peer_w = hv.apply_weighting(raw, FS, name)
        ours_w = signal.sosfilt(ix.iso2631_weighting(name, FS), raw)
        assert math.sqrt(np.mean(ours_w[sl] ** 2)) == pytest.approx(
            math.sqrt(np.mean(peer_w[sl] ** 2)), rel=1e-3
        )
    # running r.m.s. / MTVV / VDV on the same weighted signal. The peer sums
    # rectangles over the window, we use the trapezoid rule; for t ≥ τ the two
    # mean squares differ by exactly dt/(2τ)·(a²(t−τ) − a²(t)), so the bound
    # below is that identity's maximum (1e-12 for round-off).
    x = ours_w
    x2max = float(np.max(x**2))
    ms_ours = ix.running_rms(x, DT, 1.0)[int(FS) :] ** 2
    ms_peer = hv.running_rms(x, FS, integration_time=1.0)[int(FS) :] ** 2
    assert np.max(np.abs(ms_ours - ms_peer)) <= DT / 2 * x2max + 1e-12
    # (MTVV may sit in the first τ, where the start terms make it ≤ dt·max a²)
    assert abs(ix.mtvv(x, DT, None) ** 2 - hv.mtvv(x, FS) ** 2) <= DT * x2max + 1e-12
    assert ix.vdv(x, DT, None) == pytest.approx(hv.vibration_dose_value(x, FS), rel=1e-12)
