"""Scenario parameters shared by the slaves that need the whole parameter set."""

from __future__ import annotations

from typing import Any

from ..components.config import parameter_table as table
from ..components.config import signal_table as signals
from ..components.config.parameter_table import default_document
from ..components.config.parameters import CELL_LISTS, parameters_from_document
from ..components.config.scenario import flatten, unflatten
from ._base import RailroughSlave
from ._parameters import parameter_items

__all__ = ["ScenarioSlave"]

#: Scenario keys the vehicle supplies per block (their signals are inputs, not parameters, of the slaves).
PER_BLOCK_KEYS = frozenset(s.declaration for s in signals.vehicle_signals())


class ScenarioSlave(RailroughSlave):
    """A slave exposing the keys of the physics parameter set as FMU parameters.

    The keys whose values the vehicle supplies per block (speed, static loads,
    creepages: :data:`PER_BLOCK_KEYS`) are inputs instead, with the scenario's
    defaults as start values; the parameters keep their defaults in
    :meth:`build_parameters`.
    """

    #: Wheel offsets of the build (structural: their number is ``WHEELS``).
    WHEEL_OFFSETS: tuple[float, ...] = (0.0,)

    def template(self) -> dict[str, dict[str, Any]]:
        """The default document for this FMU's structure (its parameters' start values).

        The shortest wavelength starts at the finest the grid resolves if the
        default is finer, so that the start values are a valid set.
        """
        doc = default_document()
        doc["operation"]["wheel_offsets_m"] = [float(v) for v in self.WHEEL_OFFSETS]
        doc["numerics"]["grid_points"] = n = int(self.GRID_POINTS) // int(self.BAYS)
        doc["cell"]["bays"] = int(self.BAYS)
        if self.BAYS > 1:  # one parameter per bay of each list (the scenario's empty list: every one 1)
            for key in CELL_LISTS:
                doc["cell"][key] = [1.0] * int(self.BAYS)
        spacing = doc["sleeper"]["spacing_m"]
        doc["numerics"]["min_wavelength_m"] = max(doc["numerics"]["min_wavelength_m"], spacing / ((n - 1) // 2))
        return doc

    def define_parameters(self) -> None:
        if len(self.WHEEL_OFFSETS) != self.WHEELS:
            raise ValueError(f"{len(self.WHEEL_OFFSETS)} wheel offsets for {self.WHEELS} wheels")
        for name, value, unit, desc in parameter_items(self.template()):
            key = name.partition("[")[0]
            if key in PER_BLOCK_KEYS:
                continue
            decl = table.by_key(key)
            self.parameter(name, value, unit, desc,
                           check=lambda v, d=decl, n=name: d.check_element(v, label=f"parameter {n}"), declaration=decl)

    def build_parameters(self):
        """Validated :class:`railrough.components.config.parameters.Parameters` from the FMU parameter values.

        The same check as every command's (:func:`railrough.components.config.parameters.validate`),
        before any work.
        """
        self.check_structure()
        template = self.template()  # the per-block keys keep their defaults: the inputs carry the values
        return parameters_from_document(unflatten({**flatten(template), **self._params}, template))
