"""The one declaration of every scenario setting: key, kind, default, unit, range, description, source.

A scenario is a TOML document of sections.  The physics sections (``rail``,
``pad``, ... ``numerics``) hold the parameter set of the model of Sheng,
Thompson, Jones et al., J. Sound Vib. 293 (2006), with Table 1 of the paper
as the default; the ``run`` section holds the settings of the co-simulation.
Every key is declared once, here.  From this table come:

- the default document and ``components/data/table1.toml`` (generated,
  :func:`default_toml`);
- the validation of every value (:meth:`Declaration.check`), used by
  :mod:`railrough.components.config.parameters` and
  :mod:`railrough.components.config.scenario`;
- the typed parameter records (:class:`railrough.components.config.parameters.Parameters`);
- the FMU parameters of the slaves, with their units and descriptions
  (:mod:`railrough.fmus`), and so the parameter attributes of the results;
- the reference ``docs/parameters.md`` (generated, :func:`reference_markdown`).

This module is data and pure Python (no numpy): the command line and the
co-simulation master may import it to check a scenario before any work.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from itertools import groupby
from typing import Any, Iterable

from ...errors import Problem
from . import signal_table as _signals

__all__ = [
    "Declaration", "PHYSICS", "RUN", "ALL", "PHYSICS_SECTIONS", "by_key", "section_of",
    "default_document", "default_run", "default_toml", "reference_markdown", "shown",
    "signal_bounds", "signal_range_text", "signal_start", "check_signal",
]

#: Why a count of passages may be any positive number up to 1e12.
_COUNT = "any positive count, up to far more than a rail carries in its life"

#: Sources of the values.
TABLE1 = "Table 1"
NUMERICAL = "numerical setting"
RAILROUGH = "railrough"


def shown(text: Any) -> str:
    """``text`` as typed where it prints on one line, else quoted with its escapes (``'\\n'``).

    Every name a user gives (a key, a path, a file) goes through this into a
    message, so that each message is one line however the name was typed.
    """
    text = str(text)
    return text if text.isprintable() else repr(text)


#: A mathematical symbol in a description (k_p, E, mu, xi, ...), left out of :attr:`Declaration.short`.
_SYMBOL = re.compile(r"^(?:[A-Z]|[a-z]_[A-Za-z]+|[A-Z]_[a-z]+|mu|xi|eta|phi|kappa|c|2b)$")


def _interval(text: str) -> tuple[float, float, bool, bool]:
    """``"(0, inf)"`` -> (0.0, inf, lower open, upper open)."""
    lo_open = text[0] == "("
    hi_open = text[-1] == ")"
    lo, hi = (float(v) for v in text[1:-1].split(","))
    return lo, hi, lo_open, hi_open


@dataclass(frozen=True)
class Declaration:
    """One setting of a scenario.

    Attributes
    ----------
    key : str
        Dotted name, ``section.key`` or ``run.sub.key``; a unit suffix where
        the name could be read two ways (``speed_m_s``).
    kind : str
        ``real``, ``integer``, ``boolean``, ``choice`` (one of ``choices``),
        ``text``, ``path`` (a file, relative to the scenario; empty: none),
        ``folder`` (a directory, relative to the scenario, created if missing;
        empty: none), ``reals`` (a list of reals: one per wheel, one per bay), ``names``
        (a list of texts) or ``mix`` (a list of vehicle types: tables of
        ``share`` and any of :data:`MIX_FIELDS`).
    default : object
        The default value (for ``Table 1`` sources, the paper's).
    unit : str
        FMI unit name (``1`` if dimensionless).
    interval : str
        Allowed range of a number (or of each element of a list), e.g.
        ``"(0, 150]"``; empty for other kinds.
    description : str
        What the value means, for docs, FMU variables and messages.
    source : str
        Where the default comes from: ``Table 1``, the paper's text
        (``paper Sec. ...``), a ``numerical setting``, or ``railrough``.
    choices : tuple of str
        The allowed values of a ``choice``.
    fmu_name : str
        The FMU parameter carrying the value, when it is not ``key``.
    why : str
        Why the range of a number is what it is: what the model serves
        there, and why not beyond (every number has one; ``docs/parameters.md``
        shows it).
    label : str
        A short name for an axis or a legend ("pad stiffness"), when the
        start of the description is not one (:attr:`short`).
    empty : str
        For a list (``reals``) that may be empty: what an empty list means
        (``"every support 1"``); a list without it must hold a value.
    """

    key: str
    kind: str
    default: Any
    unit: str
    interval: str
    description: str
    source: str
    choices: tuple[str, ...] = ()
    fmu_name: str = ""
    why: str = ""
    label: str = ""
    empty: str = ""

    @property
    def section(self) -> str:
        return self.key.rpartition(".")[0]

    @property
    def name(self) -> str:
        return self.key.rpartition(".")[2]

    @property
    def short(self) -> str:
        """A short name for an axis or a legend: :attr:`label`, else the description up to its first clause,
        without its mathematical symbols ("rail pad stiffness k_p" -> "rail pad stiffness")."""
        if self.label:
            return self.label
        text = re.split(r" \(|;|: |, ", self.description)[0]
        return " ".join(w for w in text.split() if not _SYMBOL.match(w))

    @property
    def fmi(self) -> str:
        """The FMU parameter name of the value."""
        return self.fmu_name or self.key

    def bounds(self) -> tuple[float, float, bool, bool]:
        return _interval(self.interval)

    def range_text(self) -> str:
        """The allowed values as a reader sees them."""
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind in ("real", "integer", "reals"):
            lo, hi, lo_open, hi_open = self.bounds()
            left, right = "(" if lo_open else "[", ")" if hi_open else "]"
            text = f"{left}{_num(lo)}, {_num(hi)}{right}"
            if self.kind == "reals" and self.empty:
                return f"each in {text}, or empty ({self.empty})"
            return f"each in {text}" if self.kind == "reals" else text
        if self.kind == "boolean":
            return "true or false"
        if self.kind == "path":
            return "a readable file (relative to the scenario), or empty"
        if self.kind == "folder":
            return "a folder (relative to the scenario), or empty"
        if self.kind == "names":
            return "a list of names"
        if self.kind == "mix":
            return "a list of tables with share (> 0, summing to 1) and any of " + ", ".join(MIX_FIELDS)
        if self.kind == "components":
            return "tables [run.components.NAME] with fmu = FILE and a table parameters"
        return "any text"

    def check(self, value: Any, label: str | None = None) -> list[str]:
        """Problems of ``value`` for this setting (empty if allowed); each names the key and is a
        :class:`~railrough.errors.Problem` (the key, the value, what is allowed)."""
        label = label or self.key
        kind = self.kind

        def problem(text: str, allowed: str | None = None) -> list[str]:
            return [Problem(f"{label} = {value!r}: {text}", label, value, allowed)]

        if kind in ("real", "integer"):
            return self._check_number(label, value)
        if kind == "boolean":
            return [] if isinstance(value, bool) else problem(
                f"expected true or false, got {type(value).__name__}", "true or false")
        if kind == "choice":
            if not isinstance(value, str) or value not in self.choices:
                return problem(f"must be one of {', '.join(self.choices)}", ", ".join(self.choices))
            return []
        if kind in ("text", "path", "folder"):
            return [] if isinstance(value, str) else problem(f"expected a text, got {type(value).__name__}",
                                                             "a text")
        if kind == "names":
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                return problem("expected a list of names", "a list of names")
            return []
        if kind == "mix":
            return _check_mix(label, value)
        if kind == "components":
            return _check_components(label, value)
        if kind == "reals":
            if not isinstance(value, list) or not (value or self.empty):
                return problem(f"expected a non-empty list of numbers in {self.unit}", self.range_text())
            problems: list[str] = []
            for i, v in enumerate(value):
                problems += self._check_number(f"{label}[{i}]", v, "real")
            return problems
        raise AssertionError(kind)

    def check_element(self, value: Any, label: str) -> list[str]:
        """Problems of one element of a list setting (``reals``), or of the value of any other kind."""
        return self._check_number(label, value, "real") if self.kind == "reals" else self.check(value, label)

    def _check_number(self, label: str, value: Any, kind: str | None = None) -> list[str]:
        kind = kind or self.kind
        interval = self.range_text().removeprefix("each in ").partition(", or empty")[0]

        def problem(text: str) -> list[str]:
            return [Problem(f"{label} = {value!r}: {text}", label, value, interval)]

        if kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                return problem(f"expected an integer, got {type(value).__name__}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            return problem(f"expected a number, got {type(value).__name__}")
        lo, hi, lo_open, hi_open = self.bounds()
        v = float(value)
        if not math.isfinite(v):
            return problem(f"must be finite, allowed range {interval}")
        if (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi):
            return problem(f"outside the allowed range {interval}")
        return []

    def convert(self, value: Any) -> Any:
        """The checked value in its Python type (reals as float, lists as tuples)."""
        if self.kind == "real":
            return float(value)
        if self.kind == "reals":
            return tuple(float(v) for v in value)
        if self.kind == "names":
            return tuple(value)
        return value

    def python_type(self) -> type:
        return {"real": float, "integer": int, "boolean": bool, "reals": tuple, "names": tuple,
                "mix": list, "components": dict}.get(self.kind, str)


def _check_components(label: str, value: Any) -> list[str]:
    """Problems of ``run.components``: each a table with an FMU file and scalar parameters."""
    if not isinstance(value, dict):
        return [f"{label} = {value!r}: expected tables [{label}.NAME]"]
    problems = []
    for name, entry in value.items():
        where = shown(f"{label}.{name}")
        if not isinstance(entry, dict):
            problems.append(f"[{where}] must be a table, got {type(entry).__name__}")
            continue
        problems += [f"unknown key {shown(f'{label}.{name}.{k}')}; known: fmu, parameters" for k in entry
                     if k not in ("fmu", "parameters")]
        if not isinstance(entry.get("fmu"), str) or not entry.get("fmu"):
            problems.append(f"{where}.fmu: expected the path of an FMU file")
        params = entry.get("parameters", {})
        if not isinstance(params, dict):
            problems.append(f"{where}.parameters = {params!r}: expected a table of FMU parameter values")
            continue
        for k, v in params.items():
            if isinstance(v, float) and not math.isfinite(v) or not isinstance(v, (bool, int, float, str)):
                problems.append(f"{shown(f'{label}.{name}.parameters.{k}')} = {v!r}: expected a finite number, a boolean or a text")
    return problems


def _check_mix(label: str, value: Any) -> list[str]:
    """Problems of a list of vehicle types (each value by the range of its declaration)."""
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        return [f"{label} = {value!r}: expected a list of tables ([[{label}]])"]
    problems: list[str] = []
    shares = []
    for i, vehicle in enumerate(value, start=1):
        where = f"{label}[{i}]"
        for key in vehicle:
            if key not in MIX_FIELDS and key not in ("share", "name"):
                hint = f" (now {RENAMED_MIX[key]})" if key in RENAMED_MIX else ""
                problems.append(f"unknown key {shown(f'{where}.{key}')}{hint}; known: share, name, "
                                f"{', '.join(MIX_FIELDS)}")
        if "share" not in vehicle:
            problems.append(f"{where}: missing share")
        else:
            found = Declaration(f"{where}.share", "real", 1.0, "1", "(0, 1]", "", "").check(vehicle["share"])
            problems += found
            if not found:
                shares.append(float(vehicle["share"]))
        for key, decl_key in MIX_FIELDS.items():
            if key in vehicle:
                v = vehicle[key]
                decl = _BY_KEY[decl_key]
                items = v if isinstance(v, list) and decl.key != "operation.speed_m_s" else [v]
                for j, item in enumerate(items):
                    suffix = f"[{j + 1}]" if isinstance(v, list) else ""
                    problems += decl.check(item, label=f"{where}.{key}{suffix}")
    if not problems and value and abs(sum(shares) - 1.0) > 1e-9:
        problems.append(f"{label}: the shares sum to {sum(shares)!r}, not 1")
    return problems


def _num(v: float) -> str:
    """Shortest exact text of a number: ``7850``, ``0.005``, ``2.1e11``, ``3.055e-5``, ``inf``."""
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == int(v) and abs(v) < 1e5:
        return str(int(v))
    if 1e-3 <= abs(v) < 1e5:
        return repr(v)
    for digits in range(17):
        text = f"{v:.{digits}e}"
        if float(text) == v:
            mantissa, exponent = text.split("e")
            return f"{mantissa}e{int(exponent)}"
    return repr(v)


D = Declaration

#: The physics parameter set: Table 1 of Sheng et al. (2006) and the settings the paper leaves open.
PHYSICS: tuple[Declaration, ...] = (
    D("rail.density_kg_m3", "real", 7850.0, "kg/m3", "[1000, 25000]", "rail density", TABLE1, why='solids, from light alloys to past tungsten (19,300)'),
    D("rail.youngs_modulus_Pa", "real", 2.1e11, "Pa", "[1e9, 1e12]", "rail Young's modulus E", TABLE1, why='solids, from stiff polymers to past tungsten carbide (7e11)'),
    D("rail.shear_modulus_Pa", "real", 8.1e10, "Pa", "[1e8, 5e11]", "rail shear modulus G", TABLE1, why="solids: G = E / (2 (1 + nu)) over the Young's moduli allowed, and softer"),
    D("rail.loss_factor", "real", 0.01, "1", "[0, 1]", "rail loss factor", TABLE1, why='from undamped to a loss as large as the stiffness (steel: about 0.01)'),
    D("rail.area_m2", "real", 7.69e-3, "m2", "[1e-4, 0.1]", "rail cross-section area A", TABLE1, why='from 1 to 1,000 cm2 (UIC 60: 77 cm2)'),
    D("rail.second_moment_m4", "real", 3.055e-5, "m4", "[1e-7, 1e-3]", "rail second moment of area I", TABLE1, why='from 10 to 100,000 cm4 (UIC 60: 3,055 cm4)'),
    D("rail.shear_coefficient", "real", 0.4, "1", "(0, 1]", "rail Timoshenko shear coefficient kappa", TABLE1, why="Timoshenko's coefficient is positive and at most 1"),
    D("pad.stiffness_N_m", "real", 3.5e8, "N/m", "[1e6, 1e11]", "rail pad stiffness k_p", TABLE1, why='from the softest resilient fastenings to a nearly rigid one (pads: 50 to 1,000 MN/m)'),
    D("pad.loss_factor", "real", 0.25, "1", "[0, 2]", "rail pad loss factor", TABLE1, why='from undamped to twice the stiffness (pads: 0.1 to 0.5)'),
    D("sleeper.mass_kg", "real", 162.0, "kg", "[1, 2000]", "sleeper mass M_s (half a sleeper per rail)", TABLE1, why="from a light steel sleeper's half to a slab's share"),
    D("sleeper.spacing_m", "real", 0.6, "m", "[0.2, 2]", "sleeper spacing L, the period of the grid", TABLE1, why="from closely spaced fastenings to girders 2 m apart; the bay is the grid's period"),
    D("ballast.stiffness_N_m", "real", 5.0e7, "N/m", "[1e5, 1e10]", "ballast stiffness k_b under one sleeper",
      TABLE1, why='from a soft subgrade to a slab', label='ballast stiffness'),
    D("ballast.loss_factor", "real", 1.0, "1", "[0, 2]", "ballast loss factor", TABLE1, why='from undamped to twice the stiffness (ballast: about 1)'),
    D("damping.model", "choice", "hysteretic", "1", "",
      "damping model: hysteretic eta sgn(omega) (the paper's) or viscous dashpots with the same loss at "
      "reference_frequency_Hz", "paper Sec. 2", choices=("hysteretic", "viscous")),
    D("damping.reference_frequency_Hz", "real", 100.0, "Hz", "[1, 10000]",
      "frequency at which the viscous model has the loss factors' loss", RAILROUGH, why='the frequencies of wheel/rail dynamics and rolling noise', label='damping reference frequency'),
    D("wheel.static_load_N", "real", 1.0e5, "N", "(0, 500000]", "static wheel load W", TABLE1, why='any load up to 50 t a wheel (the heaviest axle loads are 35 to 40 t)'),
    D("wheel.mass_kg", "real", 1350.0, "kg", "[10, 10000]", "wheel mass M (rigid)", TABLE1, why='from a light wheel to a wheelset and axle box and more'),
    D("wheel.radius_m", "real", 0.575, "m", "[0.2, 1.5]", "wheel rolling radius R", TABLE1, why='from small bogie wheels to the largest locomotive wheels'),
    D("contact.stiffness_N_m", "real", 1.4e9, "N/m", "[1e7, 1e11]", "linearised Hertzian contact stiffness k_H",
      TABLE1, why="linearised Hertz stiffnesses from soft wheels to far stiffer than steel's"),
    D("contact.width_m", "real", 0.016, "m", "[0.001, 0.1]", "contact patch width 2b transverse to the rail",
      TABLE1, why='from a narrow running band to the whole rail head', label='contact patch width'),
    D("contact.friction_coefficient", "real", 0.3, "1", "(0, 1]", "coefficient of friction mu", TABLE1, why='positive, and at most 1: more than wheel and rail reach (dry steel: 0.3 to 0.6)'),
    D("contact.wear_constant_kg_N_m", "real", 2.5e-9, "kg/(N.m)", "[0, 1e-6]",
      "wear coefficient K of the frictional-work model", TABLE1, why="from no wear to 400 times Table 1's", label='wear coefficient'),
    D("contact.creepage_long", "real", 0.001, "1", "[-1, 1]", "longitudinal creepage xi of every wheel", TABLE1, why='a slip velocity over the rolling speed: 1 is sliding at the rolling speed', label='longitudinal creepage'),
    D("contact.creepage_lat", "real", 0.0, "1", "[-1, 1]", "lateral creepage eta of every wheel (FASTSIM)",
      RAILROUGH, why='a slip velocity over the rolling speed: 1 is sliding at the rolling speed', label='lateral creepage'),
    D("contact.spin_1_m", "real", 0.0, "1/m", "[-20, 20]", "spin creepage phi of every wheel (FASTSIM)",
      RAILROUGH, why='phi = sin(contact angle) / wheel radius: at most 5 1/m for the smallest wheel, 20 with margin', label='spin creepage'),
    D("contact.transverse_radius_m", "real", 1.55, "m", "[0.05, 100]",
      "transverse radius of the rail head for the 3D (FASTSIM) patch", "paper Sec. 3.3", why="from a gauge corner's 5 cm to a nearly flat head", label='rail head transverse radius'),
    D("contact.poisson_ratio", "real", 0.0, "1", "[0, 0.5)",
      "Poisson's ratio for contact; 0: derived from the rail's E and G, nu = E/(2G) - 1", RAILROUGH, why='solids, up to but not reaching the incompressible 0.5, where E* has no meaning'),
    D("contact.model", "choice", "steady2d", "1", "",
      "contact model: quasi-steady 2D on the actual profile (half-plane normal contact, steady rolling), "
      "quasi-steady Carter on a Hertz patch, transient 2D (Kalker) or FASTSIM", "paper Sec. 3",
      choices=("steady2d", "carter", "transient2d", "fastsim")),
    D("operation.speed_m_s", "real", 40.0, "m/s", "[1, 150]", "train speed c", "paper Sec. 3.3",
      why="from walking pace to 540 km/h; below 1 m/s the wavenumber quadrature of the moving loads slows by "
          "orders of magnitude (Table 1: 0.2 s at 0.1 m/s, 16 s at 0.002 m/s, 165 s at 0.001 m/s, with its "
          "tolerance unreached below) and no train wears rails there"),
    D("operation.wheel_offsets_m", "reals", [0.0], "m", "[0, 1000]",
      "offset of each wheel behind the first one along the train (first 0, increasing)", "paper Sec. 4.3", why='within a train of 1 km', label='wheel offsets'),
    D("cell.bays", "integer", 1, "1", "[1, 200]",
      "sleeper bays in one period of the track and of the roughness (1: the paper's single bay); structural in "
      "the FMUs", RAILROUGH,
      why="from the paper's single bay to 200 bays (120 m of Table 1's track); the cost of the moving loads grows "
          "with about the fourth power of the bays (docs/track.md)", label="bays per cell"),
    D("cell.spacing_sd", "real", 0.0, "1", "[0, 0.3]",
      "relative standard deviation of the cell's bay lengths about sleeper.spacing_m (normal; the bays rescaled "
      "so that their mean is sleeper.spacing_m exactly)", RAILROUGH,
      why="from equal bays to 30 %, beyond any laid track (hand-laid: about 5 %); a larger scatter would draw bays "
          "of negative length", label="sleeper spacing scatter"),
    D("cell.pad_sd", "real", 0.0, "1", "[0, 0.5]",
      "relative standard deviation of the pad stiffness of the cell's supports about pad.stiffness_N_m (normal)",
      RAILROUGH, why="from equal pads to 50 %, worn and new pads side by side; a larger scatter would draw pads of "
                     "negative stiffness", label="pad stiffness scatter"),
    D("cell.bay_factors", "reals", [], "1", "[0.1, 10]",
      "length of each bay relative to sleeper.spacing_m, rescaled to a mean of 1 (bay j from support j to j + 1); "
      "one per bay", RAILROUGH, empty="equal bays",
      why="from a tenth to ten times the mean bay; each bay must also lie in 0.2-2 m, as sleeper.spacing_m",
      label="bay length factors"),
    D("cell.pad_factors", "reals", [], "1", "[0.01, 100]",
      "factor on pad.stiffness_N_m of the support at the start of each bay (cell.pad_sd scatters about it); one "
      "per bay", RAILROUGH, empty="every pad the track's own",
      why="from a pad a hundred times softer to one a hundred times stiffer", label="pad factors"),
    D("cell.ballast_factors", "reals", [], "1", "[0, 100]",
      "factor on ballast.stiffness_N_m under the support at the start of each bay; 0: a hanging sleeper (its "
      "mass on the pad, nothing under it); one per bay", RAILROUGH, empty="every support on the track's ballast",
      why="from a hanging sleeper to ballast a hundred times stiffer", label="ballast factors"),
    D("cell.loss_factors", "reals", [], "1", "[0, 10]",
      "factor on pad.loss_factor and ballast.loss_factor of the support at the start of each bay; one per bay",
      RAILROUGH, empty="every support the track's own",
      why="from undamped supports to ten times the track's loss", label="support loss factors"),
    D("cell.seed", "integer", 0, "1", "[0, 2147483647]",
      "seed of numpy's generator drawing the cell's bay lengths and pad factors", RAILROUGH,
      why="any seed an FMI integer (32 bits, signed) holds", label="cell seed"),
    D("wheelset.model", "choice", "rigid", "1", "",
      "the wheelsets' rotation: rigid (each wheel's creepage constant along the passage, the paper's) or torsion "
      "(each wheel on a wheelset whose rotation follows its tangential force: the creepage varies along the "
      "passage, docs/vehicle.md)", RAILROUGH, choices=("rigid", "torsion")),
    D("wheelset.wheel_inertia_kg_m2", "real", 110.0, "kg.m2", "[1, 10000]",
      "wheelset.model torsion: polar moment of inertia of each wheel with its half of the axle", RAILROUGH,
      why="from a light-rail wheel to far over a locomotive's; 110: a 1.15 m wheel of about 500 kg lies between "
          "the uniform disc (83 kg m2) and its mass at the rim (140 kg m2)", label="wheel inertia"),
    D("wheelset.axle_stiffness_N_m_rad", "real", 5.5e6, "N.m/rad", "[1e4, 1e10]",
      "wheelset.model torsion: torsional stiffness of the axle between the wheels", RAILROUGH,
      why="from a hollow light axle to a rigid one; 5.5e6: G pi d^4 / (32 l) of a solid steel axle of d = 180 mm "
          "over l = 1.5 m", label="axle torsional stiffness"),
    D("wheelset.axle_damping_ratio", "real", 0.02, "1", "[0, 1]",
      "wheelset.model torsion: damping ratio of the two wheels' torsional mode", RAILROUGH,
      why="from none to critical; 0.02: an assumed structural damping of a steel axle", label="axle damping ratio"),
    D("wheelset.drive_inertia_kg_m2", "real", 0.0, "kg.m2", "[0, 100000]",
      "wheelset.model torsion: inertia of the drive (motor rotor and gears, or a brake disc) referred to the axle, "
      "i^2 J_m, coupled to the opposite wheel; 0: none", RAILROUGH,
      why="from none to a hundred times a wheel's (a traction motor of 10 kg m2 behind a gear ratio of 7 is "
          "490 kg m2)", label="drive inertia"),
    D("wheelset.drive_stiffness_N_m_rad", "real", 0.0, "N.m/rad", "[0, 1e10]",
      "wheelset.model torsion: torsional stiffness of the drive's coupling referred to the axle, i^2 k_m (> 0 "
      "with a drive)", RAILROUGH, why="from none to a rigid coupling", label="drive coupling stiffness"),
    D("wheelset.drive_damping_ratio", "real", 0.0, "1", "[0, 1]",
      "wheelset.model torsion: damping ratio of the drive's coupling", RAILROUGH,
      why="from none to critical", label="drive damping ratio"),
    D("wheelset.opposite_rail", "choice", "smooth", "1", "",
      "wheelset.model torsion: the rail under each wheelset's other wheel: smooth (its force follows its own "
      "creepage, a creep damper) or the same as the modelled rail (both wheels feel the same force)", RAILROUGH,
      choices=("smooth", "same")),
    D("numerics.grid_points", "integer", 600, "1", "[16, 100000]",
      "points N per sleeper bay (x = 0 above a sleeper; a cell of several bays has N per bay); structural in the FMUs", NUMERICAL, why="from 16 points (7 harmonics) to 6 um spacing on Table 1's bay, far under any contact patch"),
    D("numerics.min_wavelength_m", "real", 0.005, "m", "[0.0001, 2]",
      "shortest roughness and force wavelength kept in the wheel/track interaction (harmonics of L)", NUMERICAL, why='from 0.1 mm, under any contact patch, to the longest bay', label='shortest wavelength'),
    D("numerics.quadrature_tol", "real", 1.0e-7, "1", "[1e-13, 0.01]",
      "relative tolerance of the adaptive wavenumber quadrature of the moving-load coefficients", NUMERICAL, why="from near double precision's round-off to 1 %", label='quadrature tolerance'),
)

#: The co-simulation settings of the ``[run]`` section.
RUN: tuple[Declaration, ...] = (
    D("run.passages", "real", 100_000.0, "1", "(0, 1e12]", "total vehicle passages, each every wheel of the vehicle over the bay once (the FMI stop "
      "time; the results give the wheel passages beside them)", RAILROUGH, why=_COUNT),
    D("run.block", "real", 10_000.0, "1", "(0, 1e12]",
      "vehicle passages per block, the communication step (the first block's size if adaptive)", RAILROUGH,
      why=_COUNT),
    D("run.algorithm", "choice", "gauss-seidel", "1", "",
      "co-simulation algorithm: Gauss-Seidel (sequential) or Jacobi (parallel)", RAILROUGH,
      choices=("gauss-seidel", "jacobi")),
    D("run.adaptive", "boolean", False, "1", "", "adapt the block size to limit the profile change per block",
      RAILROUGH),
    D("run.max_change_m", "real", 1.0e-7, "m", "(0, 0.001]", "adaptive: the largest profile change per block",
      RAILROUGH, why="positive, and at most the 1 mm bound of a profile's heights", label='largest profile change per block'),
    D("run.max_relative_change", "real", 0.0, "1", "[0, 1]",
      "adaptive: a block is also taken whose profile change is at most this fraction of the profile's largest "
      "height at its start (0: the absolute limit alone)", RAILROUGH,
      why="a fraction of the profile; 0 leaves the absolute run.max_change_m alone",
      label='largest relative profile change per block'),
    D("run.min_block", "real", 1.0, "1", "(0, 1e12]", "adaptive: the smallest block", RAILROUGH, why=_COUNT, label='smallest block'),
    D("run.max_block", "real", 100_000.0, "1", "(0, 1e12]", "adaptive: the largest block", RAILROUGH, why=_COUNT, label='largest block'),
    D("run.checkpoint_every", "integer", 0, "1", "[0, 1000000000]",
      "blocks between checkpoints (0: by time only, run.checkpoint_seconds)", RAILROUGH,
      why="0 (by time only) or any count of blocks"),
    D("run.checkpoint_seconds", "real", 60.0, "s", "[0, 1e6]",
      "wall time between checkpoints (0: by blocks only); a run also checkpoints when it stops and when it ends",
      RAILROUGH, why="0 (by blocks only) up to 11 days"),
    D("run.step_timeout_s", "real", 1800.0, "s", "[0, 1e7]",
      "a block that takes longer (an FMU that hangs) stops the run, which then resumes from its last "
      "checkpoint; 0: no limit", RAILROUGH, why="0 (no limit) up to 4 months", label='step timeout'),
    D("run.order", "names", [], "1", "",
      "Gauss-Seidel: the order in which the components step; empty: derived from the connections and "
      "the FMUs' output dependencies", RAILROUGH),
    D("run.record_blocks", "integer", 1000, "1", "[2, 1000000000]",
      "the most blocks the results keep: every block while a run has no more, else the block that ends in "
      "each 1/record_blocks of run.passages, and the last (a run folder's size is bounded by it)", RAILROUGH,
      why="at least the first and the last block; on Table 1's grid a block's record is 12 kB in the record "
          "log and as much in results.nc, so the default keeps a run folder under about 30 MB", label='blocks kept'),
    D("run.monitor", "names", ["store.roughness"], "1", "",
      "adaptive: the variables (component.variable, arrays by their name) whose change per block is limited",
      RAILROUGH),
    D("run.components", "components", {}, "1", "",
      "components of the system to run as other FMUs: [run.components.NAME] with fmu (a file, relative to "
      "the scenario) and a table parameters (FMU parameter name = value), e.g. a vehicle-dynamics FMU for "
      "vehicle", RAILROUGH),
    D("run.operator_cache", "folder", "", "1", "",
      "folder of the on-disk cache of the track operators, shared across runs; empty: kept in memory only",
      RAILROUGH, fmu_name="cache.directory"),
    D("run.initial.kind", "choice", "smooth", "1", "", "initial roughness of the rail", RAILROUGH,
      choices=("smooth", "csv", "random"), fmu_name="initial.kind"),
    D("run.initial.file", "path", "", "1", "",
      "kind csv: profile file, one column of N heights [m] or columns x_m, roughness_m", RAILROUGH,
      fmu_name="initial.file"),
    D("run.initial.seed", "integer", 0, "1", "[0, 2147483647]",
      "kind random: seed of the random profile (an FMI Integer: 32 bits)", RAILROUGH,
      fmu_name="initial.seed", why="numpy's seeds that an FMI 2.0 Integer holds: non-negative 32-bit integers",
      label='seed of the random profile'),
    D("run.initial.level_offset_dB", "real", 0.0, "dB", "[-100, 20]",
      "kind random: band levels = the ISO 3095 limit + this offset", RAILROUGH, fmu_name="initial.level_offset_dB",
      why="from round-off levels to 20 dB over the limit, where the highest point stays under half the 1 mm "
          "bound of a profile (at 0 dB: 0.03 mm at most over 2,000 seeds on Table 1's bay, 0.044 mm on a 2 m "
          "one)", label="random profile's level over the ISO 3095 limit"),
    D("run.traffic.timetable", "path", "", "1", "",
      "vehicles over the passages (CSV: passages, then any of "
      + ", ".join(s.name + ("[w]" if s.per_wheel else "") for s in _signals.vehicle_signals())
      + "); empty: the scenario's speed, load and creepages", RAILROUGH,
      fmu_name="traffic.timetable"),
    D("run.traffic.interpolation", "choice", "previous", "1", "", "interpolation of the timetable",
      RAILROUGH, choices=("previous", "linear"), fmu_name="traffic.interpolation"),
    D("run.traffic.mix", "mix", [], "1", "",
      "vehicle types with their shares of the passages, each block one type ([[run.traffic.mix]] tables: "
      "share, and any of " + ", ".join(s.name for s in _signals.vehicle_signals()) + "); empty: one vehicle",
      RAILROUGH, fmu_name="traffic.mix"),
    D("run.noise.wheel_roughness", "choice", "none", "1", "",
      "wheel roughness added to the rail's (energy sum per band) in the results' combined and effective "
      "roughness: none, the published spectra of cast-iron block, composite block or disc-braked treads "
      "(Directive (EU) 2015/996, Annex II, Table G-1), or csv (run.noise.wheel_roughness_file)", RAILROUGH,
      choices=("none", "cast_iron", "composite", "disc", "csv")),
    D("run.noise.wheel_roughness_file", "path", "", "1", "",
      "wheel_roughness csv: band levels of the wheel (columns wavelength_cm, level_dB; nominal band wavelengths, "
      "dB re 1 um, e.g. an EN 15610 measurement)", RAILROUGH),
    D("run.noise.contact_filter", "choice", "dprs", "1", "",
      "contact filter of the results' effective roughness: distributed point-reacting springs with the roughness "
      "correlated across the width (Remington and Webb 1996; Ford and Thompson 2006) or in uncorrelated strips, "
      "or railrough's 2D non-Hertzian normal contact", RAILROUGH,
      choices=("dprs", "dprs_uncorrelated", "nonhertz")),
    D("run.noise.strips", "integer", 8, "1", "[2, 64]",
      "contact_filter dprs_uncorrelated: strips of equal width across the contact, each with its own roughness",
      RAILROUGH, why="from two strips to 64, where the long-wavelength limit 10 lg(1/n) (-18 dB) is far under "
                     "any partly correlated rail"),
) + tuple(
    # The results: one role per observed signal of the signal table, recording railrough's own component.
    D(f"run.observe.{s.result}", "text", s.observed_as, "1", "",
      f"results: {s.description.format(w='w', i='i', n='n', b='b', s='s')} ({s.kind if s.kind != 'real' else 'per block'})",
      RAILROUGH)
    for s in _signals.observed())

#: Keys of earlier scenario layouts and where they went.
RENAMED = {"run.creepage": "run.traffic (timetable, interpolation)",
           "run.creepage.file": "run.traffic.timetable", "run.creepage.interpolation": "run.traffic.interpolation",
           "run.observe.profile": "run.observe.roughness", "run.observe.speed": "run.observe.speed_m_s"}

#: The fields of a vehicle type of ``run.traffic.mix`` (the signal names of the vehicle's per-block
#: quantities) and the declaration giving each one's range.
MIX_FIELDS = {s.name: s.declaration for s in _signals.vehicle_signals()}
#: Keys of earlier mix tables and what they are now.
RENAMED_MIX = {"spin_1_m": "spin"}

ALL: tuple[Declaration, ...] = PHYSICS + RUN
PHYSICS_SECTIONS: tuple[str, ...] = tuple(dict.fromkeys(d.section for d in PHYSICS))
_BY_KEY = {d.key: d for d in ALL}


def by_key(key: str) -> Declaration:
    """The declaration of a dotted key (KeyError if undeclared)."""
    return _BY_KEY[key]


def section_of(section: str, table: Iterable[Declaration] = ALL) -> list[Declaration]:
    """The declarations of one section (``run.initial`` holds only its own keys)."""
    return [d for d in table if d.section == section]


def _nested(decls: Iterable[Declaration], strip: str = "") -> dict[str, Any]:
    doc: dict[str, Any] = {}
    for d in decls:
        parts = d.key.removeprefix(strip).split(".")
        node = doc
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = list(d.default) if isinstance(d.default, list) else d.default
    return doc


def default_document() -> dict[str, dict[str, Any]]:
    """The default physics document (Table 1): ``{section: {key: value}}``, a new copy."""
    return _nested(PHYSICS)


def default_run() -> dict[str, Any]:
    """The default ``[run]`` settings, nested (``initial``, ``creepage``), a new copy."""
    return _nested(RUN, "run.")


# ------------------------------------------------------------ generated ----

def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        text = _num(v)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return str(v)


def default_toml() -> str:
    """The default scenario as TOML, each key with its meaning, range and source."""
    lines = [
        "# The default railrough scenario: Table 1 of Sheng, Thompson, Jones et al.,",
        '# "Simulations of roughness initiation and growth on railway rails",',
        "# J. Sound Vib. 293 (2006), and the settings the paper leaves open.",
        "# SI units; every key carries its unit.  Generated from",
        "# railrough/components/config/parameter_table.py (railrough parameters --toml): do not edit.",
    ]
    for section, decls in groupby(ALL, key=lambda d: d.section):
        lines += ["", f"[{section}]"]
        for d in decls:
            why = f" ({d.why})" if d.why else ""
            lines.append(f"# {d.description}; {d.range_text()}{why}; source: {d.source}")
            lines.append(f"{d.name} = {_toml_value(d.default)}")
    return "\n".join(lines) + "\n"


def reference_markdown() -> str:
    """``docs/parameters.md``: every setting with unit, default, range, source and meaning."""
    out = [
        "# Scenario reference",
        "",
        "Every key of a scenario file, generated from `components/config/parameter_table.py`",
        "(`railrough parameters`; a test regenerates it and compares).",
        "A scenario sets any subset; the rest keep these defaults.  `railrough",
        "validate SCENARIO.toml` checks every value against the allowed range:",
        "the range the model serves, each with its reason (why this range), and",
        "any value inside it runs in bounded time.",
        "FMU parameters carry the same name unless the FMU column says otherwise.",
    ]
    for section, decls in groupby(ALL, key=lambda d: d.section):
        out += ["", f"## [{section}]", "", "| key | unit | default | allowed | why this range | source | FMU | meaning |",
                "|---|---|---|---|---|---|---|---|"]
        for d in decls:
            fmu = f"`{d.fmu_name}`" if d.fmu_name else ""
            out.append(f"| `{d.name}` | {d.unit} | `{_toml_value(d.default)}` | {d.range_text()} | {d.why} "
                       f"| {d.source} | {fmu} | {d.description} |")
    return "\n".join(out) + "\n"


# ------------------------------------------------------- signals' ranges ----

def signal_bounds(signal: "_signals.Signal") -> tuple[float, float, bool, bool]:
    """(lowest, highest, lower open, upper open) of an input signal's elements: those of its declaration
    (the scenario key of its constant), else of its own interval, else any finite value."""
    if signal.declaration:
        return by_key(signal.declaration).bounds()
    if signal.interval:
        return _interval(signal.interval)
    return (-math.inf, math.inf, True, True)


def signal_range_text(signal: "_signals.Signal") -> str:
    """The allowed range of an input signal's elements, as the problems name it."""
    if signal.declaration:
        return by_key(signal.declaration).range_text()
    return signal.interval or "any finite value"


def signal_start(signal: "_signals.Signal") -> float:
    """The start value of an input signal: the default of its ``start`` key or of its declaration (the
    scenario's vehicle), else 0."""
    key = signal.start or signal.declaration
    return float(by_key(key).default) if key else 0.0


def check_signal(signal: "_signals.Signal", value: float, label: str) -> list[str]:
    """Problems of one element of an input signal (empty if allowed)."""
    if not math.isfinite(value):
        return [f"input {label} = {value!r} is not finite"]
    lo, hi, lo_open, hi_open = signal_bounds(signal)
    if (value <= lo if lo_open else value < lo) or (value >= hi if hi_open else value > hi):
        return [f"input {label} = {value!r} {signal.unit}: outside the allowed range {signal_range_text(signal)}"]
    return []
