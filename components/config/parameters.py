"""The typed, validated parameter set of the model (Sheng et al., J. Sound Vib. 293 (2006)).

Everything here comes from the declarations of
:mod:`railrough.components.config.parameter_table`: one frozen record per section
(``params.rail.density_kg_m3``, ...), its fields, their types and the
validation.  :func:`load_parameters` reads a scenario through
:mod:`railrough.components.config.scenario` (the one reader and the one check of a
scenario), so an invalid value anywhere in the scenario is reported before
anything is computed: :func:`validate` returns the list of problems (empty
means valid), each naming the key, the value and the allowed range, and the
loaders raise :class:`ParameterError` carrying that list.

Pure Python (no numpy), like the table.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Any, Mapping

from ...errors import RailroughError
from . import parameter_table as table

__all__ = [
    "ParameterError",
    "Parameters",
    "RunSettings",
    "run_settings_from_document",
    "RECORDS",
    "CELL_LISTS",
    "default_document",
    "merge",
    "apply_dotted",
    "parameters_from_document",
    "structure_problems",
    "validate",
]

#: Most wheels a scenario may have (each adds a block row to the interaction matrix).
MAX_WHEELS = 64


class ParameterError(RailroughError, ValueError):
    """Raised for an invalid parameter set or scenario; ``problems`` lists every issue."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("invalid parameters:\n  " + "\n  ".join(self.problems))


def default_document() -> dict[str, dict[str, Any]]:
    """The default parameter document (the paper's Table 1), a new copy."""
    return table.default_document()


# ------------------------------------------------------------ validation ----

def merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``override`` merged over ``base``, table by table, key by key (new objects)."""
    out = copy.deepcopy(dict(base))
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def apply_dotted(document: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """``document`` with dotted-key changes, e.g. ``{"pad.stiffness_N_m": 7e7, "run.initial.seed": 3}``."""
    nested: dict[str, Any] = {}
    for dotted, value in changes.items():
        parts = dotted.split(".")
        if len(parts) < 2 or not all(parts):
            raise ParameterError([f"{dotted!r}: expected SECTION.KEY"])
        node = nested
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return merge(document, nested)


def validate(document: Mapping[str, Any]) -> list[str]:
    """Return every problem of a complete parameter document (empty if valid).

    Parameters
    ----------
    document : mapping
        ``{section: {key: value}}`` with every physics section of the table.

    Returns
    -------
    list of str
        One message per problem, naming the key, its value and the allowed
        range or type; unknown and missing keys are problems too.
    """
    problems: list[str] = []
    for section in document:
        if section not in table.PHYSICS_SECTIONS:
            problems.append(f"unknown section [{table.shown(section)}]; known: {', '.join(table.PHYSICS_SECTIONS)}")
    for section in table.PHYSICS_SECTIONS:
        decls = table.section_of(section, table.PHYSICS)
        values = document.get(section, {})
        if not isinstance(values, Mapping):
            problems.append(f"[{section}] must be a table, got {type(values).__name__}")
            continue
        names = [d.name for d in decls]
        for key in values:
            if key not in names:
                problems.append(f"unknown key {table.shown(f'{section}.{key}')}; known: {', '.join(names)}")
        for d in decls:
            if d.name not in values:
                problems.append(f"missing key {d.key}")
            else:
                problems += d.check(values[d.name])
    if not problems:
        problems += _cross_checks(document)
    return problems


def _cross_checks(doc: Mapping[str, Any]) -> list[str]:
    problems = []
    spacing = doc["sleeper"]["spacing_m"]
    lam = doc["numerics"]["min_wavelength_m"]
    npts = doc["numerics"]["grid_points"]
    harmonics = int(math.floor(spacing / lam + 1e-9))
    if harmonics < 1:
        problems.append(
            f"numerics.min_wavelength_m = {lam!r}: must not exceed sleeper.spacing_m = {spacing!r}")
    elif npts < 2 * harmonics + 1:
        problems.append(
            f"numerics.grid_points = {npts!r}: must be at least {2 * harmonics + 1} to sample "
            f"wavelengths down to numerics.min_wavelength_m = {lam!r} over sleeper.spacing_m = {spacing!r}")
    losses = ("rail.loss_factor", "pad.loss_factor", "ballast.loss_factor")
    if all(doc[k.partition(".")[0]][k.partition(".")[2]] == 0.0 for k in losses):
        problems.append(f"{', '.join(losses)} = 0: an undamped track, whose Bloch waves' poles lie on the real "
                        "wavenumber axis, where the quadrature of the moving loads does not reach its tolerance; give "
                        "one of them a loss (Table 1: 0.01, 0.25, 1)")
    nu_rail = doc["rail"]["youngs_modulus_Pa"] / (2.0 * doc["rail"]["shear_modulus_Pa"]) - 1.0
    if doc["contact"]["poisson_ratio"] == 0.0 and not 0.0 < nu_rail < 0.5:
        problems.append(
            f"rail.youngs_modulus_Pa / rail.shear_modulus_Pa give Poisson's ratio {nu_rail:.3f}, "
            "outside (0, 0.5); set contact.poisson_ratio explicitly")
    ws = doc["wheelset"]
    if ws["model"] == "torsion" and ws["drive_inertia_kg_m2"] > 0.0 and not ws["drive_stiffness_N_m_rad"] > 0.0:
        problems.append(f"wheelset.drive_stiffness_N_m_rad = {ws['drive_stiffness_N_m_rad']!r}: a drive "
                        f"(wheelset.drive_inertia_kg_m2 = {ws['drive_inertia_kg_m2']!r}) needs a coupling "
                        "stiffness, in (0, 1e10]")
    if ws["model"] == "torsion" and doc["contact"]["model"] not in ("steady2d", "carter"):
        problems.append(f"wheelset.model = 'torsion' with contact.model = {doc['contact']['model']!r}: the loop "
                        "of creepage and force needs the force along the passage, of contact.model steady2d or "
                        "carter")
    return problems + cell_problems(doc) + offsets_problems(doc["operation"]["wheel_offsets_m"])


#: The ``[cell]`` lists with one value per bay, in the order of :meth:`~.cell.Cell.scattered`'s arguments.
CELL_LISTS: tuple[str, ...] = tuple(d.name for d in table.section_of("cell", table.PHYSICS) if d.kind == "reals")


def cell_problems(doc: Mapping[str, Any]) -> list[str]:
    """The rules of the ``[cell]`` settings beyond each value's range: a scatter needs several bays, and the
    cell drawn must be one (each bay in :data:`~.cell.BAY_RANGE_M`)."""
    c = doc["cell"]
    lists = CELL_LISTS
    if c["bays"] == 1:
        return [f"cell.{k} = {c[k]!r}: a scatter needs a cell of several bays; set cell.bays (2 to 200)"
                for k in ("spacing_sd", "pad_sd") if c[k] != 0.0] + [
                f"cell.{k} = {c[k]!r}: factors per bay need a cell of several bays; set cell.bays (2 to 200)"
                for k in lists if c[k]]
    wrong = [f"cell.{k}: {len(c[k])} values for cell.bays = {c['bays']}; give one per bay, or none"
             for k in lists if len(c[k]) not in (0, c["bays"])]
    if wrong:
        return wrong
    from .cell import Cell, CellError  # numpy, for a cell only: the scenario check stays pure Python

    try:
        Cell.scattered(c["bays"], doc["sleeper"]["spacing_m"], c["spacing_sd"], c["pad_sd"], c["seed"],
                       *(c[k] for k in lists))
    except CellError as exc:
        given = ", ".join(f"cell.{k}" for k in lists if any(v != 1.0 for v in c[k]))  # not every one 1
        return [f"the cell drawn by cell.bays = {c['bays']!r}, cell.spacing_sd = {c['spacing_sd']!r}, "
                f"cell.seed = {c['seed']!r}{' and ' + given if given else ''} about sleeper.spacing_m = "
                f"{doc['sleeper']['spacing_m']!r}: {p}" for p in exc.problems]
    return []


def offsets_problems(offsets: list[float]) -> list[str]:
    """The rules of a valid list of wheel offsets beyond each value's range."""
    key = "operation.wheel_offsets_m"
    problems = []
    if offsets[0] != 0:
        problems.append(f"{key} = {offsets!r}: the first wheel's offset must be 0")
    if any(b <= a for a, b in zip(offsets, offsets[1:])):
        problems.append(f"{key} = {offsets!r}: offsets must be strictly increasing")
    if len(offsets) > MAX_WHEELS:
        problems.append(f"{key}: {len(offsets)} wheels, at most {MAX_WHEELS}")
    return problems


def structure_problems(grid_points: Any = None, wheel_offsets: Any = None, bays: Any = None) -> list[str]:
    """Problems of the structural settings of the FMUs (grid size, wheel offsets, bays), by the table."""
    problems = []
    if grid_points is not None:
        problems += table.by_key("numerics.grid_points").check(grid_points)
    if bays is not None:
        problems += [p.replace("cell.bays", "--bays", 1) for p in table.by_key("cell.bays").check(bays)]
    if wheel_offsets is not None:
        found = table.by_key("operation.wheel_offsets_m").check(wheel_offsets)
        problems += found or offsets_problems(wheel_offsets)
    return problems


# -------------------------------------------------------------- records ----

class _ParametersBase:
    """Methods of :class:`Parameters` (the fields come from the table)."""

    @property
    def harmonics(self) -> int:
        """Highest harmonic of the sleeper-passing frequency kept: floor(L / lambda_min)."""
        return int(math.floor(self.sleeper.spacing_m / self.numerics.min_wavelength_m + 1e-9))

    def track_cell(self):
        """The track's cell of ``cell.bays`` bays (:meth:`~.cell.Cell.scattered` of ``sleeper.spacing_m`` with
        the ``[cell]`` scatter), or None for the paper's single bay."""
        from .cell import Cell  # numpy, for a cell only: the scenario check stays pure Python

        c = self.cell
        if c.bays == 1:
            return None
        return Cell.scattered(c.bays, self.sleeper.spacing_m, c.spacing_sd, c.pad_sd, c.seed,
                              *(getattr(c, k) for k in CELL_LISTS))

    @property
    def period_m(self) -> float:
        """The period of the track and of the roughness [m]: ``cell.bays`` times ``sleeper.spacing_m`` (a
        scattered cell keeps its mean bay, :meth:`track_cell`)."""
        return self.cell.bays * self.sleeper.spacing_m

    @property
    def period_points(self) -> int:
        """Grid points over the period: ``numerics.grid_points`` per bay."""
        return self.cell.bays * self.numerics.grid_points

    @property
    def poisson_ratio(self) -> float:
        """Poisson's ratio for contact: set explicitly, else E/(2G) - 1 of the rail."""
        if self.contact.poisson_ratio > 0.0:
            return self.contact.poisson_ratio
        return self.rail.youngs_modulus_Pa / (2.0 * self.rail.shear_modulus_Pa) - 1.0

    def to_document(self) -> dict[str, dict[str, Any]]:
        """The set as a TOML-ready document of sections."""
        doc = {}
        for f in dataclasses.fields(self):
            section = dataclasses.asdict(getattr(self, f.name))
            doc[f.name] = {k: list(v) if isinstance(v, tuple) else v for k, v in section.items()}
        return doc

    def replace(self, **changes: Any) -> "Parameters":
        """A new validated set with dotted-key changes, e.g. ``{"pad.stiffness_N_m": 7e7}``."""
        return parameters_from_document(apply_dotted(self.to_document(), changes))


def _record(section: str) -> type:
    decls = table.section_of(section, table.PHYSICS)
    cls = dataclasses.make_dataclass(
        section.capitalize(), [(d.name, d.python_type()) for d in decls], frozen=True)
    lines = [f"The ``[{section}]`` parameters (:mod:`railrough.components.config.parameter_table`).", "",
             "Attributes", "----------"]
    for d in decls:
        lines += [f"{d.name} : {d.python_type().__name__}", f"    {d.description} [{d.unit}]; {d.source}."]
    cls.__doc__ = "\n".join(lines)
    cls.__module__ = __name__
    return cls


#: One frozen record class per physics section, by section name.
RECORDS: dict[str, type] = {s: _record(s) for s in table.PHYSICS_SECTIONS}

Parameters = dataclasses.make_dataclass(
    "Parameters", [(s, cls) for s, cls in RECORDS.items()], bases=(_ParametersBase,), frozen=True)
Parameters.__module__ = __name__
Parameters.__doc__ = ("A complete, validated parameter set (SI units): one record per section of "
                      ":data:`railrough.components.config.parameter_table.PHYSICS`.")


def _run_record(prefix: str) -> type:
    """The frozen record of the ``[run]`` settings under ``prefix`` (``run``, ``run.initial``, ...): a field per
    key, a nested record per sub-table; from :data:`railrough.components.config.parameter_table.RUN`."""
    decls = [d for d in table.RUN if d.key.startswith(prefix + ".")]
    own = [d for d in decls if "." not in d.key.removeprefix(prefix + ".")]
    subs = list(dict.fromkeys(d.key.removeprefix(prefix + ".").split(".")[0] for d in decls if d not in own))
    fields = [(d.name, d.python_type()) for d in own] + [(sub, _run_record(f"{prefix}.{sub}")) for sub in subs]
    name = "".join(part.capitalize() for part in prefix.split(".")) + "Settings"
    cls = dataclasses.make_dataclass(name, fields, frozen=True)
    lines = [f"The ``[{prefix}]`` settings (:data:`railrough.components.config.parameter_table.RUN`); file paths are "
             "absolute (resolved when the scenario was read).", "", "Attributes", "----------"]
    for d in own:
        lines += [f"{d.name} : {d.python_type().__name__}", f"    {d.description}; {d.range_text()}."]
    lines += [f"{sub} : {prefix.replace('.', '_')}_{sub} settings" for sub in subs]
    cls.__doc__ = "\n".join(lines)
    cls.__module__ = __name__
    return cls


#: The typed, checked ``[run]`` settings (a record per sub-table: ``settings.initial.kind``).
RunSettings = _run_record("run")


def run_settings_from_document(run: Mapping[str, Any]) -> "RunSettings":
    """The typed record of complete, checked ``[run]`` settings (nested as in a scenario, paths resolved)."""

    def build(cls, node: Mapping[str, Any], prefix: str):
        values = {}
        for f in dataclasses.fields(cls):
            if dataclasses.is_dataclass(f.type):
                values[f.name] = build(f.type, node[f.name], f"{prefix}.{f.name}")
            else:
                values[f.name] = table.by_key(f"{prefix}.{f.name}").convert(node[f.name])
        return cls(**values)

    return build(RunSettings, run, "run")


def parameters_from_document(document: Mapping[str, Any]) -> Parameters:
    """Validate a complete document and build the frozen record.

    Raises
    ------
    ParameterError
        With every problem found, before anything is computed.
    """
    problems = validate(document)
    if problems:
        raise ParameterError(problems)
    sections = {}
    for name, cls in RECORDS.items():
        sections[name] = cls(**{d.name: d.convert(document[name][d.name])
                                for d in table.section_of(name, table.PHYSICS)})
    return Parameters(**sections)
