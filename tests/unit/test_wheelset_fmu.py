"""The wheelset through its FMU (fmus/wheelset_dynamics.py) and the contact's (fmus/contact_wear.py): the gains
the WheelsetDynamics slave sends and the loop the ContactWear slave closes with them are those of the
components (components/vehicle/wheelset.py), wheel by wheel; unconnected, the contact is today's."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.wear import passage_contact
from railrough.components.vehicle.wheelset import Wheelset, wheelset_passage
from railrough.fmus.registry import slave_class

N = 64
OFFSETS = (0.0, 1.3)  # not a multiple of half a bay
LOADS = np.array([8.3e4, 1.17e5])  # unequal wheels
CREEPAGES = np.array([0.0021, -0.0013])
SPEED = 33.0
X = np.arange(N) * 0.6 / N


def _initialised(model, **parameters):
    slave = slave_class(model, grid_points=N, wheel_offsets=OFFSETS)(instance_name="s")
    variables = {v.name: v for v in slave.vars.values()}
    slave.enter_initialization_mode()
    for name, value in {"numerics.min_wavelength_m": 0.6 / 31, **parameters}.items():
        variables[name].setter(value)
    slave.exit_initialization_mode()
    return slave


def _vehicle_inputs(slave):
    slave._scalars["speed_m_s"] = SPEED
    slave._arrays["static_load_N"][:] = LOADS
    slave._arrays["creepage_long"][:] = CREEPAGES
    slave._unchecked = slave._dirty = True


def _contact(gains=None, variation=None):
    c = _initialised("ContactWear")
    _vehicle_inputs(c)
    r = 1.5e-6 * np.sin(2 * np.pi * 5 * X / 0.6 + 0.2) + 0.7e-6 * np.cos(2 * np.pi * 9 * X / 0.6)
    force = LOADS[:, None] * (1 + 0.12 * np.sin(2 * np.pi * 5 * X / 0.6 + np.array([[0.4], [2.2]])))
    c._arrays["roughness"][:] = r
    c._arrays["force"][:] = force
    if gains is not None:
        c._arrays["creepage_gain_re"][:], c._arrays["creepage_gain_im"][:] = gains.real, gains.imag
    if variation is not None:
        c._arrays["creepage_long_variation"][:] = variation
    c._refresh()
    return c, r, force


def _params():
    return load_parameters(None, {"numerics.grid_points": N, "numerics.min_wavelength_m": 0.6 / 31,
                                  "operation.wheel_offsets_m": list(OFFSETS), "wheelset.model": "torsion"})


@pytest.mark.parametrize("opposite", ["smooth", "same"])
def test_the_fmus_close_each_wheel_s_loop_as_the_components_do(opposite):
    w = _initialised("WheelsetDynamics", **{"wheelset.model": "torsion", "wheelset.opposite_rail": opposite})
    _vehicle_inputs(w)
    w._refresh()
    gains = w._arrays["creepage_gain_re"] + 1j * w._arrays["creepage_gain_im"]
    assert gains.shape == (2, N // 2) and np.all(np.abs(gains) > 0)
    c, r, force = _contact(gains)
    expected = wheelset_passage(_params(), force, r, CREEPAGES, [0.0, 0.0], [0.0, 0.0], Wheelset.of(_params()),
                                opposite=opposite, speed=SPEED, static_load=LOADS)
    np.testing.assert_allclose(c.wear, expected.wear, rtol=1e-10, atol=1e-10 * expected.wear.max())
    np.testing.assert_allclose(c._arrays["creepage_long_along"], expected.creepage, rtol=0, atol=1e-10)
    np.testing.assert_allclose(c._arrays["tangential_force"], expected.traction, rtol=1e-9, atol=1e-6)
    np.testing.assert_array_equal(c._arrays["contact_force"], np.maximum(force, 0.0))
    assert c._scalars["loop_evaluations"] == expected.iterations.sum() > 2
    # each wheel's own: its creepage swings about its own mean, the force pulls against its creepage's sign
    along = c._arrays["creepage_long_along"]
    np.testing.assert_allclose(along.mean(axis=1), CREEPAGES, rtol=0.05)
    assert np.all(np.sign(c._arrays["tangential_force"]) == -np.sign(CREEPAGES)[:, None])


def test_a_rigid_wheelset_sends_no_gain_and_the_contact_is_today_s():
    w = _initialised("WheelsetDynamics")
    _vehicle_inputs(w)
    w._refresh()
    assert not w._arrays["creepage_gain_re"].any() and not w._arrays["creepage_gain_im"].any()
    c, r, force = _contact()
    today = passage_contact(_params(), force, r, CREEPAGES, [0.0, 0.0], [0.0, 0.0], speed=SPEED, static_load=LOADS)
    np.testing.assert_array_equal(c.wear, today.wear)
    np.testing.assert_array_equal(c._arrays["tangential_force"], today.traction)
    assert c._scalars["loop_evaluations"] == 2


def test_a_creepage_profile_from_the_vehicle_is_added_to_each_wheel_s_mean():
    variation = 4e-4 * np.array([[1.0], [-0.5]]) * np.cos(2 * np.pi * 3 * X / 0.6)
    c, r, force = _contact(variation=variation)
    expected = passage_contact(_params(), force, r, CREEPAGES[:, None] + variation, [0.0, 0.0], [0.0, 0.0],
                               speed=SPEED, static_load=LOADS)
    np.testing.assert_array_equal(c.wear, expected.wear)
    np.testing.assert_array_equal(c._arrays["creepage_long_along"], CREEPAGES[:, None] + variation)
