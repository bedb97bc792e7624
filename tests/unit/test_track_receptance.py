"""Stationary receptances of the periodically supported Timoshenko rail (paper Sec. 2, Fig. 1)."""

import numpy as np
import pytest
from scipy.signal import argrelextrema

from railrough.components.track.receptance import (bloch_wavenumbers, rail_receptance, transfer_receptances,
                                                   wheel_receptance)


@pytest.fixture(scope="module")
def curves(model):
    f = np.geomspace(10.0, 3500.0, 3000)
    w = 2 * np.pi * f
    return f, np.abs(rail_receptance(model, w, 0.0)), np.abs(rail_receptance(model, w, 0.3))


def _extrema(f, h, kind, lo, hi):
    idx = argrelextrema(h, np.greater if kind == "peak" else np.less)[0]
    sel = f[idx][(f[idx] >= lo) & (f[idx] <= hi)]
    return sel


def test_sleeper_antiresonance_dip_near_250_hz(curves):
    # Paper: "The dip at 250 Hz corresponds to the resonance of the sleepers".
    f, h0, hm = curves
    assert len(_extrema(f, h0, "dip", 200, 300)) == 1
    assert len(_extrema(f, hm, "dip", 200, 300)) == 1


def test_rail_on_pad_peak_near_500_hz(curves):
    f, h0, hm = curves
    assert len(_extrema(f, h0, "peak", 450, 600)) == 1
    assert len(_extrema(f, hm, "peak", 450, 600)) == 1


def test_first_pinned_pinned_midspan_peaks_sleeper_dips(curves):
    # Paper: "The peak and dip at 1 kHz corresponds to the pinned-pinned vibration".
    f, h0, hm = curves
    peak = _extrema(f, hm, "peak", 950, 1150)
    dip = _extrema(f, h0, "dip", 1000, 1200)
    assert len(peak) == 1 and len(dip) == 1
    assert hm[np.searchsorted(f, peak[0])] > 3 * h0[np.searchsorted(f, peak[0])]
    # Above the sleeper the dip is followed by the displaced peak.
    assert len(_extrema(f, h0, "peak", dip[0], 1400)) == 1


def test_second_pinned_pinned_near_2900_hz(curves):
    # Full bending wavelength between sleepers: nodes at sleeper and mid-span alike,
    # so both curves show the same sharp dip/peak pair near 2.9 kHz.
    f, h0, hm = curves
    for h in (h0, hm):
        dip = _extrema(f, h, "dip", 2750, 3050)
        peak = _extrema(f, h, "peak", 2750, 3100)
        assert len(dip) == 1 and len(peak) == 1 and dip[0] < peak[0]


def test_wheel_track_resonance_near_50_hz(model):
    # Paper: wheel and track receptances equal in magnitude near 50 Hz (opposite phase).
    f = np.linspace(20, 100, 801)
    w = 2 * np.pi * f
    rail = rail_receptance(model, w, 0.3)
    wheel = wheel_receptance(1350.0, w)
    cross = f[np.argmin(np.abs(np.abs(rail) - np.abs(wheel)))]
    assert 40 <= cross <= 60
    phase = np.angle(rail[f == cross][0] / wheel[f == cross][0], deg=True)
    assert abs(abs(phase) - 180) < 60


def test_negative_frequencies_are_conjugate(model):
    w = 2 * np.pi * np.array([3.0, 80.0, 500.0, 1070.0, 2900.0])
    for x in (0.0, 0.17, 0.3):
        assert np.allclose(rail_receptance(model, -w, x), np.conj(rail_receptance(model, w, x)),
                           rtol=1e-12, atol=0)


def test_cross_receptances_are_reciprocal(model):
    w = 2 * np.pi * np.array([50.0, 300.0, 1000.0, 2500.0])
    L = model.spacing
    for a, b in [(0.1, 0.35), (0.0, 0.45), (0.05, 0.95), (0.2, -0.9)]:
        # b may lie outside the bay: the load at b is the load at b mod L, shifted.
        shift = np.floor(b / L) * L
        h_ab = rail_receptance(model, w, a, b)
        h_ba = rail_receptance(model, w, b - shift, a - shift)
        assert np.allclose(h_ab, h_ba, rtol=1e-9, atol=0)


def test_transfer_matrix_equals_floquet_lattice_sum(model):
    # Two exact methods: transfer matrix (receptance.py) and the Floquet
    # integral over the Brillouin zone of the closed-form lattice sum,
    # u = G0(0) - k_s L/(2 pi) int G^2/(1 + k_s G) dq = L/(2 pi) int G/(1 + k_s G) dq
    # (Sheng, Jones, Thompson 2005; the second form has no free-beam pole),
    # the periodic integrand by the trapezoid rule.
    L = model.spacing
    nq = 20000
    q = (np.arange(nq) + 0.5) / nq * 2 * np.pi / L - np.pi / L
    for f in (40.0, 300.0, 1000.0, 2000.0):
        om = 2 * np.pi * f
        ks = model.support_stiffness(om)
        G = model.lattice_sum(q, np.full(nq, om))
        u = L / (2 * np.pi) * np.sum(G / (1 + ks * G)) * (2 * np.pi / L / nq)
        assert u == pytest.approx(rail_receptance(model, np.array([om]), 0.0)[0], rel=1e-9)


def test_lattice_sum_closed_form_against_direct_sum(model):
    L = model.spacing
    om = 2 * np.pi * 700.0
    q = np.array([0.3, 2.0, 5.0])
    m = np.arange(-400000, 400001)
    direct = [np.sum(1 / model.beam_dynamic_stiffness(qi + 2 * np.pi * m / L, om)) / L for qi in q]
    # Tail of the direct sum ~ sum_{|m|>J} 1/(kGA g^2): bound it and compare.
    tail = 2 / (model.kGA * (2 * np.pi / L) ** 2 * 400000)
    closed = model.lattice_sum(q, np.full(3, om))
    assert np.all(np.abs(closed - direct) < 2 * tail)
    rem = model.lattice_remainder(q, np.full(3, om))
    assert np.allclose(rem, closed - 1 / (L * model.beam_dynamic_stiffness(q, om)), rtol=1e-9)


def _static_fe_deflection(model, x_load, bays=60):
    """Independent check: a long finite rail on springs, exact static Timoshenko elements."""
    L = model.spacing
    ks = model.static_support_stiffness
    nodes = sorted({j * L for j in range(-bays, bays + 1)} | {x_load})
    nodes = np.array(nodes)
    n = len(nodes)
    K = np.zeros((2 * n, 2 * n))
    EI, kGA = model.EI, model.kGA
    for e in range(n - 1):
        le = nodes[e + 1] - nodes[e]
        phi = 12 * EI / (kGA * le * le)
        k = EI / ((1 + phi) * le**3) * np.array([
            [12, 6 * le, -12, 6 * le],
            [6 * le, (4 + phi) * le * le, -6 * le, (2 - phi) * le * le],
            [-12, -6 * le, 12, -6 * le],
            [6 * le, (2 - phi) * le * le, -6 * le, (4 + phi) * le * le]])
        dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        K[np.ix_(dofs, dofs)] += k
    for i, xn in enumerate(nodes):
        if abs(xn / L - round(xn / L)) < 1e-12:
            K[2 * i, 2 * i] += ks
    F = np.zeros(2 * n)
    i_load = int(np.argmin(np.abs(nodes - x_load)))
    F[2 * i_load] = 1.0
    return np.linalg.solve(K, F)[2 * i_load]


@pytest.mark.parametrize("x_load", [0.0, 0.3, 0.13])
def test_static_deflection_against_finite_element_model(model, x_load):
    exact = rail_receptance(model, np.array([0.0]), x_load)[0]
    assert abs(exact.imag) < 1e-12 * abs(exact)
    assert exact.real == pytest.approx(_static_fe_deflection(model, x_load), rel=1e-9)


def test_bloch_waves_decay(model):
    q = bloch_wavenumbers(model, 2 * np.pi * np.array([100.0, 1000.0]))
    assert np.all(q.imag > 0)


@pytest.mark.parametrize("f", [1000.0, 1500.0, 2500.0])
def test_far_field_decays_at_the_slowest_bloch_rate(model, f):
    # Far from the load only the least-damped Bloch wave remains:
    # |H(x0 -> x0 + jL)| ~ C exp(-Im(q) j L) with Im(q) the smallest decay rate.
    L = model.spacing
    w = np.array([2 * np.pi * f])
    j = np.arange(0, 60, 5)
    h = np.array([abs(rail_receptance(model, w, 0.2, 0.2 + k * L)[0]) for k in j])
    assert np.all(h[1:] <= h[0])
    slope = -np.polyfit(j[4:] * L, np.log(h[4:]), 1)[0]
    q = bloch_wavenumbers(model, w)[0]
    assert slope == pytest.approx(np.min(q.imag), rel=0.02)
    # ... in both directions, and reciprocal at long range too.
    back = abs(rail_receptance(model, w, 0.2, 0.2 - 40 * L)[0])
    assert back == pytest.approx(abs(rail_receptance(model, w, 0.2, 0.2 + 40 * L)[0]), rel=1e-6)


@pytest.mark.parametrize("x_load", [0.0, 0.3])
def test_cross_receptance_symmetric_about_a_sleeper_and_mid_span(model, x_load):
    # The track is symmetric about every sleeper and every mid-span: a load there
    # gives the same response at equal distances ahead and behind, across supports
    # and over whole periods alike.
    w = 2 * np.pi * np.array([150.0, 700.0, 1500.0, 2900.0])
    for d in (0.15, 0.3, 0.45, 0.75, 1.3, 6.1):
        ahead = rail_receptance(model, w, x_load, x_load + d)
        behind = rail_receptance(model, w, x_load, x_load - d)
        assert np.allclose(behind, ahead, rtol=1e-9, atol=0)


@pytest.mark.parametrize("x_load", [0.0, 0.21, 0.3])
def test_transfer_receptances_equal_the_single_position_ones(model, x_load):
    w = 2 * np.pi * np.array([120.0, 640.0, 1100.0, 3300.0])
    x = x_load + np.array([0.0, 0.15, 0.3, 0.45, 0.6, 1.35, 4.8, -0.15, -0.3, -0.55, -3.7])
    many = transfer_receptances(model, w, x_load, x)
    assert many.shape == (4, x.size)
    for k, xr in enumerate(x):
        assert np.allclose(many[:, k], rail_receptance(model, w, x_load, xr), rtol=1e-12, atol=0)


def _pinned_pinned_Hz(n, E=2.1e11, G=8.1e10, kappa=0.4, rho=7850.0, A=7.69e-3, I=3.055e-5, L=0.6):
    """Mode n of a Timoshenko beam pinned every L (k = n pi / L), the lower root of
    rho A (rho I / kappa G A) w^4 - (rho A + rho I k^2 + E I rho A k^2 / (kappa G A)) w^2 + E I k^4 = 0
    (Timoshenko 1921; Table 1 values)."""
    k = n * np.pi / L
    a = rho * A * rho * I / (kappa * G * A)
    b = -(rho * A + rho * I * k**2 + E * I * rho * A * k**2 / (kappa * G * A))
    c = E * I * k**4
    return np.sqrt((-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)) / (2 * np.pi)


def test_pinned_pinned_resonances_are_those_of_the_timoshenko_beam_between_sleepers(model):
    """At the pinned-pinned frequencies the supports sit at nodes, so the track's features fall on the
    free Timoshenko beam's modes: 1069 Hz (mid-span peak) and 2864 Hz (dip at sleeper and mid-span)."""
    f1, f2 = _pinned_pinned_Hz(1), _pinned_pinned_Hz(2)
    f = np.linspace(0.9 * f1, 1.1 * f1, 801)
    peak = f[np.argmax(np.abs(rail_receptance(model, 2 * np.pi * f, 0.3)))]
    assert peak == pytest.approx(f1, rel=1e-3)
    f = np.linspace(0.95 * f2, 1.05 * f2, 801)
    for x in (0.0, 0.3):
        dip = f[np.argmin(np.abs(rail_receptance(model, 2 * np.pi * f, x)))]
        assert dip == pytest.approx(f2, rel=2e-3)
    # a 10 % change of the shear coefficient moves the second one by 3 %: the test sees it
    assert _pinned_pinned_Hz(2, kappa=0.44) / f2 > 1.03
