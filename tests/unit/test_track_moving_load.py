"""Moving harmonic loads: the coefficients alpha_n (Sheng, Jones, Thompson 2005)."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.track import moving_load, quadrature
from railrough.components.track.model import TrackModel
from railrough.components.track.moving_load import alpha, build_rule, moving_receptance_matrices
from railrough.components.track.receptance import rail_receptance

import moving_load_reference

OMEGA = 2 * np.pi * 300.0
M = 6


def _position_fourier(model, omega, a, b, n=512):
    """Fourier coefficients, in load position x, of the stationary receptance x+a -> x+b."""
    L = model.spacing
    x = np.arange(n) * L / n
    h = np.array([rail_receptance(model, np.array([omega]), (xi + a) % L,
                                  (xi + a) % L + (b - a))[0] for xi in x])
    return (np.fft.fft(h) / n)[np.arange(-M, M + 1)]


@pytest.mark.parametrize("a,b", [(0.2, 0.2), (0.0, 0.0), (0.0, 0.9)])
@pytest.mark.slow
def test_slow_load_limit_is_the_stationary_position_spectrum(model, a, b):
    # As c -> 0, alpha_n(Omega) -> Fourier coefficients in position of the
    # stationary receptance, with an O(c) error (Doppler shift g c).
    ref = _position_fourier(model, OMEGA, a, b)
    errs = []
    for c in (0.05, 0.01):
        al = alpha(model, c, OMEGA, a, b, harmonics=M, tol=1e-9)
        errs.append(np.max(np.abs(al - ref)) / np.max(np.abs(ref)))
    assert errs[1] < 2e-4
    # First-order convergence in c: 5x slower load, ~5x smaller error (the
    # floor of the reference's position quadrature is ~1e-6).
    assert 3.0 < errs[0] / max(errs[1], 1e-6) < 7.0


def test_negative_frequency_is_conjugate(model):
    c = 40.0
    ap = alpha(model, c, OMEGA, 0.1, 0.1, harmonics=M, tol=1e-9)
    am = alpha(model, c, -OMEGA, 0.1, 0.1, harmonics=M, tol=1e-9)
    # alpha_{-n}(-Omega) = conj(alpha_n(Omega)) for the real physical system.
    assert np.allclose(am[::-1], np.conj(ap), rtol=0, atol=1e-9 * np.abs(ap).max())


def test_quadrature_converges_with_tolerance(model):
    # The achieved accuracy of the adaptive Gauss-Legendre rule follows the
    # requested tolerance; errors against a tol = 1e-11 reference.
    ref = moving_receptance_matrices(model, 40.0, 20, tol=1e-11)
    scale = np.abs(ref).max()
    errs = {}
    nodes = {}
    for tol in (1e-3, 1e-5, 1e-7):
        A = moving_receptance_matrices(model, 40.0, 20, tol=tol)
        errs[tol] = np.abs(A - ref).max() / scale
        nodes[tol] = len(build_rule(model, 40.0, 20, tol=tol).nodes)
    assert errs[1e-7] < 1e-7 and errs[1e-5] < 1e-5 and errs[1e-3] < 1e-3
    assert errs[1e-7] < errs[1e-5] < errs[1e-3]
    # Rate: error per node count steepens like an exponentially converging rule.
    assert nodes[1e-3] < nodes[1e-5] < nodes[1e-7]


def test_matrices_have_the_conjugate_symmetry_of_a_real_system(model):
    # alpha_{p-m}(m w_s) with (p, m) -> (-p, -m) is the conjugate.
    A = moving_receptance_matrices(model, 40.0, 12, offsets=(0.0, -0.9), tol=1e-8)
    flipped = A[:, :, ::-1, ::-1]
    assert np.allclose(flipped, np.conj(A), rtol=0, atol=1e-8 * np.abs(A).max())


def test_speed_must_be_positive(model):
    with pytest.raises(ValueError, match="speed"):
        build_rule(model, 0.0, 4)


# ----------------------------------------------------------- fast method details
@pytest.fixture(scope="module")
def reference_pair(model):
    """The reference method at a tight tolerance, two wheels 2.5 m apart, M = 20."""
    return moving_load_reference.moving_receptance_matrices(model, 40.0, 20, offsets=(0.0, -2.5), tol=1e-11)


@pytest.mark.slow
def test_matrices_agree_with_the_reference_method(model, reference_pair):
    # Point and cross-wheel entries against the first method (one adaptive rule
    # over the line, no pole subtraction) at tol = 1e-11; the error follows tol.
    scale = np.abs(reference_pair).max()
    errs = {}
    for tol in (1e-3, 1e-5, 1e-7):
        A = moving_receptance_matrices(model, 40.0, 20, offsets=(0.0, -2.5), tol=tol)
        errs[tol] = np.abs(A - reference_pair).max() / scale
        cross = np.abs(A[0, 1] - reference_pair[0, 1]).max() / scale
        assert errs[tol] < tol / 2 and cross < tol / 2, (tol, errs[tol], cross)
    assert errs[1e-7] < errs[1e-5] < errs[1e-3]


@pytest.mark.slow
def test_moving_harmonic_load_agrees_with_the_reference_method(model):
    # Omega0 != 0: the rule covers the line, with poles of W on both sides of
    # the breakpoint where the Doppler frequency changes sign.  Errors relative
    # to the point receptance, the scale of the tolerance (the cross-wheel
    # coefficients 2.5 m away are 0.4 % of it at 300 Hz).
    point = moving_load_reference.alpha(model, 40.0, OMEGA, 0.1, 0.1, harmonics=M, tol=1e-11)
    for b in (0.1, 2.6):
        ref = point if b == 0.1 else moving_load_reference.alpha(model, 40.0, OMEGA, 0.1, b, harmonics=M,
                                                                  tol=1e-11)
        got = alpha(model, 40.0, OMEGA, 0.1, b, harmonics=M, tol=1e-7)
        assert np.abs(got - ref).max() < 5e-8 * np.abs(point).max()


def test_rule_covers_half_the_line_and_each_separation_has_its_own_panels(model):
    rule = build_rule(model, 40.0, 20, separations=(0.0, 2.5, -2.5, 9.7))
    assert rule.mirrored and rule.nodes.min() > 0 and rule.converged
    sizes = {d: int(rule.member(d).sum()) for d in rule.separations}
    # exp(i g' d) needs more nodes the larger |d|; the point receptance the fewest.
    assert sizes[0.0] < sizes[2.5] < sizes[9.7]
    assert len(build_rule(model, 40.0, 20, omega0=OMEGA).poles.z) > 0
    assert not build_rule(model, 40.0, 20, omega0=OMEGA).mirrored


@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_continued_factors_equal_the_model_on_the_real_axis(damping):
    model = TrackModel.from_parameters(load_parameters(overrides={"damping.model": damping}))
    g = np.linspace(0.3, 900.0, 200)
    omega = 2 * np.pi * 100 - 40.0 * g  # both signs of omega
    sign = np.where(omega > 0, 1.0, -1.0)
    m = np.arange(-3, 4)
    direct = 1.0 / model.beam_dynamic_stiffness(g[:, None] + 2 * np.pi / model.spacing * m, omega[:, None])
    for sg in (1.0, -1.0):
        k = sign == sg
        cont = moving_load.inverse_stiffness(model, g[k] + 0j, omega[k] + 0j, m, sign=sg)
        assert np.allclose(cont, direct[k], rtol=1e-13, atol=0)
        P, N = moving_load._bloch_condition(model, g[k] + 0j, 2 * np.pi * 100, 40.0, sg)
        w = model.support_stiffness(omega[k]) / (1 + model.support_stiffness(omega[k])
                                                  * model.lattice_sum(g[k], omega[k]))
        assert np.allclose(N / P, w, rtol=1e-11, atol=0)


def test_subtracted_poles_are_the_poles_of_w_with_their_residues(model):
    rule = build_rule(model, 40.0, 40)
    ps = rule.poles
    assert len(ps.z) > 50 and np.all(ps.z.real > 0)
    # W (z + e) e -> residue as e -> 0, from any direction.
    for e in (1e-4, 1e-4j, -1e-4 * (1 + 1j)):
        eps = e * np.abs(ps.z.imag)
        P, N = moving_load._bloch_condition(model, ps.z + eps, 0.0, 40.0, -1.0)
        assert np.allclose(N / P * eps, ps.residue, rtol=1e-3, atol=0)
    assert np.all((ps.lo < ps.z.real) & (ps.z.real < ps.hi))


@pytest.mark.parametrize("d", [0.0, 3.3, -3.3, 13.3, -0.7])
def test_pole_integral_is_exact(d):
    rng = np.random.default_rng(7)
    z = rng.uniform(-4, 4, 12) + 1j * rng.choice([-1.0, 1.0], 12) * rng.uniform(0.03, 2.0, 12)
    a = rng.uniform(-9, -1, 12) + np.where(np.arange(12) % 3 == 0, 6.0, 0.0)  # some exclude Re z
    b = a + rng.uniform(2, 9, 12)
    x, w = np.polynomial.legendre.leggauss(64)
    edges = np.linspace(0.0, 1.0, 401)
    ref = []
    for ai, bi, zi in zip(a, b, z):
        e = ai + (bi - ai) * edges
        t = 0.5 * (e[:-1, None] + e[1:, None]) + 0.5 * (e[1:, None] - e[:-1, None]) * x
        ref.append(np.sum(0.5 * (e[1:, None] - e[:-1, None]) * w * np.exp(1j * d * t) / (t - zi)))
    got = moving_load._pole_integral(a, b, z, d)
    assert np.allclose(got, ref, rtol=1e-12, atol=0)


@pytest.mark.slow
def test_pole_subtraction_shortens_the_rules(model):
    # With the Bloch-wave poles subtracted, the point receptance needs a small
    # part of the first method's nodes at the same tolerance, and a cross-wheel
    # rule hardly more than the panels that resolve exp(i g' d) alone.
    M, seps = 40, (0.0, 2.5, -2.5, 9.7)
    fast = build_rule(model, 40.0, M, separations=seps)
    first = moving_load_reference.build_rule(model, 40.0, M)
    assert 2 * fast.member(0.0).sum() < len(first.nodes) / 4
    core = (1 + quadrature.TAPER) * quadrature.cross_reach(model.spacing, M)
    dk = 2 * np.pi / model.spacing
    for d in (2.5, 9.7):
        h = dk / 2.0 ** np.ceil(np.log2(dk * d / moving_load._MAX_PHASE))
        assert fast.member(d).sum() < 1.2 * quadrature.GL_ORDER * np.ceil(core / h), d
    # Omega0 != 0, the whole line: poles on both sides of the breakpoint.
    line = build_rule(model, 40.0, 20, omega0=OMEGA)
    assert len(line.nodes) < len(moving_load_reference.build_rule(model, 40.0, 20, omega0=OMEGA).nodes) / 2.5
