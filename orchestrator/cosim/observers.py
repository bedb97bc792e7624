"""Observers: what the master records after every block, with a read-only view of the slaves.

:class:`Recorder` records the variables that the configuration's
``observe`` names by role (``profile = "store.roughness"``, ``speed =
"vehicle.speed_m_s"``, ...; an array by its base name), as far as the system
has them.  Outputs and inputs are recorded after every block (an input: the
value the slave used in the block; NaN in the initial record), parameters
and calculated parameters once (:attr:`Recorder.constants`: coordinates such
as the band centres).  The master adds the time, the step size and the
largest change of the monitored variables and the block's number
(:data:`MASTER_FIELDS`).  Rows go to an append-only :class:`RecordLog` as
they come: the cost of a block and the memory do not grow with the blocks
run.  With a budget (``record_steps``) the log keeps at most that many blocks
besides the initial state, so that its size does not grow with them either:
every block while the run has no more, else the block that ends in each
``1/record_steps`` of the stop time, and the last; which blocks those are
depends on the times alone, so a resumed run keeps the same ones.  The
other observers are given every block's row, kept or not.

Other observers (:class:`Observer`) are given each recorded row and the
block's number after the recorder (:attr:`~.master.Master.observers`).
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from .slaves import Slave
from .records import RecordLog

__all__ = ["Recorder", "Observer", "resolve", "every_output", "MASTER_FIELDS"]

#: Fields the master itself adds to every record: the time at the block's end, the block's step size,
#: the largest change of the monitored variables in it and the block's number (0: the initial state).
MASTER_FIELDS = {"time": 1, "step_size": 1, "max_change": 1, "block": 1}


class Observer(Protocol):
    """An observer of the recorded rows (read only): ``observe(row, block)`` after every block."""

    def observe(self, row: dict[str, Any], block: int) -> None: ...


def every_output(slaves: dict[str, Slave]) -> dict[str, str]:
    """Every output of every component, as roles: ``{"component.variable": "component.variable"}`` (an
    array by its base name), what fmpy records of an FMU by default."""
    out = {}
    for name, slave in slaves.items():
        for var in slave.variables.values():
            if var.causality == "output":
                base = var.name.partition("[")[0]
                out.setdefault(f"{name}.{base}", f"{name}.{base}")
    return out


def resolve(slaves: dict[str, Slave], target: str) -> tuple[str, list[str]] | None:
    """``component.variable`` (an array by its base name) -> (component, element names), or None."""
    component, _, variable = target.partition(".")
    slave = slaves.get(component)
    if slave is None or not variable:
        return None
    names = slave.array_names(variable)
    return (component, names) if names else None


def _fed(links, component: str, names: list[str]):
    """Where the master sets the inputs ``names`` of ``component``: [(link key, positions)], or None."""
    place = {}
    for (src, dst), (_, ins) in links.groups.items():
        if dst == component:
            for pos, name in enumerate(ins.names):
                place[name] = ((src, dst), pos)
    if not all(n in place for n in names):
        return None
    out: list[tuple[tuple[str, str], list[int]]] = []
    for n in names:
        key, pos = place[n]
        if out and out[-1][0] == key:
            out[-1][1].append(pos)
        else:
            out.append((key, [pos]))
    return [(key, np.asarray(pos)) for key, pos in out]


class Recorder:
    """Observer of the roles of the configuration's ``observe`` (module notes)."""

    def __init__(self, observe: dict[str, str], slaves: dict[str, Slave], directory, links=None,
                 budget: int = 0, stop: float = 0.0):
        self.slaves = slaves
        self.links = links
        self.budget, self.stop = int(budget), float(stop)
        self._slot = -1
        #: The last row observed but not kept (None: the last was kept).
        self.pending: np.ndarray | None = None
        self.per_block: dict[str, tuple[str, Any, bool, str]] = {}  # role -> (component, refs, input, type)
        self.constants: dict[str, np.ndarray] = {}
        self._constant_roles: dict[str, tuple[str, list[str]]] = {}
        self.sources: dict[str, str] = {}
        #: Role -> the unit its variable declares (empty: none).
        self.units: dict[str, str] = {}
        for role, target in observe.items():
            found = resolve(slaves, target)
            if found is None:
                continue
            component, names = found
            slave = slaves[component]
            var = slave.variable(names[0])
            self.sources[role] = target
            self.units[role] = var.unit or ""
            if var.causality in ("parameter", "calculatedParameter"):
                self._constant_roles[role] = (component, names)
            else:
                self.per_block[role] = (component, names, var.causality == "input", var.type)
        fields = dict(MASTER_FIELDS)
        fields.update({role: len(names) for role, (_, names, _, _) in self.per_block.items()})
        self.log = RecordLog(directory, "records", fields)
        self._refs = {role: slaves[c].refs(names) for role, (c, names, _, kind) in self.per_block.items()
                      if kind == "Real"}
        # A connected input is recorded from the values the master set (no call to the slave).
        self._from_links: dict[str, list[tuple[tuple[str, str], np.ndarray]]] = {}
        for role, (component, names, is_input, kind) in self.per_block.items():
            if is_input and kind == "Real" and links is not None:
                where = _fed(links, component, names)
                if where is not None:
                    self._from_links[role] = where

    def reads(self) -> dict[str, object]:
        """The Real references this recorder reads from the slaves each block, by role."""
        return {role: refs for role, refs in self._refs.items() if role not in self._from_links}

    @staticmethod
    def _read(slave: Slave, names: list[str]) -> np.ndarray:
        var = slave.variable(names[0])
        if var.type == "Real":
            return slave.get(names)
        return np.array([float(slave.get_value(n)) for n in names])

    def _slot_of(self, time: float) -> int:
        """The share of the stop time a block ending at ``time`` falls in (module notes)."""
        return math.floor(time / self.stop * self.budget + 1e-6) if self.budget and self.stop > 0 else -1

    def kept(self, time: float, last: bool) -> bool:
        """Whether the record of a block ending at ``time`` is kept (``last``: the run's last block)."""
        return not self.budget or last or self._slot_of(time) > self._slot

    def resumed(self) -> None:
        """Continue the budget after the log was cut back (a resume): from the last row kept."""
        count = self.log.count
        self._slot = self._slot_of(float(self.log.rows(count - 1, count)[0, 0])) if count else -1
        self.pending = None

    def observe(self, time: float, step_size: float, change: float, initial: bool = False, block: int = 0,
                last: bool = False) -> None:
        """Observe a block (``initial``: the state after initialisation, when the constants are read); its
        row is kept in the log as the budget says (module notes), :attr:`last` either way."""
        if initial:
            self.constants = {role: self._read(self.slaves[c], names) for role, (c, names) in
                              self._constant_roles.items()}
        row: dict[str, Any] = {"time": time, "step_size": step_size, "max_change": change, "block": block}
        for role, (component, names, is_input, kind) in self.per_block.items():
            if is_input and initial:
                continue  # NaN: no block has used it yet
            slave = self.slaves[component]
            if role in self._from_links and all(key in self.links.last for key, _ in self._from_links[role]):
                row[role] = np.concatenate([self.links.last[key][pos] for key, pos in self._from_links[role]])
            else:
                row[role] = slave.get_refs(self._refs[role]) if kind == "Real" else self._read(slave, names)
        if initial or self.kept(time, last):
            self.log.append(row)
            self._slot, self.pending = self._slot_of(time), None
        else:
            self.pending = self.log.row(row)
        self.last = row

    @property
    def count(self) -> int:
        return self.log.count

    def close(self) -> None:
        self.log.close()
