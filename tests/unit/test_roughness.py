"""Identities of the roughness state and its spectra (components/roughness/profile.py)."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railrough.components import roughness as rg

L = 0.6
N = 600


def test_block_integration_is_linear_wear_then_mean_removal():
    rng = np.random.default_rng(1)
    r = rng.normal(size=N) * 1e-6
    w = rng.normal(size=N) * 1e-12 + 3e-12
    out = rg.integrate_block(r, w, 10_000)
    expected = r - 1e4 * w
    expected -= expected.mean()
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-20)
    assert abs(out.mean()) < 1e-20


def test_two_half_blocks_equal_one_block_for_the_same_wear():
    rng = np.random.default_rng(2)
    r = rng.normal(size=N) * 1e-6
    w = rng.normal(size=N) * 1e-12
    one = rg.integrate_block(r, w, 2000)
    two = rg.integrate_block(rg.integrate_block(r, w, 1000), w, 1000)
    np.testing.assert_allclose(two, one, rtol=0, atol=1e-18)


def test_uniform_wear_changes_nothing():
    r = rg.remove_mean(np.sin(np.arange(N)))
    out = rg.integrate_block(r, np.full(N, 5e-9), 1e5)
    np.testing.assert_allclose(out, r, atol=1e-18)


def test_mean_removal_and_state_roundtrip():
    s = rg.RoughnessState(np.arange(N, dtype=float), L)
    assert abs(s.profile.mean()) < 1e-12
    s.advance(np.linspace(0, 1e-9, N), 100.0)
    t = rg.RoughnessState.from_dict(s.to_dict())
    assert np.array_equal(t.profile, s.profile) and t.passages == 100.0


def test_bad_input_names_index_and_value():
    w = np.zeros(N)
    w[7] = np.nan
    with pytest.raises(ValueError, match=r"wear\[7\] = nan"):
        rg.integrate_block(np.zeros(N), w, 1.0)
    with pytest.raises(ValueError, match="passages"):
        rg.integrate_block(np.zeros(N), np.zeros(N), -1.0)


@settings(max_examples=30 * (settings.default.max_examples // 100), deadline=None)
@given(seed=st.integers(0, 2**31 - 1), npts=st.integers(16, 700))
def test_parseval_bands_sum_to_mean_square(seed, npts):
    r = np.random.default_rng(seed).normal(size=npts)
    bands = rg.band_levels(r, L)
    total = np.mean((r - r.mean()) ** 2)
    assert math.isclose(bands.mean_square_m2.sum(), total, rel_tol=1e-12)
    spec = rg.harmonic_spectrum(r, L)
    assert math.isclose(spec.mean_square_m2.sum(), total, rel_tol=1e-12)
    assert bands.harmonics.sum() == npts // 2


@pytest.mark.parametrize("n", [1, 3, 17, 60, 299])
def test_pure_sinusoid_lands_in_its_band_with_its_level(n):
    amp = 2.5e-6
    x = rg.grid(N, L)
    r = amp * np.cos(2 * np.pi * n * x / L + 0.3)
    spec = rg.harmonic_spectrum(r, L)
    assert math.isclose(spec.amplitude_m[n - 1], amp, rel_tol=1e-12)
    assert math.isclose(spec.level_dB[n - 1], 20 * math.log10(amp / 1e-6), rel_tol=1e-12)
    assert math.isclose(spec.wavenumber_rad_m[n - 1], 2 * math.pi * n / L)
    bands = rg.band_levels(r, L)
    j = rg.band_of_harmonics(n, L)
    lo, hi = rg.band_edges(j)
    assert lo <= n / L < hi
    i = int(np.flatnonzero(bands.j == j)[0])
    # rms of a sinusoid is amp/sqrt(2)
    assert math.isclose(bands.level_dB[i], 10 * math.log10(amp**2 / 2 / 1e-12), rel_tol=1e-12)
    others = np.delete(bands.level_dB, i)
    filled = np.delete(bands.harmonics, i) > 0
    assert np.all(np.delete(bands.mean_square_m2, i)[filled] < 1e-15 * bands.mean_square_m2[i])  # round-off only
    assert np.all(np.isnan(others))  # below the floor of a roughness, or no harmonic


@pytest.mark.parametrize("level, kept", [(-79.9, True), (-80.1, False), (-120.0, False)])
def test_a_band_level_below_a_tenth_of_a_nanometre_is_none(level, kept):
    """LEVEL_FLOOR_DB: -80 dB re 1 um (0.1 nm rms) is the lowest band level; its mean square stays."""
    n = 37
    amp = math.sqrt(2.0 * 1e-12 * 10 ** (level / 10))  # rms amp / sqrt(2) at the level
    r = amp * np.cos(2 * np.pi * n * rg.grid(N, L) / L + 1.1)
    bands = rg.band_levels(r, L)
    i = int(np.flatnonzero(bands.j == rg.band_of_harmonics(n, L))[0])
    assert bands.mean_square_m2[i] == pytest.approx(amp ** 2 / 2, rel=1e-12)
    if kept:
        assert bands.level_dB[i] == pytest.approx(level, abs=1e-9)
    else:
        assert np.isnan(bands.level_dB[i])
    assert rg.harmonic_spectrum(r, L).level_dB[n - 1] == pytest.approx(level + 10 * math.log10(2), abs=1e-9)


def test_nyquist_harmonic_mean_square():
    r = 1e-6 * (-1.0) ** np.arange(N)
    spec = rg.harmonic_spectrum(r, L)
    assert math.isclose(spec.mean_square_m2[-1], 1e-12, rel_tol=1e-12)
    assert math.isclose(spec.amplitude_m[-1], 1e-6, rel_tol=1e-12)


def test_band_convention_matches_en15610_nominal_wavelengths():
    j, lam, lev = rg.iso3095_limit()
    assert j[0] == 4 and math.isclose(lam[0], 0.40)  # 40 cm is 10^(4/10) = 2.51 1/m
    assert j[-1] == 25 and np.all(np.diff(j) == 1)
    assert np.allclose(1 / rg.band_centre(j), lam, rtol=0.03)
    assert lev[0] == 17.1 and lev[-1] == -11.0
    assert np.isnan(rg.iso3095_limit_for_bands([3, 4]))[0]
    assert rg.iso3095_limit_for_bands([4])[0] == 17.1


#: Nominal one-third-octave wavelengths in mm, longest first, as the rail roughness table of
#: Commission Delegated Directive (EU) 2021/1226 (Annex II of 2002/49/EC, Table G-1) lists them;
#: its row "E" is the EN ISO 3095:2013 limit (17.1 dB at 400 mm ... -11.0 dB at 3.15 mm).
#: 2000 mm is band j = -3 (centre 10^(-0.3) = 0.501 1/m), 0.8 mm is band j = 31.
TABLE_G1_MM = (2000, 1600, 1250, 1000, 800, 630, 500, 400, 315, 250, 200, 160, 125, 100, 80, 63, 50, 40,
               31.5, 25, 20, 16, 12.5, 10, 8, 6.3, 5, 4, 3.15, 2.5, 2, 1.6, 1.25, 1, 0.8)


def test_nominal_wavelengths_are_the_standard_table():
    j = np.arange(-3, 32)
    assert len(TABLE_G1_MM) == j.size
    expected_cm = {int(b): mm / 10 for b, mm in zip(j, TABLE_G1_MM)}
    got = rg.nominal_wavelength_cm(j)
    for b in j:
        assert got[b + 3] == pytest.approx(expected_cm[int(b)], rel=1e-15), b
    # The default grid (600 points over 0.6 m) has the bands j = 2 (63 cm) to 27 (0.2 cm).
    bands = rg.band_levels(np.random.default_rng(0).normal(size=N), L)
    assert bands.j[0] == 2 and bands.j[-1] == 27
    names = [f"{v:g}" for v in bands.nominal_wavelength_cm]
    assert names == ["63", "50", "40", "31.5", "25", "20", "16", "12.5", "10", "8", "6.3", "5", "4", "3.15",
                     "2.5", "2", "1.6", "1.25", "1", "0.8", "0.63", "0.5", "0.4", "0.315", "0.25", "0.2"]
    assert rg.nominal_wavelength_cm(4) == 40.0 and isinstance(rg.nominal_wavelength_cm(5), float)


def test_nominal_wavelengths_lie_in_their_bands_and_name_the_iso_limit():
    j = np.arange(-20, 60)
    lo, hi = rg.band_edges(j)
    inverse = 100.0 / rg.nominal_wavelength_cm(j)  # cycles per metre
    assert np.all((lo < inverse) & (inverse < hi))
    assert np.all(np.abs(10 * np.log10(inverse) - j) < 0.042)  # R10 numbers are within 1 % of 10^(k/10)
    text = (Path(rg.__file__).parent.parent / "data" / "iso3095_limit.csv").read_text()
    cm = [float(line.split(",")[0]) for line in text.splitlines()[3:] if line.strip()]
    assert cm[0] == 40.0 and len(cm) == 22
    jl, lam, _ = rg.iso3095_limit()
    assert list(rg.nominal_wavelength_cm(jl)) == cm and list(jl) == list(range(4, 26))
    np.testing.assert_array_equal(lam * 100, cm)


def _harmonics_per_band(points, length_m, j):
    """Harmonics n = 1 .. N//2 with lo <= n/L < hi, counted in exact rational arithmetic on n."""
    n = np.arange(1, points // 2 + 1)[:, None]
    lo, hi = 10.0 ** ((j - 0.5) / 10), 10.0 ** ((j + 0.5) / 10)
    return np.sum((n >= lo * length_m) & (n < hi * length_m), axis=0)


@pytest.mark.parametrize("points,length_m", [(600, 0.6), (64, 0.6), (601, 0.6), (200, 0.65), (48, 1.3)])
def test_levels_are_nan_exactly_where_a_band_holds_no_harmonic(points, length_m):
    r = np.random.default_rng(points).normal(size=points) * 1e-6  # every harmonic is non-zero
    j = np.arange(-2, 30)
    bands = rg.band_levels(r, length_m, bands=j)
    count = _harmonics_per_band(points, length_m, j)
    np.testing.assert_array_equal(bands.harmonics, count)
    np.testing.assert_array_equal(np.isnan(bands.level_dB), count == 0)
    assert np.all(np.isfinite(bands.level_dB[count > 0]))
    spec = rg.harmonic_spectrum(r, length_m)
    assert np.all(np.isfinite(spec.level_dB))


def test_the_bay_of_the_paper_leaves_the_50_40_and_25_cm_bands_empty():
    # n / L = 1.667 n per metre: no harmonic in [1.995, 2.512), [2.512, 3.162) or [3.548, 4.467).
    bands = rg.band_levels(np.random.default_rng(5).normal(size=N), L)
    empty = bands.nominal_wavelength_cm[np.isnan(bands.level_dB)]
    assert list(empty) == [50.0, 40.0, 25.0]


def test_no_roughness_gives_nan_levels_not_a_sentinel():
    spec = rg.harmonic_spectrum(np.zeros(N), L)
    bands = rg.band_levels(np.zeros(N), L)
    assert np.all(np.isnan(spec.level_dB)) and np.all(np.isnan(bands.level_dB))
    # A constant on 8 points: the FFT gives every harmonic exactly 0.
    assert np.all(np.isnan(rg.harmonic_spectrum(np.full(8, 3e-6), L).level_dB))
    r = rg.initial_roughness("random", N, L, seed=2)
    assert not np.any(np.isinf(rg.band_levels(r, L).level_dB))


def test_band_edges_tile_the_axis():
    lo, hi = rg.band_edges(np.arange(-5, 30))
    np.testing.assert_allclose(lo[1:], hi[:-1], rtol=1e-15)
    np.testing.assert_allclose(np.sqrt(lo * hi), rg.band_centre(np.arange(-5, 30)), rtol=1e-14)


def test_random_profile_has_exact_band_levels_and_is_reproducible():
    levels = {5: 10.0, 10: 0.0, 20: -10.0}
    a = rg.random_profile(N, L, levels, seed=42)
    b = rg.random_profile(N, L, levels, seed=42)
    c = rg.random_profile(N, L, levels, seed=43)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    bands = rg.band_levels(a, L, bands=sorted(levels))
    np.testing.assert_allclose(bands.level_dB, [levels[j] for j in sorted(levels)], atol=1e-9)
    assert abs(a.mean()) < 1e-18
    with pytest.raises(ValueError, match="no harmonic"):
        rg.random_profile(N, L, {0: 0.0}, seed=1)  # 1 1/m < 1/L


def test_random_default_is_iso_limit():
    r = rg.initial_roughness("random", N, L, seed=3)
    j, _, lev = rg.iso3095_limit()
    bands = rg.band_levels(r, L, bands=j)
    ok = bands.harmonics > 0
    np.testing.assert_allclose(bands.level_dB[ok], lev[ok], atol=1e-9)


def test_csv_profiles(tmp_path):
    x = rg.grid(N, L)
    r = 1e-6 * np.sin(2 * np.pi * 3 * x / L)
    one = tmp_path / "one.csv"
    one.write_text("# profile\nroughness_m\n" + "\n".join(repr(float(v)) for v in r))
    np.testing.assert_allclose(rg.profile_from_csv(one, N, L), r - r.mean(), atol=1e-21)
    xs = np.linspace(0, L, 200, endpoint=False)
    two = tmp_path / "two.csv"
    two.write_text("x_m,roughness_m\n" + "\n".join(f"{float(a)!r},{float(1e-6 * np.sin(2 * np.pi * 3 * a / L))!r}" for a in xs))
    got = rg.initial_roughness("csv", N, L, file=two)
    # linear interpolation error (h k)^2/8 * amplitude, h = 3 mm, k = 31.4 rad/m
    np.testing.assert_allclose(got, r - r.mean(), atol=1.2e-9)
    assert np.array_equal(rg.initial_roughness("smooth", N, L), np.zeros(N))
    with pytest.raises(ValueError, match="600 heights, the grid has 599 points"):
        rg.profile_from_csv(one, 599, L)


# --- the peak-to-valley height per wavelength range (the acceptance of reprofiling) ---

def _dense(components, length, points=200_000):
    """The sum of cosines ``(amplitude, wavelength, phase)`` evaluated on a dense grid of the period."""
    x = np.arange(points) * length / points
    return sum(a * np.cos(2 * np.pi * x / lam + ph) for a, lam, ph in components)


def test_the_peak_to_valley_of_each_range_is_that_of_its_own_harmonics():
    from railrough.components.roughness import range_peak_to_valley

    L, N = 0.6, 600
    x = np.arange(N) * L / N
    # two harmonics in 10-30 mm (12 and 20 mm), one each in 30-100 (50 mm) and 100-300 (200 mm), and
    # the 30 mm harmonic on the edge between 10-30 and 30-100 (it belongs to the upper range)
    parts = [(3e-6, 0.012, 0.7), (1.5e-6, 0.02, 2.1), (5e-6, 0.05, 0.3), (2e-6, 0.2, 1.3), (1e-6, 0.03, 0.4)]
    r = sum(a * np.cos(2 * np.pi * x / lam + ph) for a, lam, ph in parts)
    got = range_peak_to_valley(r, L, [(0.01, 0.03), (0.03, 0.1), (0.1, 0.3), (0.3, 1.0)])
    low = _dense(parts[:2], L)
    mid = _dense([parts[2], parts[4]], L)
    want = [low.max() - low.min(), mid.max() - mid.min(), 4e-6]
    np.testing.assert_allclose(got[:3], want, rtol=2e-3)
    assert abs(got[3]) < 1e-15  # 300-1000 mm holds the 600 and 300 mm harmonics, without amplitude here


def test_a_range_without_a_harmonic_of_the_grid_is_nan_and_batches_keep_their_shape():
    from railrough.components.roughness import range_peak_to_valley

    L, N = 0.6, 64
    x = np.arange(N) * L / N
    r = 1e-6 * np.cos(2 * np.pi * 3 * x / L + 0.2)
    got = range_peak_to_valley(np.stack([r, -2 * r, 0 * r]), L, [(0.7, 1.0), (0.1, 0.3), (0.001, 0.005)])
    assert got.shape == (3, 3)
    assert np.all(np.isnan(got[:, 0])) and np.all(np.isnan(got[:, 2]))  # longer than L; shorter than 2 L / N
    np.testing.assert_allclose(got[:, 1], [2e-6, 4e-6, 0.0], rtol=2e-3, atol=1e-15)


def test_the_peak_to_valley_refuses_bad_ranges_and_profiles():
    from railrough.components.roughness import range_peak_to_valley

    with pytest.raises(ValueError, match=r"ranges_m\[1\]"):
        range_peak_to_valley(np.zeros(8), 0.6, [(0.01, 0.03), (0.03, 0.03)])
    with pytest.raises(ValueError, match="length_m"):
        range_peak_to_valley(np.zeros(8), -1.0, [(0.01, 0.03)])
    with pytest.raises(ValueError, match="finite"):
        range_peak_to_valley(np.array([0.0, np.nan, 0.0]), 0.6, [(0.01, 0.03)])


def test_the_nyquist_harmonic_keeps_its_height_on_the_finer_grid():
    from railrough.components.roughness import range_peak_to_valley

    L, N = 0.6, 600
    r = 1e-6 * np.cos(np.pi * np.arange(N))  # +-1 um on alternate points: the 2 mm harmonic
    np.testing.assert_allclose(range_peak_to_valley(r, L, [(0.0015, 0.0025)]), [2e-6], rtol=2e-3)
