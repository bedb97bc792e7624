"""The ripples of about 1 cm in the last 4 cm before the sleeper: physical or numerical?

Every grown profile of Table 1 has them near ``x = 0.56 .. 0.6 m``.  The
study grows the default case (100,000 passages at 40 m/s from a smooth
rail, blocks of 10,000) on finer and finer grids, the shortest wavelength
kept halved with the grid spacing (600 points and 5 mm, 1,200 and 2.5 mm,
2,400 and 1.25 mm), and compares, in the last ``NEAR_M`` of the bay, the
roughness of wavelengths 5-20 mm (the ripples, resolved by every grid) with
the same band over the rest of the bay, and the roughness shorter than 5 mm
(what the finer grids add).  It also gives the slope of the normal contact
force on the smooth rail on either side of the sleeper.

What it shows (docs/track.md, "The ripples before the sleeper"): the ripples
are the same on every grid, so they are no artefact of the grid or of the
harmonics kept; they follow a kink of the contact force where the wheel
passes the sleeper (the rail is supported at a point: the force's slope
jumps there), which the wear, averaged over the contact patch, spreads over
the rail within one patch length of the sleeper.  A physical result of the
model, then, and of its point supports: a pad of finite length would round
the kink.  Only the part shorter than 5 mm grows with the resolution.

Files: ``sleeper_ripples.csv`` (``grid_points, min_wavelength_m,
ripple_rms_um, rest_rms_um, fine_rms_um``), ``sleeper_ripples.png`` (the
profiles near the sleeper); the command prints the figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..paper.growth import grow
from ..paper.output import save_csv
from ..style import WIDE, pyplot, save_png

DESCRIPTION = ("the 1 cm ripples before the sleeper on grids of 600, 1,200 and 2,400 points: converged, "
               "so physical (the force's kink at the point support)")
#: (grid points, shortest wavelength kept [m]) of the runs: the spacing and the wavelength halved together.
RESOLUTIONS = ((600, 0.005), (1200, 0.0025), (2400, 0.00125))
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


def force_slopes(params) -> tuple[float, float]:
    """The slope of the normal force on the smooth rail [N/m] one grid step before and after the sleeper."""
    from railrough.components.interaction import WheelTrackInteraction

    n, length = params.numerics.grid_points, params.sleeper.spacing_m
    force = np.asarray(WheelTrackInteraction(params).solve(np.zeros(n)).force)[0]
    h = length / n
    return float((force[-1] - force[-2]) / h), float((force[1] - force[0]) / h)


def compare(out_dir: Path, params, settings: dict[str, Any] | None = None,
            resolutions=RESOLUTIONS) -> dict[str, Any]:
    """Grow the profile at each resolution; the figures of the module notes."""
    work = Path(out_dir) / "sleeper_ripples_runs"
    rows, profiles = [], []
    length = params.sleeper.spacing_m
    for points, shortest in resolutions:
        ds = grow(work, f"n{points}", {**(settings or {}), "numerics.grid_points": points,
                                       "numerics.min_wavelength_m": shortest,
                                       "run.operator_cache": str(work / "operators")})
        x, r = ds["x"].values, ds["roughness"].values[-1]
        near = x >= length - NEAR_M
        ripple = _band(r, length, *RIPPLE_M)
        fine = _band(r, length, 0.0, RIPPLE_M[0])
        rows.append([points, shortest, *(1e6 * np.sqrt(np.mean(v ** 2)) for v in
                                         (ripple[near], ripple[~near & (x > NEAR_M)], fine[near]))])
        profiles.append((points, shortest, x, r))
    finest = params.replace(**{"numerics.grid_points": resolutions[-1][0],
                               "numerics.min_wavelength_m": resolutions[-1][1]})
    return {"rows": np.array(rows), "profiles": profiles, "slopes": force_slopes(finest)}


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    r = compare(out_dir, params, settings, **kwargs)
    out = Path(out_dir)
    csv = save_csv(out / "sleeper_ripples.csv", "grid_points,min_wavelength_m,ripple_rms_um,rest_rms_um,fine_rms_um",
                   r["rows"])
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=WIDE)
    length = params.sleeper.spacing_m
    for points, shortest, x, profile in r["profiles"]:
        label = f"{points} points, shortest wavelength {shortest * 1e3:g} mm"
        a1.plot(x, profile * 1e6, label=label)
        a2.plot(x, profile * 1e6, ".-", label=label)
    a1.set_xlabel("position x in the sleeper bay (m)")
    a1.set_ylabel("roughness (µm), mean removed")
    a1.set_title("Profile after the default run, three resolutions")
    a2.set_xlim(length - 1.5 * NEAR_M, length)
    near = [p[3][p[2] >= length - 1.5 * NEAR_M] for p in r["profiles"]]
    lo, hi = min(float(v.min()) for v in near), max(float(v.max()) for v in near)
    a2.set_ylim(1e6 * lo - 0.05, 1e6 * hi + 0.05)
    a2.set_xlabel("position x in the sleeper bay (m); the sleeper at x = L")
    a2.set_ylabel("roughness (µm), mean removed")
    a2.set_title("The last 6 cm before the sleeper")
    a1.legend()
    png = save_png(fig, out / "sleeper_ripples.png")
    for points, shortest, ripple, rest, fine in r["rows"]:
        print(f"{points:.0f} points, shortest wavelength {shortest * 1e3:g} mm: 5-20 mm roughness in the last "
              f"{NEAR_M * 100:g} cm {ripple * 1e3:.1f} nm rms, over the rest of the bay {rest * 1e3:.1f} nm; "
              f"shorter than 5 mm there {fine * 1e3:.1f} nm")
    before, after = r["slopes"]
    print(f"slope of the contact force on the smooth rail: {before / 1e3:.0f} kN/m before the sleeper, "
          f"{after / 1e3:.0f} kN/m after it")
    return [csv, png]
