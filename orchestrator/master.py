"""The co-simulation master: initialisation, block stepping, observers, checkpoints.

FMI time counts passages; a communication step of ``h`` passages is a block.

Algorithms
    ``gauss-seidel`` (default): within each block the slaves step in the order
    of ``run.order`` (track, contact, store, vehicle): before a slave steps its
    inputs are set from the current outputs of their sources, so the track
    sees the store's profile at the block start, the contact sees the track's
    new forces, and the store integrates the contact's new wear
    (store -> track -> contact -> store).
    ``jacobi``: all inputs are set from the outputs at the block start, then
    every slave steps; the wear reaching the store lags by one block per
    slave in the loop.

Block size
    Fixed (``run.block``), or adaptive (``run.adaptive``): the next block is
    sized so that the largest change of the profile stays near
    ``run.max_change_m``, from the rate of change of the previous block; a
    block whose change exceeds 1.5 times the limit is rolled back (all slaves
    restored from their FMU states) and repeated with a smaller size.

Observers (read only) record after every block; a :class:`Checkpointer`
writes the slaves' serialised FMU states, the master's state and the records
every ``run.checkpoint_every`` blocks so that a run can be resumed.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .backends import open_slave
from .system import System, default_connections

__all__ = ["Master", "Recorder", "Checkpointer", "MasterState", "prepare_slaves"]


@dataclass
class MasterState:
    time: float = 0.0
    block: int = 0
    next_block: float = 0.0
    rejected: int = 0

    def to_dict(self) -> dict[str, Any]:
        return dict(time=self.time, block=self.block, next_block=self.next_block, rejected=self.rejected)


def prepare_slaves(system: System, backend: str, work_dir: Path | None = None) -> dict[str, Any]:
    """Open one slave per component; complete the structure and the connections."""
    slaves = {}
    try:
        for comp in system.components:
            unzip = None
            if work_dir is not None and backend == "fmu":
                unzip = work_dir / "unzipped" / comp.name
                if unzip.exists():
                    shutil.rmtree(unzip)
                unzip.mkdir(parents=True)
            structure = {k: v for k, v in system.structure.items() if v is not None}
            slaves[comp.name] = open_slave(backend, comp.name, fmu=comp.fmu, slave=comp.slave,
                                           structure=structure, unzip_dir=unzip)
    except Exception:
        for s in slaves.values():
            s.terminate()
        raise
    store, vehicle = slaves["store"], slaves["vehicle"]
    n = sum(1 for v in store.variables if v.startswith("roughness["))
    w = sum(1 for v in vehicle.variables if v.startswith("creepage_long["))
    if system.structure.get("grid_points") not in (None, n) or system.structure.get("wheels") not in (None, w):
        for s in slaves.values():
            s.terminate()
        raise ValueError(f"the FMUs have {n} grid points and {w} wheels; the scenario needs "
                         f"{system.structure.get('grid_points')} and {system.structure.get('wheels')}")
    system.structure["grid_points"], system.structure["wheels"] = n, w
    if not system.connections:
        system.connections = default_connections(n, w)
    return slaves


class Recorder:
    """Observer: profile, wear, rms, band and harmonic levels after every block."""

    def __init__(self):
        self.rows: dict[str, list] = {k: [] for k in (
            "passages", "block_size", "roughness", "wear", "rms", "band_level", "spectrum_level",
            "max_change", "wear_mean", "loss_of_contact")}

    def observe(self, master: "Master", block_size: float, wear: np.ndarray | None, change: float) -> None:
        store = master.slaves["store"]
        n, nb, nh = master.n, master.n_bands, master.n // 2
        self.rows["passages"].append(master.state.time)
        self.rows["block_size"].append(block_size)
        self.rows["roughness"].append(store.get_refs(master.refs["roughness"]))
        self.rows["wear"].append(np.full(n, np.nan) if wear is None else np.asarray(wear, float))
        self.rows["rms"].append(float(store.get(["rms"])[0]))
        self.rows["band_level"].append(store.get_refs(master.refs["band_level"]) if nb else np.zeros(0))
        self.rows["spectrum_level"].append(store.get_refs(master.refs["spectrum_level"]) if nh else np.zeros(0))
        self.rows["max_change"].append(change)
        self.rows["wear_mean"].append(np.nan if wear is None else float(np.mean(wear)))
        loss = master.slaves["track"].get_typed("loss_of_contact") if "loss_of_contact" in \
            master.slaves["track"].variables else False
        self.rows["loss_of_contact"].append(bool(loss))

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v, dtype=bool if k == "loss_of_contact" else float) for k, v in self.rows.items()}

    def save(self, path: Path) -> None:
        np.savez(path, **self.arrays())

    @classmethod
    def load(cls, path: Path) -> "Recorder":
        rec = cls()
        with np.load(path, allow_pickle=False) as data:
            for k in rec.rows:
                rec.rows[k] = list(data[k])
        return rec


class Checkpointer:
    """Writes ``DIR/checkpoints/<block>/`` atomically and points ``DIR/checkpoints/latest`` at it."""

    def __init__(self, directory: Path, every: int):
        self.dir = Path(directory) / "checkpoints"
        self.every = int(every)

    def due(self, master: "Master") -> bool:
        return master.state.block % self.every == 0

    def write(self, master: "Master") -> Path:
        name = f"{master.state.block:08d}"
        final = self.dir / name
        tmp = self.dir / f".{name}.tmp"
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        for comp, slave in master.slaves.items():
            (tmp / f"{comp}.state").write_bytes(slave.get_state())
        (tmp / "master.json").write_text(json.dumps(master.state.to_dict()))
        master.recorder.save(tmp / "records.npz")
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
        pointer = self.dir / "latest.tmp"
        pointer.write_text(name)
        os.replace(pointer, self.dir / "latest")
        for old in self.dir.iterdir():
            if old.is_dir() and old.name != name and not old.name.startswith("."):
                shutil.rmtree(old, ignore_errors=True)
        return final

    def latest(self) -> Path | None:
        pointer = self.dir / "latest"
        if not pointer.exists():
            return None
        return self.dir / pointer.read_text().strip()


class Master:
    """Runs a :class:`System` on slaves of one backend."""

    def __init__(self, system: System, slaves: dict[str, Any], checkpointer: Checkpointer | None = None):
        self.system = system
        self.slaves = slaves
        self.run_settings = system.run
        self.n = int(system.structure["grid_points"])
        self.wheels = int(system.structure["wheels"])
        self.state = MasterState(next_block=float(system.run["block"]))
        self.recorder = Recorder()
        self.checkpointer = checkpointer
        store = slaves["store"]
        self.n_bands = sum(1 for v in store.variables if v.startswith("band_level["))
        self.refs = {
            "roughness": store.refs([f"roughness[{i}]" for i in range(1, self.n + 1)]),
            "band_level": store.refs([f"band_level[{b}]" for b in range(1, self.n_bands + 1)]),
            "spectrum_level": store.refs([f"spectrum_level[{k}]" for k in range(1, self.n // 2 + 1)]),
        }
        self.contact_wear = slaves["contact"].refs([f"wear[{i}]" for i in range(1, self.n + 1)])
        # connections grouped by target, as value-reference lists
        groups: dict[tuple[str, str], tuple[list[int], list[int]]] = {}
        for con in system.connections:
            src, dst = slaves[con.source], slaves[con.target]
            outs, ins = groups.setdefault((con.source, con.target), ([], []))
            outs.append(src.refs([con.output])[0])
            ins.append(dst.refs([con.input])[0])
        self.links = groups
        order = list(system.run.get("order", ["track", "contact", "store", "vehicle"]))
        if sorted(order) != sorted(slaves):
            raise ValueError(f"run.order {order} must list every component: {sorted(slaves)}")
        self.order = order

    # ------------------------------------------------------------ setup ----
    def initialise(self) -> None:
        """Set parameters, leave initialisation mode, propagate the initial outputs."""
        for comp in self.system.components:
            slave = self.slaves[comp.name]
            slave.setup(0.0)
            slave.set_parameters(comp.parameters)
        for comp in self.system.components:
            self.slaves[comp.name].exit_initialization()
        for name in self.order:
            self._set_inputs(name)
        self.recorder.observe(self, 0.0, None, 0.0)

    def parameter_values(self) -> dict[str, Any]:
        """Every parameter of every component as ``component.name`` (read from the slaves)."""
        out = {}
        for comp in self.system.components:
            slave = self.slaves[comp.name]
            for name in self._parameters_of(slave):
                out[f"{comp.name}.{name}"] = slave.get_typed(name)
        return out

    @staticmethod
    def _parameters_of(slave) -> list[str]:
        if hasattr(slave, "md"):
            return [v.name for v in slave.md.modelVariables if v.causality == "parameter"]
        from_inst = []
        for var in slave.inst.vars.values():
            if var.causality is not None and var.causality.name == "parameter":
                from_inst.append(var.name)
        return from_inst

    def _set_inputs(self, target: str) -> None:
        for (source, dst), (outs, ins) in self.links.items():
            if dst == target:
                self.slaves[dst].set_refs(ins, self.slaves[source].get_refs(outs))

    # ------------------------------------------------------------ block ----
    def _step_all(self, t: float, h: float) -> np.ndarray:
        if self.run_settings["algorithm"] == "jacobi":
            values = {key: self.slaves[key[0]].get_refs(outs) for key, (outs, _) in self.links.items()}
            for key, (_, ins) in self.links.items():
                self.slaves[key[1]].set_refs(ins, values[key])
            wear = values[("contact", "store")] if ("contact", "store") in values else None
            for name in self.order:
                self.slaves[name].do_step(t, h)
            return wear
        wear = None
        for name in self.order:
            self._set_inputs(name)
            if name == "store":
                wear = self.slaves["contact"].get_refs(self.contact_wear)
            self.slaves[name].do_step(t, h)
        return wear

    def step(self) -> float:
        """One block; returns its size."""
        run = self.run_settings
        t = self.state.time
        stop = float(run["passages"])
        h = min(self.state.next_block, stop - t)
        before = self.slaves["store"].get_refs(self.refs["roughness"])
        saved = None
        if run["adaptive"]:
            saved = {k: s.get_state() for k, s in self.slaves.items()}
        while True:
            wear = self._step_all(t, h)
            after = self.slaves["store"].get_refs(self.refs["roughness"])
            change = float(np.max(np.abs(after - before)))
            if not run["adaptive"] or change <= 1.5 * run["max_change_m"] or h <= run["min_block"]:
                break
            for k, s in self.slaves.items():
                s.set_state(saved[k])
            self.state.rejected += 1
            h = max(run["min_block"], 0.9 * h * run["max_change_m"] / change)
        self.state.time = t + h
        self.state.block += 1
        if run["adaptive"]:
            rate = change / h if h > 0 else 0.0
            proposal = run["max_block"] if rate == 0.0 else 0.9 * run["max_change_m"] / rate
            self.state.next_block = float(min(run["max_block"], max(run["min_block"], proposal)))
        self.recorder.observe(self, h, wear, change)
        if self.checkpointer is not None and self.checkpointer.due(self):
            self.checkpointer.write(self)
        return h

    def finished(self) -> bool:
        return self.state.time >= float(self.run_settings["passages"]) * (1 - 1e-15)

    def run(self, progress: Callable[[float], None] | None = None, max_blocks: int | None = None) -> None:
        """Step until the stop time (or ``max_blocks`` more blocks, to simulate an interruption)."""
        done = 0
        while not self.finished():
            if max_blocks is not None and done >= max_blocks:
                return
            h = self.step()
            done += 1
            if progress is not None:
                progress(h)

    # ----------------------------------------------------------- resume ----
    def restore(self, checkpoint: Path) -> None:
        """Continue from a checkpoint written by :class:`Checkpointer` (after :meth:`initialise`)."""
        for comp, slave in self.slaves.items():
            slave.set_state((checkpoint / f"{comp}.state").read_bytes())
        data = json.loads((checkpoint / "master.json").read_text())
        self.state = MasterState(**data)
        self.recorder = Recorder.load(checkpoint / "records.npz")

    def terminate(self) -> None:
        for slave in self.slaves.values():
            try:
                slave.terminate()
            except Exception:  # noqa: BLE001 - best effort at shutdown
                pass
