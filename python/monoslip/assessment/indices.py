"""Ride-comfort and impact indices computed from simulated time histories.

Every function here works on plain NumPy arrays sampled at a constant step
``dt`` [s]. Units: accelerations in m/s², time in s, frequencies in Hz, forces
in N. The formulas and their units are collected in ``docs/indices.md``.

Contents
--------
* Sperling ride index, GB 5599-85 form, vertical and lateral
  (:func:`sperling`).
* ISO 2631-1:1997 frequency weightings Wk (vertical) and Wd (horizontal):
  analog magnitude (:func:`iso2631_weight_magnitude`) and a digital filter
  (:func:`iso2631_weighting`); weighted r.m.s. (:func:`weighted_rms`), running
  r.m.s. (:func:`running_rms`), MTVV (:func:`mtvv`), VDV (:func:`vdv`) and the
  point vibration total value (:func:`point_vibration_total`).
* Impact factor (:func:`impact_factor`) and the tyre unloading margin
  (:func:`unloading_margin`).
* The EN 1990 A2.4.4.2.1 deck-acceleration band (:func:`en1990_band`) and the peak of an
  acceleration low-pass filtered to it (:func:`band_limited_peak`).
* :func:`comfort_summary`, a dict of the named comfort numbers of one floor
  point.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..foundation import validate as check
from ..model.channels import COMFORT_KEYS


def _signal():
    """``scipy.signal``, imported where a filter is designed or applied: the import pulls
    in scipy.stats (about 0.7 s), which commands that compute no index need not pay."""
    from scipy import signal

    return signal


__all__ = [
    "EN1990_FILTER_ORDER",
    "ISO2631_WEIGHTINGS",
    "SPERLING_BAND",
    "band_limited_peak",
    "comfort_summary",
    "en1990_band",
    "impact_factor",
    "iso2631_weight_magnitude",
    "iso2631_weighting",
    "mtvv",
    "point_vibration_total",
    "running_rms",
    "sperling",
    "sperling_correction",
    "unloading_margin",
    "vdv",
    "weighted_rms",
]

Weighting = str | None | NDArray[np.float64]

# ---------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------


def _check_dt(dt: float) -> float:
    return check.positive("dt", dt, "s")


def _check_record(acc: ArrayLike, name: str = "acc", min_len: int = 2) -> NDArray[np.float64]:
    return check.real_array(name, acc, "m/s²", ndim=1, min_len=min_len)


def _check_duration(n: int, dt: float, need: float, name: str, why: str) -> None:
    if n * dt < need * (1.0 - 1e-12):
        raise ValueError(
            f"{name} [m/s²] record is too short: {n} samples × dt = {n * dt:g} s, "
            f"needs a duration ≥ {need:g} s ({why})"
        )


# ---------------------------------------------------------------------------
# EN 1990 A2.4.4.2.1: deck acceleration over the band it specifies
# ---------------------------------------------------------------------------

#: Butterworth order of each pass of the zero-phase low-pass of :func:`band_limited_peak`
#: (forward and backward: the combined magnitude is 1 / (1 + (f/f_c)^(2 n)), a roll-off of
#: 12 n dB per octave, 48 dB for n = 4)
EN1990_FILTER_ORDER = 4
#: the lower bound of the EN 1990 A2.4.4.2.1 band [Hz]
EN1990_MIN_BAND = 30.0


def en1990_band(f1: float, f3: float) -> float:
    """Upper frequency of the EN 1990 A2.4.4.2.1 deck-acceleration check [Hz]:
    max(30 Hz, 1.5 f1, f3).

    Parameters
    ----------
    f1 : float
        Frequency of the fundamental (first vertical bending) mode of the member [Hz], > 0.
    f3 : float
        Frequency of its third (vertical bending) mode [Hz], >= f1.
    """
    f1 = check.positive("f1", f1, "Hz")
    f3 = check.real("f3", f3, "Hz", low=f1)
    return max(EN1990_MIN_BAND, 1.5 * f1, f3)


def band_limited_peak(acc: ArrayLike, dt: float, f_max: float, axis: int = -1):
    """Peak |a| of an acceleration low-pass filtered to ``f_max`` (EN 1990 A2.4.4.2.1:
    "frequencies up to" f_max): a Butterworth low-pass of order
    :data:`EN1990_FILTER_ORDER` run forward and backward (``scipy.signal.sosfiltfilt``:
    zero phase, so the filtered peak is not shifted or skewed in time), its cut-off placed
    so that the combined gain at ``f_max`` is 1/sqrt(2) (-3 dB, the band edge).

    The combined magnitude is G(f) = 1 / (1 + (f / f_c)^(2 n)), monotonic (no ripple):
    a component at f keeps G(f) of its amplitude, e.g. 1 - 7e-8 at 5 Hz and 4.7e-8 at
    200 Hz for f_max = 30 Hz.

    Parameters
    ----------
    acc : array_like
        Acceleration history [m/s^2] sampled at ``dt`` along ``axis`` (one or more
        histories), at least 32 samples.
    dt : float
        Sample step [s], > 0.
    f_max : float
        Upper band frequency [Hz], in (0, Nyquist = 1 / (2 dt)).
    axis : int
        Time axis of ``acc``.

    Returns
    -------
    float or ndarray
        max |filtered a| [m/s^2] along ``axis``.
    """
    dt = _check_dt(dt)
    nyquist = 0.5 / dt
    f_max = check.real("f_max", f_max, "Hz", low=0.0, high=nyquist, low_open=True, high_open=True)
    a = np.asarray(acc, dtype=float)
    if a.ndim == 0 or a.shape[axis] < 32:
        raise ValueError(f"acc [m/s²]: needs at least 32 samples along axis {axis}")
    if not np.all(np.isfinite(a)):
        raise ValueError("acc [m/s²]: contains NaN or inf")
    n = EN1990_FILTER_ORDER
    # G(f_max) = 1/sqrt(2)  <=>  (f_max / f_c)^(2 n) = sqrt(2) - 1
    f_c = f_max * (math.sqrt(2.0) - 1.0) ** (-1.0 / (2 * n))
    if f_c >= nyquist:  # the band reaches past the sampled one: nothing to take away
        return np.max(np.abs(a), axis=axis)
    sos = _signal().butter(n, f_c, btype="low", fs=1.0 / dt, output="sos")
    # edge padding of four periods of the cut-off, the filter's ringing (scipy's default,
    # 3 (2 n_sections + 1) samples, leaves 4e-4 of a 200 Hz sine's edge transient)
    pad = min(a.shape[axis] - 1, math.ceil(4.0 / (f_c * dt)))
    return np.max(np.abs(_signal().sosfiltfilt(sos, a, axis=axis, padlen=pad)), axis=axis)


def en1990_gain(f: ArrayLike, f_max: float) -> NDArray[np.float64]:
    """Combined (forward and backward) magnitude of the filter of
    :func:`band_limited_peak` at frequencies ``f`` [Hz]: 1 / (1 + (f / f_c)^(2 n))."""
    n = EN1990_FILTER_ORDER
    f_c = f_max * (math.sqrt(2.0) - 1.0) ** (-1.0 / (2 * n))
    return 1.0 / (1.0 + (np.asarray(f, dtype=float) / f_c) ** (2 * n))


# ---------------------------------------------------------------------------
# Sperling ride index (GB 5599-85)
# ---------------------------------------------------------------------------

#: Default frequency band [Hz] over which Sperling components are summed.
SPERLING_BAND: tuple[float, float] = (0.5, 40.0)


def sperling_correction(f: ArrayLike, direction: str = "vertical") -> NDArray[np.float64]:
    """Frequency correction factor F(f) of the GB 5599-85 Sperling index.

    Vertical: ``0.325 f²`` (0.5–5.9 Hz), ``400/f²`` (5.9–20 Hz), ``1`` (> 20 Hz).
    Lateral:  ``0.8 f²``   (0.5–5.4 Hz), ``650/f²`` (5.4–26 Hz), ``1`` (> 26 Hz).
    Below 0.5 Hz the factor is not defined by the standard; 0 is returned.

    Parameters
    ----------
    f : array_like
        Frequency [Hz], ≥ 0.
    direction : {"vertical", "lateral"}
        Direction of the acceleration.

    Returns
    -------
    numpy.ndarray
        F(f) [dimensionless], same shape as ``f``.
    """
    f = check.real_array("f", f, "Hz", low=0.0)
    check.choice("direction", direction, ("vertical", "lateral"))
    if direction == "vertical":
        c, f_a, k_b, f_b = 0.325, 5.9, 400.0, 20.0
    else:
        c, f_a, k_b, f_b = 0.8, 5.4, 650.0, 26.0
    with np.errstate(divide="ignore"):
        out = np.where(
            f < f_a, c * f**2, np.where(f <= f_b, k_b / np.where(f > 0, f, 1.0) ** 2, 1.0)
        )
    return np.where(f < 0.5, 0.0, out)


def _sperling_gain(
    f: NDArray[np.float64], direction: str, band: tuple[float, float]
) -> NDArray[np.float64]:
    """B(f) = 0.896^(10/3) (F(f)/f)^(1/3) [(cm/s²)^-1 scaling], zero outside ``band``."""
    ff = np.where(f > 0, f, 1.0)
    b = 0.896 ** (10.0 / 3.0) * (sperling_correction(f, direction) / ff) ** (1.0 / 3.0)
    return np.where((f >= band[0]) & (f <= band[1]) & (f > 0), b, 0.0)


def sperling(
    acc: ArrayLike,
    dt: float,
    direction: str = "vertical",
    method: str = "fft",
    band: tuple[float, float] = SPERLING_BAND,
) -> float:
    """Sperling ride index W (GB 5599-85 form).

    For one harmonic component of amplitude A [cm/s²] at frequency f [Hz]

        W_i = 0.896 · (A_i³ · F(f_i) / f_i)^0.1

    with the correction F(f) of :func:`sperling_correction`; components are
    combined as ``W = (Σ W_i^10)^0.1``. Writing
    ``B(f) = 0.896^(10/3) · (F(f)/f)^(1/3)`` gives ``W_i = (A_i B(f_i))^0.3``.

    Two ways of obtaining the components from a sampled record are offered:

    ``method="fft"`` (default)
        The record (mean kept, **no window** — rectangular) is transformed
        with a real FFT; the one-sided amplitude spectrum
        ``A_k = 2|X_k|/N`` (k = 1 … N/2−1; the Nyquist bin ``|X_k|/N``) gives one
        component per bin, f_k = k/(N·dt). Bins with f_k inside ``band`` are
        summed: ``W = (Σ_k (A_k B(f_k))³)^0.1``. A sinusoid that completes an
        integer number of cycles in the record lands in one bin with its exact
        amplitude. Note the usual caveats: off-bin tones leak into several
        bins, and for broadband signals the result depends on the record
        length (bin width), as with every per-bin Sperling evaluation. A Hann
        window is *not* used because it spreads one tone over three bins and
        raises Σ A³ by 1.25 (W by 2.3 %).
    ``method="filter"`` (spectral-filter variant)
        The record is weighted by the zero-phase spectral filter B(f) (FFT,
        multiply by B(f_k), zero outside ``band``, inverse FFT) and the r.m.s.
        value a_B of the weighted record [cm/s²] gives

            W = (√2 · a_B)^0.3 = (Σ_k (A_k B(f_k))²)^0.15,

        i.e. the weighted signal is treated as one equivalent sinusoid. Equal
        to ``"fft"`` for a single tone; for several tones the components are
        combined in energy (power 2) instead of the power 3 of Σ W^10, and the
        result does not depend on the record length for random signals.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration history [m/s²] (converted to cm/s² internally).
    dt : float
        Sampling step [s], > 0; the Nyquist frequency 1/(2 dt) must be ≥
        ``band[1]``.
    direction : {"vertical", "lateral"}
        Selects the correction F(f).
    method : {"fft", "filter"}
        Component extraction, see above.
    band : (float, float)
        Frequency band [Hz] of the evaluation, 0.5 ≤ band[0] < band[1];
        default (0.5, 40). The record must last at least 1/band[0] s so that
        the first bin lies inside the band.

    Returns
    -------
    float
        Sperling index W [dimensionless]; 0 for a record with no content in
        the band.
    """
    dt = _check_dt(dt)
    a = _check_record(acc)
    check.choice("direction", direction, ("vertical", "lateral"))
    check.choice("method", method, ("fft", "filter"))
    try:
        f_lo, f_hi = (float(band[0]), float(band[1]))
    except (TypeError, ValueError, IndexError):
        raise TypeError("band [Hz] must be a pair (f_low, f_high)") from None
    if not (math.isfinite(f_lo) and math.isfinite(f_hi) and 0.5 <= f_lo < f_hi):
        raise ValueError(f"band [Hz] must satisfy 0.5 ≤ f_low < f_high (finite), got {band!r}")
    if f_hi > 0.5 / dt:
        raise ValueError(
            f"dt [s] = {dt:g} is too coarse for band[1] = {f_hi:g} Hz: need dt ≤ 1/(2·band[1]) = {0.5 / f_hi:g} s"
        )
    n = a.size
    _check_duration(n, dt, 1.0 / f_lo, "acc", f"one period of band[0] = {f_lo:g} Hz")

    a_cm = 100.0 * a
    x = np.fft.rfft(a_cm)
    f = np.fft.rfftfreq(n, dt)
    gain = _sperling_gain(f, direction, (f_lo, f_hi))
    if method == "fft":
        amp = 2.0 * np.abs(x) / n
        if n % 2 == 0:
            amp[-1] *= 0.5  # the Nyquist bin is not doubled
        amp[0] = 0.0
        return float(np.sum((amp * gain) ** 3) ** 0.1)
    weighted = np.fft.irfft(x * gain, n)
    rms = math.sqrt(float(np.mean(weighted**2)))
    return float((math.sqrt(2.0) * rms) ** 0.3)


# ---------------------------------------------------------------------------
# ISO 2631-1:1997 frequency weightings (Annex A)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _WeightingParams:
    """ISO 2631-1:1997 Table A.2 parameters [Hz and dimensionless Q]."""

    f1: float  # band-limiting high-pass corner, Q1 = 1/√2
    f2: float  # band-limiting low-pass corner, Q2 = 1/√2
    f3: float  # a–v transition zero (inf: none)
    f4: float  # a–v transition pole pair (inf: none)
    q4: float
    f5: float  # upward step zero pair (inf: no step)
    q5: float
    f6: float  # upward step pole pair
    q6: float


_INF = math.inf
_Q_BW = 1.0 / math.sqrt(2.0)

#: ISO 2631-1:1997 Table A.2 parameters of the weightings offered here.
ISO2631_WEIGHTINGS: dict[str, _WeightingParams] = {
    # vertical z, seated/standing/recumbent (health, comfort, perception)
    "Wk": _WeightingParams(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    # horizontal x and y
    "Wd": _WeightingParams(0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0),
}


def _params(name: str) -> _WeightingParams:
    check.choice("weighting name", name, ISO2631_WEIGHTINGS)
    return ISO2631_WEIGHTINGS[name]


def _pair(w: float, q: float) -> NDArray[np.complex128]:
    """Roots of s² + (w/q) s + w² [rad/s]."""
    return np.roots([1.0, w / q, w * w]).astype(np.complex128)


def _analog_zpk(name: str, warp=None) -> tuple[NDArray, NDArray, float]:
    """Analog zpk of the full weighting H = Hh·Hl·Ht·Hs (s in rad/s).

    ``warp`` maps a corner angular frequency [rad/s] to the one actually used
    (pre-warping for the bilinear transform); identity if None.
    """
    p = _params(name)
    wf = (lambda w: w) if warp is None else warp
    w1 = wf(2 * math.pi * p.f1)
    w2 = wf(2 * math.pi * p.f2)
    zeros: list[complex] = [0.0, 0.0]  # Hh = s² / (s² + w1/Q1 s + w1²)
    poles = list(_pair(w1, _Q_BW)) + list(_pair(w2, _Q_BW))
    k = w2 * w2  # Hl = w2² / (s² + w2/Q2 s + w2²)
    if math.isfinite(p.f4):  # Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s²/w4²)
        w4 = wf(2 * math.pi * p.f4)
        poles += list(_pair(w4, p.q4))
        k *= w4 * w4
        if math.isfinite(p.f3):
            w3 = wf(2 * math.pi * p.f3)
            zeros.append(-w3)
            k /= w3
    if math.isfinite(p.f5) and math.isfinite(p.f6):
        # Hs = (s² + w5/Q5 s + w5²)/(s² + w6/Q6 s + w6²): gain (f5/f6)² at DC, 1 at high f
        w5 = wf(2 * math.pi * p.f5)
        w6 = wf(2 * math.pi * p.f6)
        zeros += list(_pair(w5, p.q5))
        poles += list(_pair(w6, p.q6))
    return np.array(zeros, dtype=np.complex128), np.array(poles, dtype=np.complex128), float(k)


def iso2631_weight_magnitude(name: str, f: ArrayLike) -> NDArray[np.float64]:
    """Analog magnitude |W(f)| of an ISO 2631-1:1997 frequency weighting.

    ``H(s) = Hh(s) Hl(s) Ht(s) Hs(s)`` with (Annex A, ω = 2πf, Q1 = Q2 = 1/√2)

    * ``Hh = 1 / (1 + ω1/(Q1 s) + (ω1/s)²)``           band-limiting high-pass
    * ``Hl = 1 / (1 + s/(Q2 ω2) + (s/ω2)²)``           band-limiting low-pass
    * ``Ht = (1 + s/ω3) / (1 + s/(Q4 ω4) + (s/ω4)²)``  acceleration–velocity transition
    * ``Hs = (1 + s/(Q5 ω5) + (s/ω5)²) / (1 + s/(Q6 ω6) + (s/ω6)²) · (ω5/ω6)²``  upward step

    and the Table A.2 parameters in :data:`ISO2631_WEIGHTINGS`
    (Wk: f1 0.4, f2 100, f3 = f4 12.5, Q4 0.63, f5 2.37, Q5 0.91, f6 3.35,
    Q6 0.91; Wd: f1 0.4, f2 100, f3 = f4 2.0, Q4 0.63, no step).

    Parameters
    ----------
    name : {"Wk", "Wd"}
        Weighting.
    f : array_like
        Frequency [Hz], finite and ≥ 0.

    Returns
    -------
    numpy.ndarray
        |W(f)| [dimensionless], same shape as ``f``.
    """
    z, p, k = _analog_zpk(name)
    f = check.real_array("f", f, "Hz", low=0.0)
    _, h = _signal().freqs_zpk(z, p, k, worN=2 * math.pi * f.ravel())
    return np.abs(h).reshape(f.shape)


def iso2631_weighting(name: str = "Wk", fs: float = 1000.0) -> NDArray[np.float64]:
    """Digital ISO 2631-1 weighting filter as second-order sections.

    The analog filter of :func:`iso2631_weight_magnitude` is discretised with
    the bilinear transform (``scipy.signal.bilinear_zpk``), each corner
    frequency ω_i being pre-warped to ``2 fs tan(ω_i / (2 fs))`` so that every
    section keeps its corner. What remains is the bilinear frequency
    compression away from the corners: the digital response at f is the
    analog one at about f·(1 + (πf/fs)²/3), so at fs = 1000 Hz the magnitude
    is within 0.35 % of the analog |W(f)| up to 31.5 Hz and within 3.4 % up
    to 100 Hz (measured in tests/test_indices.py). Use fs ≥ 2000 Hz (0.9 % at
    100 Hz) if content near 100 Hz matters.

    Parameters
    ----------
    name : {"Wk", "Wd"}
        Weighting.
    fs : float
        Sampling frequency [Hz], must exceed 2·f2 = 200 Hz (the band-limiting
        low-pass corner has to lie below the Nyquist frequency).

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        ``sos`` array for ``scipy.signal.sosfilt``.
    """
    p = _params(name)
    fs = check.positive("fs", fs, "Hz")
    if fs <= 2.0 * p.f2:
        raise ValueError(
            f"fs [Hz] must be > {2 * p.f2:g} (twice the band-limiting corner f2), got {fs:g}"
        )

    return _weighting_sos(name, float(fs)).copy()


@functools.lru_cache(maxsize=32)
def _weighting_sos(name: str, fs: float) -> NDArray[np.float64]:
    """The design of :func:`iso2631_weighting` (checked arguments), cached and read-only: a
    run's summary filters 2 directions of every car at one rate."""

    def warp(w: float) -> float:
        return 2.0 * fs * math.tan(w / (2.0 * fs))

    z, pp, k = _analog_zpk(name, warp)
    zd, pd, kd = _signal().bilinear_zpk(z, pp, k, fs)
    sos = _signal().zpk2sos(zd, pd, kd)
    sos.setflags(write=False)
    return sos


def _apply_weighting(
    a: NDArray[np.float64], dt: float, weighting: Weighting, name: str = "acc"
) -> NDArray[np.float64]:
    if weighting is None:
        return a
    if isinstance(weighting, str):
        p = _params(weighting)
        _check_duration(
            a.shape[-1],
            dt,
            1.0 / p.f1,
            name,
            f"one period of the band-limiting corner f1 = {p.f1:g} Hz",
        )
        if 1.0 / dt <= 2.0 * p.f2:
            iso2631_weighting(weighting, 1.0 / dt)  # raises, naming fs
        sos = _weighting_sos(weighting, 1.0 / dt).copy()  # sosfilt needs a writable array
    else:
        sos = np.asarray(weighting, dtype=np.float64)
        if sos.ndim != 2 or sos.shape[1] != 6 or not np.all(np.isfinite(sos)):
            raise ValueError(
                "weighting must be 'Wk', 'Wd', None or a finite sos array of shape (n_sections, 6)"
            )
    return _signal().sosfilt(sos, a)


def _skip_samples(n: int, dt: float, skip: float, name: str = "acc") -> int:
    skip = check.nonnegative("skip", skip, "s")
    i0 = int(round(skip / dt))
    if i0 >= n:
        raise ValueError(
            f"skip [s] = {skip:g} must be shorter than the {name} record ({n * dt:g} s)"
        )
    return i0


def weighted_rms(
    acc: ArrayLike, dt: float, weighting: Weighting = "Wk", *, skip: float = 0.0
) -> float:
    """Frequency-weighted r.m.s. acceleration a_w (ISO 2631-1 Eq. 1).

    ``a_w = [ (1/T) ∫ a_w(t)² dt ]^½`` [m/s²], where a_w(t) is ``acc`` passed
    causally (from rest) through the digital weighting filter, and the average
    is the sample mean over t ≥ ``skip``.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Unweighted acceleration [m/s²].
    dt : float
        Sampling step [s], > 0; for a named weighting 1/dt must exceed 200 Hz.
    weighting : {"Wk", "Wd"}, None or sos array
        Weighting name, None (no weighting) or a ready ``sos`` array.
    skip : float
        Initial duration [s] excluded from the average (filter settling), ≥ 0.
        With a named weighting the record must last ≥ 1/f1 = 2.5 s.

    Returns
    -------
    float
        a_w [m/s²].
    """
    dt = _check_dt(dt)
    a = _check_record(acc)
    i0 = _skip_samples(a.size, dt, skip)
    aw = _apply_weighting(a, dt, weighting)[i0:]
    return math.sqrt(float(np.mean(aw**2)))


def running_rms(
    acc: ArrayLike,
    dt: float,
    tau: float = 1.0,
    *,
    weighting: Weighting = None,
    mode: str = "linear",
) -> NDArray[np.float64]:
    """Running r.m.s. a_w(t0) (ISO 2631-1 Eq. 2 or 3).

    ``mode="linear"`` (Eq. 2): ``a_w(t0) = [ (1/τ) ∫_{t0−τ}^{t0} a_w² dt ]^½``,
    the integral by the trapezoidal rule over a window of ``round(τ/dt)``
    steps; the signal before t = 0 is taken as zero (the value ramps up over
    the first τ).

    ``mode="exponential"`` (Eq. 3): ``a_w(t0) = [ (1/τ) ∫_{0}^{t0} a_w²
    exp((t − t0)/τ) dt ]^½``, i.e. the mean square follows
    ``τ y' + y = a_w²`` with the signal zero before t = 0, discretised with
    the trapezoidal rule.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration [m/s²] (already weighted unless ``weighting`` is given).
    dt : float
        Sampling step [s], > 0.
    tau : float
        Integration time [s], ≥ dt; ISO 2631-1 recommends 1 s.
    weighting : {"Wk", "Wd"}, None or sos array
        Weighting applied first (None: ``acc`` is used as is).
    mode : {"linear", "exponential"}
        Averaging, see above.

    Returns
    -------
    numpy.ndarray, shape (n,)
        a_w(t0) [m/s²] at every sample time t0 = i·dt.
    """
    dt = _check_dt(dt)
    a = _check_record(acc)
    tau = check.positive("tau", tau, "s")
    if tau < dt:
        raise ValueError(f"tau [s] must be ≥ dt = {dt:g}, got {tau:g}")
    check.choice("mode", mode, ("linear", "exponential"))
    return _running_rms_rows(_apply_weighting(a, dt, weighting), dt, tau, mode)


def _running_rms_rows(
    aw: NDArray[np.float64], dt: float, tau: float, mode: str
) -> NDArray[np.float64]:
    """:func:`running_rms` of already weighted records along the last axis (checked input)."""
    x2 = aw**2
    if mode == "linear":
        m = int(round(tau / dt))
        # cumulative trapezoid integral I[i] = ∫_0^{t_i} a² dt
        zero = np.zeros(x2.shape[:-1] + (1,))
        cum = np.concatenate(
            (zero, np.cumsum(0.5 * dt * (x2[..., 1:] + x2[..., :-1]), axis=-1)), axis=-1
        )
        n = cum.shape[-1]
        lagged = np.zeros_like(cum)
        if m < n:
            lagged[..., m:] = cum[..., : n - m]
        ms = (cum - lagged) / (m * dt)
    else:
        r = dt / (2.0 * tau)
        c = (1.0 - r) / (1.0 + r)
        b = r / (1.0 + r)
        ms = _signal().lfilter(
            [b, b], [1.0, -c], x2, axis=-1
        )  # y(0) = b·x0: trapezoid from x(-dt) = 0
    return np.sqrt(np.maximum(ms, 0.0))


def mtvv(
    acc: ArrayLike,
    dt: float,
    weighting: Weighting = "Wk",
    tau: float = 1.0,
    *,
    mode: str = "linear",
) -> float:
    """Maximum transient vibration value (ISO 2631-1 Eq. 4).

    ``MTVV = max_t0 a_w(t0)`` [m/s²], the largest running r.m.s. value
    (:func:`running_rms`, integration time ``tau`` [s], default 1 s) of the
    weighted acceleration.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Unweighted acceleration [m/s²] (weighted one with ``weighting=None``).
    dt : float
        Sampling step [s], > 0.
    weighting : {"Wk", "Wd"}, None or sos array
        Frequency weighting.
    tau : float
        Integration time [s], ≥ dt.
    mode : {"linear", "exponential"}
        Running-average form.

    Returns
    -------
    float
        MTVV [m/s²].
    """
    return float(np.max(running_rms(acc, dt, tau, weighting=weighting, mode=mode)))


def vdv(acc: ArrayLike, dt: float, weighting: Weighting = "Wk", *, skip: float = 0.0) -> float:
    """Fourth-power vibration dose value (ISO 2631-1 Eq. 5).

    ``VDV = [ ∫_0^T a_w(t)⁴ dt ]^¼`` [m/s^1.75], the integral by the sample
    sum ``Σ a_w⁴ · dt`` over t ≥ ``skip``.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Unweighted acceleration [m/s²].
    dt : float
        Sampling step [s], > 0.
    weighting : {"Wk", "Wd"}, None or sos array
        Frequency weighting (None: ``acc`` used as is).
    skip : float
        Initial duration [s] excluded (filter settling), ≥ 0.

    Returns
    -------
    float
        VDV [m/s^1.75].
    """
    dt = _check_dt(dt)
    a = _check_record(acc)
    i0 = _skip_samples(a.size, dt, skip)
    aw = _apply_weighting(a, dt, weighting)[i0:]
    return float(np.sum(aw**4) * dt) ** 0.25


def point_vibration_total(
    awx: ArrayLike, awy: ArrayLike, awz: ArrayLike, k: Sequence[float] = (1.4, 1.4, 1.0)
) -> float | NDArray[np.float64]:
    """Vibration total value at one point (ISO 2631-1 Eq. 10).

    ``a_v = [ (k_x a_wx)² + (k_y a_wy)² + (k_z a_wz)² ]^½`` [m/s²].

    Parameters
    ----------
    awx, awy, awz : float or array_like
        Weighted r.m.s. accelerations [m/s²] in x, y, z, ≥ 0 (broadcast).
    k : (float, float, float)
        Multiplying factors [dimensionless], ≥ 0. Default (1.4, 1.4, 1.0): seated,
        health (ISO 2631-1 §7.2.3); use (1, 1, 1) for comfort (§8.2.3).

    Returns
    -------
    float or numpy.ndarray
        a_v [m/s²].
    """
    vals = []
    for nm, v in (("awx", awx), ("awy", awy), ("awz", awz)):
        vals.append(check.real_array(nm, v, "m/s²", low=0.0))
    kk = np.array(check.vector("k", k, 3, "dimensionless"))
    check.real_array("k", kk, "dimensionless", low=0.0)
    out = np.sqrt((kk[0] * vals[0]) ** 2 + (kk[1] * vals[1]) ** 2 + (kk[2] * vals[2]) ** 2)
    return float(out) if out.ndim == 0 else out


# ---------------------------------------------------------------------------
# impact factor and unloading margin
# ---------------------------------------------------------------------------


def impact_factor(dynamic: ArrayLike, static: ArrayLike) -> float:
    """Impact factor (dynamic amplification minus one).

    ``μ = max|dynamic| / max|static| − 1`` [dimensionless], where ``dynamic``
    is the history (or peak) of a response under the moving train and
    ``static`` the same response under the quasi-static passage (same loads,
    no inertia) — e.g. the midspan deflection [m]. Both in the same unit.

    Parameters
    ----------
    dynamic : array_like
        Dynamic response, any shape, finite, not empty [unit of the response].
    static : array_like
        Quasi-static reference, finite, not empty, peak ≠ 0 [same unit].

    Returns
    -------
    float
        μ [dimensionless].
    """
    peaks = []
    for nm, v in (("dynamic", dynamic), ("static", static)):
        v = np.asarray(v, dtype=np.float64)
        if v.size == 0 or not np.all(np.isfinite(v)):
            raise ValueError(f"{nm} [unit of the response] must be a non-empty finite array")
        peaks.append(float(np.max(np.abs(v))))
    if peaks[1] == 0.0:
        raise ValueError(
            "static [unit of the response] must have a non-zero peak (quasi-static reference)"
        )
    return peaks[0] / peaks[1] - 1.0


def unloading_margin(forces: ArrayLike, preload: ArrayLike) -> float:
    """Minimum guide/stabilizing tyre force as a fraction of its preload.

    ``η = min_{t, i} f_i(t) / P_i`` [dimensionless] with tyre contact force
    f (compression positive) [N] and static preload P > 0 [N]. η = 1: the
    force never dropped below the preload; η = 0: the tyre just unloads
    (contact loss); η < 0 would mean tension.

    Parameters
    ----------
    forces : array_like, shape (n,) or (n, n_tyres)
        Tyre force history [N], finite.
    preload : float or array_like, shape (n_tyres,)
        Preload of each tyre [N], > 0 (broadcast along the last axis).

    Returns
    -------
    float
        η [dimensionless].
    """
    f = np.asarray(forces, dtype=np.float64)
    p = np.asarray(preload, dtype=np.float64)
    if f.ndim not in (1, 2) or f.size == 0 or not np.all(np.isfinite(f)):
        raise ValueError(
            "forces [N] must be a non-empty finite array of shape (n,) or (n, n_tyres)"
        )
    if not np.all(np.isfinite(p)) or np.any(p <= 0):
        raise ValueError("preload [N] must be finite and > 0")
    if p.ndim > 1 or (p.ndim == 1 and (f.ndim != 2 or p.shape[0] != f.shape[1])):
        raise ValueError(
            f"preload [N] must be a scalar or of shape (n_tyres,) = ({f.shape[-1] if f.ndim == 2 else 1},), got {p.shape}"
        )
    return float(np.min(f / p))


# ---------------------------------------------------------------------------
# summary
# ---------------------------------------------------------------------------


def comfort_summary(
    acc_vertical: ArrayLike,
    acc_lateral: ArrayLike,
    dt: float,
    *,
    k: Sequence[float] = (1.0, 1.0, 1.0),
    skip: float = 0.0,
    sperling_method: str = "fft",
) -> dict[str, float]:
    """Comfort numbers of one floor point.

    Parameters
    ----------
    acc_vertical, acc_lateral : array_like, shape (n,)
        Vertical (z) and lateral (y) floor acceleration [m/s²], same length.
    dt : float
        Sampling step [s], > 0, 1/dt > 200 Hz.
    k : (float, float, float)
        ISO 2631-1 multiplying factors for a_v [dimensionless]; default
        (1, 1, 1) for comfort (use (1.4, 1.4, 1) for health). The
        longitudinal a_wx is taken as 0.
    skip : float
        Initial duration [s] left out of a_w and VDV (filter settling).
    sperling_method : {"fft", "filter"}
        See :func:`sperling`.

    Returns
    -------
    dict of str to float
        ``sperling_v``, ``sperling_l`` [-]; ``aw_v`` (Wk), ``aw_l`` (Wd),
        ``av``, ``mtvv_v``, ``mtvv_l`` [m/s²]; ``vdv_v``, ``vdv_l`` [m/s^1.75].
    """
    dt = _check_dt(dt)
    av_ = _check_record(acc_vertical, "acc_vertical")
    al_ = _check_record(acc_lateral, "acc_lateral")
    if av_.shape != al_.shape:
        raise ValueError(
            f"acc_vertical and acc_lateral [m/s²] must have the same length, got {av_.size} and {al_.size}"
        )
    rows = _comfort_rows(av_[None], al_[None], dt, k=k, skip=skip, sperling_method=sperling_method)
    return {key: float(v[0]) for key, v in rows.items()}


def _comfort_rows(
    acc_vertical: ArrayLike,
    acc_lateral: ArrayLike,
    dt: float,
    *,
    k: Sequence[float] = (1.0, 1.0, 1.0),
    skip: float = 0.0,
    sperling_method: str = "fft",
) -> dict[str, NDArray[np.float64]]:
    """:func:`comfort_summary` of several floor points at once (e.g. every car of a train):
    each weighting filter is applied once to all records (and once, not three times, per
    record for a_w, VDV and MTVV).

    Parameters
    ----------
    acc_vertical, acc_lateral : array_like, shape (m, n)
        Vertical and lateral floor accelerations [m/s²] of m points, same shape.
    dt : float
        Sampling step [s], > 0, 1/dt > 200 Hz.
    k : (float, float, float)
        ISO 2631-1 multiplying factors for a_v [dimensionless].
    skip : float
        Initial duration [s] left out of a_w and VDV.
    sperling_method : {"fft", "filter"}
        See :func:`sperling`.

    Returns
    -------
    dict of str to numpy.ndarray
        The keys of :func:`comfort_summary`, each of shape (m,), in the same units.
    """
    dt = _check_dt(dt)
    av_ = check.real_array("acc_vertical", acc_vertical, "m/s²", ndim=2)
    al_ = check.real_array("acc_lateral", acc_lateral, "m/s²", ndim=2)
    if av_.shape != al_.shape or av_.shape[1] < 2:
        raise ValueError(
            f"acc_vertical and acc_lateral [m/s²] must have the same shape (m, n >= 2), "
            f"got {av_.shape} and {al_.shape}"
        )
    i0 = _skip_samples(av_.shape[1], dt, skip)
    out = {
        "sperling_v": np.array([sperling(a, dt, "vertical", sperling_method) for a in av_]),
        "sperling_l": np.array([sperling(a, dt, "lateral", sperling_method) for a in al_]),
    }
    for key, acc, name in (("v", av_, "Wk"), ("l", al_, "Wd")):
        aw = _apply_weighting(acc, dt, name)
        out[f"aw_{key}"] = np.sqrt(np.mean(aw[:, i0:] ** 2, axis=1))
        out[f"vdv_{key}"] = (np.sum(aw[:, i0:] ** 4, axis=1) * dt) ** 0.25
        out[f"mtvv_{key}"] = np.max(_running_rms_rows(aw, dt, 1.0, "linear"), axis=1)
    out["av"] = np.asarray(point_vibration_total(0.0, out["aw_l"], out["aw_v"], k), dtype=float)
    return {key: out[key] for key in COMFORT_KEYS}
