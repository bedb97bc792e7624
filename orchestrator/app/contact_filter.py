"""The contact filter of one contact (``railrough contact-filter``): every method per band, and CNOSSOS-EU.

:func:`filters` computes the contact filter of a load and wheel radius by
each method of :mod:`railrough.components.contact.filter` on the bands
200 cm ... 0.08 cm (those of the CNOSSOS-EU table); :func:`table` is what the
command prints, :func:`write_csv` and :func:`plot` its files.
:func:`cnossos_comparison` computes the DPRS for the five load and diameter
pairs of the CNOSSOS-EU table (``components/data/cnossos_contact_filter.csv``)
and the differences per band.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.filter import band_filter, contact_filter, dprs_response
from railrough.components.noise import cnossos_contact_filter
from railrough.components.roughness import nominal_wavelength_cm

from .paper.output import save_csv
from .scenarios import check
from .style import SINGLE, pyplot, save_png, wavelength_axis

__all__ = ["BANDS", "COLUMNS", "option_problems", "filters", "table", "write_csv", "plot", "cnossos_comparison",
           "cnossos_table", "agreement", "nearest", "write_cnossos_csv"]

#: The bands: 200 cm (j = -3) to 0.08 cm (j = 31), those of the CNOSSOS-EU contact filter table.
BANDS = tuple(range(-3, 32))
#: Method -> (CSV column, label).
COLUMNS = {"dprs": ("dprs_dB", "DPRS, correlated across the width"),
           "dprs_uncorrelated": ("dprs_uncorrelated_dB", "DPRS, uncorrelated strips"),
           "nonhertz": ("nonhertz_dB", "2D non-Hertzian contact (railrough)"),
           "elastic_ellipse": ("elastic_ellipse_dB", "elastic half-space, elliptical patch (linear)"),
           "elastic_strip": ("elastic_strip_dB", "elastic half-plane, 2D strip (linear)")}


def option_problems(normal_force: float, wheel_radius: float | None, strips: int) -> list[str]:
    """What is wrong with the options (one line each, naming the option and the allowed range)."""
    problems = []
    if not (math.isfinite(normal_force) and 0.0 < normal_force <= 5e5):
        problems.append(f"--normal-force = {normal_force!r}: outside the allowed range (0, 500000] N")
    if wheel_radius is not None:
        problems += check("wheel.radius_m", wheel_radius, "--wheel-radius")
    if not 2 <= strips <= 64:
        problems.append(f"--strips = {strips!r}: outside the allowed range [2, 64]")
    return problems


def filters(params, normal_force: float, wheel_radius: float, strips: int) -> dict[str, Any]:
    """The contact filter of the contact by every method (:data:`COLUMNS`), on :data:`BANDS`."""
    el = elastic_from_params(params)
    out = {m: contact_filter(m, list(BANDS), normal_force, wheel_radius, params.contact.transverse_radius_m,
                             el.e_star, params.contact.width_m, strips) for m in COLUMNS}
    return {"filters": out, "normal_force_N": normal_force, "wheel_radius_m": wheel_radius, "strips": strips,
            "transverse_radius_m": params.contact.transverse_radius_m, "width_m": params.contact.width_m}


def agreement(result: dict[str, Any], tolerance_dB: float = 3.0) -> list[str]:
    """Where the DPRS and the other methods agree within ``tolerance_dB``: the shortest wavelength down to which
    every longer band agrees, and the largest difference beyond it."""
    f = result["filters"]
    cm = f["dprs"].nominal_wavelength_cm
    lines = []
    for other in ("nonhertz", "elastic_ellipse"):
        d = f[other].level_dB - f["dprs"].level_dB
        bad = np.flatnonzero(np.abs(d) > tolerance_dB)
        upto = cm[bad[0] - 1] if bad.size and bad[0] > 0 else (cm[-1] if not bad.size else None)
        worst = int(np.argmax(np.abs(d)))
        where = f"down to {upto:g} cm" if upto is not None else "in no band"
        lines.append(f"{COLUMNS[other][1]} - DPRS: within {tolerance_dB:g} dB {where}; largest difference "
                     f"{d[worst]:+.1f} dB at {cm[worst]:g} cm")
    return lines


def table(result: dict[str, Any]) -> str:
    """The filters as a Markdown table, with the patch half-lengths and the agreement lines."""
    f = result["filters"]
    head = "| band (cm) | " + " | ".join(f"{COLUMNS[m][1]} (dB)" for m in COLUMNS) + " |"
    lines = [f"contact: {result['normal_force_N']:g} N, wheel radius {result['wheel_radius_m']:g} m, rail head "
             f"transverse radius {result['transverse_radius_m']:g} m (Hertz ellipse a = "
             f"{f['dprs'].half_length_m * 1e3:.2f} mm along the rail); 2D line contact {result['width_m'] * 1e3:g} mm "
             f"wide (a = {f['nonhertz'].half_length_m * 1e3:.2f} mm); {result['strips']} strips", "",
             head, "|" + "---|" * (len(COLUMNS) + 1)]
    cm = f["dprs"].nominal_wavelength_cm
    for i, c in enumerate(cm):
        lines.append(f"| {c:g} | " + " | ".join(f"{f[m].level_dB[i]:.1f}" for m in COLUMNS) + " |")
    return "\n".join(lines + [""] + agreement(result))


def write_csv(path: Path, result: dict[str, Any]) -> Path:
    """``contact_filter.csv``: ``wavelength_cm`` and one column per method."""
    f = result["filters"]
    cols = [f["dprs"].nominal_wavelength_cm] + [f[m].level_dB for m in COLUMNS]
    return save_csv(path, ",".join(["wavelength_cm"] + [COLUMNS[m][0] for m in COLUMNS]), np.column_stack(cols))


def plot(path: Path, result: dict[str, Any], cnossos: dict[str, Any] | None = None) -> Path:
    """``contact_filter.png``: every method against the wavelength (decreasing to the right)."""
    plt = pyplot()
    f = result["filters"]
    x = f["dprs"].nominal_wavelength_cm
    fig, ax = plt.subplots(figsize=SINGLE)
    for (m, (_, label)), style in zip(COLUMNS.items(), ("o-", "s--", "^-", "x:", "d-.")):
        ax.plot(x, f[m].level_dB, style, mfc="none", label=label)
    if cnossos and cnossos.get("nearest") is not None:
        key, values = cnossos["nearest"]
        ax.plot(cnossos["wavelength_cm"], values, "k-", lw=2,
                label=f"CNOSSOS-EU {key[0] / 1e3:g} kN, {key[1] * 1e3:g} mm")
    wavelength_axis(ax, x)
    ax.set_ylabel("contact filter (dB)")
    ax.set_ylim(-45.0, 3.0)
    ax.set_title(f"Contact filter: {result['normal_force_N'] / 1e3:g} kN, wheel radius {result['wheel_radius_m']:g} m")
    ax.legend(loc="lower left")
    return save_png(fig, path)


def cnossos_comparison(params, strips: int = 8) -> dict[str, Any]:
    """The DPRS (and the DPRS of a patch twice the Hertzian length) for each load and diameter pair of the
    CNOSSOS-EU table, and the differences from it."""
    el = elastic_from_params(params)
    j, table_ = cnossos_contact_filter()
    cases = []
    for (load, diameter), values in table_.items():
        dprs = contact_filter("dprs", j, load, diameter / 2.0, params.contact.transverse_radius_m, el.e_star,
                              params.contact.width_m, strips)
        double = band_filter(lambda k: dprs_response(k, 2.0 * dprs.half_length_m), j, 64)
        cases.append({"load_N": load, "diameter_m": diameter, "cnossos_dB": values, "dprs_dB": dprs.level_dB,
                      "dprs_2a_dB": double, "half_length_m": dprs.half_length_m})

    return {"j": j, "wavelength_cm": np.asarray(nominal_wavelength_cm(j), dtype=float), "cases": cases,
            "transverse_radius_m": params.contact.transverse_radius_m}


def cnossos_table(comparison: dict[str, Any], above_dB: float = -12.0) -> str:
    """Per pair: where the CNOSSOS-EU table rolls off and the DPRS does, and their differences."""
    cm = comparison["wavelength_cm"]
    lines = [f"CNOSSOS-EU contact filter against the DPRS (rail head transverse radius "
             f"{comparison['transverse_radius_m']:g} m); differences where CNOSSOS-EU is above {above_dB:g} dB", "",
             "| wheel load (kN) | wheel diameter (mm) | Hertz a (mm) | -3 dB: CNOSSOS-EU / DPRS (cm) "
             "| DPRS - CNOSSOS-EU: largest, rms (dB) | DPRS with 2a - CNOSSOS-EU: largest, rms (dB) |",
             "|---|---|---|---|---|---|"]
    for c in comparison["cases"]:
        ok = c["cnossos_dB"] > above_dB
        d1, d2 = (c["dprs_dB"] - c["cnossos_dB"])[ok], (c["dprs_2a_dB"] - c["cnossos_dB"])[ok]
        w = lambda lev: f"{cm[np.argmax(lev <= -3.0)]:g}"  # noqa: E731
        lines.append(f"| {c['load_N'] / 1e3:g} | {c['diameter_m'] * 1e3:g} | {c['half_length_m'] * 1e3:.2f} | "
                     f"{w(c['cnossos_dB'])} / {w(c['dprs_dB'])} | {d1[np.argmax(np.abs(d1))]:+.1f}, "
                     f"{np.sqrt(np.mean(d1 ** 2)):.1f} | {d2[np.argmax(np.abs(d2))]:+.1f}, {np.sqrt(np.mean(d2 ** 2)):.1f} |")
    return "\n".join(lines)


def nearest(comparison: dict[str, Any], result: dict[str, Any]) -> dict[str, Any]:
    """The CNOSSOS-EU pair nearest the contact of ``result`` (in log load and log diameter), for :func:`plot`."""
    def distance(c):
        return (math.log(c["load_N"] / result["normal_force_N"]) ** 2
                + math.log(c["diameter_m"] / (2.0 * result["wheel_radius_m"])) ** 2)

    best = min(comparison["cases"], key=distance)
    return {"wavelength_cm": comparison["wavelength_cm"],
            "nearest": ((best["load_N"], best["diameter_m"]), best["cnossos_dB"])}


def write_cnossos_csv(path: Path, comparison: dict[str, Any]) -> Path:
    """``cnossos_contact_filter.csv``: per band, each pair's CNOSSOS-EU value, DPRS and DPRS with 2a."""
    cols, names = [comparison["wavelength_cm"]], ["wavelength_cm"]
    for c in comparison["cases"]:
        tag = f"F{c['load_N'] / 1e3:g}kN_D{c['diameter_m'] * 1e3:g}mm"
        cols += [c["cnossos_dB"], c["dprs_dB"], c["dprs_2a_dB"]]
        names += [f"{tag}_cnossos_dB", f"{tag}_dprs_dB", f"{tag}_dprs_2a_dB"]
    return save_csv(path, ",".join(names), np.column_stack(cols))
