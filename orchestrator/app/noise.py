"""The noise quantities of a run's results: wheel, combined and effective roughness, contact filter, frequency.

Computed from the recorded roles (the band levels, the speed and the static
loads of each block) and the run's ``[run.noise]`` settings
(:mod:`railrough.components.noise`, :mod:`railrough.components.contact.filter`),
per block and band:

- ``band_wheel_level`` (band): the wheel roughness (``run.noise.wheel_roughness``);
- ``band_combined_level``: rail and wheel, energy sum;
- ``band_contact_filter``: the contact filter (``run.noise.contact_filter``) of the block's contact, the
  wheels' mean static load on the scenario's wheel radius and rail head;
- ``band_effective_level``: combined plus filter;
- ``band_frequency``: ``f = c / lambda`` at the block's speed.

The block's vehicle is the recorded speed and the wheels' mean static load; the initial state (block 0),
which records none, takes the scenario's (``operation.speed_m_s``, ``wheel.static_load_N``).

NaN where undefined: a band the grid does not resolve, a band the wheel
spectrum does not cover, no roughness at all (a smooth rail without wheel
roughness); no value is a sentinel.  In ``summary.csv`` the columns are named
like the band levels: ``Lcombined_40cm_dB``, ``Leffective_40cm_dB``,
``A_40cm_dB`` (the filter), ``f_40cm_Hz``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from railrough.components import noise
from railrough.components.config import parameter_table as table
from railrough.components.config.parameter_table import PHYSICS_SECTIONS, default_document
from railrough.components.config.parameters import merge, parameters_from_document
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.filter import contact_filter
from railrough.components.roughness import band_of_harmonics

__all__ = ["NoiseBands", "noise_bands", "csv_columns", "VARIABLES", "settings_of", "filter_for"]

#: netCDF variable -> (unit, long name, per block).
VARIABLES = {
    "band_wheel_level": ("dB", "wheel roughness level re 1 um (run.noise.wheel_roughness; NaN: none in the band)",
                         False),
    "band_combined_level": ("dB", "combined roughness level re 1 um: rail and wheel, energy sum (NaN: band not "
                            "resolved, no wheel level, or no roughness)", True),
    "band_contact_filter": ("dB", "contact filter of the block's contact (run.noise.contact_filter)", True),
    "band_effective_level": ("dB", "effective roughness level re 1 um: combined level plus contact filter", True),
    "band_frequency": ("Hz", "frequency the band centre wavelength excites at the block's speed, f = c / lambda",
                       True),
}
#: summary.csv column prefix and suffix of each per-block variable.
CSV_COLUMNS = {"band_combined_level": ("Lcombined_", "_dB"), "band_effective_level": ("Leffective_", "_dB"),
               "band_contact_filter": ("A_", "_dB"), "band_frequency": ("f_", "_Hz")}


@dataclass(frozen=True)
class NoiseBands:
    """The noise quantities of the blocks of a run (module notes): arrays (blocks, bands), the wheel's (bands,)."""

    wheel: np.ndarray
    combined: np.ndarray
    contact_filter: np.ndarray
    effective: np.ndarray
    frequency: np.ndarray
    wheel_source: str
    method: str

    def variable(self, name: str) -> np.ndarray:
        return {"band_wheel_level": self.wheel, "band_combined_level": self.combined,
                "band_contact_filter": self.contact_filter, "band_effective_level": self.effective,
                "band_frequency": self.frequency}[name]


def settings_of(settings: dict[str, Any]) -> dict[str, Any]:
    """The run's ``[run.noise]`` settings (the defaults for results without them)."""
    noise = dict(table.default_run()["noise"])
    noise.update(((settings.get("run") or {}).get("noise") or {}))
    return noise


def _physics(settings: dict[str, Any]):
    """The scenario's parameter set (the defaults where the results hold no scenario)."""
    given = settings.get("scenario") or {}
    return parameters_from_document(merge(default_document(), {s: v for s, v in given.items()
                                                               if s in PHYSICS_SECTIONS}))


@functools.lru_cache(maxsize=64)
def filter_for(method: str, bands: tuple[int, ...], load_N: float, wheel_radius: float, transverse_radius: float,
               e_star: float, width: float, strips: int) -> np.ndarray:
    """The contact filter [dB] per band of one contact (kept per contact: a run has few loads)."""
    out = contact_filter(method, list(bands), load_N, wheel_radius, transverse_radius, e_star, width, strips).level_dB
    out.flags.writeable = False
    return out


def _resolved(bands: np.ndarray, points: int, period: float) -> np.ndarray:
    """Which bands hold a harmonic ``n = 1 .. N/2`` of the grid."""
    have = set(band_of_harmonics(np.arange(1, points // 2 + 1), period).tolist())
    return np.array([int(b) in have for b in bands])


def noise_bands(levels: np.ndarray, centres: np.ndarray, speed: np.ndarray | None, loads: np.ndarray | None,
                settings: dict[str, Any], points: int, period: float) -> NoiseBands:
    """The noise quantities of ``levels`` (blocks, bands) of bands with ``centres`` (1/m).

    ``speed`` (blocks,) and ``loads`` (blocks, wheels) as recorded (None: the scenario's), ``settings`` the
    run's (``run.noise``, ``scenario``), ``points`` and ``period`` the grid's.
    """
    cfg = settings_of(settings)
    params = _physics(settings)
    bands = np.rint(10.0 * np.log10(np.asarray(centres, dtype=float))).astype(int)
    levels = np.asarray(levels, dtype=float)
    rows = levels.shape[0]
    if cfg["wheel_roughness"] == "none":
        wheel = np.full(bands.size, -np.inf)
        source = "none"
    else:
        spectrum = noise.wheel_roughness(cfg["wheel_roughness"], cfg.get("wheel_roughness_file") or None)
        wheel, source = noise.levels_for_bands(spectrum, bands), spectrum.source
    resolved = _resolved(bands, points, period)
    with np.errstate(over="ignore"):
        combined = noise.combined_level(levels, wheel, resolved[None, :])
    # the block's vehicle; the scenario's where none is recorded (the initial state, block 0)
    speed = np.full(rows, np.nan) if speed is None else np.asarray(speed, dtype=float)
    speed = np.where(np.isfinite(speed), speed, params.operation.speed_m_s)
    load = (np.full(rows, np.nan) if loads is None else np.asarray(loads, dtype=float).reshape(rows, -1).mean(axis=1))
    load = np.where(np.isfinite(load), load, params.wheel.static_load_N)
    el = elastic_from_params(params)
    flt = np.empty((rows, bands.size))
    for r in range(rows):
        if not (np.isfinite(load[r]) and load[r] > 0.0):
            flt[r] = np.nan
            continue
        flt[r] = filter_for(cfg["contact_filter"], tuple(bands.tolist()), float(load[r]), params.wheel.radius_m,
                            params.contact.transverse_radius_m, el.e_star, params.contact.width_m, int(cfg["strips"]))
    wheel_out = np.where(np.isinf(wheel), np.nan, wheel)
    return NoiseBands(wheel=wheel_out, combined=combined, contact_filter=flt,
                      effective=noise.effective_level(combined, flt),
                      frequency=noise.excited_frequency(speed, bands), wheel_source=source,
                      method=cfg["contact_filter"])


def csv_columns(names: list[str]) -> list[str]:
    """The summary columns of the noise quantities, from the band level columns ``L_40cm_dB`` ...."""
    out = []
    for var, (prefix, suffix) in CSV_COLUMNS.items():
        out += [prefix + n.removeprefix("L_").removesuffix("_dB") + suffix for n in names]
    return out


def for_rows(log, rows, constants: dict[str, np.ndarray], settings: dict[str, Any]) -> NoiseBands | None:
    """The noise quantities of the record ``rows`` of ``log``; None if the log holds no band levels on a grid."""
    if "band_level" not in log.fields or "roughness" not in log.fields or "period" not in constants:
        return None
    centres = constants.get("band_centre")
    if centres is None or len(centres) != log.fields["band_level"]:
        return None
    speed = log.field(rows, "speed_m_s")[:, 0] if "speed_m_s" in log.fields else None
    loads = log.field(rows, "static_load_N") if "static_load_N" in log.fields else None
    return noise_bands(log.field(rows, "band_level"), centres, speed, loads, settings, log.fields["roughness"],
                       float(np.asarray(constants["period"]).ravel()[0]))


def create_variables(ds, log, constants: dict[str, np.ndarray], settings: dict[str, Any], define) -> dict[str, Any]:
    """The noise variables of ``results.nc`` (:data:`VARIABLES`; the wheel's written now), or {} without bands;
    ``define(ds, name, dims, units, long_name)`` makes a variable with its attributes (``results.define``)."""
    first = for_rows(log, log.rows(0, 1), constants, settings) if log.count else None
    if first is None:
        return {}
    out = {}
    for name, (unit, long_name, per_block) in VARIABLES.items():
        var = define(ds, name, ("block", "band") if per_block else ("band",), unit, long_name)
        if per_block:
            out[name] = var
        else:
            var[:] = first.wheel
            var.source = first.wheel_source
    out["band_contact_filter"].method = first.method
    return out


def write_rows(variables: dict[str, Any], log, rows, constants, settings, where: slice) -> None:
    """Write the noise variables of the record ``rows`` at ``where``."""
    if not variables:
        return
    bands = for_rows(log, rows, constants, settings)
    for name, var in variables.items():
        var[where] = bands.variable(name)


def csv_values(log, rows, constants, settings) -> np.ndarray:
    """The summary's noise columns of the record ``rows`` (rows, 4 x bands); no columns without bands."""
    bands = for_rows(log, rows, constants, settings) if len(rows) else None
    if bands is None:
        return np.zeros((len(rows), 0))
    return np.hstack([bands.variable(name) for name in CSV_COLUMNS])


def draw(ax, log, constants, settings, x: np.ndarray) -> None:
    """The last block's combined and effective roughness on the band-level axes ``ax`` (wavelengths ``x``)."""
    last = log.rows(log.count - 1, log.count)
    bands = for_rows(log, last, constants, settings)
    if bands is None:
        return
    wheel = settings_of(settings)["wheel_roughness"]
    if wheel != "none":
        ax.plot(x, bands.wheel, "v:", color="tab:brown", mfc="none", label=f"wheel ({wheel.replace('_', ' ')})")
        ax.plot(x, bands.combined[0], "s--", color="tab:blue", mfc="none", label="combined (rail + wheel)")
    ax.plot(x, bands.effective[0], "^-.", color="tab:red", mfc="none",
            label=f"effective (combined + contact filter, {bands.method})")
