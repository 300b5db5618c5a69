"""Verification cases: comfort weightings and indices, irregularity statistics.

Oracles: ISO 2631-1 Table 3 as printed, GB 5599's formula evaluated by hand for single and
summed sinusoids, closed forms of the r.m.s. and VDV of a sinusoid, the ISO 8608 PSD
integral, the standard error of a sample variance, Welch's estimate and the Lagrange
remainder of the profile interpolation.
"""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import scipy.integrate
import scipy.signal

from ...assessment import indices as ix
from ...model.irregularity import Irregularity
from .._framework import Check, Convergence, case, observed_order
from ..published import SPERLING_CASES, WD_10HZ_PRINTED, iso2631_table3, sperling_by_hand

FS = 1000.0  # the simulator's usual output rate [Hz]
DT = 1.0 / FS


def _warp_bound(f: float) -> float:
    """Relative error of the bilinear (digital) weighting at f [Hz] for fs = FS: the
    response at f is the analog one at f (1 + (pi f/fs)^2/3), and |d ln W/d ln f| <= 2 in
    the roll-offs; plus 1e-4 for the pre-warped corners of the step section."""
    return 2.0 * (math.pi * f / FS) ** 2 / 3.0 + 1e-4


@case("comfort", "ISO 2631-1 Table 3 weighting factors")
def iso2631_table(quick: bool) -> list:
    rows = iso2631_table3()
    if quick:
        rows = rows[::5]
    out = []
    for name, f, printed in rows:
        got = 1000.0 * float(ix.iso2631_weight_magnitude(name, f))
        unit = float(10.0 ** Decimal(printed).as_tuple().exponent)
        ref = float(printed)
        note = (
            "Table 3 prints 3 significant figures at nominal band frequencies: one "
            "unit of the last printed digit"
        )
        if name == "Wd" and f == 10.0 and printed == WD_10HZ_PRINTED:
            # the printed 212 contradicts Annex A and its neighbours (1/f roll-off: 202)
            ref, note = (
                202.0,
                (
                    "Wd at 10 Hz: Table 3 prints 212, which contradicts the "
                    "standard's Annex A and its 1/f neighbours (202)"
                ),
            )
        out.append(
            Check(
                "comfort",
                f"{name} at {f:g} Hz",
                f"1000 |{name}(f)| [-]",
                got,
                ref,
                unit,
                mode="abs",
                note=note,
            )
        )
    return out


@case("comfort", "digital weighting filters vs analog magnitude")
def digital_weighting(quick: bool) -> list:
    out = []
    f = np.logspace(-1, np.log10(31.5), 200 if quick else 800)
    for name in ("Wk", "Wd"):
        _, h = scipy.signal.sosfreqz(ix.iso2631_weighting(name, FS), worN=f, fs=FS)
        rel = np.abs(np.abs(h) / ix.iso2631_weight_magnitude(name, f) - 1.0)
        out.append(
            Check(
                "comfort",
                f"{name} sos at fs = {FS:g} Hz, 0.1-31.5 Hz",
                "max relative magnitude error [-]",
                float(rel.max()),
                0.0,
                _warp_bound(31.5),
                mode="abs",
                note="bilinear warping bound 2 (pi f/fs)^2 / 3 + 1e-4 at 31.5 Hz",
            )
        )
    return out


@case("comfort", "weighted r.m.s. and VDV of sinusoids")
def weighted_rms(quick: bool) -> list:
    amp = 1.7  # m/s^2
    t = np.arange(int(30 * FS)) * DT
    out = []
    freqs = (1.0, 8.0) if quick else (0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5)
    note = (
        "skip 10 s (slowest pole decays to 2e-8); tolerance: the bilinear warping "
        "bound (pi f/fs)^2/3 + 1e-4"
    )
    for name in ("Wk", "Wd"):
        for f in freqs:
            acc = amp * np.sin(2 * np.pi * f * t)
            ref = float(ix.iso2631_weight_magnitude(name, f)) * amp / math.sqrt(2.0)
            out.append(
                Check(
                    "comfort",
                    f"{name}, {amp} m/s^2 at {f:g} Hz",
                    "a_w [m/s^2]",
                    ix.weighted_rms(acc, DT, name, skip=10.0),
                    ref,
                    (math.pi * f / FS) ** 2 / 3.0 + 1e-4,
                    note=note,
                )
            )
    # VDV: int A^4 sin^4 = 3 A^4 T / 8 over whole cycles; the sample sum is exact there
    f, dur = 3.0, 8.0
    acc = 1.5 * np.sin(2 * np.pi * f * np.arange(int(dur * FS)) * DT)
    out.append(
        Check(
            "comfort",
            "unweighted, 1.5 m/s^2 at 3 Hz for 8 s",
            "VDV [m/s^1.75]",
            ix.vdv(acc, DT, None),
            1.5 * (3 * dur / 8) ** 0.25,
            1e-12,
            note="whole cycles: the sample sum of sin^4 equals the integral",
        )
    )
    return out


@case("comfort", "Sperling index (GB 5599) of sinusoids")
def sperling(quick: bool) -> list:
    amp = 0.8  # m/s^2 = 80 cm/s^2
    t = np.arange(int(10 * FS)) * DT  # every frequency below falls on a 0.1 Hz FFT bin
    out = []
    note = "on-bin tones: exact up to FFT round-off"
    cases = SPERLING_CASES[::2] if quick else SPERLING_CASES
    for direction, f, corr in cases:
        acc = amp * np.sin(2 * np.pi * f * t + 0.3)
        for method in ("fft", "filter"):
            out.append(
                Check(
                    "comfort",
                    f"{direction}, 80 cm/s^2 at {f:g} Hz ({method})",
                    "W [-]",
                    ix.sperling(acc, DT, direction, method),
                    sperling_by_hand(80.0, f, corr),
                    1e-10,
                    note=note,
                )
            )
    comps = [
        (0.5, 1.0, 0.325 * 1.0),
        (0.3, 4.0, 0.325 * 16.0),
        (0.2, 12.0, 400.0 / 144.0),
        (0.1, 25.0, 1.0),
    ]
    acc = sum(a * np.cos(2 * np.pi * f * t + k) for k, (a, f, _) in enumerate(comps))
    w_i = [sperling_by_hand(100.0 * a, f, c) for a, f, c in comps]
    out.append(
        Check(
            "comfort",
            "vertical, four tones (fft)",
            "W [-]",
            ix.sperling(acc, DT, "vertical", "fft"),
            sum(w**10 for w in w_i) ** 0.1,
            1e-10,
            note="W = (sum W_i^10)^0.1 over the tones",
        )
    )
    return out


# ---------------------------------------------------------------------------------------------
# irregularity statistics
# ---------------------------------------------------------------------------------------------
G0 = 16e-6  # ISO 8608 class-A-like running-surface level used by the default [m^3]
N_LO, N_HI = 1.0 / 80.0, 1.0 / 0.5  # the default wavelength band 0.5-80 m [1/m]


def _iso(n, g0=G0):
    return g0 * (n / 0.1) ** -2


def _band_integral(g0=G0) -> float:
    return scipy.integrate.quad(lambda n: _iso(n, g0), N_LO, N_HI, limit=200)[0]


@case("irregularity", "variance of the ISO 8608 profile")
def irregularity_variance(quick: bool) -> list:
    irr = Irregularity.iso8608(g0=G0, seed=3)
    p = irr.surfaces[0]
    dn = p.dn
    edges = N_LO + dn * np.arange(len(p.frequencies) + 1)
    exact = _band_integral()
    # midpoint rule on each harmonic cell: |error| <= dn^3/24 max|G''|, G'' = 6 G0 0.01 n^-4
    bound = float(np.sum(dn**3 / 24 * 6 * G0 * 0.01 * edges[:-1] ** -4))
    out = [
        Check(
            "irregularity",
            "harmonic amplitudes, seed 3",
            "variance sum A_k^2/2 [m^2]",
            p.variance,
            exact,
            bound / exact,
            note="midpoint-rule bound of the harmonic cells against int G dn",
        )
    ]
    n_seeds, length = (12, 400.0) if quick else (48, 400.0)
    est = [
        np.mean(Irregularity.iso8608(g0=G0, seed=s).grid(0.0, length).samples[0] ** 2)
        for s in range(n_seeds)
    ]
    sd_one = math.sqrt(
        scipy.integrate.quad(lambda n: _iso(n) ** 2, N_LO, N_HI, limit=200)[0] / length
    )
    out.append(
        Check(
            "irregularity",
            f"sample mean square over {length:g} m, {n_seeds} seeds",
            "mean over seeds [m^2]",
            float(np.mean(est)),
            exact,
            4 * sd_one / math.sqrt(n_seeds),
            mode="abs",
            note="4 standard errors of a Gaussian-process sample variance, "
            "sqrt(int G^2 dn / L) per seed",
        )
    )
    return out


@case("irregularity", "Welch PSD of the ISO 8608 profile")
def irregularity_psd(quick: bool) -> list:
    irr = Irregularity.iso8608(g0=G0, seed=11)
    p = irr.surfaces[0]
    g = irr.grid(0.0, 1.0 / p.dn)  # one full record before the profile repeats
    nper = 8192
    k_seg = 2 * g.samples.shape[1] // nper - 1
    out = []
    for face, level in ((0, G0), (1, 4e-6)):
        n, P = scipy.signal.welch(g.samples[face], fs=1.0 / g.dz, nperseg=nper)
        sel = (n >= 0.1) & (n <= 1.5)
        ratio = P[sel] / _iso(n[sel], level)
        out.append(
            Check(
                "irregularity",
                f"face {face}, G0 = {level:g} m^3, {sel.sum()} bins",
                "mean Welch PSD / target [-]",
                float(ratio.mean()),
                1.0,
                4 / math.sqrt(sel.sum() * k_seg) * 1.5,
                mode="abs",
                note="Welch bins ~ chi^2 with 2K dof (K Hann segments): 4 standard "
                "errors of the mean over the bins, x1.5 for bin overlap",
            )
        )
        if face == 0:
            slope = float(np.polyfit(np.log(n[sel]), np.log(P[sel]), 1)[0])
            out.append(
                Check(
                    "irregularity",
                    "face 0, 0.1-1.5 1/m",
                    "log-log PSD slope [-]",
                    slope,
                    -2.0,
                    0.1,
                    mode="abs",
                    note="ISO 8608 slope -2; 0.1 for the scatter of the estimate",
                )
            )
    return out


@case("irregularity", "profile interpolation convergence")
def irregularity_interpolation(quick: bool) -> list:
    lam = 1.3  # m
    irr = Irregularity.sine(2e-3, lam, phase=0.4)
    z = np.linspace(0.05, 9.9, 3001)
    r_ex, dr_ex = irr.profiles(z)[0], irr.slopes(z)[0]
    dzs = [lam / m for m in ((10, 20, 40) if quick else (10, 14, 20, 28, 40, 56))]
    ev, es = [], []
    for dz in dzs:
        r, dr = irr.grid(0.0, 10.0, dz=dz).evaluate(z)
        ev.append(np.abs(r[0] - r_ex).max() / 2e-3)
        es.append(np.abs(dr[0] - dr_ex).max() / (2e-3 * 2 * np.pi / lam))
    out = [
        Convergence(
            "irregularity",
            "profile_interpolation",
            "4-point cubic interpolation of a 1.3 m sine profile (value)",
            dzs,
            ev,
            "grid spacing dz [m]",
            4.0,
            ylabel="max error / amplitude [-]",
        ),
        Convergence(
            "irregularity",
            "profile_slope_interpolation",
            "4-point cubic interpolation of a 1.3 m sine profile (slope)",
            dzs,
            es,
            "grid spacing dz [m]",
            3.0,
            ylabel="max slope error / slope amplitude [-]",
        ),
    ]
    note = "asymptotic orders 4 (value) and 3 (slope); 0.3 for the pre-asymptotic range"
    grid = f"sine profile, dz = lambda/10 ... lambda/40 ({len(dzs)} grids)"
    out.append(
        Check(
            "irregularity",
            grid,
            "observed order, value [-]",
            observed_order(dzs, ev),
            4.0,
            0.3,
            mode="abs",
            note=note,
        )
    )
    out.append(
        Check(
            "irregularity",
            grid,
            "observed order, slope [-]",
            observed_order(dzs, es),
            3.0,
            0.3,
            mode="abs",
            note=note,
        )
    )
    return out
