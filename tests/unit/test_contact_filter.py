"""The contact filter: its limits, the DPRS in closed form and solved, the 2D non-Hertzian contact, CNOSSOS-EU."""

import numpy as np
import pytest
from scipy.special import j0, j1

from railrough.components.contact import filter as cf
from railrough.components.contact.hertz import hertz_ellipse, hertz_line
from railrough.components.noise import cnossos_contact_filter

# Table 1's elastic constants; a load and radius that are not round
E, G = 2.1e11, 8.1e10
NU = E / (2 * G) - 1
E_STAR = G / (1 - NU)
F, R, R_T, WIDTH = 87_300.0, 0.4613, 1.55, 0.016


def _a3():
    return float(hertz_ellipse(F, 1 / R, 1 / R_T, E_STAR).a)


def _a2():
    return float(hertz_line(F / WIDTH, 1 / R, E_STAR)[0])


@pytest.mark.parametrize("method", cf.METHODS)
def test_long_wavelengths_pass_at_0_dB_and_short_ones_are_attenuated(method):
    # bands 200 cm .. 31.5 cm (j = -3 .. 5): at least 10 patch lengths
    long = cf.contact_filter(method, range(-3, 6), F, R, R_T, E_STAR, WIDTH)
    limit = 10 * np.log10(np.sum(cf.strip_layout(8)[1] ** 2)) if method == "dprs_uncorrelated" else 0.0
    assert np.all(np.abs(long.level_dB - limit) < 0.05)
    # 0.5 cm and shorter (ka > 3): below -8 dB for every method
    short = cf.contact_filter(method, range(23, 28), F, R, R_T, E_STAR, WIDTH)
    assert np.all(short.level_dB < limit - 8.0)
    assert np.all(np.isfinite(short.level_dB))


def test_dprs_closed_form_against_hand_values():
    a = 5.3e-3
    # 2 J1(ka)/ka: its first zero at ka = 3.8317, 0.5 at ka = 2.2152 (from the Bessel function by hand: J1(2.2152) =
    # 0.55380, 2 x 0.55380 / 2.2152 = 0.5000)
    k = np.array([3.8317059702 / a, 2.2152 / a, 0.8 / a])
    h2 = cf.dprs_response(k, a)
    assert h2[0] == pytest.approx(0.0, abs=1e-12)
    assert h2[1] == pytest.approx(0.25, rel=2e-4)
    assert h2[2] == pytest.approx((2 * j1(0.8) / 0.8) ** 2, rel=1e-12)
    # two strips at y = +-b/2: equal chords sqrt(3)/2 a, shares 1/2: |H|^2 = 2 x 1/4 sinc^2(k a sqrt(3)/2)
    x = 1.7 * np.sqrt(3) / 2
    assert cf.dprs_response(1.7 / a, a, strips=2) == pytest.approx(0.5 * (np.sin(x) / x) ** 2, rel=1e-12)
    assert 10 * np.log10(cf.dprs_response(1e-6, a, strips=2)) == pytest.approx(-3.0103, abs=1e-4)


@pytest.mark.parametrize("ka", [0.37, 1.3, 2.9, 4.6, 7.7])
def test_nonlinear_dprs_at_small_roughness_is_the_closed_form(ka):
    a = _a3()
    k = ka / a
    solved = cf.dprs_sinusoid_response(k, a, R)
    assert solved == pytest.approx(float(cf.dprs_response(k, a)), rel=2e-3, abs=2e-6)


def test_nonlinear_dprs_strips_add_their_powers():
    a = _a3()
    k = np.array([0.9, 3.4]) / a
    solved = cf.dprs_sinusoid_response(k, a, R, strips=3)
    assert solved == pytest.approx(cf.dprs_response(k, a, strips=3), rel=3e-2)


def test_nonlinear_dprs_follows_large_roughness_and_loses_contact():
    """Roughness deeper than the bed's approach: part of the patch unloads and the wheel's path is no longer the
    linear filter's sinusoid (Ford and Thompson 2006: the 2D DPRS for large-amplitude roughness)."""
    a = _a3()
    d_w = a * a / (2 * R)
    k = 1.3 / a
    pos = np.linspace(0, 2 * np.pi / k, 16, endpoint=False)
    small = cf.dprs_equivalent_roughness(lambda x: 1e-3 * d_w * np.cos(k * x), pos, a, R)
    large = cf.dprs_equivalent_roughness(lambda x: 2.0 * d_w * np.cos(k * x), pos, a, R)
    # linear: the equivalent roughness is the sinusoid times H, at every position
    h = np.sqrt(cf.dprs_response(k, a))
    assert np.allclose(small, 1e-3 * d_w * h * np.cos(k * pos), atol=2e-3 * 1e-3 * d_w)
    # large: the wheel rides the crests: its path is not symmetric (the troughs are bridged)
    assert large.max() + large.min() > 0.2 * d_w


@pytest.mark.parametrize("ka", [0.71, 1.7, 3.3, 4.4])
def test_nonhertz_contact_on_a_sinusoid_is_the_strip_punch(ka):
    """railrough's half-plane solver at small amplitude gives the flat strip punch's weighting, J0(ka)."""
    a = _a2()
    measured = cf.nonhertz_response(ka / a, F / WIDTH, R, E_STAR)
    assert 10 * np.log10(measured) == pytest.approx(10 * np.log10(j0(ka) ** 2), abs=0.35)


def test_band_values_of_the_two_methods_agree_long_and_part_short():
    """DPRS and the 2D non-Hertzian contact agree within 3 dB down to 3.15 cm (ka <= 1.4 for the 2D patch) and
    part below 1.25 cm, the 2D strip passing short wavelengths the ellipse averages out."""
    j = np.arange(-3, 28)
    dprs = cf.contact_filter("dprs", j, F, R, R_T, E_STAR, WIDTH)
    nh = cf.contact_filter("nonhertz", j, F, R, R_T, E_STAR, WIDTH)
    cm = dprs.nominal_wavelength_cm
    d = nh.level_dB - dprs.level_dB
    assert np.all(np.abs(d[cm >= 3.15]) < 3.0)
    assert np.mean(d[cm <= 0.8]) > 8.0 and np.median(d[cm <= 0.8]) > 8.0


def test_dprs_and_the_elastic_ellipse_within_3_dB_where_ford_and_thompson_found_it():
    j = np.arange(-3, 28)
    dprs = cf.contact_filter("dprs", j, F, R, R_T, E_STAR, WIDTH)
    el = cf.contact_filter("elastic_ellipse", j, F, R, R_T, E_STAR, WIDTH)
    cm = dprs.nominal_wavelength_cm
    assert np.all(np.abs(el.level_dB - dprs.level_dB)[cm >= 2.0] < 3.0)


def test_band_filter_is_the_band_mean_of_the_power():
    # a response 1 on the lower half of band j = 12 and 0 above: -3.01 dB
    j = [12]
    lo = 2 * np.pi * 10 ** (11.5 / 10)
    hi = 2 * np.pi * 10 ** (12.5 / 10)
    mid = 0.5 * (lo + hi)
    assert cf.band_filter(lambda k: (k < mid).astype(float), j, 64)[0] == pytest.approx(-3.0103, abs=1e-3)


def test_cnossos_table_matches_the_dprs_of_a_patch_twice_the_hertzian_length():
    """The CNOSSOS-EU contact filter rolls off an octave early: it is the DPRS of a patch 2a long (to 2.5 dB where
    the table is above -12 dB), not of the Hertzian one (differences up to 7 dB)."""
    j, table = cnossos_contact_filter()
    assert len(table) == 5 and j.size == 35
    for (load, diameter), values in table.items():
        a = float(hertz_ellipse(load, 2 / diameter, 1 / R_T, E_STAR).a)
        ok = values > -12
        doubled = cf.band_filter(lambda k: cf.dprs_response(k, 2 * a), j, 64)
        hertz = cf.band_filter(lambda k: cf.dprs_response(k, a), j, 64)
        assert np.max(np.abs(doubled - values)[ok]) < 2.5
        assert np.max(np.abs(hertz - values)[ok]) > 5.0
