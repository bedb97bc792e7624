"""TrackDynamics FMU: normal wheel/rail forces over one sleeper bay.

Inputs ``roughness[i]`` (m), and per block the train speed ``speed_m_s``
and the static wheel loads ``static_load_N[w]`` (a vehicle supplies them;
their start values are the scenario's, Table 1's); outputs ``force[w,i]``
(N), the normal force of wheel ``w`` at rail position ``x_i = (i-1) L/N``,
and ``loss_of_contact``; the calculated parameters ``support_x[s]``, ``bay_length[s]`` (m), ``pad_factor[s]``,
``ballast_factor[s]`` and ``loss_factor[s]`` give the cell it runs on, bay by bay (one bay: 0, the
spacing, 1, 1, 1); the variables are those of the signal table
(:mod:`railrough.components.config.signal_table`).
Wraps :class:`railrough.components.track.interaction.WheelTrackInteraction`: one
operator per speed, built once, kept in memory and, with the parameter
``cache.directory``, on disk across runs (the static load only scales the
parametric excitation: no new operator).
"""

from __future__ import annotations

import warnings

from ..components.config.cell import Cell
from ..components.track.interaction import LossOfContactWarning, WheelTrackInteraction
from ..components.track.operator_cache import OperatorCache
from ._scenario import ScenarioSlave

__all__ = ["TrackDynamics"]

#: Operators (one per speed) kept in memory by one instance.
SPEEDS_HELD = 8
#: The cell's layout, one value per bay (calculated parameters: the structure the run ran on).
LAYOUT = ("support_x", "bay_length", "pad_factor", "ballast_factor", "loss_factor")


class TrackDynamics(ScenarioSlave):
    """Direct feedthrough (roughness, speed, loads) -> force."""

    description = "Moving wheels on a periodically supported Timoshenko rail: normal contact forces"
    MODEL = "TrackDynamics"
    STATEFUL = False

    def define(self) -> None:
        self.define_parameters()
        self.declared_parameter("run.operator_cache")
        arrays = self.declare_signals()
        self.roughness, self.static_load, self.force = arrays["roughness"], arrays["static_load_N"], arrays["force"]
        self.layout = {name: arrays[name] for name in LAYOUT}
        self.params = None
        self._sims: dict[float, object] = {}
        self._cache = None

    def initialise(self) -> None:
        self.params = self.build_parameters()
        self.check_declared()
        cell = self.params.track_cell() or Cell.uniform(1, self.params.sleeper.spacing_m)
        values = {"support_x": cell.supports, "bay_length": cell.bays_m, "pad_factor": cell.pad_factors,
                  "ballast_factor": cell.ballast_factors, "loss_factor": cell.loss_factors}
        for name, array in self.layout.items():
            array[:] = values[name]
        self._cache = OperatorCache(self._params["cache.directory"] or None, memory=SPEEDS_HELD)
        self._sims = {}

    def interaction(self, speed: float):
        """The factorised operator of a speed (built once per instance, matrices from the cache)."""
        sim = self._sims.get(speed)
        if sim is None:
            if len(self._sims) >= SPEEDS_HELD:
                self._sims.pop(next(iter(self._sims)))
            sim = self._sims[speed] = WheelTrackInteraction(self.params, speed=speed, cache=self._cache)
        return sim

    def compute(self) -> None:
        speed, loads = float(self._scalars["speed_m_s"]), self.static_load.copy()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LossOfContactWarning)
            res = self.interaction(speed).solve(self.roughness, loads)
        self.force[...] = res.force
        self._scalars["loss_of_contact"] = bool(res.loss_of_contact)
