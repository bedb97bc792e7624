"""The rail on a finite set of supports, solved directly (components/track/lattice.py), against the Floquet
transfer-matrix receptances and against the free rail's Green's function by quadrature."""

import numpy as np
import pytest

from railrough.components.track.lattice import free_rail_receptance, lattice_receptances
from railrough.components.track.receptance import transfer_receptances

FREQUENCIES = np.array([50.0, 173.0, 268.0, 528.0, 1069.0, 1287.0, 2210.0, 2960.0])


def test_the_free_rails_greens_function_is_the_transfer_matrix_solution_of_a_rail_without_supports(model):
    """G(x) from the partial fractions against the transfer-matrix receptance (matrix exponentials of the
    Timoshenko equations) of the same rail on supports a billion times softer."""
    import dataclasses

    free = dataclasses.replace(model, k_pad=model.k_pad * 1e-9, k_ballast=model.k_ballast * 1e-9)
    x = np.array([0.0, 0.37, 1.13, -2.41])
    w = 2 * np.pi * FREQUENCIES
    ref = transfer_receptances(free, w, 0.0, x)
    got = free_rail_receptance(model, w, x)
    assert np.max(np.abs(got / ref - 1)) < 1e-5


def test_a_truncated_lattice_of_equal_supports_gives_the_floquet_receptances(model):
    """Point and transfer receptances of the periodic track, load and responses off the symmetry points,
    from 401 supports solved directly: within 1e-6 of the transfer-matrix solution from 50 Hz to 3 kHz."""
    L = model.spacing
    x_load, x_resp = 0.23, np.array([0.23, 0.41, 1.37, -2.9])
    supports = L * np.arange(-200, 201)
    got = lattice_receptances(model, 2 * np.pi * FREQUENCIES, supports, model.support_stiffness, x_load, x_resp)
    ref = transfer_receptances(model, 2 * np.pi * FREQUENCIES, x_load, x_resp)
    assert np.max(np.abs(got / ref - 1)) < 1e-6


def test_a_support_that_carries_nothing_makes_the_rail_softer_above_it(model):
    """A hanging sleeper (its support stiffness 0): the rail above it is more compliant at low frequency,
    and the lattice of the others equals the lattice without that support."""
    L = model.spacing
    supports = L * np.arange(-150, 151)
    w = 2 * np.pi * np.array([50.0, 120.0])
    k = model.support_stiffness(w)
    ks = np.broadcast_to(k, (supports.size, w.size)).copy()
    ks[150] = 0.0  # the support at x = 0
    hanging = lattice_receptances(model, w, supports, ks, 0.0, [0.0])[:, 0]
    intact = lattice_receptances(model, w, supports, k, 0.0, [0.0])[:, 0]
    removed = lattice_receptances(model, w, np.delete(supports, 150), k, 0.0, [0.0])[:, 0]
    assert np.all(np.abs(hanging) > 1.3 * np.abs(intact))
    np.testing.assert_allclose(hanging, removed, rtol=1e-12)


def test_omega_zero_is_refused(model):
    with pytest.raises(ValueError, match="omega = 0"):
        free_rail_receptance(model, [0.0, 10.0], 0.1)
