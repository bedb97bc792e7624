"""Normal contact: Hertz line contact, Hertz ellipse, non-Hertzian 2D solver."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.elastic import Elastic, elastic_from_params
from railrough.components.contact.hertz import effective_curvature, hertz_ellipse, hertz_line, hertz_mn, rail_curvature
from railrough.components.contact.nonhertz import line_contact

E_STAR = 1.151e11
R = 0.575
P = 1.0e5 / 0.016

# Classical Hertz coefficients (Timoshenko & Goodier; Johnson 1985; Kalker 1990
# appendix): theta [deg] -> (m, n), 3-4 significant figures.
HERTZ_TABLE = {
    30: (2.731, 0.493), 35: (2.397, 0.530), 40: (2.136, 0.567), 45: (1.926, 0.604),
    50: (1.754, 0.641), 55: (1.611, 0.678), 60: (1.486, 0.717), 65: (1.378, 0.759),
    70: (1.284, 0.802), 75: (1.202, 0.846), 80: (1.128, 0.893), 85: (1.061, 0.944),
    90: (1.000, 1.000),
}


def test_elastic_constants_of_table1():
    el = elastic_from_params(load_parameters())
    assert el.poisson_ratio == pytest.approx(2.1e11 / (2 * 8.1e10) - 1)
    # E* = E / (2 (1 - nu^2)) for two equal bodies
    assert el.e_star == pytest.approx(2.1e11 / (2 * (1 - el.poisson_ratio**2)), rel=1e-12)


def test_hertz_line_formulae():
    a, p0 = hertz_line(P, 1 / R, E_STAR)
    assert a == pytest.approx(np.sqrt(4 * P * R / (np.pi * E_STAR)))
    assert 0.5 * np.pi * a * p0 == pytest.approx(P)  # integral of the ellipse of pressure
    assert a == pytest.approx(6.30e-3, rel=2e-3)      # Table 1 case: 2a = 12.6 mm


@pytest.mark.parametrize("theta", sorted(HERTZ_TABLE))
def test_hertz_coefficients_against_table(theta):
    m, n = hertz_mn(theta)
    mt, nt = HERTZ_TABLE[theta]
    assert m[0] == pytest.approx(mt, rel=3e-3)
    assert n[0] == pytest.approx(nt, rel=3e-3)


def test_hertz_ellipse_against_table_and_force():
    F = 1.0e5
    A, B = 0.5 / R, 0.5 / 1.55
    ell = hertz_ellipse(F, 1 / R, 1 / 1.55, E_STAR)
    theta = np.degrees(np.arccos(abs(B - A) / (A + B)))
    c0 = (3 * F / (4 * E_STAR * (A + B))) ** (1 / 3)
    # interpolate the table at theta (between 40 and 45 degrees)
    th = np.array(sorted(HERTZ_TABLE))
    mt = np.interp(theta, th, [HERTZ_TABLE[t][0] for t in th])
    nt = np.interp(theta, th, [HERTZ_TABLE[t][1] for t in th])
    assert float(ell.b) == pytest.approx(mt * c0, rel=5e-3)   # long axis across the rail
    assert float(ell.a) == pytest.approx(nt * c0, rel=5e-3)   # short axis along the rail
    assert 2 / 3 * np.pi * ell.a * ell.b * ell.p0 == pytest.approx(F)
    # circular limit: a = (3 F R / (4 E*))^(1/3), approach a^2 / R
    circ = hertz_ellipse(F, 2.0, 2.0, E_STAR)
    a_c = (3 * F * 0.5 / (4 * E_STAR)) ** (1 / 3)
    assert float(circ.a) == pytest.approx(a_c, rel=1e-9)
    assert float(circ.b) == pytest.approx(a_c, rel=1e-9)
    assert float(circ.approach) == pytest.approx(a_c**2 / 0.5, rel=1e-9)
    # swapping the curvatures swaps the axes
    sw = hertz_ellipse(F, 1 / 1.55, 1 / R, E_STAR)
    assert float(sw.a) == pytest.approx(float(ell.b)) and float(sw.b) == pytest.approx(float(ell.a))


def test_effective_curvature_sign():
    N, L = 600, 0.6
    x = np.arange(N) * L / N
    lam, amp = 0.04, 10e-6
    r = amp * np.sin(2 * np.pi * x / lam)
    k = effective_curvature(R, r, L / N)
    crest = np.argmax(r)
    # a crest sharpens the contact: 1/R_eff = 1/R + A k^2 there
    assert k[crest] == pytest.approx(1 / R + amp * (2 * np.pi / lam) ** 2, rel=1e-3)
    assert rail_curvature(np.zeros(N), 1e-3) == pytest.approx(np.zeros(N))


def test_nonhertz_equals_hertz_on_smooth_rail():
    a, p0 = hertz_line(P, 1 / R, E_STAR)
    x = np.linspace(-1.6 * a, 1.6 * a, 161)
    sol = line_contact(x, x**2 / (2 * R), P, E_STAR)
    dx = x[1] - x[0]
    assert sol.pressure.sum() * dx == pytest.approx(P, rel=1e-10)
    assert sol.half_length == pytest.approx(a, abs=dx)
    assert sol.pressure.max() == pytest.approx(p0, rel=5e-3)
    hertz = p0 * np.sqrt(np.clip(1 - (x / a) ** 2, 0, None))
    assert np.max(np.abs(sol.pressure - hertz)) < 0.06 * p0  # edge panels only


def _rough_case(lam, amp, n=300):
    a_s, _ = hertz_line(P, 1 / R, E_STAR)
    x = np.linspace(-2.5 * a_s, 2.5 * a_s, n)
    r = amp * np.cos(2 * np.pi * x / lam)  # a crest under the wheel
    sol = line_contact(x, x**2 / (2 * R) - r, P, E_STAR)
    a_h, p_h = hertz_line(P, 1 / R + amp * (2 * np.pi / lam) ** 2, E_STAR)
    return sol, a_h, p_h


def test_nonhertz_departs_from_hertz_for_short_wavelengths():
    # long wavelength: Hertz with 1/R_eff = 1/R - r'' holds
    sol, a_h, p_h = _rough_case(0.3, 10e-6)
    assert sol.half_length == pytest.approx(a_h, rel=0.01)
    assert sol.pressure.max() == pytest.approx(p_h, rel=0.01)
    # 40 mm at 10 um (paper Fig. 3 case): still close
    sol, a_h, p_h = _rough_case(0.04, 10e-6)
    assert sol.half_length == pytest.approx(a_h, rel=0.02)
    # wavelength comparable to the patch (2a = 12.6 mm): Hertz fails
    sol, a_h, p_h = _rough_case(0.008, 1e-6)
    assert abs(sol.half_length / a_h - 1) > 0.10
    assert abs(sol.pressure.max() / p_h - 1) > 0.05


def test_normal_bad_inputs():
    with pytest.raises(ValueError, match="force_per_width"):
        hertz_line(-1.0, 1 / R, E_STAR)
    with pytest.raises(ValueError, match="curvature"):
        hertz_line(P, -0.1, E_STAR)
    with pytest.raises(ValueError, match="force"):
        hertz_ellipse(-5.0, 1 / R, 1 / 1.55, E_STAR)
    with pytest.raises(ValueError, match="curvature_y"):
        hertz_ellipse(1e5, 1 / R, 0.0, E_STAR)
    with pytest.raises(ValueError, match="force_per_width"):
        line_contact(np.linspace(-1e-2, 1e-2, 50), np.zeros(50), -3.0, E_STAR)
    with pytest.raises(ValueError, match="poisson_ratio"):
        Elastic(8e10, 0.7)
