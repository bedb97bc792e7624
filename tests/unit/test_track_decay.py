"""Vertical track decay rate (components/track/decay.py): bands, EN 15461 Formula 1, Bloch waves, the modelled track."""

import dataclasses
import math

import numpy as np
import pytest

from railrough.components.track import decay
from railrough.components.track.receptance import bloch_wavenumbers, transfer_receptances

NOMINAL = [100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000]


@pytest.fixture(scope="module")
def table1(model):
    # 24 frequencies per band: band values within 0.3 % of the converged ones.
    return decay.track_decay_rates(model, points_per_band=24)


# ----------------------------------------------------------------- bands

def test_band_centres_are_the_standard_ones():
    b = decay.third_octave_bands()
    assert b.nominal_Hz.tolist() == NOMINAL
    assert b.j.tolist() == list(range(20, 38))
    assert np.allclose(b.centre_Hz, 10.0 ** (b.j / 10.0), rtol=1e-12)
    assert np.all(np.abs(b.centre_Hz / b.nominal_Hz - 1) < 0.01)
    # the bands tile the axis, a third of an octave (base 10) each, centred geometrically
    assert np.allclose(b.upper_Hz[:-1], b.lower_Hz[1:], rtol=1e-12)
    assert np.allclose(b.upper_Hz / b.lower_Hz, 10.0 ** 0.1, rtol=1e-12)
    assert np.allclose(np.sqrt(b.upper_Hz * b.lower_Hz), b.centre_Hz, rtol=1e-12)
    assert decay.third_octave_bands(630.0, 1250.0).nominal_Hz.tolist() == [630, 800, 1000, 1250]
    assert decay.nominal_frequency([9, 33, 39]).tolist() == [8.0, 2000.0, 8000.0]


def test_band_frequencies_give_the_mean_over_linear_frequency():
    b = decay.third_octave_bands(400.0, 500.0)
    f = decay.band_frequencies(b, 64)
    assert f.shape == (2, 64)
    assert np.all((f > b.lower_Hz[:, None]) & (f < b.upper_Hz[:, None]))
    # a quadratic: the midpoint rule is short by (width/n)^2 / 12 of its curvature
    g = f**2
    exact = (b.upper_Hz**3 - b.lower_Hz**3) / (3 * (b.upper_Hz - b.lower_Hz))
    width = b.upper_Hz - b.lower_Hz
    assert np.allclose(decay.band_mean(g), exact - (width / 64) ** 2 / 12, rtol=1e-12)


# -------------------------------------------------------------- EN 15461

def test_en15461_positions_and_intervals():
    x = decay.en15461_positions(0.65)
    assert x.size == 29 and x[0] == 0.0 and x[-1] == pytest.approx(66 * 0.65)
    spans = x / 0.65
    assert np.allclose(spans[:11], np.arange(11) * 0.25)          # quarter spans to 2 1/2
    assert np.allclose(spans[11:14], [3.0, 3.5, 4.0])            # half spans to 4
    assert np.allclose(spans[14:18], [5, 6, 7, 8])               # whole spans to 8
    assert np.allclose(spans[18:], [10, 12, 16, 20, 24, 30, 36, 42, 48, 54, 66])
    dx = decay.en15461_intervals(x) / 0.65
    # cells from halfway to halfway: [0, 1/8], [1/8, 3/8], ..., [2 7/8, 3 1/4], ..., [60, 72]
    assert dx[0] == pytest.approx(0.125)
    assert np.allclose(dx[1:10], 0.25)
    assert dx[10] == pytest.approx(0.375) and dx[11] == pytest.approx(0.5) and dx[13] == pytest.approx(0.75)
    assert dx[14] == pytest.approx(1.0) and dx[17] == pytest.approx(1.5) and dx[18] == pytest.approx(2.0)
    assert dx[-2] == pytest.approx(9.0) and dx[-1] == pytest.approx(12.0)
    assert dx.sum() == pytest.approx(72.0)
    assert decay.en15461_floor(x) == pytest.approx(4.343 / (66 * 0.65))
    with pytest.raises(ValueError):
        decay.en15461_intervals([0.1, 0.2])
    with pytest.raises(ValueError):
        decay.en15461_decay_rate(x, np.ones((28, 3)))


def test_en15461_on_a_uniform_grid_is_a_geometric_series():
    # |A(x)|^2 = exp(-2 beta x) on x_n = n h, n = 0..N: the cells are h/2, h, ..., h, so the sum is
    # h/2 + h r (1 - r^N) / (1 - r), r = exp(-2 beta h), in closed form.
    for rate, h, n in ((0.7, 0.05, 300), (3.1, 0.2, 40), (11.0, 0.01, 2000)):
        beta = rate / decay.DB_PER_NEPER
        x = h * np.arange(n + 1)
        r = math.exp(-2 * beta * h)
        closed = h / 2 + h * r * (1 - r**n) / (1 - r)
        got = decay.en15461_decay_rate(x, 7.3e-18 * np.exp(-2 * beta * x))
        assert got == pytest.approx(4.343 / closed, rel=1e-12)
    # fine and long: the rate it was built with (4.343 is 10 lg e to four figures)
    beta = 1.3 / decay.DB_PER_NEPER
    x = 1e-4 * np.arange(400001)
    assert decay.en15461_decay_rate(x, np.exp(-2 * beta * x)) == pytest.approx(1.3, rel=1e-4)


@pytest.mark.parametrize("rate", [0.5, 2.0, 8.0])
def test_en15461_grid_gives_a_synthetic_exponential_decay_rate(rate):
    # A synthetic transfer function C(f) exp(i q x), Im q = beta the same over the band, through the
    # band averaging and Formula 1 on the 29 positions: the band values are <|C|^2> exp(-2 beta x_n),
    # so EN 15461 gives 4.343 / S with S = sum_n exp(-2 beta x_n) dx_n -- here written as
    # (x_{n+1} - x_{n-1}) / 2 with mirrored ends -- and the built rate within 1 %.
    L = 0.63
    x = decay.en15461_positions(L)
    b = decay.third_octave_bands(800.0, 800.0)
    f = decay.band_frequencies(b, 16)[0]
    beta = rate / decay.DB_PER_NEPER
    k = 2 * np.pi * f / 400.0
    c = (1.0 + 0.4 * np.sin(f / 37.0)) * 1e-9
    a = c[None, :] * np.exp(1j * (k[None, :] + 1j * beta) * x[:, None])
    got = decay.en15461_decay_rate(x, decay.band_mean(np.abs(a) ** 2))
    xe = np.concatenate([[-x[1]], x, [2 * x[-1] - x[-2]]])
    weights = (xe[2:] - xe[:-2]) / 2
    weights[0] = x[1] / 2
    s = np.sum(np.exp(-2 * beta * x) * weights)
    assert got == pytest.approx(4.343 / s, rel=1e-12)
    assert got == pytest.approx(rate, rel=0.01)


def test_en15461_without_decay_gives_the_length_of_the_grid():
    L = 0.6
    x = decay.en15461_positions(L)
    assert decay.en15461_decay_rate(x, np.full(29, 2.5)) == pytest.approx(4.343 / (72 * L))


def test_bloch_band_value_is_what_en15461_gives_for_one_wave():
    # One wave per frequency, |A(x)|^2 = w(f) exp(-2 beta(f) x), the rate and the amplitude varying
    # across the band, on a fine uniform grid: EN 15461 gives 4.343 <w> / <w S(beta)> with the
    # geometric series S (previous test), and that is the weighted harmonic mean of the rates
    # (bloch_band_rates) up to the grid's own error, bounded by max |2 beta S(beta) - 1|.
    b = decay.third_octave_bands(2000.0, 2000.0)
    f = decay.band_frequencies(b, 40)[0]
    rates = 0.6 + 0.5 * ((f - f[0]) / (f[-1] - f[0])) ** 2
    w = (1.0 + 0.8 * np.cos(f / 53.0)) ** 2
    beta = rates / decay.DB_PER_NEPER
    h, n = 0.01, 8000
    x = h * np.arange(n + 1)
    a2 = decay.band_mean(w[None, :] * np.exp(-2 * np.outer(x, beta)))
    en = decay.en15461_decay_rate(x, a2)
    r = np.exp(-2 * beta * h)
    s = h / 2 + h * r * (1 - r**n) / (1 - r)
    assert en == pytest.approx(4.343 * w.mean() / np.mean(w * s), rel=1e-10)
    bound = np.max(np.abs(2 * beta * s * decay.DB_PER_NEPER / (2 * 4.343) - 1))
    assert abs(en / decay.bloch_band_rates(rates, w) - 1) <= bound + 1e-12
    assert bound < 2e-3
    # the weights matter: the plain harmonic mean differs by more than the grid error
    assert abs(decay.bloch_band_rates(rates, np.ones_like(w)) / decay.bloch_band_rates(rates, w) - 1) > 10 * bound


# ----------------------------------------------------------- Bloch waves

def _timoshenko_wavenumbers(m, omega):
    """Closed form: the roots gamma^2 of EI kGA g^4 - w^2 (rhoI kGA + rhoA EI) g^2 - rhoA w^2 (kGA - rhoI w^2) = 0."""
    EI = m.EI * (1 + 1j * m.eta_rail)
    kGA = m.kGA * (1 + 1j * m.eta_rail)
    a = EI * kGA
    b = -omega**2 * (m.rhoI * kGA + m.rhoA * EI)
    c = -m.rhoA * omega**2 * (kGA - m.rhoI * omega**2)
    disc = np.sqrt(b * b - 4 * a * c)
    g = np.sqrt(np.stack([(-b + disc) / (2 * a), (-b - disc) / (2 * a)]))
    return np.where(g.imag < 0, -g, g)


def test_free_timoshenko_beam_decays_as_its_closed_form(model):
    # Without supports the Bloch waves are the beam's own: the propagating one decays
    # 8.686 Im(gamma) dB/m, about 8.686 eta k / 4 (Euler-Bernoulli, k^4 = rhoA w^2 / EI) at low frequency.
    free = dataclasses.replace(model, k_pad=0.0, eta_rail=0.013)
    omega = 2 * np.pi * np.array([130.0, 770.0, 2300.0, 4400.0])
    g = _timoshenko_wavenumbers(free, omega)
    expected = np.sort(decay.DB_PER_NEPER * g.imag.T, axis=-1)
    assert np.allclose(decay.bloch_decay_rates(free, omega), expected, rtol=1e-8)
    # the Timoshenko correction grows like k^2: 1 % at 23 Hz
    w_low = 2 * np.pi * 23.0
    k_eb = (free.rhoA * w_low**2 / free.EI) ** 0.25
    assert decay.bloch_decay_rates(free, w_low)[0] == pytest.approx(
        decay.DB_PER_NEPER * 0.013 * k_eb / 4, rel=0.015)
    # ... and its transfer receptances are the closed-form Green's function sum_j i A_j e^{i g_j |x|} / (2 g_j),
    # A_j the partial fractions of 1/D(g): 1/D = sum_j A_j / (g^2 - g_j^2).
    EI = free.EI * (1 + 1j * free.eta_rail)
    kGA = free.kGA * (1 + 1j * free.eta_rail)
    s = g**2
    num = EI * s + kGA - free.rhoI * omega**2
    amp = np.stack([num[0] / (EI * kGA * (s[0] - s[1])), num[1] / (EI * kGA * (s[1] - s[0]))])
    x = np.array([-2.3, -0.41, 0.0, 0.17, 0.6, 5.9])
    green = np.sum((1j * amp / (2 * g))[..., None] * np.exp(1j * g[..., None] * np.abs(x)), axis=0)
    assert np.allclose(transfer_receptances(free, omega, 0.21, 0.21 + x), green, rtol=1e-9)


def test_bloch_rates_are_the_least_and_most_attenuated_waves(model):
    omega = 2 * np.pi * np.array([180.0, 1500.0])
    q = bloch_wavenumbers(model, omega)
    rates = decay.bloch_decay_rates(model, omega)
    assert np.allclose(rates[:, 0], decay.DB_PER_NEPER * q.imag.min(axis=-1), rtol=1e-12)
    assert np.allclose(rates[:, 1], decay.DB_PER_NEPER * q.imag.max(axis=-1), rtol=1e-12)


# -------------------------------------------------------- the modelled track

def _near_field_factor(model, nominal, x_ref, cycles=12):
    """<|A(x0)|^2> / <|A_far(x0)|^2>: the far wave's share of the point response, from the response
    `cycles` spans away (where the other wave has died) carried back by its Bloch factor."""
    L = model.spacing
    f = decay.band_frequencies(decay.third_octave_bands(nominal, nominal), 24)[0]
    w = 2 * np.pi * f
    q = bloch_wavenumbers(model, w)
    qf = q[np.arange(w.size), np.argmin(q.imag, axis=-1)]
    h = transfer_receptances(model, w, x_ref, [x_ref, x_ref + cycles * L])
    far = h[:, 1] / np.exp(1j * qf * cycles * L)
    return np.mean(np.abs(h[:, 0]) ** 2) / np.mean(np.abs(far) ** 2)


@pytest.mark.parametrize("band", [2000, 2500, 3150, 4000])
@pytest.mark.slow
def test_both_computations_agree_where_one_wave_carries_the_response(model, table1, band):
    # Above the first pinned-pinned frequency (1.07 kHz) and its stop band, below the rail's shear
    # cut-on (5.1 kHz): the other Bloch wave decays > 10x faster and adds < 15 % to the point
    # response (the premise), so the EN 15461 rate is the far wave's within 10 % (the conclusion).
    i = NOMINAL.index(band)
    assert table1.bloch_near_dB_per_m[i] > 10 * table1.bloch_dB_per_m[i]
    for x_ref, en in ((0.5 * model.spacing, table1.en15461_midspan_dB_per_m),
                      (0.0, table1.en15461_sleeper_dB_per_m)):
        assert abs(_near_field_factor(model, band, x_ref) - 1) < 0.15
        assert en[i] == pytest.approx(table1.bloch_dB_per_m[i], rel=0.10)
    assert table1.bloch_dB_per_m[i] > 2 * table1.floor_dB_per_m


@pytest.mark.slow
def test_en15461_is_higher_than_the_far_wave_between_cut_on_and_pinned_pinned(model, table1):
    # Documented difference (docs/track.md): with the reference at mid-span EN 15461 is never below the
    # far wave's rate and is > 25 % above it from 630 Hz to 1.25 kHz, where the near field adds to
    # the point response and the pinned-pinned mode modulates the response within each span.
    ratio = table1.en15461_midspan_dB_per_m / table1.bloch_dB_per_m
    assert np.all(ratio > 0.97)
    for band in (630, 800, 1000, 1250):
        assert ratio[NOMINAL.index(band)] > 1.25
        assert _near_field_factor(model, band, 0.5 * model.spacing) > 1.1
    # the second Timoshenko wave cuts on at sqrt(kGA / rhoI) / 2 pi, inside the 5 kHz band
    cut_on = math.sqrt(model.kGA / model.rhoI) / (2 * math.pi)
    assert 4467 < cut_on < 5623
    assert table1.bloch_near_dB_per_m[-1] < 5 < table1.bloch_near_dB_per_m[-2]


def test_stiffer_pad_gives_higher_decay_around_the_pad_resonance(model):
    soft, stiff = (decay.track_decay_rates(dataclasses.replace(model, k_pad=k), 315.0, 1000.0,
                                           points_per_band=16) for k in (2.6e8, 4.9e8))
    for name in ("bloch_dB_per_m", "en15461_midspan_dB_per_m", "en15461_sleeper_dB_per_m"):
        assert np.all(getattr(stiff, name) > 1.1 * getattr(soft, name)), name


def test_table1_track_decay_rates(table1):
    # The figures of docs/track.md (railrough decay), to 5 %.
    i = [NOMINAL.index(f) for f in (125, 315, 630, 1000, 2000, 4000)]
    assert table1.bloch_dB_per_m[i] == pytest.approx([4.20, 18.46, 3.23, 0.82, 0.65, 0.69], rel=0.05)
    assert table1.en15461_midspan_dB_per_m[i] == pytest.approx([5.01, 20.39, 4.79, 1.06, 0.69, 0.69], rel=0.05)
    # the grid is long enough: the far response is > 10 dB down (EN 15461 6.7), every rate above twice the floor
    assert np.all(table1.far_drop_midspan_dB > 10) and np.all(table1.far_drop_sleeper_dB > 10)
    assert np.all(table1.en15461_midspan_dB_per_m > 2 * table1.floor_dB_per_m)
    assert table1.bands.nominal_Hz.tolist() == NOMINAL


# -------------------------------------------------------------- ISO 3095

def test_iso3095_decay_limit():
    f, vertical, lateral = decay.iso3095_decay_limit()
    assert f.tolist() == NOMINAL[4:]
    assert vertical.tolist() == [2.0, 2.0, 6.0, 6.0, 6.0, 2.19, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8]
    assert lateral[0] == 2.04 and lateral[-1] == 0.5
    lim = decay.iso3095_vertical_limit_for(NOMINAL)
    assert np.all(np.isnan(lim[:4])) and lim[4:].tolist() == vertical.tolist()
