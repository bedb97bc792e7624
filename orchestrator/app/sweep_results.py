"""The results of a sweep: every case's final state in one netCDF, one CSV row per case, one plot.

``sweep.nc``.  Dimensions: for a grid one per swept key, named by the key
(``pad.stiffness_N_m``), its values the coordinate, in the order of the sweep
file; for zipped lists and explicit cases ``case``, with every swept key a
coordinate along it.  Then ``x``, ``harmonic`` and ``band`` as in a run's
``results.nc`` (the union over the cases: a case without a position, harmonic
or band has NaN there).  Variables, each the case's last block: ``roughness``
(x), ``spectrum_level`` (harmonic), ``band_level``, ``band_exceedance``,
``band_combined_level`` and ``band_effective_level`` (band, with the coordinate
``wavelength_cm``; the run's noise quantities, :mod:`.noise`), ``rms``, ``passages``,
``max_exceedance_dB`` (the largest band exceedance) and ``band_limit``
(band); ``case`` (the folder name), ``status`` (``finished`` or ``failed``)
and ``error`` (one line, empty if none) over the case dimensions.  A failed
case is NaN throughout (its folder keeps the blocks it completed).
Attributes: ``railrough_version``, ``sweep`` (the file), ``mode``, ``keys``
(JSON), ``base``, ``backend``, ``failed_cases``.

``sweep.csv``: ``case``, the swept keys, ``status``, ``passages``, ``rms_m``,
``max_exceedance_dB``, ``max_exceedance_band_cm``, ``L_63cm_dB`` ... (one
column per band, by nominal wavelength), ``Lcombined_63cm_dB`` ... and
``Leffective_63cm_dB`` ... (the combined and effective roughness), ``error``;
a NaN is an empty field.

``sweep.png``: the plot quantity (``rms``, ``max_exceedance``,
``band_level@31.5cm``, ``band_exceedance@31.5cm``) against the swept key
``x``, one line for each combination of the other keys; failed cases are
named under the axes.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

import railrough
from railrough.components.config import parameter_table as table

from .style import LIMIT, SINGLE, pyplot, save_png

__all__ = ["combine", "final_state", "write_results", "quantity_values", "sweep_figure", "key_scale", "value_text", "VARIABLES"]

#: Per-case variables taken from the last block of each case's results.nc.
VARIABLES = ("roughness", "spectrum_level", "band_level", "band_exceedance", "rms", "passages",
             "band_combined_level", "band_effective_level")
#: The noise band variables in sweep.csv: variable -> column prefix (``Leffective_40cm_dB``).
NOISE_COLUMNS = {"band_combined_level": "Lcombined_", "band_effective_level": "Leffective_"}
_AXES = ("x", "harmonic", "band")


def _coordinate(values: Sequence[Any]) -> np.ndarray:
    """Key values as a netCDF coordinate: booleans, integers, reals or strings; anything else as JSON."""
    if all(isinstance(v, bool) for v in values):
        return np.array(values, dtype=bool)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int64)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=float)
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=object)
    return np.array([json.dumps(v) for v in values], dtype=object)


#: The attributes of the coordinate ``case``.
CASE_ATTRIBUTES = {"long_name": "the case's run folder (case_000, ...)"}


def _attributes(present: Sequence, name: str) -> dict[str, str]:
    """The CF attributes (units, long_name) of a coordinate as the cases' results give them."""
    for ds in present:
        if name in ds.coords:
            return {k: v for k, v in ds[name].attrs.items() if k in ("units", "long_name")}
    return {}


def _key_attributes(key: str) -> dict[str, str]:
    """The CF attributes of a swept key's coordinate: its unit and meaning from the parameter table."""
    try:
        d = table.by_key(key)
    except KeyError:
        return {"long_name": f"{key} (the swept value)"}
    attrs = {"long_name": f"{d.description} ({key})"}
    if d.kind in ("real", "integer", "reals"):
        attrs["units"] = d.unit
    return attrs


def _max_exceedance(exceedance: np.ndarray, cm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Along the last axis: the largest exceedance and its band's wavelength (NaN where there is none)."""
    known = np.isfinite(exceedance)
    some = known.any(axis=-1)
    k = np.argmax(np.where(known, exceedance, -np.inf), axis=-1)
    value = np.take_along_axis(exceedance, k[..., None], axis=-1)[..., 0] if exceedance.shape[-1] else k * np.nan
    band = cm[k] if cm.size else k * np.nan
    return np.where(some, value, np.nan), np.where(some, band, np.nan)


def final_state(directory: Path):
    """The last block of a case's results (an xarray Dataset, loaded), or None without readable results: what
    :func:`combine` takes of a finished case (a report's ``final``)."""
    # xarray/netCDF4, loaded when results are read or written
    import xarray as xr

    path = Path(directory) / "results.nc"
    if not path.is_file():
        return None
    try:
        with xr.open_dataset(path) as ds:
            keep = [v for v in VARIABLES + ("band_limit",) if v in ds.variables]
            return ds[keep].isel(block=-1).load()
    except (OSError, ValueError, KeyError):
        return None


def combine(sweep, plans: Sequence, reports: Mapping[str, Mapping[str, Any]]):
    """The combined dataset of a sweep (module notes) from the cases' folders and their reports (a report's
    ``final``, :func:`final_state` read as the case finished, is taken instead of reading its folder again)."""
    # xarray/netCDF4, loaded when results are read or written
    import xarray as xr

    shape = sweep.shape
    case_dims = list(sweep.keys) if sweep.mode == "grid" else ["case"]
    status = {p.name: reports.get(p.name, {}).get("status", "failed") for p in plans}
    errors = {p.name: reports.get(p.name, {}).get("error", "") or "" for p in plans}
    finals = {p.name: (reports[p.name]["final"] if "final" in reports[p.name] else final_state(p.directory))
              if status[p.name] == "finished" else None for p in plans}
    for name, ds in finals.items():
        if ds is None and status[name] == "finished":
            status[name], errors[name] = "failed", "finished, but its results.nc cannot be read"
    present = [ds for ds in finals.values() if ds is not None]
    axes = {d: np.unique(np.concatenate([ds[d].values for ds in present if d in ds.coords]))
            for d in _AXES if any(d in ds.coords for ds in present)}
    cm, limit = {}, {}
    for ds in present:
        if "band" in ds.coords:
            if "wavelength_cm" in ds.coords:
                cm.update(zip(ds["band"].values.tolist(), ds["wavelength_cm"].values.tolist()))
            if "band_limit" in ds:
                limit.update(zip(ds["band"].values.tolist(), ds["band_limit"].values.tolist()))

    data_vars: dict[str, Any] = {}
    for var in VARIABLES:
        holders = [ds for ds in present if var in ds]
        if not holders:
            continue
        dims = [d for d in holders[0][var].dims]
        values = np.full(shape + tuple(len(axes[d]) for d in dims), np.nan)
        for i, p in enumerate(plans):
            ds = finals[p.name]
            if ds is None or var not in ds:
                continue
            da = ds[var].reindex({d: axes[d] for d in dims}) if dims else ds[var]
            values[np.unravel_index(i, shape)] = da.values
        attrs = {k: v for k, v in holders[0][var].attrs.items() if k in ("units", "long_name")}
        data_vars[var] = (case_dims + dims, values, attrs)

    band_cm = np.array([cm.get(b, np.nan) for b in axes.get("band", [])], dtype=float)
    if "band_exceedance" in data_vars:
        worst, where = _max_exceedance(data_vars["band_exceedance"][1], band_cm)
        data_vars["max_exceedance_dB"] = (case_dims, worst, {"units": "dB", "long_name":
                                          "largest band level above the ISO 3095 limit"})
        data_vars["max_exceedance_band_cm"] = (case_dims, where, {"units": "cm", "long_name":
                                               "nominal wavelength of the band with the largest exceedance"})
    if "band" in axes and limit:
        data_vars["band_limit"] = (["band"], np.array([limit.get(b, np.nan) for b in axes["band"]]),
                                   {"units": "dB", "long_name": "ISO 3095 limit"})
    names = np.array([p.name for p in plans], dtype=object).reshape(shape)
    data_vars["status"] = (case_dims, np.array([status[p.name] for p in plans], dtype=object).reshape(shape),
                           {"long_name": "the case's end: finished or failed"})
    data_vars["error"] = (case_dims, np.array([errors[p.name] for p in plans], dtype=object).reshape(shape),
                          {"long_name": "why the case failed (empty: it finished)"})
    coords: dict[str, Any] = {d: (d, v, _attributes(present, d)) for d, v in axes.items()}
    if "band" in axes:
        coords["wavelength_cm"] = ("band", band_cm, {"units": "cm", "long_name": "nominal wavelength of the band"})
    if sweep.mode == "grid":
        for axis, key in enumerate(sweep.keys):
            along = [np.ravel_multi_index(tuple(j if a == axis else 0 for a in range(len(shape))), shape)
                     for j in range(shape[axis])]
            coords[key] = (key, _coordinate([plans[i].coords[key] for i in along]), _key_attributes(key))
        coords["case"] = (case_dims, names, CASE_ATTRIBUTES)
    else:
        coords["case"] = ("case", names.ravel(), CASE_ATTRIBUTES)
        coords.update({k: ("case", _coordinate([p.coords[k] for p in plans]), _key_attributes(k))
                       for k in sweep.keys})
    attrs = {"railrough_version": railrough.__version__, "sweep": str(sweep.source.resolve()),
             "mode": sweep.mode, "keys": json.dumps(list(sweep.keys)), "base": sweep.base_name,
             "backend": sweep.backend, "failed_cases": int(sum(s != "finished" for s in status.values()))}
    return xr.Dataset(data_vars, coords, attrs)


def _field(value: Any) -> str:
    if isinstance(value, (float, np.floating)):
        return "" if np.isnan(value) else repr(float(value))
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, str):
        return value
    return json.dumps(value)


def _csv_text(ds, sweep, plans: Sequence) -> str:
    flat = {v: ds[v].values.reshape(len(plans), *ds[v].shape[len(sweep.shape):])
            for v in ds.data_vars if ds[v].dims[:len(sweep.shape)] == ds["status"].dims}
    bands = [f"L_{c:g}cm_dB" for c in ds["wavelength_cm"].values] if "wavelength_cm" in ds.coords else []
    noise = [(var, [prefix + b.removeprefix("L_") for b in bands]) for var, prefix in NOISE_COLUMNS.items()
             if var in flat]
    header = (["case", *sweep.keys, "status", "passages", "rms_m", "max_exceedance_dB", "max_exceedance_band_cm"]
              + bands + [c for _, cols in noise for c in cols] + ["error"])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    nan = np.full(len(plans), np.nan)
    for i, p in enumerate(plans):
        row = [p.name, *(_field(p.coords[k]) for k in sweep.keys), str(flat["status"][i])]
        for var in ("passages", "rms", "max_exceedance_dB", "max_exceedance_band_cm"):
            row.append(_field(flat.get(var, nan)[i]))
        levels = flat.get("band_level")
        row += [_field(levels[i, b]) for b in range(len(bands))] if levels is not None else []
        for var, cols in noise:
            row += [_field(flat[var][i, b]) for b in range(len(cols))]
        row.append(str(flat["error"][i]))
        writer.writerow(row)
    return buffer.getvalue()


def quantity_values(ds, quantity: str) -> tuple[np.ndarray, str]:
    """The values of a plot quantity over the case dimensions, and its axis label.

    Raises
    ------
    ValueError
        A quantity the results do not hold (e.g. a band no case has).
    """
    if quantity == "rms":
        if "rms" not in ds:
            raise ValueError("no case has an rms roughness")
        return ds["rms"].values * 1e6, "rms roughness (µm)"
    if quantity == "max_exceedance":
        if "max_exceedance_dB" not in ds:
            raise ValueError("no case has band levels against the ISO 3095 limit")
        return ds["max_exceedance_dB"].values, f"worst band: level minus the ISO 3095 limit (dB){UNDER}"
    name, _, rest = quantity.partition("@")
    wavelength = float(rest.removesuffix("cm"))
    if name not in ds or "wavelength_cm" not in ds.coords:
        raise ValueError(f"no case has {name}")
    cm = ds["wavelength_cm"].values
    hit = np.flatnonzero(np.isclose(cm, wavelength, rtol=1e-9, atol=0.0))
    if hit.size != 1:
        raise ValueError(f"no band of {wavelength:g} cm; the bands are {', '.join(f'{c:g}' for c in cm)} cm")
    label = ("band level re 1 µm (dB)" if name == "band_level" else
             f"band level minus the ISO 3095 limit (dB){UNDER}")
    return ds[name].isel(band=int(hit[0])).values, f"{wavelength:g} cm {label}"


#: What the axis of a level against the ISO 3095 limit says of its sign.
UNDER = "; negative: under it"
#: The titles of the plot quantities.
TITLES = {"rms": "rms roughness", "max_exceedance": "worst band against the ISO 3095 limit",
          "band_level": "band level", "band_exceedance": "band level against the ISO 3095 limit"}
#: Units whose values an axis shows with an SI prefix (N/m -> MN/m), and the prefixes.
_PREFIXED = ("N/m", "N", "Pa", "Hz", "W")
_PREFIXES = {-9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G", 12: "T"}


def key_scale(key: str, values: Sequence[Any]) -> tuple[str, str, float]:
    """How a swept key is shown: its short name (parameter table), the unit with the SI prefix that suits its
    ``values`` (the smallest of them 1 or more: MN/m for 7e7 N/m; mm for lengths under 10 cm) and the factor to
    that unit."""
    try:
        d = table.by_key(key)
    except KeyError:
        return key, "", 1.0
    numbers = [abs(float(v)) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool) and v]
    unit = "" if d.unit == "1" else d.unit
    if not numbers or d.kind not in ("real", "integer", "reals"):
        return d.short, unit, 1.0
    least = min(numbers)
    if unit in _PREFIXED:
        power = max(-9, min(12, 3 * math.floor(math.log10(least) / 3)))
        return d.short, f"{_PREFIXES[power]}{unit}", 10.0 ** -power
    if unit == "m" and max(numbers) < 0.1:
        return d.short, "mm", 1e3
    return d.short, unit, 1.0


def value_text(key: str, value: Any) -> str:
    """A swept value as a legend shows it: the key's short name and the value in the unit that suits it
    ("rail pad stiffness 70 MN/m")."""
    name, unit, scale = key_scale(key, [value])
    return f"{name} {_label(value, scale, unit)}"


def _label(value: Any, scale: float = 1.0, unit: str = "") -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        text = f"{float(value) * scale:.4g}" if isinstance(value, float) or scale != 1.0 else str(value)
        return f"{text} {unit}".strip()
    return str(value)


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _plot(ds, sweep, plans: Sequence, path: Path) -> None:
    save_png(sweep_figure(ds, sweep, plans), path)


def sweep_figure(ds, sweep, plans: Sequence):
    """``sweep.png`` as a matplotlib figure (module notes): the plot quantity against the swept key ``x``, one
    line per combination of the others, named and scaled as the parameter table names them."""
    values, label = quantity_values(ds, sweep.quantity)
    values = values.reshape(len(plans))
    status = ds["status"].values.reshape(len(plans))
    others = [k for k in sweep.keys if k != sweep.plot_x]
    groups: dict[str, list[int]] = {}
    for i, p in enumerate(plans):
        groups.setdefault(json.dumps([p.coords[k] for k in others], default=str), []).append(i)
    xs = [p.coords[sweep.plot_x] for p in plans]
    numeric = _numeric(xs)
    x_name, x_unit, x_scale = key_scale(sweep.plot_x, xs)
    names = {k: key_scale(k, [p.coords[k] for p in plans])[0] for k in others}
    ticks = list(dict.fromkeys(json.dumps(v) if not isinstance(v, str) else v for v in xs))
    position = (lambda v: float(v) * x_scale) if numeric else (
        lambda v: float(ticks.index(json.dumps(v) if not isinstance(v, str) else v)))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=SINGLE)
    for members in groups.values():
        members = sorted(members, key=lambda i: position(xs[i]))
        text = ", ".join(value_text(k, plans[members[0]].coords[k]) for k in others)
        ax.plot([position(xs[i]) for i in members], [values[i] for i in members], "o-", label=text or None)
    if numeric and min(xs) > 0 and max(xs) >= 10 * min(xs):
        ax.set_xscale("log")
    if not numeric:
        ax.set_xticks(range(len(ticks)))
        ax.set_xticklabels(ticks, rotation=30)
    ax.set_xlabel(f"{x_name} ({x_unit})" if x_unit else x_name)
    ax.set_ylabel(label)
    if "exceedance" in sweep.quantity:
        ax.axhline(0.0, **LIMIT, label="the ISO 3095 limit")
    what = TITLES[sweep.quantity.partition("@")[0]]
    band = sweep.quantity.partition("@")[2].replace("cm", " cm")
    title = f"{what}{' of the ' + band + ' band' if band else ''} at the end of each case, against {x_name}"
    if others:
        title += f",\none line per {' and '.join(names[k] for k in others)}"
    ax.set_title(title + f" ({len(plans)} cases)")
    if ax.get_legend_handles_labels()[0] and len(groups) <= 12:
        ax.legend()
    failed = [p.name for p, s in zip(plans, status) if s != "finished"]
    if failed:
        shown = ", ".join(failed[:8]) + (", ..." if len(failed) > 8 else "")
        fig.text(0.01, 0.005, f"failed (no value): {shown}", fontsize=7, color="tab:red")
    return fig


def _replace(tmp: Path, path: Path) -> Path:
    os.replace(tmp, path)
    return path


def write_results(sweep, plans: Sequence, reports: Mapping[str, Mapping[str, Any]], out: Path) -> dict[str, Any]:
    """Write ``sweep.nc``, ``sweep.csv`` and ``sweep.png`` into ``out`` (each to a temporary name, then renamed).

    Returns
    -------
    dict
        ``netcdf``, ``csv``, ``plot`` (None if it could not be drawn), ``plot_error`` (why not, or ""),
        ``status`` and ``errors`` (case name -> its final status, its error).
    """
    out = Path(out)
    ds = combine(sweep, plans, reports)
    tmp = out / ".sweep.nc.tmp"
    ds.to_netcdf(tmp, engine="netcdf4")
    names = ds["case"].values.ravel().tolist()
    files: dict[str, Any] = {"netcdf": str(_replace(tmp, out / "sweep.nc")),
                             "status": dict(zip(names, ds["status"].values.ravel().tolist())),
                             "errors": dict(zip(names, ds["error"].values.ravel().tolist()))}
    tmp = out / ".sweep.csv.tmp"
    tmp.write_text(_csv_text(ds, sweep, plans))
    files["csv"] = str(_replace(tmp, out / "sweep.csv"))
    tmp = out / ".sweep.tmp.png"
    try:
        _plot(ds, sweep, plans, tmp)
        files["plot"], files["plot_error"] = str(_replace(tmp, out / "sweep.png")), ""
    except ValueError as exc:
        files["plot"], files["plot_error"] = None, f"sweep.plot.quantity = {sweep.quantity!r}: {exc}"
    return files
