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
:func:`railrough.components.contact.wear.passage_wear`; stateless.  A
negative input force (a wheel that the linearised track model lifts off the
rail) counts as no contact.
"""

from __future__ import annotations

import numpy as np

from ..components.contact import wear as contact_wear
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
        wear = contact_wear.passage_wear(self.params, force, self.roughness, self.creepage_long, self.creepage_lat,
                                         self.spin, speed=speed, static_load=loads)
        self.wear[:] = wear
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
        creepage = (self.creepage_long**2 + self.creepage_lat**2) ** 0.5
        # the least saturation creepage of each wheel is at its least force
        least = contact_wear.saturation_creepage(self.params, force.min(axis=1, keepdims=True))[:, 0]
        self._scalars["saturated"] = bool(np.any(creepage >= least))
