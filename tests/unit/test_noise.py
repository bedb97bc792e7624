"""Wheel roughness, the energy sums of combined and effective roughness, frequencies and the track-noise indicator."""

import math

import numpy as np
import pytest

from railrough.components import noise


def test_published_wheel_spectra_with_their_source():
    disc = noise.wheel_roughness("disc")
    cast = noise.wheel_roughness("cast_iron")
    comp = noise.wheel_roughness("composite")
    # Directive (EU) 2015/996 Table G-1: disc 2.3 dB at 250 mm, cast iron 11.1 dB at 50 mm, composite -7.3 at 12 mm
    assert noise.levels_for_bands(disc, [6])[0] == 2.3      # 25 cm: j = 6
    assert noise.levels_for_bands(cast, [13])[0] == 11.1    # 5 cm
    assert noise.levels_for_bands(comp, [19])[0] == -7.3    # 1.25 cm (the Directive's "12 mm")
    assert "2015/996" in disc.source
    assert disc.j.size == 32 and disc.j[0] == 0 and disc.j[-1] == 31  # 100 cm .. 0.08 cm
    assert np.isnan(noise.levels_for_bands(disc, [-3, 40])).all()


def test_a_wheel_spectrum_from_a_file(tmp_path):
    path = tmp_path / "wheel.csv"
    path.write_text("# EN 15610 measurement\nwavelength_cm,level_dB\n3.15,-2.5\n1.25,-7.75\n")
    w = noise.wheel_roughness("csv", path)
    assert w.j.tolist() == [15, 19] and w.level_dB.tolist() == [-2.5, -7.75]


@pytest.mark.parametrize("text, words", [
    ("wavelength,level\n3.15,1\n", ["header", "wavelength_cm,level_dB"]),
    ("wavelength_cm,level_dB\n3.2,1\n", ["line 2", "3.2 cm", "3.15 cm"]),
    ("wavelength_cm,level_dB\n3.15,1\n3.15,2\n", ["line 3", "twice"]),
    ("wavelength_cm,level_dB\n3.15,abc\n", ["line 2", "not two numbers"]),
    ("wavelength_cm,level_dB\n3.15,90\n", ["line 2", "[-100, 60]"]),
])
def test_a_bad_wheel_file_is_named_with_its_line(tmp_path, text, words):
    path = tmp_path / "w.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        noise.wheel_roughness("csv", path)
    for w in words:
        assert w in str(info.value)


def test_energy_sums_against_hand_values():
    # 3 dB + 3 dB = 6.0103 dB; -5.9 dB (disc, 100 cm) + 2.2 dB (cast iron): 10 lg(0.25704 + 1.65959) = 2.8253 dB
    assert noise.energy_sum(3.0, 3.0) == pytest.approx(6.0103, abs=1e-4)
    assert noise.energy_sum(-5.9, 2.2) == pytest.approx(2.8253, abs=1e-4)
    rail = np.array([-5.9, np.nan, np.nan, -12.37, 4.0])
    wheel = np.array([2.2, 1.0, 1.0, np.nan, -np.inf])
    resolved = np.array([True, True, False, True, True])
    c = noise.combined_level(rail, wheel, resolved)
    assert c[0] == pytest.approx(2.8253, abs=1e-4)
    assert c[1] == pytest.approx(1.0, abs=1e-12)  # a smooth rail adds no energy
    assert np.isnan(c[2])              # a band the grid does not resolve
    assert np.isnan(c[3])              # no wheel level in the band
    assert c[4] == pytest.approx(4.0)  # no wheel roughness: the rail's
    assert np.isnan(noise.combined_level([np.nan], [-np.inf])[0])  # no roughness at all
    # effective = combined + filter: 2.8253 - 7.3 = -4.4747
    assert noise.effective_level(c, [-7.3, 0, 0, 0, -1.5])[[0, 4]] == pytest.approx([-4.4747, 2.5], abs=1e-4)


def test_the_excited_frequency_and_its_band():
    # 40 m/s over the 5 cm band (centre 10^1.3 = 19.953 1/m): 798.1 Hz, in the 800 Hz band (n = 29)
    f = noise.excited_frequency(40.0, [13])
    assert f[0] == pytest.approx(798.11, abs=0.01)
    assert noise.frequency_band(f)[0] == 29
    assert noise.excited_frequency([20.0, 37.3], [13, 20]).shape == (2, 2)
    assert np.isnan(noise.frequency_band([np.nan, 0.0])).all()


def test_a_weighting():
    assert noise.a_weighting_dB(1000.0) == pytest.approx(0.0, abs=0.01)
    assert noise.a_weighting_dB(100.0) == pytest.approx(-19.1, abs=0.05)
    assert noise.a_weighting_dB(4000.0) == pytest.approx(1.0, abs=0.05)


def test_indicator_reproduces_its_relation_on_a_constructed_case():
    """Two tracks: the second's decay rate is doubled in every band and its effective roughness is 6 dB higher in
    the 1.6 kHz band only.  Per band -3.01 dB (+2.99 dB in that band); overall by hand."""
    f = np.array([400.0, 1600.0, 3150.0])
    eff = np.array([-3.0, 1.0, -8.0])
    d = np.array([12.0, 0.9, 0.7])
    per1, all1 = noise.track_noise_indicator(eff, f, d)
    per2, all2 = noise.track_noise_indicator(eff + [0.0, 6.0, 0.0], f, 2 * d)
    assert per2 - per1 == pytest.approx([-3.0103, 2.9897, -3.0103], abs=1e-4)
    # by hand: L = L_eff + 20 lg f - 10 lg D
    hand = [-3.0 + 20 * math.log10(400) - 10 * math.log10(12.0), 1.0 + 20 * math.log10(1600) - 10 * math.log10(0.9),
            -8.0 + 20 * math.log10(3150) - 10 * math.log10(0.7)]
    assert per1 == pytest.approx(hand, abs=1e-9)
    assert all1 == pytest.approx(10 * math.log10(sum(10 ** (h / 10) for h in hand)), abs=1e-9)
    p2 = [h - 3.0103 + (6.0 if i == 1 else 0.0) for i, h in enumerate(hand)]
    assert all2 - all1 == pytest.approx(10 * math.log10(sum(10 ** (h / 10) for h in p2))
                                        - 10 * math.log10(sum(10 ** (h / 10) for h in hand)), abs=1e-4)
    # A-weighted adds the weighting per band; bands without a value drop out of the sum; none at all is NaN
    perA, _ = noise.track_noise_indicator(eff, f, d, a_weighted=True)
    assert perA - per1 == pytest.approx(noise.a_weighting_dB(f), abs=1e-12)
    _, partial = noise.track_noise_indicator(np.array([np.nan, 1.0, np.nan]), f, d)
    assert partial == pytest.approx(hand[1])
    assert np.isnan(noise.track_noise_indicator(np.full(3, np.nan), f, d)[1])
