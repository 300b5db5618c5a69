"""Irregularity profiles: spectral identities, statistics over seeds, Welch PSD, C-kernel
interpolation error against the exact harmonic sum, deterministic profiles, bad input."""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

import monoslip as ms
from monoslip import _core
from monoslip.model.irregularity import HarmonicProfile

G0 = 16e-6
N_LO, N_HI = 1.0 / 80.0, 1.0 / 0.5


def iso(n, g0=G0):
    return g0 * (n / 0.1) ** -2


def band_integral(g0=G0):
    return scipy.integrate.quad(lambda n: iso(n, g0), N_LO, N_HI, limit=200)[0]


def test_harmonic_variance_equals_band_integral():
    irr = ms.Irregularity.iso8608(g0=G0, seed=3)
    p = irr.surfaces[0]
    dn = p.dn
    # deterministic identity on the harmonic frequencies: sum A_k^2 / 2 = sum G(n_k) dn
    assert p.variance == pytest.approx(np.sum(iso(p.frequencies)) * dn, rel=1e-13)
    # against the integral: midpoint rule error of one cell <= dn^3/24 max|G''| with
    # G'' = 6 G0 0.01 n^-4, summed over the cells
    edges = N_LO + dn * np.arange(len(p.frequencies) + 1)
    bound = np.sum(dn**3 / 24 * 6 * G0 * 0.01 * edges[:-1] ** -4)
    exact = band_integral()
    assert abs(p.variance - exact) <= bound
    assert bound / exact < 1e-3  # the bound is tight enough to mean something
    # the alignment faces at their own level
    assert irr.surfaces[1].variance == pytest.approx(p.variance * 4e-6 / G0, rel=1e-13)


def test_sample_variance_over_seeds():
    """Mean over seeds of the sample mean square over L = 400 m equals ∫G dn.  The standard
    deviation of one estimate of a Gaussian process is sqrt(∫G² dn / L); with 48 seeds the
    tolerance is 4 standard errors of their mean."""
    L, n_seeds = 400.0, 48
    est = []
    for seed in range(n_seeds):
        irr = ms.Irregularity.iso8608(g0=G0, seed=seed)
        g = irr.grid(0.0, L)
        est.append(np.mean(g.samples[0] ** 2))
    var = band_integral()
    sd_one = np.sqrt(scipy.integrate.quad(lambda n: iso(n) ** 2, N_LO, N_HI, limit=200)[0] / L)
    tol = 4 * sd_one / np.sqrt(n_seeds)
    print(
        f"\n  sample variance over {n_seeds} seeds: {np.mean(est):.4e} m^2, target {var:.4e} "
        f"m^2, tolerance {tol:.1e} m^2; spread per seed {np.std(est):.2e} (theory {sd_one:.2e})"
    )
    assert abs(np.mean(est) - var) < tol
    # Fixed amplitudes with random phases fluctuate less than a Gaussian process (no
    # amplitude scatter), so the Gaussian spread is an upper bound (1.3: sampling error of a
    # standard deviation from 48 values, ~ 1/sqrt(2 x 48) = 10 %, times 3)
    assert np.std(est) < 1.3 * sd_one


def test_welch_psd_lies_on_the_target():
    irr = ms.Irregularity.iso8608(g0=G0, seed=11)
    p = irr.surfaces[0]
    period = 1.0 / p.dn  # the profile's full record before it repeats
    g = irr.grid(0.0, period)
    x = g.samples[0]
    nper = 8192  # about 64 m per segment
    n, P = scipy.signal.welch(x, fs=1.0 / g.dz, nperseg=nper)
    sel = (n >= 0.1) & (n <= 1.5)
    ratio = P[sel] / iso(n[sel])
    k_seg = 2 * len(x) // nper - 1
    # each Welch bin is ~ chi^2 with 2 K dof (K ~ 31 Hann segments, 50 % overlap): relative
    # standard deviation ~ 1/sqrt(K); the mean over ~90 bins has ~1/sqrt(90 K) ~ 2 %.
    print(
        f"\n  Welch/target over {sel.sum()} bins: mean {ratio.mean():.3f}, "
        f"5-95 % [{np.percentile(ratio, 5):.2f}, {np.percentile(ratio, 95):.2f}], K = {k_seg}"
    )
    assert abs(ratio.mean() - 1.0) < 4 / np.sqrt(sel.sum() * k_seg) * 1.5  # 1.5: bin overlap
    assert np.mean(np.abs(ratio - 1.0) > 4 / np.sqrt(k_seg)) < 0.02
    slope = np.polyfit(np.log(n[sel]), np.log(P[sel]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.1)
    # the left face at the alignment level
    n, P = scipy.signal.welch(g.samples[1], fs=1.0 / g.dz, nperseg=nper)
    r1 = P[sel] / iso(n[sel], 4e-6)
    assert abs(r1.mean() - 1.0) < 4 / np.sqrt(sel.sum() * k_seg) * 1.5


def test_grid_interpolation_error_against_exact_sum():
    irr = ms.Irregularity.iso8608(g0=G0, seed=5)
    g = irr.grid(-30.0, 120.0)
    # grid samples are the exact harmonic sum (FFT), to rounding
    zs = g.z0 + g.dz * np.arange(0, g.samples.shape[1], 97)
    exact = irr.profiles(zs)
    assert np.abs(g.samples[:, ::97] - exact).max() < 1e-14
    # interpolation between samples
    z = np.random.default_rng(0).uniform(-29.0, 119.0, 800)
    r, dr = g.evaluate(z)
    r_ex, dr_ex = irr.profiles(z), irr.slopes(z)
    err, derr = np.abs(r - r_ex).max(), np.abs(dr - dr_ex).max()
    # Lagrange remainder of the 4-point rule on its middle interval:
    # |e| <= (9/16)/4! dz^4 max|r''''| <= (9/16)/24 dz^4 sum A_k (2 pi n_k)^4
    bound = 0.0
    for p in irr.surfaces:
        bound = max(
            bound,
            9 / 16 / 24 * g.dz**4 * np.sum(np.abs(p.amplitude) * (2 * np.pi * p.frequencies) ** 4),
        )
    print(
        f"\n  grid dz = {g.dz:.5f} m: max value error {err:.2e} m (bound {bound:.2e}, profile rms "
        f"{r_ex.std():.2e}), max slope error {derr:.2e} (slope rms {dr_ex.std():.2e})"
    )
    assert err <= bound
    assert derr < 1e-3 * dr_ex.std()  # O(dz^3): see the convergence test below


def test_interpolation_converges_at_fourth_and_third_order():
    lam = 1.3
    irr = ms.Irregularity.sine(2e-3, lam, phase=0.4)
    z = np.linspace(0.05, 9.9, 3001)
    r_ex, dr_ex = irr.profiles(z)[0], irr.slopes(z)[0]
    errs = []
    for dz in (lam / 10, lam / 20, lam / 40):
        g = irr.grid(0.0, 10.0, dz=dz)
        r, dr = g.evaluate(z)
        errs.append((np.abs(r[0] - r_ex).max(), np.abs(dr[0] - dr_ex).max()))
    errs = np.array(errs)
    order = np.log2(errs[:-1] / errs[1:])
    # asymptotic orders 4 (value) and 3 (slope); 0.3 allows the pre-asymptotic range
    assert np.all(order[:, 0] > 3.7) and np.all(order[:, 1] > 2.7)


def test_c_kernel_ends_and_exactness_on_cubics():
    z0, dz = 1.0, 0.25
    zz = z0 + dz * np.arange(12)
    cubic = 0.3 - 0.2 * zz + 0.05 * zz**2 - 0.01 * zz**3
    samples = np.vstack([cubic, np.sin(zz)])
    z = np.array([1.0, 1.1, 2.37, 3.7, 3.75])
    r, dr = _core.profile_eval(z0, dz, samples, z)
    # 4-point Lagrange interpolation reproduces a cubic exactly, slope included
    np.testing.assert_allclose(r[0], 0.3 - 0.2 * z + 0.05 * z**2 - 0.01 * z**3, atol=1e-14)
    np.testing.assert_allclose(dr[0], -0.2 + 0.1 * z - 0.03 * z**2, atol=1e-13)
    # outside the grid the end value is held with zero slope
    r, dr = _core.profile_eval(z0, dz, samples, np.array([0.0, 10.0]))
    np.testing.assert_array_equal(r[:, 0], samples[:, 0])
    np.testing.assert_array_equal(r[:, 1], samples[:, -1])
    np.testing.assert_array_equal(dr, 0.0)
    with pytest.raises(ValueError, match="samples"):
        _core.profile_eval(z0, dz, samples[:, :3].copy(), z)
    with pytest.raises(ValueError, match="dz"):
        _core.profile_eval(z0, -1.0, samples, z)


def test_reproducible_from_seed_and_contract_shapes():
    a = ms.Irregularity.iso8608(seed=7)
    b = ms.Irregularity.iso8608(seed=7)
    c = ms.Irregularity.iso8608(seed=8)
    z = np.linspace(0, 30, 50)
    np.testing.assert_array_equal(a.profiles(z), b.profiles(z))
    assert np.abs(a.profiles(z) - c.profiles(z)).max() > 1e-4
    np.testing.assert_array_equal(a.grid(0, 30).samples, b.grid(0, 30).samples)
    assert a.profiles(z).shape == (3, 50)
    g = a.grid(-5.0, 40.0)
    assert g.samples.shape[0] == 3 and g.z0 == -5.0
    assert g.z0 + g.dz * (g.samples.shape[1] - 1) >= 40.0
    # phases come from numpy.random.default_rng(seed): running surface first
    rng = np.random.default_rng(7)
    np.testing.assert_array_equal(a.surfaces[0].phase, rng.uniform(0, 2 * np.pi, 2048))
    # smooth track
    for smooth in (ms.Irregularity.none(), ms.Irregularity.iso8608(g0=0.0, alignment_g0=None)):
        assert np.all(smooth.profiles(z)[1:] == 0.0)
    assert np.all(ms.Irregularity.none().grid(0, 10).samples == 0.0)


def test_user_psd_table_and_alignment_mode():
    n_tab = np.geomspace(0.01, 3.0, 40)
    t = ms.Irregularity.from_psd(
        (n_tab, iso(n_tab)), seed=2, alignment_psd=(n_tab, iso(n_tab, 4e-6))
    )
    f = ms.Irregularity.iso8608(seed=2)
    # log-log linear interpolation is exact for a power law
    for pt, pf in zip(t.surfaces, f.surfaces):
        np.testing.assert_allclose(pt.amplitude, pf.amplitude, rtol=1e-12)
        np.testing.assert_array_equal(pt.phase, pf.phase)
    al = ms.Irregularity.iso8608(seed=2, faces="alignment")
    z = np.linspace(0, 20, 30)
    pr = al.profiles(z)
    np.testing.assert_array_equal(pr[2], -pr[1])  # one lateral deviation moves both faces
    with pytest.raises(ValueError, match="cover the band"):
        ms.Irregularity.from_psd((n_tab[5:], iso(n_tab[5:])))


def test_deterministic_profiles(tmp_path):
    z = np.linspace(-2, 12, 200)
    s = ms.Irregularity.sine(3e-3, 4.0, phase=0.5, surface="left")
    np.testing.assert_allclose(
        s.profiles(z)[1], 3e-3 * np.cos(2 * np.pi * z / 4.0 + 0.5), atol=1e-17
    )
    np.testing.assert_allclose(
        s.slopes(z)[1], -3e-3 * 2 * np.pi / 4 * np.sin(2 * np.pi * z / 4 + 0.5), atol=1e-16
    )
    assert np.all(s.profiles(z)[[0, 2]] == 0.0)
    st = ms.Irregularity.step(2e-3, 5.0)
    np.testing.assert_array_equal(st.profiles(z)[0], np.where(z >= 5.0, 2e-3, 0.0))
    ramp = ms.Irregularity.step(2e-3, 5.0, ramp=0.2)
    assert ramp.profiles([4.9])[0, 0] == 0.0 and ramp.profiles([5.1])[0, 0] == 2e-3
    assert ramp.profiles([5.0])[0, 0] == pytest.approx(1e-3, rel=1e-14)
    assert ramp.slopes([5.0])[0, 0] == pytest.approx(2e-3 * np.pi / 2 / 0.2, rel=1e-14)
    # samples from a file: the not-a-knot spline reproduces a cubic exactly
    zs = np.linspace(0, 10, 21)
    rs = 1e-3 * (1 + 0.1 * zs - 0.02 * zs**2 + 0.001 * zs**3)
    path = tmp_path / "profile.txt"
    np.savetxt(path, np.column_stack([zs, rs]), header="z [m]  r [m]")
    fl = ms.Irregularity.from_file(path, surface="right")
    zq = np.linspace(0.1, 9.9, 37)
    np.testing.assert_allclose(
        fl.profiles(zq)[2], 1e-3 * (1 + 0.1 * zq - 0.02 * zq**2 + 0.001 * zq**3), atol=1e-15
    )
    combo = ms.Irregularity.iso8608(seed=1) + st
    np.testing.assert_allclose(
        combo.profiles(z)[0],
        ms.Irregularity.iso8608(seed=1).profiles(z)[0] + st.profiles(z)[0],
        atol=1e-18,
    )


def test_bad_input_names_the_field():
    with pytest.raises(ValueError, match="seed"):
        ms.Irregularity.iso8608(seed=1.5)
    with pytest.raises(ValueError, match="seed"):
        ms.Irregularity.iso8608(seed="1")
    with pytest.raises(ValueError, match="seed"):
        ms.Irregularity.iso8608(seed=-1)
    with pytest.raises(ValueError, match="wavelengths.*empty band"):
        ms.Irregularity.iso8608(wavelengths=(80.0, 0.5))
    with pytest.raises(ValueError, match="wavelengths.*empty band"):
        ms.Irregularity.iso8608(wavelengths=(2.0, 2.0))
    with pytest.raises(ValueError, match="g0"):
        ms.Irregularity.iso8608(g0=-1e-6)
    with pytest.raises(ValueError, match="wavelength"):
        ms.Irregularity.sine(1e-3, 0.0)
    with pytest.raises(ValueError, match="surface"):
        ms.Irregularity.sine(1e-3, 1.0, surface="top")
    with pytest.raises(ValueError, match="strictly increasing"):
        ms.Irregularity.from_samples([0, 1, 1, 2], [0, 0, 0, 0])
    with pytest.raises(ValueError, match="faces"):
        ms.Irregularity.iso8608(faces="mirror")
    with pytest.raises(TypeError, match="psd"):
        ms.Irregularity.from_psd(3.0)
    assert isinstance(ms.Irregularity.iso8608().surfaces[0], HarmonicProfile)


# -- measured profiles: file formats and coverage ------------------------------------------


@pytest.mark.parametrize("fmt", ["csv_header", "csv", "semicolon", "whitespace_header", "tabs"])
def test_measured_profile_files_in_common_formats(fmt, tmp_path):
    """CSV, semicolon and whitespace files, with or without a header line, give the same
    samples as from_samples on the numbers written (to the 17 digits written)."""
    z = np.linspace(-5.0, 40.0, 46)
    r = 1e-3 * np.sin(0.3 * z)
    sep = {
        "csv_header": ",",
        "csv": ",",
        "semicolon": ";",
        "whitespace_header": "   ",
        "tabs": "\t",
    }[fmt]
    lines = [f"{float(a)!r}{sep}{float(b)!r}" for a, b in zip(z, r)]
    if fmt.endswith("header"):
        lines.insert(0, sep.join(["z_m", "r_m"]) if sep.strip() else "z [m]   r [m]")
    path = tmp_path / "profile.txt"
    path.write_text("# measured 2026\n" + "\n".join(lines) + "\n")
    got = ms.Irregularity.from_file(path)
    ref = ms.Irregularity.from_samples(z, r)
    zq = np.linspace(0.0, 30.0, 61)
    np.testing.assert_array_equal(got.profiles(zq), ref.profiles(zq))
    assert got.recipe["kind"] == "file" and got.recipe["z_range_m"] == [-5.0, 40.0]


def test_measured_profile_file_errors_name_the_line_and_columns(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("z,r\n0,0\n1,0.001\n2\n3,0\n4,0\n")
    with pytest.raises(ValueError, match=r"line 4: '2' is not two numbers.*station z \[m\]"):
        ms.Irregularity.from_file(path)
    path.write_text("z,r\n0,0\n1,0\n")
    with pytest.raises(ValueError, match="at least 4 rows"):
        ms.Irregularity.from_file(path)


def test_profile_that_does_not_cover_the_beam_is_refused_or_held_loudly():
    z = np.linspace(0.0, 20.0, 41)
    r = 1e-3 * np.sin(z)
    beam = ms.TrackBeam(spans=[30.0], elements_per_span=10)
    short = ms.Irregularity.from_samples(z, r)
    with pytest.raises(ValueError, match=r"covers z = \[0, 20\] m but the beam spans \[0, 30\]"):
        ms.Scenario(beam=beam, irregularity=short)
    held = ms.Irregularity.from_samples(z, r, outside="hold")
    with pytest.warns(UserWarning, match="end values are held"):
        ms.Scenario(beam=beam, irregularity=held)
    # inside a sum, too
    with pytest.raises(ValueError, match="covers z"):
        ms.Scenario(beam=beam, irregularity=short + ms.Irregularity.sine(1e-3, 5.0))
    covering = ms.Irregularity.from_samples(np.linspace(-1.0, 31.0, 65), np.zeros(65))
    ms.Scenario(beam=beam, irregularity=covering)  # no error, no warning


def test_sample_cache_gives_the_fft_samples_bit_for_bit_and_stays_bounded(monkeypatch):
    """HarmonicProfile.sample keeps FFT samples keyed on the profile's content and the grid:
    a hit returns exactly the uncached FFT samples (bitwise equal, a fresh writable copy),
    an equal profile built anew hits, a changed phase misses, and the cache holds at most
    SAMPLE_CACHE_SIZE entries.  Bitwise: the hit is a copy of the same computation."""
    from monoslip.model import irregularity as irm

    irm._clear_sample_cache()
    p = ms.Irregularity.iso8608(seed=5, n_harmonics=256).surfaces[0]
    dz = ms.Irregularity.iso8608(seed=5, n_harmonics=256).default_dz()
    M = int(round(1.0 / (p.dn * dz)))
    exact = p._fft_sample(-3.0, dz, 5000, M)  # the FFT, no cache
    calls = []
    fft = HarmonicProfile._fft_sample
    monkeypatch.setattr(
        HarmonicProfile, "_fft_sample", lambda self, *a: calls.append(a) or fft(self, *a)
    )
    first = p.sample(-3.0, dz, 5000)
    first[:] = 0.0  # the caller's copy: the cache is untouched
    again = ms.Irregularity.iso8608(seed=5, n_harmonics=256).surfaces[0].sample(-3.0, dz, 5000)
    assert len(calls) == 1 and np.array_equal(again, exact) and again.flags.writeable
    q = HarmonicProfile(p.n0, p.dn, p.amplitude, p.phase + 1e-12)
    assert not np.array_equal(q.sample(-3.0, dz, 5000), exact) and len(calls) == 2
    for seed in range(irm.SAMPLE_CACHE_SIZE + 5):
        ms.Irregularity.iso8608(seed=seed, n_harmonics=64).grid(0.0, 10.0)
    assert len(irm._SAMPLE_CACHE) == irm.SAMPLE_CACHE_SIZE
    irm._clear_sample_cache()
    assert not irm._SAMPLE_CACHE


def test_a_case_runs_the_same_with_a_cold_and_a_warm_sample_cache():
    """The same case with the sample cache empty (every profile by FFT) and warm (every
    profile from the cache): identical channels and summary, bit for bit."""
    from monoslip.model import irregularity as irm

    spec = ms.ScenarioSpec(spans=(10.0,), elements_per_span=4, cars=1, dt=4e-3, tail=0.3)
    irm._clear_sample_cache()
    cold = ms.simulate(spec.build())
    assert irm._SAMPLE_CACHE  # the run filled it
    warm = ms.simulate(spec.build())
    assert cold.channels.keys() == warm.channels.keys()
    for name, v in cold.channels.items():
        assert np.array_equal(v, warm.channels[name]), name
    a, b = cold.summary(), warm.summary()
    assert a.keys() == b.keys()
    assert all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a)
    irm._clear_sample_cache()
