"""Damping models: hysteretic eta*sgn(omega) (the paper's) against viscous dashpots."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.track.model import TrackModel
from railrough.components.track.moving_load import moving_receptance_matrices
from railrough.components.track.receptance import rail_receptance


def _static_mean(model, n=128):
    x = np.arange(n) * model.spacing / n
    return np.mean([rail_receptance(model, np.array([0.0]), xi)[0].real for xi in x])


def _moving_mean(model, speed):
    # p = m = 0 entry: mean rail deflection under a moving constant unit load.
    return moving_receptance_matrices(model, speed, 8, tol=1e-9)[0, 0, 8, 8]


@pytest.mark.slow
def test_viscous_mean_deflection_tends_to_the_static_one():
    model = TrackModel.from_parameters(load_parameters(overrides={"damping.model": "viscous"}))
    assert _moving_mean(model, 1.0).real == pytest.approx(_static_mean(model), rel=1e-5)


@pytest.mark.slow
def test_hysteretic_mean_deflection_is_smaller_than_static():
    # The loss does not vanish as omega -> 0+: with ballast eta = 1 the support
    # seen by a slowly moving load is stiffer than the static one (docs/track.md, damping).
    model = TrackModel.from_parameters(load_parameters())
    ratio = _moving_mean(model, 1.0).real / _static_mean(model)
    assert 0.6 < ratio < 0.8
    # ... and it is a property of the loss, not of the speed:
    assert _moving_mean(model, 1.0).real == pytest.approx(_moving_mean(model, 10.0).real, rel=1e-3)


def test_loss_factor_zero_removes_the_difference():
    p = load_parameters(overrides={"ballast.loss_factor": 0.0, "pad.loss_factor": 0.0,
                                   "rail.loss_factor": 1e-4})
    model = TrackModel.from_parameters(p)
    assert _moving_mean(model, 1.0).real == pytest.approx(_static_mean(model), rel=2e-3)


def test_viscous_receptance_is_conjugate_symmetric_and_matches_at_reference():
    hyst = TrackModel.from_parameters(load_parameters())
    visc = TrackModel.from_parameters(load_parameters(overrides={"damping.model": "viscous"}))
    w = 2 * np.pi * np.array([30.0, 250.0, 900.0])
    assert np.allclose(rail_receptance(visc, -w, 0.2), np.conj(rail_receptance(visc, w, 0.2)), rtol=1e-12)
    w_ref = np.array([visc.omega_ref])
    # Same loss at the reference frequency: same receptance there.
    assert rail_receptance(visc, w_ref, 0.1)[0] == pytest.approx(rail_receptance(hyst, w_ref, 0.1)[0], rel=1e-12)
