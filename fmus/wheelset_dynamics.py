"""WheelsetDynamics FMU: each wheel's wheelset and how its creepage answers its tangential force.

Inputs, per block, the vehicle's ``speed_m_s``, ``static_load_N[w]`` and ``creepage_long[w]``; outputs
``creepage_gain_re[w,n]``, ``creepage_gain_im[w,n]`` (1/N): ``G_n`` of wheel ``w``, the creepage
fluctuation of its wheelset's response at harmonic ``n`` of the passage per unit of its tangential force
there (:func:`railrough.components.vehicle.wheelset.creepage_gain`, with ``[wheelset]`` and the wheel's
radius; the opposite wheel on a smooth rail damped by Carter's creep slope at the wheel's load and
creepage).  The contact closes the loop of creepage and force along the passage with them
(:func:`railrough.components.vehicle.wheelset.closed_loop`): the wheelset is linear, so its gains are
its whole response.  ``wheelset.model = "rigid"``: every gain 0 (the creepage constant along the passage).
"""

from __future__ import annotations

import numpy as np

from ..components.vehicle.wheelset import Wheelset, wheel_gains
from ._scenario import ScenarioSlave

__all__ = ["WheelsetDynamics"]

#: Gains (one set per speed, loads and creepages) kept by one instance.
GAINS_HELD = 16


class WheelsetDynamics(ScenarioSlave):
    """Direct feedthrough (speed, loads, creepages) -> creepage gains per harmonic."""

    description = "Wheelsets whose rotation follows their wheels' tangential forces: creepage gains per harmonic"
    MODEL = "WheelsetDynamics"
    STATEFUL = False

    def define(self) -> None:
        self.define_parameters()
        arrays = self.declare_signals()
        self.static_load, self.creepage_long = arrays["static_load_N"], arrays["creepage_long"]
        self.gain_re, self.gain_im = arrays["creepage_gain_re"], arrays["creepage_gain_im"]
        self.params = None
        self.wheelset = None
        self._gains: dict[tuple, np.ndarray] = {}

    def initialise(self) -> None:
        self.params = self.build_parameters()
        self.wheelset = Wheelset.of(self.params) if self.params.wheelset.model == "torsion" else None
        self._gains = {}

    def compute(self) -> None:
        if self.wheelset is None:
            self.gain_re[:] = 0.0
            self.gain_im[:] = 0.0
            return
        speed = float(self._scalars["speed_m_s"])
        key = (speed, *self.static_load, *self.creepage_long)
        gains = self._gains.get(key)
        if gains is None:
            if len(self._gains) >= GAINS_HELD:
                self._gains.pop(next(iter(self._gains)))
            gains = self._gains[key] = wheel_gains(self.params, self.wheelset, self.params.wheelset.opposite_rail,
                                                   speed, self.static_load, self.creepage_long,
                                                   self.GRID_POINTS)[:, 1:]
        self.gain_re[:] = gains.real
        self.gain_im[:] = gains.imag
