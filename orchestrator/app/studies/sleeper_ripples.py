"""The ripples of about 1 cm in the last 4 cm before the sleeper: physical or numerical?

Every grown profile of Table 1 has them near ``x = 0.56 .. 0.6 m``.  The
study grows the default case (100,000 passages at 40 m/s from a smooth
rail) on finer and finer grids, the shortest wavelength kept halved with the
grid spacing (600 points and 5 mm, 1,200 and 2.5 mm, 2,400 and 1.25 mm, in
blocks of 10,000), and once more on Table 1's grid in blocks of 2,500.  In
the last ``NEAR_M`` of the bay it compares the roughness of wavelengths
5-20 mm (the ripples, resolved by every grid) with the same band over the
rest of the bay (from ``NEAR_M`` after the sleeper on), and gives the
roughness shorter than 5 mm there (what the finer grids add).  It also gives
the 5-20 mm part of the normal contact force on the smooth rail near the
sleeper and elsewhere: the force has a kink at the point support, whose
short-wavelength content sits on either side of the sleeper.

``docs/track.md`` ("The ripples before the sleeper") says what the figures
show.  Files: ``sleeper_ripples.csv`` (``grid_points, min_wavelength_m,
block, ripple_rms_um, rest_rms_um, fine_rms_um``), ``sleeper_ripples.png``
(the profiles near the sleeper); the command prints the figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.track.interaction import WheelTrackInteraction

from ..paper.growth import grow
from ..paper.output import save_csv
from ..style import WIDE, pyplot, save_png

DESCRIPTION = ("the 1 cm ripples before the sleeper on grids of 600, 1,200 and 2,400 points and in shorter "
               "blocks: numerical or physical")
#: (grid points, shortest wavelength kept [m], block [passages]) of the runs: the spacing and the wavelength
#: halved together, then Table 1's grid in blocks four times shorter.
RESOLUTIONS = ((600, 0.005, 10_000), (1200, 0.0025, 10_000), (2400, 0.00125, 10_000), (600, 0.005, 2_500))
#: The part of the bay before the sleeper the ripples lie in [m], and the ripples' wavelengths [m].
NEAR_M = 0.04
RIPPLE_M = (0.005, 0.02)


def _band(r: np.ndarray, length_m: float, shortest: float, longest: float) -> np.ndarray:
    """The part of the periodic profile ``r`` of wavelengths ``shortest .. longest``."""
    c = np.fft.rfft(r)
    n = np.arange(c.size)
    with np.errstate(divide="ignore"):
        wavelength = np.where(n > 0, length_m / np.maximum(n, 1), np.inf)
    c[(wavelength < shortest) | (wavelength > longest)] = 0.0
    return np.fft.irfft(c, n=r.size)


def force_ripples(params) -> tuple[float, float]:
    """The rms of the 5-20 mm part of the normal force on the smooth rail [N]: within ``NEAR_M`` of the sleeper
    (either side), and over the rest of the bay."""
    n, length = params.numerics.grid_points, params.sleeper.spacing_m
    force = np.asarray(WheelTrackInteraction(params).solve(np.zeros(n)).force)[0]
    x = np.arange(n) * length / n
    part = _band(force, length, *RIPPLE_M)
    near = (x < NEAR_M) | (x >= length - NEAR_M)
    return float(np.sqrt(np.mean(part[near] ** 2))), float(np.sqrt(np.mean(part[~near] ** 2)))


def compare(out_dir: Path, params, settings: dict[str, Any] | None = None,
            resolutions=RESOLUTIONS) -> dict[str, Any]:
    """Grow the profile at each resolution; the figures of the module notes."""
    work = Path(out_dir) / "sleeper_ripples_runs"
    rows, profiles, first = [], [], None
    length = params.sleeper.spacing_m

    def rms(x, r):
        near = x >= length - NEAR_M
        ripple = _band(r, length, *RIPPLE_M)
        fine = _band(r, length, 0.0, RIPPLE_M[0])
        return [1e6 * np.sqrt(np.mean(v ** 2)) for v in (ripple[near], ripple[~near & (x > NEAR_M)], fine[near])]

    for points, shortest, block in resolutions:
        ds = grow(work, f"n{points}_b{block}", {**(settings or {}), "numerics.grid_points": points,
                                                "numerics.min_wavelength_m": shortest,
                                                "run.operator_cache": str(work / "operators")}, block=block)
        x, r = ds["x"].values, ds["roughness"].values[-1]
        rows.append([points, shortest, block, *rms(x, r)])
        if first is None:  # the first block of the first run: the wear from the smooth rail
            first = (float(ds["passages"].values[1]), *rms(x, ds["roughness"].values[1]))
        profiles.append((points, shortest, block, x, r))
    finest = max(resolutions)
    finest = params.replace(**{"numerics.grid_points": finest[0], "numerics.min_wavelength_m": finest[1]})
    return {"rows": np.array(rows), "profiles": profiles, "force": force_ripples(finest), "first": first}


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    r = compare(out_dir, params, settings, **kwargs)
    out = Path(out_dir)
    csv = save_csv(out / "sleeper_ripples.csv", "grid_points,min_wavelength_m,block,ripple_rms_um,rest_rms_um,fine_rms_um",
                   r["rows"])
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=WIDE)
    length = params.sleeper.spacing_m
    for points, shortest, block, x, profile in r["profiles"]:
        label = f"{points} points, shortest wavelength {shortest * 1e3:g} mm, blocks of {block:,}"
        a1.plot(x, profile * 1e6, label=label)
        a2.plot(x, profile * 1e6, ".-", label=label)
    a1.set_xlabel("position x in the sleeper bay (m)")
    a1.set_ylabel("roughness (µm), mean removed")
    a1.set_title("Profile after the default run, each grid and block")
    a2.set_xlim(length - 1.5 * NEAR_M, length)
    near = [p[4][p[3] >= length - 1.5 * NEAR_M] for p in r["profiles"]]
    lo, hi = min(float(v.min()) for v in near), max(float(v.max()) for v in near)
    a2.set_ylim(1e6 * lo - 0.05, 1e6 * hi + 0.05)
    a2.set_xlabel("position x in the sleeper bay (m); the sleeper at x = L")
    a2.set_ylabel("roughness (µm), mean removed")
    a2.set_title("The last 6 cm before the sleeper")
    a1.legend()
    png = save_png(fig, out / "sleeper_ripples.png")
    for points, shortest, block, ripple, rest, fine in r["rows"]:
        print(f"{points:.0f} points, shortest wavelength {shortest * 1e3:g} mm, blocks of {block:,.0f}: "
              f"5-20 mm roughness in the last "
              f"{NEAR_M * 100:g} cm {ripple * 1e3:.1f} nm rms, over the rest of the bay {rest * 1e3:.1f} nm; "
              f"shorter than 5 mm there {fine * 1e3:.1f} nm")
    passages, ripple, rest, _ = r["first"]
    print(f"after the first block ({passages:,.0f} passages from the smooth rail, the first run): 5-20 mm roughness "
          f"in the last {NEAR_M * 100:g} cm {ripple * 1e3:.2f} nm rms, over the rest of the bay {rest * 1e3:.2f} nm")
    near, rest = r["force"]
    print(f"5-20 mm part of the contact force on the smooth rail: {near:.1f} N rms within {NEAR_M * 100:g} cm of "
          f"the sleeper, {rest:.1f} N over the rest of the bay")
    return [csv, png]
