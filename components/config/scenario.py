"""Scenarios: the one TOML reader, the one merge over the defaults, the one check, the one flattening.

A scenario file holds any subset of the physics sections of
:mod:`railrough.components.config.parameter_table` (``[rail]`` ... ``[numerics]``)
and of its ``[run]`` section (with ``[run.initial]`` and ``[run.creepage]``)::

    [pad]
    stiffness_N_m = 7.0e7

    [run]
    passages = 50000
    [run.initial]
    kind = "csv"
    file = "measured.csv"       # relative to the scenario file

:func:`load_scenario` merges it over the defaults, applies dotted overrides
(``{"run.block": 5000.0}``), checks every value of every section at once and
returns a :class:`Scenario`, or raises :class:`ScenarioError` listing every
problem, each naming the key, the value and the allowed range.  Every
command and the FMUs use this check before any work.

FMU names: :func:`flatten` writes ``section.key`` and scalarises lists with
1-based indices (``operation.wheel_offsets_m[2]``); :func:`unflatten` is its
inverse.  Pure Python (no numpy).
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from . import parameter_table as table
from . import signal_table as signals
from .cell_cost import cell_cost
from .parameters import (ParameterError, Parameters, RunSettings, apply_dotted, merge, parameters_from_document,
                         run_settings_from_document, validate)
from .tables import TableError, read_profile, read_timetable

__all__ = [
    "ScenarioError", "Scenario", "read_scenario", "load_scenario", "load_parameters",
    "check_run", "flatten", "unflatten", "toml_text",
]


class ScenarioError(ParameterError):
    """A scenario that cannot be used; ``problems`` lists every reason, ``source`` names the file."""

    def __init__(self, problems: list[str], source: str | Path | None = None):
        super().__init__(problems)
        self.source = None if source is None else str(source)
        self.args = (str(self),)

    def __str__(self) -> str:
        text = "; ".join(self.problems)
        return f"{table.shown(self.source)}: {text}" if self.source else text


def read_scenario(path: str | Path) -> dict[str, Any]:
    """Parse a scenario TOML file (:class:`ScenarioError` naming the path if it cannot be read)."""
    path = Path(path)

    def fail(problem: str):
        return ScenarioError([problem], path)

    if path.suffix.lower() in (".ssp", ".fmu", ".zip"):
        raise fail("an archive, not a scenario TOML file (railrough run takes an .ssp)")
    try:
        text = path.read_text(encoding="utf-8")
    except IsADirectoryError:
        raise fail("a directory, not a scenario TOML file") from None
    except UnicodeDecodeError:
        raise fail("not a text file") from None
    except OSError as exc:
        raise fail(f"cannot be read: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise fail(f"not valid TOML: {exc}") from None


@dataclass(frozen=True)
class Scenario:
    """A checked scenario.

    Attributes
    ----------
    physics : dict
        The complete physics document (defaults merged), valid.
    run : dict
        The complete ``[run]`` settings (nested ``initial``, ``creepage``),
        file paths absolute.
    given : dict
        The document as the scenario wrote it (overrides applied): what it sets.
    source : Path or None
        The scenario file.
    warnings : tuple of str
        Where the scenario is valid but near a limit of the model
        (:func:`physics_warnings`): each says what to change.
    """

    physics: dict[str, Any]
    run: dict[str, Any]
    given: dict[str, Any] = field(default_factory=dict)
    source: Path | None = None
    warnings: tuple[str, ...] = ()

    def parameters(self) -> Parameters:
        """The typed parameter set."""
        return parameters_from_document(self.physics)

    def flat_physics(self) -> dict[str, Any]:
        """The physics values by FMU name (``rail.density_kg_m3``, ``operation.wheel_offsets_m[1]``)."""
        return flatten(self.physics)

    def vehicle(self) -> dict[str, Any]:
        """The scenario's vehicle: its per-block quantities (the signal table's), per wheel where they are."""
        wheels = len(self.physics["operation"]["wheel_offsets_m"])
        out = {}
        for s in signals.vehicle_signals():
            section, _, key = s.declaration.partition(".")
            value = float(self.physics[section][key])
            out[s.name] = [value] * wheels if s.per_wheel else value
        return out

    def vehicle_types(self) -> list[dict[str, Any]]:
        """The types of ``run.traffic.mix``, every field given (the scenario's vehicle for the rest)."""
        base = self.vehicle()
        wheels = len(self.physics["operation"]["wheel_offsets_m"])
        out = []
        for entry in self.run["traffic"]["mix"]:
            vehicle = {"share": float(entry["share"]), **base}
            for s in signals.vehicle_signals():
                if s.name in entry:
                    value = entry[s.name]
                    vehicle[s.name] = (([float(v) for v in value] if isinstance(value, list) else [float(value)] * wheels)
                                       if s.per_wheel else float(value))
            out.append(vehicle)
        return out

    @property
    def settings(self) -> "RunSettings":
        """The ``[run]`` settings as their typed record (:class:`railrough.components.config.parameters.RunSettings`)."""
        return run_settings_from_document(self.run)

    def run_value(self, key: str) -> Any:
        """A run setting by dotted key, e.g. ``run.initial.kind``."""
        node: Any = self.run
        for p in key.removeprefix("run.").split("."):
            node = node[p]
        return node


def _check_tables(doc: Mapping[str, Any], prefix: str) -> list[str]:
    """Unknown keys of a (nested) run document and sub-tables that are not tables, recursively."""
    problems = []
    keys = [d.key.removeprefix(prefix + ".") for d in table.RUN if d.key.startswith(prefix + ".")
            and d.kind != "components"]
    keys += [d.key.removeprefix(prefix + ".") for d in table.RUN if d.key.startswith(prefix + ".")
             and d.kind == "components" and "." not in d.key.removeprefix(prefix + ".")]
    known = {k.split(".")[0] for k in keys}
    tables = {k.split(".")[0] for k in keys if "." in k}
    for key, value in doc.items():
        dotted = f"{prefix}.{key}"
        if key not in known:
            hint = f" (now {table.RENAMED[dotted]})" if dotted in table.RENAMED else ""
            problems.append(f"unknown key {table.shown(dotted)}{hint}; known: {', '.join(sorted(known))}")
        elif key in tables:
            if isinstance(value, Mapping):
                problems += _check_tables(value, dotted)
            else:
                problems.append(f"[{table.shown(dotted)}] must be a table, got {type(value).__name__}")
    return problems


def _locate(run: dict[str, Any], key: str) -> tuple[dict[str, Any], str]:
    """The table of ``run`` holding the dotted ``run...`` key, and the key's last name."""
    parts = key.split(".")[1:]
    node = run
    for p in parts[:-1]:
        node = node[p]
    return node, parts[-1]


def check_run(run: Mapping[str, Any], base_dir: Path | None = None) -> list[str]:
    """Every problem of complete ``[run]`` settings (file paths relative to ``base_dir``)."""
    problems = _check_tables(run, "run")
    if problems:
        return problems
    values = {}
    for d in table.RUN:
        node, name = _locate(run, d.key)
        if name not in node:
            problems.append(f"missing key {d.key}")
            continue
        values[d.key] = value = node[name]
        problems += d.check(value)
        if d.kind == "path" and isinstance(value, str) and value:
            path = _resolve(value, base_dir)
            if not path.is_file():
                problems.append(f"{d.key} = {value!r}: no such file ({table.shown(path)})")
        if d.kind == "components" and not d.check(value):
            for name, entry in value.items():
                path = _resolve(entry["fmu"], base_dir)
                if not path.is_file():
                    problems.append(f"{table.shown(f'{d.key}.{name}')}.fmu = {entry['fmu']!r}: no such file "
                                    f"({table.shown(path)})")
    if problems:
        return problems
    if values["run.checkpoint_every"] == 0 and values["run.checkpoint_seconds"] == 0:
        problems.append("run.checkpoint_every = 0 and run.checkpoint_seconds = 0: give one of them")
    if values["run.min_block"] > values["run.max_block"]:
        problems.append(f"run.min_block = {values['run.min_block']!r}: must not exceed "
                        f"run.max_block = {values['run.max_block']!r}")
    if values["run.traffic.timetable"] and values["run.traffic.mix"]:
        problems.append("run.traffic: give a timetable or a mix, not both")
    kind, file = values["run.initial.kind"], values["run.initial.file"]
    if kind == "csv" and not file:
        problems.append("run.initial.kind = 'csv': needs run.initial.file")
    if kind != "csv" and file:
        problems.append(f"run.initial.file = {file!r}: only used with run.initial.kind = 'csv' (it is {kind!r})")
    wheel, wheel_file = values["run.noise.wheel_roughness"], values["run.noise.wheel_roughness_file"]
    if wheel == "csv" and not wheel_file:
        problems.append("run.noise.wheel_roughness = 'csv': needs run.noise.wheel_roughness_file")
    if wheel != "csv" and wheel_file:
        problems.append(f"run.noise.wheel_roughness_file = {wheel_file!r}: only used with "
                        f"run.noise.wheel_roughness = 'csv' (it is {wheel!r})")
    return problems


def _mix_wheels(mix: list[dict[str, Any]], wheels: int) -> list[str]:
    """Per-wheel values of the vehicle types: one per wheel, or a scalar for all."""
    problems = []
    for i, vehicle in enumerate(mix, start=1):
        for key, value in vehicle.items():
            if isinstance(value, list) and len(value) != wheels:
                problems.append(f"run.traffic.mix[{i}].{key}: {len(value)} values for {wheels} wheel(s)")
    return problems


def _file_problems(physics: Mapping[str, Any], run: Mapping[str, Any], base_dir: Path) -> list[str]:
    """What is wrong inside the files the scenario names (a valid one's): the profile against the grid, the
    timetable against the wheels and the ranges (:mod:`.tables`, the readers of the FMUs)."""
    checks = []
    if run["initial"]["kind"] == "csv":
        bays = physics["cell"]["bays"]  # the profile covers the period: a cell of several bays, or one
        points, spacing = bays * physics["numerics"]["grid_points"], bays * physics["sleeper"]["spacing_m"]
        checks.append(("run.initial.file", lambda p: read_profile(p, points, spacing)))
    if run["traffic"]["timetable"]:
        wheels = len(physics["operation"]["wheel_offsets_m"])
        checks.append(("run.traffic.timetable", lambda p: read_timetable(p, wheels)))
    problems = []
    for key, read in checks:
        node, name = _locate(dict(run), key)
        try:
            read(_resolve(node[name], base_dir))
        except TableError as exc:
            problems.append(f"{key} = {node[name]!r}: {exc.problem}")
    return problems


def _resolve(path: str, base_dir: Path | None) -> Path:
    p = Path(path).expanduser()
    return p if p.is_absolute() else (base_dir or Path.cwd()) / p


def load_scenario(source: str | Path | Mapping[str, Any] | None = None,
                  overrides: Mapping[str, Any] | None = None,
                  base_dir: str | Path | None = None) -> Scenario:
    """Read, merge and check a scenario: the one check of every command.

    Parameters
    ----------
    source : path, mapping or None
        A scenario TOML file, an already parsed document, or None for the
        embedded default.
    overrides : mapping, optional
        Dotted keys applied last, e.g. ``{"run.passages": 2e4, "pad.loss_factor": 0.3}``.
    base_dir : path, optional
        Where relative file paths point from; default the scenario file's
        folder (the working directory for a mapping).

    Raises
    ------
    ScenarioError
        Listing every problem of every section.
    """
    path = None
    if source is None:
        given: dict[str, Any] = {}
    elif isinstance(source, Mapping):
        given = copy.deepcopy(dict(source))
    else:
        path = Path(source)
        given = read_scenario(path)
        if base_dir is None:
            base_dir = path.resolve().parent
    if overrides:
        given = apply_dotted(given, overrides)
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    known = table.PHYSICS_SECTIONS + ("run",)
    problems = [f"unknown section [{table.shown(s)}]; known: {', '.join(known)}" for s in given if s not in known]
    problems += [f"[{s}] must be a table, got {type(v).__name__}" for s, v in given.items()
                 if s in known and not isinstance(v, Mapping)]
    usable = {s: v for s, v in given.items() if s in known and isinstance(v, Mapping)}
    physics = merge(table.default_document(), {s: v for s, v in usable.items() if s != "run"})
    run = merge(table.default_run(), usable.get("run", {}))
    problems += validate(physics) + check_run(run, base)
    if not problems:
        problems += _mix_wheels(run["traffic"]["mix"], len(physics["operation"]["wheel_offsets_m"]))
        problems += _file_problems(physics, run, base)
    if problems:
        raise ScenarioError(problems, path)
    for d in table.RUN:
        node, name = _locate(run, d.key)
        if d.kind in ("path", "folder") and node[name]:
            node[name] = str(_resolve(node[name], base).resolve())
        elif d.kind == "components":
            for entry in node[name].values():
                entry["fmu"] = str(_resolve(entry["fmu"], base).resolve())
        elif d.kind == "real":
            node[name] = float(node[name])
    return Scenario(physics, run, given, path, tuple(physics_warnings(physics, run)))


# --------------------------------------------------------- model limits ----

#: Warn above this fraction of the track's critical speed.
CRITICAL_SPEED_FRACTION = 0.5
#: Fewest grid points per contact half-length for a resolved wear distribution.
POINTS_PER_HALF_LENGTH = 2.0


def contact_estimates(physics: Mapping[str, Any]) -> dict[str, float]:
    """Hertz line contact at the static load on the smooth rail and the saturation creepage.

    ``a = sqrt(4 P R / (pi E*))`` with ``P = W / 2b`` and ``1/E* = 2 (1 - nu^2) / E``
    (Johnson 1985, eqs. 4.45 and 4.22, equal bodies); Carter's full sliding
    sets in at ``|xi| = mu a / R`` (Johnson 1985, eq. 8.44).
    """
    rail, contact, wheel = physics["rail"], physics["contact"], physics["wheel"]
    nu = contact["poisson_ratio"] or rail["youngs_modulus_Pa"] / (2.0 * rail["shear_modulus_Pa"]) - 1.0
    e_star = rail["youngs_modulus_Pa"] / (2.0 * (1.0 - nu * nu))
    load = wheel["static_load_N"] / contact["width_m"]
    a = math.sqrt(4.0 * load * wheel["radius_m"] / (math.pi * e_star))
    return {"half_length_m": a, "saturation_creepage": contact["friction_coefficient"] * a / wheel["radius_m"]}


def critical_speed(physics: Mapping[str, Any]) -> float:
    """The track's critical speed [m/s]: the least phase speed of bending waves on its supports.

    The rail as an Euler-Bernoulli beam on the supports' static stiffness
    smeared over the sleeper spacing, ``k = k_p k_b / ((k_p + k_b) L)``:
    ``c_cr = (4 k EI / (rho A)^2)^(1/4)`` (Fryba, *Vibration of solids and
    structures under moving loads*, 1999, Ch. 9).  An estimate: it ignores
    the sleeper mass, the shear and the discrete supports.
    """
    rail = physics["rail"]
    kp, kb = physics["pad"]["stiffness_N_m"], physics["ballast"]["stiffness_N_m"]
    k = kp * kb / ((kp + kb) * physics["sleeper"]["spacing_m"])
    ei = rail["youngs_modulus_Pa"] * rail["second_moment_m4"]
    rho_a = rail["density_kg_m3"] * rail["area_m2"]
    return (4.0 * k * ei / rho_a**2) ** 0.25


def physics_warnings(physics: Mapping[str, Any], run: Mapping[str, Any]) -> list[str]:
    """Where a valid scenario nears a limit of the model; each message says what to change."""
    out = []
    est = contact_estimates(physics)
    spacing, points = physics["sleeper"]["spacing_m"], physics["numerics"]["grid_points"]
    h, a = spacing / points, est["half_length_m"]
    if h > a / POINTS_PER_HALF_LENGTH:
        need = math.ceil(POINTS_PER_HALF_LENGTH * spacing / a)
        out.append(f"numerics.grid_points = {points}: the grid spacing {h * 1e3:.2g} mm is more than half the "
                   f"contact half-length {a * 1e3:.2g} mm at the static load, so the wear of a patch falls on "
                   f"{2 * a / h:.1f} grid points; use numerics.grid_points >= {need}")
    c_cr = critical_speed(physics)
    speeds = [physics["operation"]["speed_m_s"]] + [m["speed_m_s"] for m in run["traffic"]["mix"]
                                                     if "speed_m_s" in m]
    fast = max(speeds)
    if fast > CRITICAL_SPEED_FRACTION * c_cr:
        out.append(f"speed {fast:g} m/s is {fast / c_cr:.0%} of the track's critical speed, about {c_cr:.0f} m/s "
                   "(rail on its smeared supports): the response to moving loads rises steeply there and the "
                   "harmonic balance of a linear contact may not hold; lower the speed or stiffen the supports")
    found = saturation_warning(physics, physics["contact"]["creepage_long"])
    return out + cell_cost_warnings(physics, run) + ([found] if found else [])


#: A cell's moving loads estimated to take longer [s] or more memory [bytes] are said before the run.
CELL_SECONDS_SAID, CELL_MEMORY_SAID = 120.0, 2.0 * 2**30


def cell_cost_warnings(physics: Mapping[str, Any], run: Mapping[str, Any] | None = None) -> list[str]:
    """What a cell of several bays will cost to set up (:func:`.cell_cost.cell_cost`), when it is long or large,
    with the shortest wavelength that brings it within about two minutes."""
    bays = physics["cell"]["bays"]
    if bays == 1:
        return []
    length = bays * physics["sleeper"]["spacing_m"]
    offsets = physics["operation"]["wheel_offsets_m"]
    lam = physics["numerics"]["min_wavelength_m"]

    def cost(wavelength):
        return cell_cost(bays, int(math.floor(length / wavelength + 1e-9)), length, offsets)

    def within(c):
        return c.seconds <= CELL_SECONDS_SAID and c.memory <= CELL_MEMORY_SAID

    found = cost(lam)
    if within(found):
        return []
    longer = next(((w, c) for w in (0.01, 0.015, 0.02, 0.03, 0.04, 0.05, 0.07, 0.1) if w > lam
                   and within(c := cost(w))), None)
    kept = ", then from run.operator_cache" if (run or {}).get("operator_cache") else (
        "; run.operator_cache keeps them across runs")
    hint = (f"; numerics.min_wavelength_m = {longer[0]:g} takes about {_duration(longer[1].seconds)} and "
            f"{longer[1].memory / 2**30:.1f} GiB" if longer else "; fewer bays or wheels cost less")
    return [f"cell.bays = {bays} with harmonics down to numerics.min_wavelength_m = {lam:g} m: the moving loads of "
            f"the cell take about {_duration(found.seconds)} and {found.memory / 2**30:.1f} GiB to compute on two "
            f"cores (an estimate, within a factor of 2.5; once per speed and run{kept}){hint}"]


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def saturation_warning(physics: Mapping[str, Any], creepage: float, normal_force: float | None = None,
                       label: str = "contact.creepage_long") -> str | None:
    """What to change when the longitudinal ``creepage`` (named ``label``) is beyond saturation at
    ``normal_force`` (default the static load), or None."""
    if normal_force is not None:
        physics = {**physics, "wheel": {**physics["wheel"], "static_load_N": float(normal_force)}}
    saturation = contact_estimates(physics)["saturation_creepage"]
    if abs(creepage) < saturation:
        return None
    load = "the static load" if normal_force is None else f"{normal_force:g} N"
    return (f"{label} = {creepage!r}: beyond saturation (the whole patch slides from |xi| = {saturation:.2g} at "
            f"{load}, Carter): the wear then follows the sliding, not the stick-slip pattern of the patch; lower "
            "the creepage or raise contact.friction_coefficient if the contact does not slide in reality")


# -------------------------------------------------------------- TOML ----

def _plain(value: Any) -> Any:
    """``value`` with tuples as lists and numpy scalars as Python numbers (what a TOML writer takes)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return value.item()
    return value


def toml_text(document: Mapping[str, Any]) -> str:
    """A scenario document (nested tables; dotted keys first through :func:`apply_dotted`) as TOML, by tomli-w.

    ``tomllib.loads(toml_text(doc)) == doc`` for every document of strings, numbers, booleans, lists
    and tables.
    """
    import tomli_w  # here: the FMUs carry this module, and read scenarios without a TOML writer

    return tomli_w.dumps(_plain(document))


# -------------------------------------------------------------- FMU names ----

def dotted_keys(document: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested tables as dotted keys, lists kept (``{"pad": {"stiffness_N_m": v}}`` -> ``{"pad.stiffness_N_m": v}``)."""
    out: dict[str, Any] = {}
    for key, value in document.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(dotted_keys(value, name + "."))
        else:
            out[name] = value
    return out


def flatten(document: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """``{section: {key: value}}`` -> ``{"section.key": value}``, lists as ``key[1]``, ``key[2]`` .."""
    flat: dict[str, Any] = {}
    for section, values in document.items():
        for key, value in values.items():
            name = f"{section}.{key}"
            if isinstance(value, (list, tuple)):
                for i, v in enumerate(value):
                    flat[f"{name}[{i + 1}]"] = v
            else:
                flat[name] = value
    return flat


def unflatten(values: Mapping[str, Any], template: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Inverse of :func:`flatten` for the keys of ``template`` (list lengths from the values)."""
    out: dict[str, dict[str, Any]] = {}
    for section, keys in template.items():
        out[section] = {}
        for key, value in keys.items():
            name = f"{section}.{key}"
            if isinstance(value, (list, tuple)):
                items, i = [], 1
                while f"{name}[{i}]" in values:
                    items.append(values[f"{name}[{i}]"])
                    i += 1
                out[section][key] = items
            else:
                out[section][key] = values[name]
    return out


def load_parameters(scenario: Any = None, overrides: Mapping[str, Any] | None = None) -> Parameters:
    """The parameter set of a scenario: defaults, the scenario, dotted overrides; all checked.

    Parameters
    ----------
    scenario : path or mapping, optional
        A scenario TOML file (or an already parsed document) overriding any
        subset of the default keys.  Its ``[run]`` section is checked too
        (:func:`railrough.components.config.scenario.load_scenario`).
    overrides : mapping, optional
        Dotted keys, e.g. ``{"operation.speed_m_s": 20.0}``, applied last.

    Returns
    -------
    Parameters
    """
    return load_scenario(scenario, overrides).parameters()
