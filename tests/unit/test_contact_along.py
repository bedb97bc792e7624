"""A creepage that varies along the passage (components/contact/wear.py, passage_contact): the wear and the
tangential force of each wheel position are those of its own creepage (superposition of the positions,
each solved with one creepage), Carter's closed form on a smooth rail, and the hand calculation of the
wear of a creepage varying over the bay."""


import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.hertz import hertz_line
from railrough.components.contact.wear import passage_contact, passage_wear
from railrough.components.roughness import random_profile

PARAMS = load_parameters()
N = PARAMS.numerics.grid_points
L = PARAMS.sleeper.spacing_m
X = np.arange(N) * L / N
KR = PARAMS.contact.wear_constant_kg_N_m / PARAMS.rail.density_kg_m3
MU = PARAMS.contact.friction_coefficient
E = elastic_from_params(PARAMS).e_star
WIDTH = PARAMS.contact.width_m


def _rough():
    """A rail 10 dB under the ISO 3095 limit from 31.5 cm to 1 cm (seed 3): the patch changes along it."""
    from railrough.components.roughness import band_of_harmonics, iso3095_limit_for_bands

    held = set(band_of_harmonics(np.arange(1, N // 2), L).tolist())  # the bands that hold a harmonic of the bay
    bands = np.array([j for j in range(5, 21) if j in held])
    levels = dict(zip(bands.tolist(), (iso3095_limit_for_bands(bands) - 10.0).tolist()))
    return random_profile(N, L, levels, seed=3)


@pytest.mark.parametrize("model", ["steady2d", "carter"])
def test_each_position_wears_and_pulls_as_its_own_creepage_says(model):
    """Two wheels, creepages of three values along the passage in an irregular pattern: the wear and the
    forces are the sum of the passages in which the wheels touch only where their creepage has one value,
    each solved with that one creepage (the quasi-steady contact of a position does not see the others)."""
    r = _rough()
    rng = np.random.default_rng(11)
    force = 1e5 * (1.0 + 0.15 * np.sin(2 * np.pi * 3 * X / L + np.array([[0.3], [2.1]])))
    values = np.array([0.0007, 0.0013, 0.0031])
    pick = rng.integers(0, 3, size=(2, N))
    creep = values[pick]
    both = passage_contact(PARAMS, force, r, creep, [0.0, 0.0], [0.0, 0.0], model=model)
    wear, traction = np.zeros(N), np.zeros((2, N))
    for j, v in enumerate(values):
        part = passage_contact(PARAMS, np.where(pick == j, force, 0.0), r, [v, v], [0.0, 0.0], [0.0, 0.0],
                               model=model)
        wear += part.wear
        traction += part.traction
    np.testing.assert_allclose(both.wear, wear, rtol=1e-12, atol=1e-12 * wear.max())
    np.testing.assert_allclose(both.traction, traction, rtol=1e-12, atol=1e-9)
    assert np.all(both.traction < 0.0)  # opposite to the creepage, on every position in contact


@pytest.mark.parametrize("model", ["steady2d", "carter"])
def test_the_force_on_a_smooth_rail_is_carter_s(model):
    xi = np.array([0.0004, -0.0021])
    res = passage_contact(PARAMS, np.full((2, N), 9.3e4), np.zeros(N), xi, [0.0, 0.0], [0.0, 0.0], model=model)
    a, p0 = hertz_line(9.3e4 / WIDTH, 1.0 / PARAMS.wheel.radius_m, E)
    gamma = 1.0 - np.abs(xi) * E / (2.0 * MU * p0)  # c / a, Johnson (1985) eq. 8.44
    carter = -np.sign(xi) * MU * 9.3e4 * (1.0 - gamma**2)
    np.testing.assert_allclose(res.traction, np.broadcast_to(carter[:, None], (2, N)), rtol=2e-3)


@pytest.mark.parametrize("model", ["steady2d", "carter"])
def test_a_creepage_varying_over_the_bay_wears_as_the_hand_calculation_says(model):
    """xi(x) = 1.5e-3 (1 + 0.4 cos(2 pi x / L + 0.7)) at 100 kN on a smooth rail: the wear at x is the work
    per unit length of the steady contact at xi(x), (K / rho) |xi| |F_x'(xi)| (the power identity of steady
    rolling, Carter's F_x'), the patch (12 mm) being short against the bay (0.6 m): it averages the wear
    over its length, which lowers it by about (k a)^2 = 0.4 % at the bay's wavenumber k (measured 0.4-1.0 %;
    with one creepage all along, the wear is the identity's within 0.02 %)."""
    xi = 1.5e-3 * (1.0 + 0.4 * np.cos(2 * np.pi * X / L + 0.7))
    wear = passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), xi[None, :], [0.0], [0.0], model=model)
    a, p0 = hertz_line(1e5 / WIDTH, 1.0 / PARAMS.wheel.radius_m, E)
    gamma = 1.0 - xi * E / (2.0 * MU * p0)
    hand = KR * xi * MU * (1e5 / WIDTH) * (1.0 - gamma**2)
    assert np.max(np.abs(wear - hand)) < 0.015 * hand.max()
    # its harmonic at the bay's wavenumber: the identity's amplitude, moved along the rail by less than the
    # patch's half-length (the work is done in the slip zone at the patch's trailing edge, not at its centre)
    w1 = np.fft.rfft(wear)[1] / N * 2
    h1 = np.fft.rfft(hand)[1] / N * 2
    assert abs(w1) == pytest.approx(abs(h1), rel=5e-3)
    shift = np.angle(w1 / h1) / (2 * np.pi / L)
    assert 0.0 < abs(shift) < float(a)


def test_a_creepage_along_the_passage_is_refused_where_it_cannot_be_used():
    xi = np.full((1, N), 1e-3)
    xi[0, 5] = 2e-3
    with pytest.raises(ValueError, match="creepage_long: varies along the passage, which model 'fastsim'"):
        passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), xi, [0.0], [0.0], model="fastsim")
    xi[0, 17] = 1.5
    with pytest.raises(ValueError, match=r"creepage_long\[1,18\] = 1.5"):
        passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), xi, [0.0], [0.0], model="steady2d")
    with pytest.raises(ValueError, match=r"creepage_long: expected shape \(1,\) \(one value per wheel\) or "
                                         rf"\(1, {N}\)"):
        passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), np.zeros((1, 7)), [0.0], [0.0])
    # the same value all along is one value per wheel: any model takes it
    same = passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), np.full((1, N), 1e-3), [0.0], [0.0], model="fastsim")
    np.testing.assert_array_equal(same, passage_wear(PARAMS, np.full(N, 1e5), np.zeros(N), [1e-3], [0.0], [0.0],
                                                     model="fastsim"))


@pytest.mark.parametrize("xi", [3e-4, -1.9e-3, 3.6e-3])
def test_the_creep_slope_is_the_force_s_derivative_on_a_smooth_rail(xi):
    from railrough.components.contact.wear import creep_slope

    step = 1e-7
    at = [passage_contact(PARAMS, np.full((1, N), 8.7e4), np.zeros(N), [v], [0.0], [0.0], model="steady2d",
                          wear=False).traction[0].mean() for v in (xi - step, xi + step)]
    assert float(creep_slope(PARAMS, 8.7e4, xi)) == pytest.approx((at[1] - at[0]) / (2 * step), rel=5e-3)
    assert float(creep_slope(PARAMS, 8.7e4, 0.05)) == 0.0  # full slip
