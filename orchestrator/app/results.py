"""Results of a run: netCDF, a CSV summary per block, PNG plots and a one-page report, from the recorder's log.

``results.nc`` has the dimensions ``block`` (0 = the initial state, then one
per block), ``x`` (grid positions ``x_i = i L / N``), ``band`` (one-third-octave
bands), ``harmonic`` and ``wheel``; a variable for each observed role (the
profile ``roughness``, ``wear``, ``rms``, ``band_level``, ``spectrum_level``,
``loss_of_contact``, ``speed_m_s``, ``creepage_long``), each with its unit;
every parameter of every component as the attribute
``<component>.<parameter>``, the run settings as the JSON attribute
``run_settings`` and the version as ``railrough_version``.

Bands: the dimension coordinate ``band`` is the centre wavenumber
``10^(j/10)`` (cycles per metre); ``wavelength_cm`` (a coordinate of every band
variable) is the band's nominal wavelength, its name in EN 15610 and ISO 3095
(40, 31.5, ... cm).  ``band_limit`` is the ISO 3095 limit and
``band_exceedance`` (block, band) the band level minus the limit.  A level is
NaN where it is not a number (a band holding no harmonic of the grid, a
harmonic or band without roughness), a limit where ISO 3095 gives none, an
exceedance where either is NaN; no value is a sentinel.

FMI time, and so ``passages``, counts vehicle passages: every wheel of the
vehicle over the bay once (the wear of a step is that of all wheels); for
railrough's system ``wheel_passages`` records the passages times the wheels.

``summary.csv`` has one row per block: the scalars, ``max_exceedance_dB`` (the
largest band exceedance) and ``max_exceedance_band_cm`` (its band), then one
column per band named by its nominal wavelength, ``L_40cm_dB``,
``L_31.5cm_dB``, ... (``L_band<b>_dB``, b = 1, 2, ... if the system records
no nominal wavelengths).  A missing value is an empty field (spreadsheets show
an empty cell; pandas reads NaN).

``report.png`` is one A4 landscape page of four panels: the final profile,
its harmonic spectrum, its band levels against the ISO 3095 limit and the rms
roughness against the passages (:func:`report_figure`).  ``profiles.png`` shows
the profile after up to 12 blocks, ``spectra.png`` the final spectrum and the
band levels of three blocks.

The log is read and written in chunks of blocks, so memory does not grow with
the run; the files are written to a temporary name and renamed.
"""

from __future__ import annotations

import csv
import json
import os
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.config import signal_table as signals

from ..cosim.observers import MASTER_FIELDS
from ..cosim.records import RecordLog
from . import noise
from .style import EARLIER, LIMIT, PAGE, SINGLE, WIDE, pyplot, save_png, wavelength_axis

__all__ = ["write_results", "final_figures", "write_netcdf", "define", "COORDINATES", "write_csv", "write_plots", "write_report", "report_figure",
           "band_wavelengths_cm", "band_columns", "ROLES", "PLOTS"]

#: The master's fields of every record (FMI time counts vehicle passages) -> (field, netCDF variable, unit,
#: long name).
MASTER_VARIABLES = (("time", "passages", "1", "vehicle passages so far (every wheel of the vehicle once each)"),
                    ("step_size", "block_size", "1", "vehicle passages in the block"),
                    ("max_change", "max_change", "m", "largest change of the monitored variables in the block"))
#: The dimension of each shape of the signal table (scalars have none).
_DIMS = {"scalar": None, "point": "x", "band": "band", "harmonic": "harmonic", "wheel": "wheel"}

#: Observed role -> (netCDF variable, second dimension or None, unit, long name): the recorded signals of the
#: signal table (:func:`railrough.components.config.signal_table.observed`), the role named as the signal's result.
ROLES = {s.result: (s.result, _DIMS[s.shape], s.unit, s.describe(()) if s.shape == "scalar" else
                    s.description.replace("{w}", "w").replace("{i}", "i").replace("{n}", "n").replace("{b}", "b"))
         for s in signals.observed() if s.kind in ("real", "boolean")}
_BOOLEAN = {s.result for s in signals.observed() if s.kind == "boolean"}
#: The PNG files of a run.
PLOTS = ("report.png", "profiles.png", "spectra.png")
CHUNK = 2048


def _attr(value: Any) -> Any:
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, bytes):
        return value.decode()
    return value


def band_wavelengths_cm(constants: dict[str, np.ndarray], bands: int) -> np.ndarray | None:
    """The bands' nominal wavelengths in cm (from the recorded ``band_wavelength``, m), or None.

    Each value is the float nearest its decimal name (31.5, not 31.499999999999996).
    """
    lam = constants.get("band_wavelength")
    if lam is None or len(lam) != bands:
        return None
    return np.array([float(f"{v * 100.0:.10g}") for v in lam])


def band_columns(constants: dict[str, np.ndarray], bands: int, quantity: str = "L") -> list[str]:
    """The summary column of each band of a quantity (``L``: the band level): ``L_40cm_dB`` ...
    (``L_band<b>_dB`` without nominal wavelengths).  Another band quantity names its columns the same way
    with its own letters (``quantity``)."""
    cm = band_wavelengths_cm(constants, bands)
    if cm is None:
        return [f"{quantity}_band{b}_dB" for b in range(1, bands + 1)]
    return [f"{quantity}_{v:g}cm_dB" for v in cm]


def _coordinates(log: RecordLog, constants: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    coords = {}
    if "roughness" in log.fields:
        n = log.fields["roughness"]
        period = float(constants["period"][0]) if "period" in constants else 1.0
        coords["x"] = np.arange(n) * (period / n)
    if "band_level" in log.fields:
        coords["band"] = constants.get("band_centre", np.arange(log.fields["band_level"], dtype=float))
    if "spectrum_level" in log.fields:
        coords["harmonic"] = constants.get("wavenumber", np.arange(1, log.fields["spectrum_level"] + 1.0))
    wheels = [log.fields[role] for role, (_, dim, _, _) in ROLES.items() if dim == "wheel" and role in log.fields]
    if wheels:
        coords["wheel"] = np.arange(1, wheels[0] + 1)
    return coords


def _other_roles(log: RecordLog) -> list[str]:
    """The recorded roles that are neither the master's fields nor railrough's results (:data:`ROLES`)."""
    return [role for role in log.fields if role not in MASTER_FIELDS and role not in ROLES]


def _block_numbers(log: RecordLog, rows: np.ndarray, start: int) -> np.ndarray:
    """The block number of each of ``rows`` (read from ``start``): recorded, or their place in a log without."""
    if "block" in log.fields:
        return log.field(rows, "block")[:, 0].astype(np.int64)
    return np.arange(start, start + len(rows))


class _WithLast:
    """A record log and one row after its last (the state a stopped run reached, when the log's budget did
    not keep it): what the results of an interrupted or failed run end with.  The log itself stays as a
    resumed run continues it."""

    def __init__(self, log: RecordLog, row: np.ndarray):
        self._log, self._row = log, np.asarray(row, dtype=float)[None, :]
        self.fields, self.offsets, self.width = log.fields, log.offsets, log.width

    @property
    def count(self) -> int:
        return self._log.count + 1

    def rows(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        n = self._log.count
        stop = self.count if stop is None else min(stop, self.count)
        if stop <= start:
            return np.zeros((0, self.width))
        head = self._log.rows(start, min(stop, n))
        return np.vstack([head, self._row]) if stop == n + 1 else head

    def field(self, rows: np.ndarray, name: str) -> np.ndarray:
        return rows[:, self.offsets[name]]


def _wheels(log: RecordLog, settings: dict[str, Any]) -> int | None:
    """The wheels of the vehicle: the structure's, else the width of a recorded per-wheel role."""
    wheels = (settings.get("structure") or {}).get("wheels")
    if wheels:
        return int(wheels)
    widths = [log.fields[role] for role, (_, dim, _, _) in ROLES.items() if dim == "wheel" and role in log.fields]
    return widths[0] if widths else None


def _limit(log: RecordLog, constants: dict[str, np.ndarray]) -> np.ndarray | None:
    if "band_level" not in log.fields or "band_limit" not in constants:
        return None
    lim = np.asarray(constants["band_limit"], dtype=float)
    return lim if lim.size == log.fields["band_level"] else None


def _max_exceedance(exceedance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row: the largest exceedance and the index of its band (NaN, -1 where no band has one)."""
    rows = exceedance.shape[0]
    if exceedance.shape[1] == 0:
        return np.full(rows, np.nan), np.full(rows, -1)
    known = ~np.isnan(exceedance)
    k = np.argmax(np.where(known, exceedance, -np.inf), axis=1)
    some = known.any(axis=1)
    value = np.where(some, exceedance[np.arange(rows), k], np.nan)
    return value, np.where(some, k, -1)


def final_figures(log: RecordLog, constants: dict[str, np.ndarray], last: np.ndarray | None = None) -> dict[str, float]:
    """The last record's ``rms_m`` and its worst band, ``max_exceedance_dB`` (level minus the ISO 3095 limit)
    at ``max_exceedance_band_cm``; NaN where the run records none.  ``last``: a row after the log's last."""
    if last is not None:
        log = _WithLast(log, last)
    out = {"rms_m": np.nan, "max_exceedance_dB": np.nan, "max_exceedance_band_cm": np.nan}
    if not log.count:
        return out
    last = log.rows(log.count - 1, log.count)
    if "rms" in log.fields:
        out["rms_m"] = float(log.field(last, "rms")[0, 0])
    limit = _limit(log, constants)
    if limit is not None:
        worst, where = _max_exceedance(log.field(last, "band_level") - limit)
        cm = band_wavelengths_cm(constants, limit.size)
        if where[0] >= 0:
            out["max_exceedance_dB"] = float(worst[0])
            out["max_exceedance_band_cm"] = float(cm[where[0]]) if cm is not None else np.nan
    return out


#: The coordinates of results.nc: dimension -> (units, long name).  One wavenumber convention: cycles per
#: metre (1/m, the inverse wavelength), as the standards name the bands; the harmonic n of the bay is n / L.
COORDINATES = {"x": ("m", "position in the period, x_i = i L / N (L: the sleeper bay, or a cell of several bays)"),
               "band": ("1/m", "band centre wavenumber 10^(j/10), cycles per metre (1 / wavelength)"),
               "harmonic": ("1/m", "wavenumber n / L of the harmonic n, cycles per metre (1 / wavelength)"),
               "wheel": ("1", "wheel number")}


def define(ds, name: str, dims: tuple[str, ...], units: str, long_name: str, dtype: str = "f8"):
    """A variable of results.nc with its CF attributes: ``units`` and ``long_name`` always, and a variable
    along ``band`` names ``wavelength_cm`` as its coordinate (the bands by their names).  Every variable is
    defined so; a new quantity (a band level of another roughness, ...) is one call, then its values."""
    var = ds.createVariable(name, dtype, dims)
    var.units, var.long_name = units, long_name
    if "band" in dims and name != "wavelength_cm" and "wavelength_cm" in ds.variables:
        var.coordinates = "wavelength_cm"
    return var


def write_netcdf(path: Path, log: RecordLog, constants: dict[str, np.ndarray], parameters: dict[str, Any],
                 settings: dict[str, Any]) -> Path:
    """``results.nc`` from the record log (module notes)."""
    # xarray/netCDF4, loaded when results are read or written
    import netCDF4

    path = Path(path)
    tmp = path.with_suffix(".nc.tmp")
    coords = _coordinates(log, constants)
    count = log.count
    limit = _limit(log, constants)
    wavelength = band_wavelengths_cm(constants, len(coords["band"])) if "band" in coords else None
    with netCDF4.Dataset(tmp, "w", format="NETCDF4") as ds:
        ds.createDimension("block", count)
        for dim, values in coords.items():
            ds.createDimension(dim, len(values))
        block = define(ds, "block", ("block",), "1", "block number (0: the initial state)", "i8")
        for dim, values in coords.items():
            define(ds, dim, (dim,), *COORDINATES[dim], "f8" if dim != "wheel" else "i8")[:] = values
        if wavelength is not None:
            define(ds, "wavelength_cm", ("band",), "cm",
                   "nominal wavelength of the band (EN 15610, ISO 3095), its name")[:] = wavelength
        if limit is not None:
            define(ds, "band_limit", ("band",), "dB", "ISO 3095 limit re 1 um (NaN: none)")[:] = limit
        out = {}
        for field, name, unit, long_name in MASTER_VARIABLES:
            out[field] = define(ds, name, ("block",), unit, long_name)
        for role, (name, dim, unit, long_name) in ROLES.items():
            if role in log.fields:
                dims = ("block",) if dim is None else ("block", dim)
                out[role] = define(ds, name, dims, unit, long_name, "i1" if role in _BOOLEAN else "f8")
        for role in _other_roles(log):
            width = log.fields[role]
            dims = ("block",)
            if width > 1:
                ds.createDimension(f"{role}_index", width)
                dims = ("block", f"{role}_index")
            unit = settings.get("units", {}).get(role)
            out[role] = define(ds, role, dims, unit or "1", f"{settings.get('sources', {}).get(role, role)} "
                               f"(recorded as it is{'' if unit else '; its FMU declares no unit'})")
        wheels = _wheels(log, settings)
        if wheels:
            out["wheel_passages"] = define(ds, "wheel_passages", ("block",), "1",
                                           f"wheel passages so far: vehicle passages x {wheels} wheels")
        if "wear" in log.fields:
            out["wear_mean"] = define(ds, "wear_mean", ("block",), "m", "mean wear depth per passage")
        if limit is not None:
            out["band_exceedance"] = define(ds, "band_exceedance", ("block", "band"), "dB",
                                            "band level minus the ISO 3095 limit (NaN: no level or no limit in the "
                                            "band)")
        noise_variables = noise.create_variables(ds, log, constants, settings, define)
        _cell_variables(ds, constants)
        for start in range(0, count, CHUNK):
            rows = log.rows(start, start + CHUNK)
            sl = slice(start, start + len(rows))
            block[sl] = _block_numbers(log, rows, start)
            for key, var in out.items():
                if key == "wear_mean":
                    var[sl] = log.field(rows, "wear").mean(axis=1)
                    continue
                if key == "wheel_passages":
                    var[sl] = log.field(rows, "time")[:, 0] * wheels
                    continue
                if key == "band_exceedance":
                    var[sl] = log.field(rows, "band_level") - limit
                    continue
                values = log.field(rows, key)
                var[sl] = values[:, 0] if var.ndim == 1 else values
            noise.write_rows(noise_variables, log, rows, constants, settings, sl)
        ds.setncatts({"title": "railrough roughness growth", "railrough_version": settings.get("railrough", ""),
                      "time_unit": "FMI time counts vehicle passages: every wheel of the vehicle over the bay "
                                   "once (wheel_passages: times the wheels)",
                      "run_settings": json.dumps(settings, sort_keys=True, default=str),
                      **{k: _attr(v) for k, v in parameters.items()}})
    os.replace(tmp, path)
    return path


def _field(value: float) -> str:
    """A CSV field: the shortest exact decimal, empty for NaN."""
    return "" if np.isnan(value) else repr(float(value))


def write_csv(path: Path, log: RecordLog, constants: dict[str, np.ndarray], wheels: int | None = None,
              settings: dict[str, Any] | None = None) -> Path:
    """``summary.csv``: one row per block (module notes); ``wheels`` gives the column ``wheel_passages``,
    ``settings`` (the run's) the noise columns (:mod:`.noise`)."""
    path = Path(path)
    bands = log.fields.get("band_level", 0)
    names = band_columns(constants, bands)
    cm = band_wavelengths_cm(constants, bands)
    limit = _limit(log, constants)
    extra = noise.csv_columns(names) if noise.csv_values(log, log.rows(0, 1), constants, settings or {}).size else []
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["block", "passages"] + (["wheel_passages"] if wheels else [])
                   + ["block_size", "rms_m", "max_abs_roughness_m", "max_change_m", "wear_mean_m", "loss_of_contact",
                      "speed_m_s", "max_exceedance_dB", "max_exceedance_band_cm"] + names + extra)
        for start in range(0, log.count, CHUNK):
            rows = log.rows(start, start + CHUNK)

            def col(role, reduce=None):
                if role not in log.fields:
                    return np.full(len(rows), np.nan)
                values = log.field(rows, role)
                return reduce(values) if reduce else values[:, 0]

            rms = col("rms")
            peak = col("roughness", lambda v: np.max(np.abs(v), axis=1))
            wear = col("wear", lambda v: v.mean(axis=1))
            loss = col("loss_of_contact")
            speed = col("speed_m_s")
            levels = log.field(rows, "band_level") if bands else np.zeros((len(rows), 0))
            worst, where = _max_exceedance(levels - limit) if limit is not None else \
                (np.full(len(rows), np.nan), np.full(len(rows), -1))
            blocks = _block_numbers(log, rows, start)
            noise_values = noise.csv_values(log, rows, constants, settings or {}) if extra else np.zeros((len(rows), 0))
            for k in range(len(rows)):
                worst_cm = "" if where[k] < 0 or cm is None else f"{cm[where[k]]:g}"
                w.writerow([int(blocks[k]), _field(rows[k, 0])] + ([_field(rows[k, 0] * wheels)] if wheels else [])
                           + [_field(rows[k, 1]), _field(rms[k]), _field(peak[k]),
                            _field(rows[k, 2]), _field(wear[k]), "" if np.isnan(loss[k]) else int(loss[k]),
                            _field(speed[k]), _field(worst[k]), worst_cm]
                           + [_field(v) for v in levels[k]] + [_field(v) for v in noise_values[k]])
    os.replace(tmp, path)
    return path


def _band_x(log: RecordLog, constants: dict[str, np.ndarray]) -> np.ndarray:
    """The bands' wavelengths for a plot axis [cm]: nominal, or the exact centre wavelength."""
    cm = band_wavelengths_cm(constants, log.fields["band_level"])
    return cm if cm is not None else 100.0 / _coordinates(log, constants)["band"]


def write_plots(directory: Path, log: RecordLog, constants: dict[str, np.ndarray],
                settings: dict[str, Any] | None = None) -> list[Path]:
    """``report.png`` (:func:`write_report`), ``profiles.png`` (up to 12 blocks), ``spectra.png`` (the last block)."""
    if "roughness" not in log.fields or log.count < 2:
        return []
    plt = pyplot()
    coords = _coordinates(log, constants)
    count = log.count
    paths = [write_report(Path(directory) / "report.png", log, constants, settings or {})]
    shown = sorted(set(np.linspace(1, count - 1, min(12, count - 1)).round().astype(int)))
    fig, ax = plt.subplots(figsize=SINGLE)
    for k in shown:
        row = log.rows(k, k + 1)
        ax.plot(coords["x"], log.field(row, "roughness")[0] * 1e6, label=f"{row[0, 0]:.0f}")
    ax.set_xlabel(_x_label(settings or {}))
    ax.set_ylabel("roughness (µm), mean removed")
    ax.set_title("Rail profile after blocks of passages")
    ax.legend(title="passages")
    paths.append(save_png(fig, Path(directory) / "profiles.png"))

    if "spectrum_level" in log.fields and "band_level" in log.fields:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=WIDE)
        last = log.rows(count - 1, count)
        x = _band_x(log, constants)
        a1.plot(100.0 / coords["harmonic"], log.field(last, "spectrum_level")[0], ".-")
        wavelength_axis(a1, x, label="wavelength L / n of the harmonic (cm)")
        a1.set_ylabel("level 20 lg(|r_n| / 1 µm) (dB)")
        a1.set_title(f"Harmonic spectrum after {last[0, 0]:,.0f} passages")
        for k in sorted({1, count // 2, count - 1} - {0}):
            row = log.rows(k, k + 1)
            _plot_visible(a2, x, log.field(row, "band_level")[0], "o-", label=f"{row[0, 0]:,.0f} passages")
        limit = _limit(log, constants)
        if limit is not None:
            a2.plot(x, limit, **LIMIT, label="ISO 3095 limit")
        wavelength_axis(a2, x)
        a2.set_ylabel("band level re 1 µm (dB)")
        a2.set_title("One-third-octave band levels")
        _legend(a2)
        paths.append(save_png(fig, Path(directory) / "spectra.png"))
    return paths


def _x_label(settings: dict[str, Any]) -> str:
    """The profile's axis: the sleeper bay, or the cell of several bays (the structure's ``bays``)."""
    bays = int((settings.get("structure") or {}).get("bays", 1))
    return "position x in the sleeper bay (m)" if bays == 1 else f"position x in the cell of {bays} bays (m)"


def _rms_history(log: RecordLog) -> tuple[np.ndarray, np.ndarray]:
    passages, rms = [], []
    for start in range(0, log.count, CHUNK):
        rows = log.rows(start, start + CHUNK)
        passages.append(log.field(rows, "time")[:, 0])
        rms.append(log.field(rows, "rms")[:, 0] if "rms" in log.fields else
                   np.sqrt(np.mean(log.field(rows, "roughness") ** 2, axis=1)))
    return np.concatenate(passages), np.concatenate(rms)


#: Level range shown by the report's spectrum panels [dB]: round-off levels (1e-20 m and below) stay off the axes.
LEVEL_RANGE_DB = 100.0


def _level_view(ax, *levels: np.ndarray) -> None:
    values = np.concatenate([np.ravel(v) for v in levels])
    values = values[np.isfinite(values)]
    if values.size:
        top = float(values.max())
        ax.set_ylim(max(float(values.min()), top - LEVEL_RANGE_DB) - 5.0, top + 5.0)


def _exceedance_text(levels: np.ndarray, limit: np.ndarray | None, cm: np.ndarray) -> str:
    if limit is None:
        return "no ISO 3095 limit recorded"
    worst, where = _max_exceedance((levels - limit)[None, :])
    if where[0] < 0:
        return "no band with both a level and an ISO 3095 limit"
    if worst[0] > 0:
        over = int(np.sum(levels - limit > 0))
        return (f"above the ISO 3095 limit in {over} band{'s' if over > 1 else ''}, "
                f"most by {worst[0]:.1f} dB at {cm[where[0]]:g} cm")
    return f"below the ISO 3095 limit in every band, closest {-worst[0]:.1f} dB under at {cm[where[0]]:g} cm"


def _plot_visible(ax, x, y, fmt: str, **style) -> bool:
    """Plot ``y`` over ``x`` where it has a value; nothing (and no legend entry) where it has none.  True: it
    had none."""
    y = np.asarray(y, dtype=float)
    if not np.any(np.isfinite(y)):
        return True
    ax.plot(x, y, fmt, **style)
    return False


def _legend(ax) -> None:
    """A legend of the lines drawn (none without a line)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend()


def report_figure(log: RecordLog, constants: dict[str, np.ndarray], settings: dict[str, Any]):
    """The one-page report of a run (module notes) as a matplotlib figure of four axes.

    Panels: (a) the final profile over the bay, with the initial one;
    (b) the harmonic spectrum of the final profile, with the initial one;
    (c) the final band levels against the ISO 3095 limit, wavelength decreasing
    to the right, ticked with the nominal wavelengths, with the initial levels;
    (d) the rms roughness after each block against the passages.
    """
    plt = pyplot()
    coords = _coordinates(log, constants)
    count = log.count
    first, last = log.rows(0, 1), log.rows(count - 1, count)
    passages = float(last[0, 0])
    fig, axes = plt.subplots(2, 2, figsize=PAGE)
    (a_profile, a_spectrum), (a_bands, a_rms) = axes

    a_profile.plot(coords["x"], log.field(first, "roughness")[0] * 1e6, **EARLIER, label="initial")
    a_profile.plot(coords["x"], log.field(last, "roughness")[0] * 1e6, color="k",
                   label=f"after {passages:,.0f} passages")
    a_profile.set_xlim(coords["x"][0], coords["x"][-1] + (coords["x"][1] - coords["x"][0]))
    a_profile.set_xlabel(_x_label(settings))
    a_profile.set_ylabel("roughness (µm), mean removed")
    a_profile.set_title("(a) Rail profile")
    a_profile.legend()

    bands_cm = _band_x(log, constants) if "band_level" in log.fields else None
    if "spectrum_level" in log.fields:
        # (b) and (c) share one axis: wavelength decreasing to the right, ticked at the bands' nominal wavelengths.
        lam = 100.0 / coords["harmonic"]
        initial, final = log.field(first, "spectrum_level")[0], log.field(last, "spectrum_level")[0]
        none = _plot_visible(a_spectrum, lam, initial, ".", label="initial", **EARLIER)
        _plot_visible(a_spectrum, lam, final, ".-", color="k", label=f"after {passages:,.0f} passages")
        _level_view(a_spectrum, initial, final)
        wavelength_axis(a_spectrum, bands_cm if bands_cm is not None else lam[::max(1, lam.size // 12)],
                        label="wavelength L / n of the harmonic (cm)")
        _legend(a_spectrum)
        a_spectrum.set_title("(b) Harmonic spectrum" + ("\nthe initial profile has no level: no roughness" if none
                                                        else ""))
    else:
        a_spectrum.set_title("(b) Harmonic spectrum")
    a_spectrum.set_ylabel("level 20 lg(|r_n| / 1 µm) (dB)")

    if bands_cm is not None:
        x = bands_cm
        limit = _limit(log, constants)
        initial, final = log.field(first, "band_level")[0], log.field(last, "band_level")[0]
        none = _plot_visible(a_bands, x, initial, "o-", label="initial", **EARLIER)
        _plot_visible(a_bands, x, final, "o-", color="k", label=f"after {passages:,.0f} passages")
        if limit is not None:
            a_bands.plot(x, limit, **LIMIT, label="ISO 3095 limit")
        noise.draw(a_bands, log, constants, settings, x)
        _level_view(a_bands, initial, final, limit if limit is not None else final)
        wavelength_axis(a_bands, x)
        missing = ", ".join(f"{v:g}" for v in x[np.isnan(final)])
        if missing:
            a_bands.set_xlabel(f"{a_bands.get_xlabel()}\nno level (no harmonic of the grid, or no roughness): "
                               f"{missing} cm" + ("; the initial profile has none" if none else ""))
        a_bands.set_title(f"(c) Band levels against the ISO 3095 limit\n{_exceedance_text(final, limit, x)}")
        _legend(a_bands)
    a_bands.set_ylabel("band level re 1 µm (dB)")

    n, rms = _rms_history(log)
    a_rms.plot(n, rms * 1e6, ".-", color="k")
    if np.any(np.isfinite(rms)):
        a_rms.set_ylim(0.0, 1.08 * float(np.nanmax(rms)) * 1e6 or 1.0)
    a_rms.set_xlabel("passages")
    a_rms.set_ylabel("rms roughness (µm)")
    a_rms.set_title("(d) rms roughness after each block")

    status = settings.get("status", "finished")
    speed = log.field(last, "speed_m_s")[0, 0] if "speed_m_s" in log.fields else np.nan
    blocks = int(_block_numbers(log, last, count - 1)[0])
    title = f"railrough {settings.get('railrough', '')}: {passages:,.0f} passages in {blocks} blocks"
    if np.isfinite(speed):
        title += f", last block at {speed:g} m/s"
    if status != "finished":
        title += "\n" + _subtitle(str(status))
    fig.suptitle(title)
    return fig


#: The characters a line of the report's title holds at its width.
TITLE_WIDTH = 110


def _subtitle(status: str) -> str:
    """A stopped run's status on at most two lines of the title's width: its first line, cut with an ellipsis."""
    lines = textwrap.wrap(status.splitlines()[0] if status else "", TITLE_WIDTH)
    if len(lines) > 2:
        lines = [lines[0], textwrap.shorten(" ".join(lines[1:]), TITLE_WIDTH, placeholder=" ...")]
    return "\n".join(lines)


def write_report(path: Path, log: RecordLog, constants: dict[str, np.ndarray], settings: dict[str, Any]) -> Path:
    """``report.png``: :func:`report_figure` on one A4 landscape page."""
    return save_png(report_figure(log, constants, settings), Path(path))


#: The cell's layout the track FMU gives as calculated parameters (one value per bay): netCDF variable, unit,
#: long name.
CELL_VARIABLES = (
    ("support_x", "m", "position of the support at the start of each bay of the cell (x = 0: the first)"),
    ("bay_length", "m", "length of each bay of the cell (cell.spacing_sd about sleeper.spacing_m)"),
    ("pad_factor", "1", "factor on the pad stiffness of the support at the start of each bay (cell.pad_factors, "
     "cell.pad_sd)"),
    ("ballast_factor", "1", "factor on the ballast stiffness under the support at the start of each bay (0: a "
     "hanging sleeper)"),
    ("loss_factor", "1", "factor on the pad's and the ballast's loss factors of the support at the start of each "
     "bay"))


def _cell_variables(ds, constants: dict[str, np.ndarray]) -> None:
    """The bays and supports of the cell the track ran on (dimension ``bay``), as its FMU gave them; nothing
    for one bay or a track FMU that gives none."""
    layout = {name: np.asarray(constants[name], dtype=float) for name, _, _ in CELL_VARIABLES if name in constants}
    if len(layout) < len(CELL_VARIABLES) or layout["support_x"].size <= 1:
        return
    ds.createDimension("bay", layout["support_x"].size)
    for name, unit, long_name in CELL_VARIABLES:
        define(ds, name, ("bay",), unit, long_name)[:] = layout[name]


def write_results(directory: Path, log: RecordLog, constants: dict[str, np.ndarray], parameters: dict[str, Any],
                  settings: dict[str, Any], plots: bool = True, last: np.ndarray | None = None) -> list[Path]:
    """``results.nc``, ``summary.csv`` and, with ``plots``, the PNGs (:data:`PLOTS`) in ``directory``; ``last``: a
    row after the log's last (the state a stopped run reached, which the log's budget did not keep)."""
    directory = Path(directory)
    if last is not None:
        log = _WithLast(log, last)
    out = [write_netcdf(directory / "results.nc", log, constants, parameters, settings),
           write_csv(directory / "summary.csv", log, constants, _wheels(log, settings), settings)]
    if plots:
        out += write_plots(directory, log, constants, settings)
    return out
