"""The cell of several bays (components/config/cell.py): its geometry, supports and the errors it gives."""

import numpy as np
import pytest

from railrough.components.config.cell import Cell, CellError
from railrough.components.config.scenario import load_parameters
from railrough.components.track.model import TrackModel


@pytest.fixture(scope="module")
def model():
    return TrackModel.from_parameters(load_parameters())


def test_supports_and_length_add_the_bays_up():
    cell = Cell((0.55, 0.62, 0.58))
    assert cell.bays == 3 and cell.length == pytest.approx(1.75)
    np.testing.assert_allclose(cell.supports, [0.0, 0.55, 1.17])


def test_a_support_of_factors_one_is_the_tracks_own(model):
    omega = 2 * np.pi * np.array([10.0, 300.0, 2000.0])
    k = model.cell_support_stiffness(Cell.uniform(2, 0.6), omega)
    np.testing.assert_allclose(k, np.stack([model.support_stiffness(omega)] * 2), rtol=1e-14)


def test_each_support_takes_its_own_factors(model):
    """A hanging sleeper (ballast 0): the pad in series with the sleeper's mass alone."""
    omega = np.array([2 * np.pi * 137.0])
    cell = Cell((0.55, 0.62), pad_factors=(1.3, 0.7), ballast_factors=(1.0, 0.0), loss_factors=(1.0, 2.0))
    k = model.cell_support_stiffness(cell, omega)[:, 0]
    kp = 0.7 * model.k_pad * (1 + 2j * model.eta_pad)
    ms = model.m_sleeper * omega[0] ** 2
    assert k[1] == pytest.approx(kp * (-ms) / (kp - ms), rel=1e-14)
    kp0 = 1.3 * model.k_pad * (1 + 1j * model.eta_pad)
    kb0 = model.k_ballast * (1 + 1j * model.eta_ballast)
    assert k[0] == pytest.approx(kp0 * (kb0 - ms) / (kp0 + kb0 - ms), rel=1e-14)


@pytest.mark.parametrize("kwargs, message", [
    ({"bays_m": (0.6, 0.1)}, "bays_m[1] = 0.1: outside the allowed range [0.2, 2]"),
    ({"bays_m": (0.6, 0.6), "pad_factors": (1.0,)}, "pad_factors: 1 values for 2 supports; give one per support"),
    ({"bays_m": (0.6,), "ballast_factors": (-1.0,)}, "ballast_factors[0] = -1.0: outside the allowed range [0, 100]"),
    ({"bays_m": (0.6,), "loss_factors": (float("nan"),)}, "loss_factors[0] = nan: outside the allowed range [0, 10]"),
    ({"bays_m": ()}, "bays_m: 0 bays; a cell has 1 to 200"),
])
def test_a_bad_cell_names_the_quantity_and_its_range(kwargs, message):
    with pytest.raises(CellError) as err:
        Cell(**kwargs)
    assert message in err.value.problems


def test_a_scattered_cell_keeps_its_length_and_its_spread():
    cells = [Cell.scattered(200, 0.6, spacing_sd=0.05, pad_sd=0.2, seed=s) for s in range(5)]
    assert all(c.length == pytest.approx(120.0, rel=1e-12) for c in cells)
    assert np.std([c.bays_m for c in cells]) / 0.6 == pytest.approx(0.05, rel=0.1)
    assert np.std([c.pad_factors for c in cells]) == pytest.approx(0.2, rel=0.1)
    assert Cell.scattered(10, 0.6, 0.05, seed=3) == Cell.scattered(10, 0.6, 0.05, seed=3)
    assert Cell.scattered(10, 0.6, 0.05, seed=3) != Cell.scattered(10, 0.6, 0.05, seed=4)


def test_the_cost_estimate_grows_as_the_assembly_and_the_rule_do():
    from railrough.components.config.cell_cost import ASSEMBLY_S, NODES_BAYS_EXPONENT, NODES_PER_HARMONIC, cell_cost

    one = cell_cost(10, 200, 6.0)
    # twice the bays at the same harmonics per bay: 2^0.41 times the nodes, each costing between twice (the
    # factors, K (2M+1)) and four times (the Bloch matrices, K n^2; the far-far products, (2M+1)^2 n / 2048
    # per node) as much
    two = cell_cost(20, 400, 12.0)
    grow = 2**NODES_BAYS_EXPONENT
    assert 2 * grow < two.seconds / one.seconds < 4 * grow * 1.01
    # every distinct separation is one more assembly: the Class 87's nine cost more than nine times one wheel's
    four = cell_cost(10, 200, 6.0, (0.0, 3.3, 10.0, 13.3))
    assert four.seconds > 9 * ASSEMBLY_S * NODES_PER_HARMONIC * 20 * 10**NODES_BAYS_EXPONENT * 401
    assert four.memory > one.memory
