"""Blocks and the contact's own damping: the implicit part of the store's update
(components/roughness.integrate_block) and the response it takes (contact/wear.wear_relaxation)."""

import numpy as np
import pytest

from railrough.components import roughness as rg
from railrough.components.config.scenario import load_parameters
from railrough.components.contact.wear import own_response, passage_wear, wear_relaxation

PARAMS = load_parameters()
N = PARAMS.numerics.grid_points
L = PARAMS.sleeper.spacing_m
X = np.arange(N) * L / N


def test_no_relaxation_is_the_explicit_update():
    rng = np.random.default_rng(1)
    r, w = rng.standard_normal(N) * 1e-6, rng.standard_normal(N) * 1e-10
    assert np.allclose(rg.integrate_block(r, w, 3000.0, np.zeros(N // 2)), rg.integrate_block(r, w, 3000.0),
                       atol=1e-21)


def test_a_linear_wear_is_integrated_by_backward_euler_and_stays_stable():
    n = 137
    T = np.zeros(N // 2, dtype=complex)
    T[n - 1] = 1.3e-4 + 1.1e-4j
    r = 1e-7 * np.cos(2 * np.pi * n * X / L + 0.4)
    c = np.fft.rfft(r)[n]
    wear = np.fft.irfft(np.where(np.arange(N // 2 + 1) == n, T[n - 1] * c, 0.0), n=N)  # w_n = T_n r_n
    for h in (10.0, 1e4, 1e6):
        new = np.fft.rfft(rg.integrate_block(r, wear, h, T))[n]
        assert new == pytest.approx(c / (1 + h * T[n - 1]), rel=1e-9)
        explicit = np.fft.rfft(rg.integrate_block(r, wear, h))[n]
        assert explicit == pytest.approx(c * (1 - h * T[n - 1]), rel=1e-9)
        assert abs(new) < abs(c)
    # small blocks: both tend to the exact decay exp(-h T)
    h = 10.0
    exact = c * np.exp(-h * T[n - 1])
    assert np.fft.rfft(rg.integrate_block(r, wear, h, T))[n] == pytest.approx(exact, rel=2e-6)


def test_a_growing_harmonic_stays_explicit():
    n = 41
    T = np.zeros(N // 2, dtype=complex)
    T[n - 1] = -2e-6 + 3e-6j
    r = 1e-7 * np.sin(2 * np.pi * n * X / L)
    wear = 1e-12 * np.cos(2 * np.pi * n * X / L)
    assert np.allclose(rg.integrate_block(r, wear, 5e4, T), rg.integrate_block(r, wear, 5e4), atol=1e-22)


@pytest.mark.parametrize("n, amplitude", [(19, 0.4e-6), (61, 0.2e-6), (250, 0.02e-6)])
def test_the_measured_response_is_the_wears_response_to_a_harmonic(n, amplitude):
    T = wear_relaxation(PARAMS.replace(**{"contact.model": "steady2d"}), [1e-3], [0.0], [0.0])
    r = amplitude * np.cos(2 * np.pi * n * X / L + 1.1)
    force = np.full((1, N), PARAMS.wheel.static_load_N)
    w = passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="steady2d")
    w0 = passage_wear(PARAMS, force, np.zeros(N), [1e-3], [0.0], [0.0], model="steady2d")
    got = np.fft.rfft(w - w0)[n] / np.fft.rfft(r)[n]
    assert got == pytest.approx(T[n - 1], rel=0.01)


def test_the_contact_on_the_profile_damps_short_roughness_and_carters_patch_does_not():
    Ts = own_response(PARAMS, [1e-3], [0.0], [0.0], model="steady2d")
    Tc = own_response(PARAMS, [1e-3], [0.0], [0.0], model="carter")
    short = np.arange(60, N // 2)  # 1 cm and shorter
    assert np.all(Ts[short - 1].real > 0)
    assert np.count_nonzero(Tc[short - 1].real < 0) > 0.6 * short.size  # 173 of the 240 on Table 1's grid
    # only the contact on the profile is integrated implicitly
    assert not wear_relaxation(PARAMS, [1e-3], [0.0], [0.0], model="carter").any()


def test_long_blocks_keep_the_grid_scale_quiet_only_when_implicit():
    """Three blocks of 100,000 passages from a profile at the ISO 3095 limit, track forces of each
    block: the harmonics shorter than 3 mm decay with the implicit update and grow without."""
    from railrough.components.track.interaction import WheelTrackInteraction

    params = PARAMS.replace(**{"contact.model": "steady2d"})
    sim = WheelTrackInteraction(params)
    T = wear_relaxation(params, [1e-3], [0.0], [0.0])
    start = rg.initial_roughness("random", N, L, seed=3, level_offset_dB=0.0)
    short = slice(200, None)
    levels = {}
    for implicit in (True, False):
        r = start.copy()
        for _ in range(3):
            w = passage_wear(params, np.maximum(sim.solve(r).force, 0.0), r, [1e-3], [0.0], [0.0])
            r = rg.integrate_block(r, w, 1e5, T if implicit else None)
        levels[implicit] = np.abs(np.fft.rfft(r)[short]).max()
    first = np.abs(np.fft.rfft(start)[short]).max()
    assert levels[True] < 0.1 * first
    assert levels[False] > 10 * first


def test_the_studies_loop_takes_the_damping_of_its_wheels_where_it_places_their_wear():
    """``_loop.own_damping``: each wheel's own response, shifted as the study places its wear, summed; compared
    with the wear of a raised grid point placed so (by the wheels' own probe, not through the transform)."""
    from types import SimpleNamespace

    from railrough.orchestrator.app.studies._loop import own_damping

    params = PARAMS.replace(**{"numerics.grid_points": 96, "numerics.min_wavelength_m": L / 47})
    n = 96
    offsets = np.array([0.0, -0.37, -2.5])  # wheels at no multiple of half a bay
    interaction = SimpleNamespace(N=n, offsets=offsets, L=L, cell=None)
    shifts = (7, 0, 61)
    T = own_damping(params, interaction, lambda w, wear: np.roll(wear, shifts[w]))
    probe = np.zeros(n)
    probe[29] = 1e-9
    force = np.full((1, n), params.wheel.static_load_N)
    xi, zero = [params.contact.creepage_long], [0.0]
    one = passage_wear(params, force, probe, xi, zero, zero) - passage_wear(params, force, np.zeros(n), xi, zero, zero)
    placed = sum(np.roll(one, s) for s in shifts)
    expected = np.fft.rfft(placed)[1:] / np.fft.rfft(probe)[1:]
    assert np.max(np.abs(T - expected)) < 1e-6 * np.max(np.abs(expected))
    assert own_damping(params.replace(**{"contact.model": "carter"}), interaction) is None
    unplaced = own_damping(params, interaction)
    assert np.allclose(unplaced, 3 * wear_relaxation(params, xi, zero, zero, points=n), rtol=1e-12, atol=0)
