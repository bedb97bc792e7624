"""The one declaration of every signal: each quantity that crosses an FMU boundary or is observed.

The physics parameters have one declaration each (:mod:`.parameter_table`);
the signals get the same.  A :class:`Signal` is declared once, here, with its
FMI name, unit, shape (scalar, per wheel, per grid point, per band, per
harmonic), the FMU that produces it and those that consume it, the range an
input must keep, and its name in the results.  From this table come:

- the FMU variables of the slaves, their units, descriptions and start
  values, and the range each input is checked against (:mod:`railrough.fmus`);
- the vehicle's per-block quantities (those with a ``declaration``: the
  scenario key of their constant, which gives their range and default): the
  fields of :class:`railrough.components.vehicle.traffic.Vehicle`, the timetable
  columns and the keys of ``[[run.traffic.mix]]``, the VehicleCreepage
  outputs and their parameters ``vehicle.<name>``;
- the connections of railrough's system and the observed roles
  (``run.observe.<result>``), with the netCDF and CSV names of the results
  (:mod:`railrough.orchestrator.app`).

Adding a quantity the vehicle supplies per block is one :class:`Signal` here
(and its use in the physics); the rest follows.  The FMU names are the
models' (``RoughnessStore``, ``TrackDynamics``, ``ContactWear``,
``VehicleCreepage``); a system names its components itself.  Pure Python (no
numpy): the scenario check reads it, and :mod:`.parameter_table` declares
the observed roles ``run.observe.<result>`` from it and gives each input its
range (:func:`.parameter_table.signal_bounds`): this table imports nothing of
railrough.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

__all__ = ["Signal", "SIGNALS", "SHAPES", "MODELS", "INSTANCES", "by_name", "vehicle_signals", "inputs_of",
           "outputs_of", "observed", "element_names", "MAX_HEIGHT_M", "MAX_WEAR_M", "MAX_FORCE_N", "MAX_GAIN_1_N",
           "WHEELSET"]

STORE, TRACK, CONTACT, VEHICLE = "RoughnessStore", "TrackDynamics", "ContactWear", "VehicleCreepage"
WHEELSET = "WheelsetDynamics"
#: The FMUs of railrough, in the order of their system description.
MODELS = (STORE, TRACK, CONTACT, VEHICLE, WHEELSET)
#: The component (instance) names railrough's own system gives them.
INSTANCES = {STORE: "store", TRACK: "track", CONTACT: "contact", VEHICLE: "vehicle", WHEELSET: "wheelset"}
#: What one value of each shape stands for, and the FMI index it takes (1-based, scalarised).
SHAPES = {"scalar": (), "wheel": ("w",), "point": ("i",), "wheel,point": ("w", "i"), "band": ("b",),
          "harmonic": ("n",), "wheel,harmonic": ("w", "n"), "bay": ("s",)}
#: The largest creepage gain an input may carry [1/N]: a wheelset's is about 1e-9 to 1e-7.
MAX_GAIN_1_N = 1.0e-3

#: The largest rail profile height a store, a file or an input may hold [m]: beyond it the model
#: (small roughness under a Hertzian contact) no longer describes a rail.
MAX_HEIGHT_M = 1.0e-3
#: The largest wear per passage an input may carry [m]; Table 1 wears about 0.3 nm off per passage.
MAX_WEAR_M = 1.0e-6
#: The largest normal force an input may carry [N]: a hundred times the largest static load, 5e5 N.
MAX_FORCE_N = 5.0e7


@dataclass(frozen=True)
class Signal:
    """One quantity crossing an FMU boundary or observed.

    Attributes
    ----------
    name : str
        The FMI variable name (an array's base name: ``force`` for ``force[w,i]``).
    unit : str
        FMI unit name (``1`` if dimensionless).
    shape : str
        One of :data:`SHAPES`.
    producer : str
        The FMU whose output (or, ``kind`` parameter/calculated, whose
        parameter) it is.
    consumers : tuple of str
        The FMUs taking it as an input.
    description : str
        Its meaning; ``{w}``, ``{i}``, ``{n}`` name the element (1-based).
    interval : str
        The range each element must keep as an input (``"[-0.001, 0.001]"``);
        empty: any finite value, or the range of ``declaration``.
    declaration : str
        For the vehicle's per-block quantities: the scenario key of the
        constant (its range, unit and default apply).
    result : str
        Its name in the results (``run.observe.<result>``, the netCDF
        variable); empty: not recorded.
    observed_at : str
        The FMU whose variable the results record (a consumer's input records
        the value the block used); default the producer.
    kind : str
        ``real``, ``boolean``, ``calculated`` (a calculated parameter) or
        ``parameter``.
    start : str
        The scenario key whose default is an input's start value, when it is
        not ``declaration`` (the force a wheel presses with when nothing is
        connected: its static load).
    optional : bool
        An input that another tool's producer may lack: connected only where
        the producing FMU declares it (its consumers keep the start value).
    """

    name: str
    unit: str
    shape: str
    producer: str
    consumers: tuple[str, ...] = ()
    description: str = ""
    interval: str = ""
    declaration: str = ""
    result: str = ""
    observed_at: str = ""
    kind: str = "real"
    start: str = ""
    optional: bool = False

    @property
    def per_wheel(self) -> bool:
        return self.shape == "wheel"

    @property
    def observed_as(self) -> str:
        """The default ``component.variable`` the results record (railrough's own component names)."""
        return f"{INSTANCES[self.observed_at or self.producer]}.{self.name}"

    @property
    def per_block(self) -> bool:
        """A quantity the vehicle supplies per block (a timetable column, a mix key)."""
        return bool(self.declaration)

    def describe(self, index: tuple[int, ...] = ()) -> str:
        """The description of one element (``index`` 0-based, in the order of the shape)."""
        keys = SHAPES[self.shape]
        return self.description.format(**{k: i + 1 for k, i in zip(keys, index)})

    def elements(self, counts: dict[str, int]) -> list[str]:
        """The scalarised FMI names, for ``counts`` of ``w`` (wheels), ``i`` (points), ``b``, ``n``."""
        return element_names(self.name, self.shape, counts)


def element_names(name: str, shape: str, counts: dict[str, int]) -> list[str]:
    """``name[1]`` ... (1-based, row-major) for a shape of :data:`SHAPES`; ``[name]`` for a scalar."""
    keys = SHAPES[shape]
    if not keys:
        return [name]
    if len(keys) == 1:
        return [f"{name}[{a}]" for a in range(1, counts[keys[0]] + 1)]
    return [f"{name}[{a},{b}]" for a in range(1, counts[keys[0]] + 1) for b in range(1, counts[keys[1]] + 1)]


S = Signal
_BAND = "band {b} of the grid"

SIGNALS: tuple[Signal, ...] = (
    S("roughness", "m", "point", STORE, (TRACK, CONTACT), "rail roughness at x_{i}, mean removed",
      interval=f"[-{MAX_HEIGHT_M!r}, {MAX_HEIGHT_M!r}]", result="roughness"),
    S("wear", "m", "point", CONTACT, (STORE,), "rail wear depth per passage at x_{i}",
      interval=f"[-{MAX_WEAR_M!r}, {MAX_WEAR_M!r}]", result="wear", observed_at=STORE),
    S("wear_relaxation_re", "1", "harmonic", CONTACT, (STORE,),
      "real part of T_{n}: the wear per passage of the contact's own response to harmonic {n} of the profile, "
      "per unit of it (the store integrates it implicitly; 0: explicitly)", interval="[-1, 1]",
      result="wear_relaxation_re", observed_at=STORE),
    S("wear_relaxation_im", "1", "harmonic", CONTACT, (STORE,),
      "imaginary part of T_{n} (see wear_relaxation_re)", interval="[-1, 1]", result="wear_relaxation_im",
      observed_at=STORE),
    S("force", "N", "wheel,point", TRACK, (CONTACT,), "normal force of wheel {w} at x_{i}",
      interval=f"[-{MAX_FORCE_N!r}, {MAX_FORCE_N!r}]", start="wheel.static_load_N"),
    S("speed_m_s", "m/s", "scalar", VEHICLE, (TRACK, CONTACT, WHEELSET), "train speed in the block",
      declaration="operation.speed_m_s", result="speed_m_s", observed_at=TRACK),
    S("static_load_N", "N", "wheel", VEHICLE, (TRACK, CONTACT, WHEELSET), "static load of wheel {w} in the block",
      declaration="wheel.static_load_N", result="static_load_N", observed_at=TRACK),
    S("creepage_long", "1", "wheel", VEHICLE, (CONTACT, WHEELSET), "longitudinal creepage of wheel {w} in the block",
      declaration="contact.creepage_long", result="creepage_long", observed_at=CONTACT),
    S("creepage_long_variation", "1", "wheel,point", VEHICLE, (CONTACT,),
      "longitudinal creepage of wheel {w} at x_{i} less creepage_long[{w}]: the vehicle's creepage along the "
      "passage (0: constant)", interval="[-1, 1]", optional=True),
    S("creepage_gain_re", "1/N", "wheel,harmonic", WHEELSET, (CONTACT,),
      "real part of G_{n} of wheel {w}: the creepage fluctuation of its wheelset's response at harmonic {n} of "
      "the passage, per unit of its tangential force there (0: a rigid wheelset)",
      interval=f"[-{MAX_GAIN_1_N!r}, {MAX_GAIN_1_N!r}]", optional=True),
    S("creepage_gain_im", "1/N", "wheel,harmonic", WHEELSET, (CONTACT,),
      "imaginary part of G_{n} of wheel {w} (see creepage_gain_re)", interval=f"[-{MAX_GAIN_1_N!r}, {MAX_GAIN_1_N!r}]",
      optional=True),
    S("tangential_force", "N", "wheel,point", CONTACT, (), "tangential force on wheel {w} at x_{i} (along the "
      "travel; opposite to the creepage; 0 off the rail)"),
    S("contact_force", "N", "wheel,point", CONTACT, (), "normal force of wheel {w} at x_{i} the contact was "
      "solved with (the track's, clipped at 0)"),
    S("creepage_long_along", "1", "wheel,point", CONTACT, (), "longitudinal creepage of wheel {w} at x_{i} the "
      "contact used: its mean, the vehicle's variation and its wheelset's response"),
    S("shortest_wavelength", "m", "scalar", CONTACT, (STORE,), "the shortest wavelength the contact's wear holds "
      "(0: every one of the grid; fastsim: its patch length); the store's bands reaching below it are NaN",
      interval="[0, 1]", result="shortest_wavelength", observed_at=STORE, optional=True),
    S("loop_evaluations", "1", "scalar", CONTACT, (), "contact evaluations of the wheelsets' loops in the block "
      "(one per wheel without a loop)", result="loop_evaluations"),
    S("creepage_lat", "1", "wheel", VEHICLE, (CONTACT,), "lateral creepage of wheel {w} in the block",
      declaration="contact.creepage_lat", result="creepage_lat", observed_at=CONTACT),
    S("spin", "1/m", "wheel", VEHICLE, (CONTACT,), "spin creepage of wheel {w} in the block",
      declaration="contact.spin_1_m", result="spin", observed_at=CONTACT),
    S("rms", "m", "scalar", STORE, (), "rms roughness", result="rms"),
    S("passages", "1", "scalar", STORE, (), "vehicle passages so far (the FMI time)"),
    S("band_level", "dB", "band", STORE, (), "one-third-octave band level re 1 um, " + _BAND,
      result="band_level"),
    S("spectrum_level", "dB", "harmonic", STORE, (), "level 20 lg(|r_n|/1 um) of harmonic {n} (NaN: r_n = 0)",
      result="spectrum_level"),
    S("band_centre", "1/m", "band", STORE, (), "centre wavenumber of " + _BAND, result="band_centre",
      kind="calculated"),
    S("band_wavelength", "m", "band", STORE, (), "nominal wavelength (EN 15610) of " + _BAND,
      result="band_wavelength", kind="calculated"),
    S("band_limit", "dB", "band", STORE, (), "ISO 3095 limit in " + _BAND + " (NaN: none)", result="band_limit",
      kind="calculated"),
    S("wavenumber", "1/m", "harmonic", STORE, (), "wavenumber n / L of harmonic {n} (cycles per metre)",
      result="wavenumber", kind="calculated"),
    S("period", "m", "scalar", STORE, (), "the period of the profile: the sleeper spacing L, or the length of a "
      "cell of several bays (cell.bays)", result="period", kind="calculated"),
    S("support_x", "m", "bay", TRACK, (), "position of the support at the start of bay {s} of the track's cell "
      "(x = 0: the first)", result="support_x", kind="calculated"),
    S("bay_length", "m", "bay", TRACK, (), "length of bay {s} of the cell (cell.spacing_sd about sleeper.spacing_m)",
      result="bay_length", kind="calculated"),
    S("pad_factor", "1", "bay", TRACK, (), "factor on the pad stiffness of the support at the start of bay {s} "
      "(cell.pad_factors, cell.pad_sd)", result="pad_factor", kind="calculated"),
    S("ballast_factor", "1", "bay", TRACK, (), "factor on the ballast stiffness under the support at the start of "
      "bay {s} (0: a hanging sleeper)", result="ballast_factor", kind="calculated"),
    S("loss_factor", "1", "bay", TRACK, (), "factor on the pad's and the ballast's loss factors of the support at "
      "the start of bay {s}", result="loss_factor", kind="calculated"),
    S("loss_of_contact", "1", "scalar", TRACK, (), "a wheel loses contact somewhere in the block",
      result="loss_of_contact", kind="boolean"),
    S("wear_mean", "m", "scalar", CONTACT, (), "mean wear depth per passage"),
    S("wear_max", "m", "scalar", CONTACT, (), "largest wear depth per passage"),
    S("saturated", "1", "scalar", CONTACT, (), "a wheel's creepage reaches saturation somewhere (the patch slides)",
      result="saturated", kind="boolean"),
)

_BY_NAME = {s.name: s for s in SIGNALS}


def by_name(name: str) -> Signal:
    """The signal of an FMI base name (KeyError if undeclared)."""
    return _BY_NAME[name]


def vehicle_signals() -> list[Signal]:
    """The vehicle's per-block quantities, in table order."""
    return [s for s in SIGNALS if s.per_block]


def inputs_of(model: str) -> list[Signal]:
    return [s for s in SIGNALS if model in s.consumers]


def outputs_of(model: str) -> list[Signal]:
    return [s for s in SIGNALS if s.producer == model and s.kind in ("real", "boolean")]


def observed() -> list[Signal]:
    """The signals the results record by default, in table order."""
    return [s for s in SIGNALS if s.result]


def check_names(names: Iterable[str]) -> list[str]:
    """Names among ``names`` that no signal declares (for messages)."""
    return [n for n in names if n.partition("[")[0] not in _BY_NAME]
