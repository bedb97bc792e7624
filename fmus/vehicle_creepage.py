"""VehicleCreepage FMU: the vehicle of each block of passages.

Outputs, for the block that starts at the current FMI time (passages so far),
the vehicle's per-block quantities of the signal table
(:func:`railrough.components.config.signal_table.vehicle_signals`): ``speed_m_s``,
and per wheel ``static_load_N[w]``, ``creepage_long[w]``, ``creepage_lat[w]``,
``spin[w]`` (1/m), from :mod:`railrough.components.vehicle.traffic`: the constant
vehicle of the parameters ``vehicle.<name>`` (default: the scenario's speed,
Table 1's load and creepage), a timetable over passages
(``traffic.timetable``, CSV), or a traffic mix (``traffic.mix``: the
scenario's ``[[run.traffic.mix]]`` tables as JSON; each block runs the type
furthest behind its share).  The plug point for a vehicle-dynamics FMU with
the same output names.
"""

from __future__ import annotations

import json

from ..components.config import signal_table as signals
from ..components.vehicle.traffic import Timetable, Vehicle, mix_from_entries
from ._base import RailroughSlave

__all__ = ["VehicleCreepage"]


class VehicleCreepage(RailroughSlave):
    """A vehicle, a timetable or a traffic mix over the passages; its state is the passage count."""

    description = "The vehicle of each block of passages: speed, wheel loads, creepages"
    MODEL = "VehicleCreepage"

    def define(self) -> None:
        w = self.WHEELS
        self.quantities = signals.vehicle_signals()
        for sig in self.quantities:
            for name in (sig.elements({"w": w}) if sig.per_wheel else [sig.name]):
                self.declared_parameter(sig.declaration, name=f"vehicle.{name}")
        for key in ("timetable", "interpolation", "mix"):
            self.declared_parameter(f"run.traffic.{key}")
        self.outputs = self.declare_signals()
        self.time = 0.0
        self.source = None

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.time = float(start_time)

    def _constant(self) -> Vehicle:
        p, w = self._params, self.WHEELS
        values = {s.name: ([p[f"vehicle.{n}"] for n in s.elements({"w": w})] if s.per_wheel else p[f"vehicle.{s.name}"])
                  for s in self.quantities}
        return Vehicle.of(w, **values)

    def initialise(self) -> None:
        self.check_declared()
        p = self._params
        base = self._constant()
        if p["traffic.timetable"]:
            self.source = Timetable.from_csv(p["traffic.timetable"], base, p["traffic.interpolation"])
        elif json.loads(p["traffic.mix"]):
            self.source = mix_from_entries(json.loads(p["traffic.mix"]), base)
        else:
            self.source = Timetable([0.0], {}, base)

    def vehicle(self) -> Vehicle:
        return self.source.at(self.time) if isinstance(self.source, Timetable) else self.source.current()

    def compute(self) -> None:
        v = self.vehicle()
        for s in self.quantities:
            if s.per_wheel:
                self.outputs[s.name][:] = getattr(v, s.name)
            else:
                self._scalars[s.name] = getattr(v, s.name)

    def advance(self, time: float, passages: float) -> None:
        if not isinstance(self.source, Timetable):
            self.source.advance(passages)
        self.time = time + passages

    def internal_state(self):
        done = None if isinstance(self.source, Timetable) or self.source is None else list(self.source.done)
        return {"time": self.time, "done": done}

    def restore_internal_state(self, data) -> None:
        self.time = float(data["time"])
        if data.get("done") is not None and self.source is not None and not isinstance(self.source, Timetable):
            self.source.done = [float(d) for d in data["done"]]
