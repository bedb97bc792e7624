"""FASTSIM: Kalker's linear theory, saturation, power identity, mesh convergence."""

import numpy as np
import pytest

from railrough.components.contact.fastsim import fastsim, fastsim_loop, flexibilities
from railrough.components.contact.kalker import kalker_coefficients

G, NU, MU = 8.1e10, 0.296, 0.3
A, B, F = 0.006, 0.0117, 1.0e5


def test_kalker_table_values_and_interpolation():
    # Kalker 1990, table E.3: a/b = 1, nu = 0.25: C11 = 4.12, C22 = 3.67, C23 = 1.47
    assert np.allclose(kalker_coefficients(1.0, 0.25), (4.12, 3.67, 1.47))
    assert np.allclose(kalker_coefficients(0.8, 0.25), (3.91, 3.41, 1.25))
    # b/a = 0.5 (a/b = 2), nu = 0.5
    assert np.allclose(kalker_coefficients(2.0, 0.5), (6.11, 5.56, 2.96))
    # linear in nu between the columns, linear in g between the rows
    c = kalker_coefficients(0.55, 0.125)
    lo = np.mean([kalker_coefficients(0.5, 0.125), kalker_coefficients(0.6, 0.125)], axis=0)
    assert np.allclose(c, lo)
    assert kalker_coefficients(0.5, 0.125)[0] == pytest.approx(0.5 * (2.88 + 3.62))
    with pytest.raises(ValueError, match="a_over_b"):
        kalker_coefficients(0.05, 0.25)
    with pytest.raises(ValueError, match="nu"):
        kalker_coefficients(0.5, 0.6)


@pytest.mark.parametrize("n", [20, 40])
def test_small_creepage_reproduces_kalker_linear_theory(n):
    c11, c22, c23 = kalker_coefficients(A / B, NU)
    xi = eta = 1e-7
    phi = 1e-5
    r = fastsim(A, B, F, xi, 0.0, 0.0, mu=MU, G=G, nu=NU, nx=n, ny=n)
    assert float(r.adhesion_fraction) == pytest.approx(1.0)
    # midpoint strips: error (1/(2 n^2)) relative
    assert float(r.fx) == pytest.approx(-G * A * B * c11 * xi, rel=1.0 / n**2)
    r = fastsim(A, B, F, 0.0, eta, 0.0, mu=MU, G=G, nu=NU, nx=n, ny=n)
    assert float(r.fy) == pytest.approx(-G * A * B * c22 * eta, rel=1.0 / n**2)
    r = fastsim(A, B, F, 0.0, 0.0, phi, mu=MU, G=G, nu=NU, nx=n, ny=n)
    assert float(r.fy) == pytest.approx(-G * (A * B) ** 1.5 * c23 * phi, rel=2.0 / n)


def test_large_creepage_saturates_at_mu_n():
    for xi, eta in ((0.05, 0.0), (0.03, -0.04)):
        r = fastsim(A, B, F, xi, eta, 0.0, mu=MU, G=G, nu=NU, nx=100, ny=100)
        assert float(np.hypot(r.fx, r.fy)) == pytest.approx(MU * F, rel=2e-3)
        assert float(r.adhesion_fraction) < 0.01
        # force opposes the creepage direction
        assert float(r.fx * xi + r.fy * eta) < 0


@pytest.mark.parametrize("creep", [(1e-3, 0, 0), (0, 8e-4, 0), (0, 0, 0.6)])
def test_frictional_power_identity(creep):
    xi, eta, phi = creep
    V = 40.0
    r = fastsim(A, B, F, xi, eta, phi, mu=MU, G=G, nu=NU, speed=V, nx=100, ny=100)
    identity = -V * (xi * r.fx + eta * r.fy + phi * r.mz)
    assert float(r.adhesion_fraction) < 0.95  # partial slip: real frictional work
    assert float(r.frictional_power) == pytest.approx(float(identity), rel=2e-3)


def test_power_identity_with_combined_creepage_uses_fastsim_weighting():
    # With different flexibilities FASTSIM's slip sees the creepages scaled by
    # L/L_k (Kalker 1982): the identity holds in that form.
    xi, eta, phi, V = 1e-3, 5e-4, 0.1, 40.0
    r = fastsim(A, B, F, xi, eta, phi, mu=MU, G=G, nu=NU, speed=V, nx=200, ny=200)
    L1, L2, L3 = flexibilities(A, B, G, NU)
    c = np.sqrt(A * B)
    L = (abs(xi) * L1 + abs(eta) * L2 + abs(phi) * c * L3) / np.sqrt(xi**2 + eta**2 + (phi * c) ** 2)
    identity = -V * (xi * L / L1 * r.fx + eta * L / L2 * r.fy + phi * L / L3 * r.mz)
    assert float(r.frictional_power) == pytest.approx(float(identity), rel=2e-3)


def _rate(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def test_mesh_convergence_rates():
    ref = fastsim(A, B, F, 1e-3, mu=MU, G=G, nu=NU, nx=640, ny=640, fields=False)
    errs = [abs(float(fastsim(A, B, F, 1e-3, mu=MU, G=G, nu=NU, nx=n, ny=n, fields=False).fx - ref.fx))
            for n in (20, 40, 80)]
    assert np.all(_rate(errs) > 1.7)  # observed ~2
    V = 40.0
    pw = []
    for n in (20, 40, 80):
        r = fastsim(A, B, F, 1e-3, mu=MU, G=G, nu=NU, speed=V, nx=n, ny=n, fields=False)
        pw.append(abs(float(r.frictional_power + V * 1e-3 * r.fx)))
    assert np.all(_rate(pw) > 1.7)
    ref = fastsim(A, B, F, 1e-3, 3e-4, 0.2, mu=MU, G=G, nu=NU, nx=640, ny=640, fields=False)
    errs = []
    for n in (20, 40, 80):
        r = fastsim(A, B, F, 1e-3, 3e-4, 0.2, mu=MU, G=G, nu=NU, nx=n, ny=n, fields=False)
        errs.append(float(np.hypot(r.fx - ref.fx, r.fy - ref.fy)))
    assert np.all(_rate(errs) > 0.8)  # observed ~1 with spin


def test_vectorised_equals_loop_and_batches():
    args = dict(mu=MU, G=G, nu=NU, speed=40.0, nx=20, ny=20)
    loop = fastsim_loop(A, B, F, 1e-3, -5e-4, 0.3, **args)
    vec = fastsim(A, B, F, 1e-3, -5e-4, 0.3, **args)
    assert np.allclose([vec.fx, vec.fy, vec.mz, vec.frictional_power], loop, rtol=1e-12)
    batch = fastsim([A, 0.005], [B, 0.009], [F, 7e4], [1e-3, 2e-3], [-5e-4, 0.0], [0.3, -0.2], **args)
    single = fastsim(0.005, 0.009, 7e4, 2e-3, 0.0, -0.2, **args)
    assert batch.fx[0] == pytest.approx(float(vec.fx))
    assert batch.fx[1] == pytest.approx(float(single.fx))
    assert batch.traction.shape == (2, 20, 20, 2)


def test_fastsim_bad_inputs():
    with pytest.raises(ValueError, match="normal_force"):
        fastsim(A, B, -1.0, 1e-3, mu=MU, G=G, nu=NU)
    with pytest.raises(ValueError, match="a ="):
        fastsim(-A, B, F, 1e-3, mu=MU, G=G, nu=NU)
    with pytest.raises(ValueError, match="mu"):
        fastsim(A, B, F, 1e-3, mu=0.0, G=G, nu=NU)


def test_the_wear_rate_map_of_fig4a_takes_each_creepage_for_its_own_direction():
    """Fig. 4(a): pure longitudinal creepage pulls along x only, pure lateral along y only; at small
    creepage each force is Kalker's linear law with its own coefficient (C11 vs C22 differ for a != b)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.elastic import elastic_from_params
    from railrough.components.contact.hertz import hertz_ellipse
    from railrough.components.contact.wear import fastsim_wear_rate_map

    params = load_parameters()
    el = elastic_from_params(params)
    ell = hertz_ellipse(F, 1 / params.wheel.radius_m, 1 / params.contact.transverse_radius_m, el.e_star)
    a, b = float(ell.a), float(ell.b)
    c11, c22, _ = kalker_coefficients(a / b, el.poisson_ratio)
    assert abs(c11 - c22) > 0.1 * c11
    xi = 1e-7
    _, _, rate_x, long_ = fastsim_wear_rate_map(params, F, creepage_long=xi, creepage_lat=0.0, spin=0.0)
    _, _, rate_y, lat = fastsim_wear_rate_map(params, F, creepage_long=0.0, creepage_lat=xi, spin=0.0)
    assert float(long_.fx) == pytest.approx(-el.shear_modulus_Pa * a * b * c11 * xi, rel=5e-3)
    assert abs(float(long_.fy)) < 1e-9 * abs(float(long_.fx))
    assert float(lat.fy) == pytest.approx(-el.shear_modulus_Pa * a * b * c22 * xi, rel=5e-3)
    assert abs(float(lat.fx)) < 1e-9 * abs(float(lat.fy))
    # the wear rate integrates to the frictional power (K / rho per unit area), which is V xi |Fx| in steady
    # rolling (within the 60 x 60 elements' discretisation)
    K, rho, V = params.contact.wear_constant_kg_N_m, params.rail.density_kg_m3, params.operation.speed_m_s
    _, _, rate, res = fastsim_wear_rate_map(params, F, creepage_long=1e-3, creepage_lat=0.0, spin=0.0)
    power = float(np.sum(rate * res.area[0][:, None])) * rho / K
    assert power == pytest.approx(float(res.frictional_power), rel=1e-9)
    assert power == pytest.approx(V * 1e-3 * abs(float(res.fx)), rel=1e-2)
