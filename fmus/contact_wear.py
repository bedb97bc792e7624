"""ContactWear FMU: rail wear depth per passage from the contact forces.

Inputs ``force[w,i]`` (N), ``roughness[i]`` (m), and per block the
vehicle's ``creepage_long[w]``, ``creepage_lat[w]``, ``spin[w]`` (1/m),
``speed_m_s`` and ``static_load_N[w]`` (start values: the scenario's); outputs
``wear[i]`` (m per passage), the contact's own response to each harmonic of the
profile ``wear_relaxation_re[n]``, ``wear_relaxation_im[n]`` (per passage; the
store integrates that part implicitly; measured once per speed, loads and
creepages, :func:`railrough.components.contact.wear.wear_relaxation`) and the
diagnostics ``wear_mean``, ``wear_max`` (m), and ``saturated`` (a creepage at or
beyond saturation somewhere).  Wraps
:func:`railrough.components.contact.wear.passage_contact`; stateless.  A
negative input force (a wheel that the linearised track model lifts off the
rail) counts as no contact.

Along the passage: the vehicle's ``creepage_long_variation[w,i]`` adds to each wheel's creepage at each
grid point, and a wheelset's gains ``creepage_gain_re[w,n]``, ``creepage_gain_im[w,n]`` (the
WheelsetDynamics FMU's) close each wheel's creepage and tangential force along the passage
(:func:`railrough.components.vehicle.wheelset.loop_passage`, ``loop_evaluations`` contact evaluations in
the block); both 0 (unconnected): the creepage of each wheel is one value, as before.  Outputs
``tangential_force[w,i]`` (0 for the models without it, transient2d and fastsim), ``contact_force[w,i]``
and ``creepage_long_along[w,i]``: what the contact used, for a vehicle that responds.  Output
``shortest_wavelength`` (m): the shortest wavelength its wear holds (fastsim: its patch length; the store
reports the bands reaching below it as NaN).
"""

from __future__ import annotations

import numpy as np

from ..components.contact import wear as contact_wear
from ..components.vehicle.wheelset import loop_passage
from ._scenario import ScenarioSlave

__all__ = ["ContactWear"]

#: Responses (one per speed, loads and creepages) kept by one instance.
RELAXATIONS_HELD = 16


class ContactWear(ScenarioSlave):
    """Direct feedthrough (force, roughness, creepages, speed, loads) -> wear."""

    description = "Rolling contact and frictional-work wear of the rail per passage"
    MODEL = "ContactWear"
    STATEFUL = False

    def define(self) -> None:
        self.define_parameters()
        arrays = self.declare_signals()
        self.force, self.roughness, self.wear = arrays["force"], arrays["roughness"], arrays["wear"]
        self.creepage_long, self.creepage_lat, self.spin = (arrays[n] for n in ("creepage_long", "creepage_lat",
                                                                               "spin"))
        self.static_load = arrays["static_load_N"]
        self.relaxation_re, self.relaxation_im = arrays["wear_relaxation_re"], arrays["wear_relaxation_im"]
        self.variation = arrays["creepage_long_variation"]
        self.gain_re, self.gain_im = arrays["creepage_gain_re"], arrays["creepage_gain_im"]
        self.tangential, self.normal = arrays["tangential_force"], arrays["contact_force"]
        self.along = arrays["creepage_long_along"]
        self.params = None
        self._relaxations: dict[tuple, object] = {}

    def initialise(self) -> None:
        self.params = self.build_parameters()
        self._relaxations = {}

    def compute(self) -> None:
        speed, loads = float(self._scalars["speed_m_s"]), self.static_load
        # A negative force of the linearised contact is a wheel off the rail: no contact, no wear there
        # (the track reports the loss of contact).
        force = np.maximum(self.force, 0.0)
        creepage = self.creepage_long[:, None] + self.variation if self.variation.any() else self.creepage_long
        if self.gain_re.any() or self.gain_im.any():
            # each wheel's creepage and force closed along the passage by its wheelset's gains (harmonic 0: none)
            gains = np.concatenate([np.zeros((self.WHEELS, 1)), self.gain_re + 1j * self.gain_im], axis=1)
            res = loop_passage(self.params, force, self.roughness, creepage, self.creepage_lat, self.spin, gains,
                               speed=speed, static_load=loads)
            wear, traction, along, evaluations = res.wear, res.traction, res.creepage, int(res.iterations.sum())
        else:
            res = contact_wear.passage_contact(self.params, force, self.roughness, creepage, self.creepage_lat,
                                               self.spin, speed=speed, static_load=loads)
            wear, traction, evaluations = res.wear, res.traction, self.WHEELS
            along = np.broadcast_to(creepage if np.ndim(creepage) == 2 else creepage[:, None], self.along.shape)
        self.wear[:] = wear
        self.tangential[:] = 0.0 if traction is None else traction
        self.normal[:] = force
        self.along[:] = along
        self._scalars["loop_evaluations"] = float(evaluations)
        self._scalars["shortest_wavelength"] = contact_wear.shortest_wavelength(self.params, loads)
        key = (speed, *loads, *self.creepage_long, *self.creepage_lat, *self.spin)
        T = self._relaxations.get(key)
        if T is None:
            if len(self._relaxations) >= RELAXATIONS_HELD:
                self._relaxations.pop(next(iter(self._relaxations)))
            T = self._relaxations[key] = contact_wear.wear_relaxation(self.params, self.creepage_long.copy(),
                                                         self.creepage_lat.copy(), self.spin.copy(), speed=speed,
                                                         static_load=loads.copy())
        self.relaxation_re[:] = T.real
        self.relaxation_im[:] = T.imag
        self._scalars["wear_mean"] = float(wear.mean())
        self._scalars["wear_max"] = float(wear.max())
        # a wheel saturates where its creepage along the passage reaches the saturation creepage of its force
        total = (along**2 + self.creepage_lat[:, None] ** 2) ** 0.5
        self._scalars["saturated"] = bool(np.any(total >= contact_wear.saturation_creepage(self.params, force)))
