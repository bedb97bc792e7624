"""Fig. 8 of Sheng et al. (2006): one wheel against the four driving wheels of a Class 87.

Spectra after 100,000 wheel passages from a smooth rail at 20 and 40 m/s:
one wheel (100,000 passages) against four wheels at 0, 3.3, 10 and 13.3 m
(25,000 passages of the two bogies = 100,000 wheel passages).
``fig8.csv``: ``speed_m_s, wheels, wavenumber_rad_m, level_dB``; the
command prints, per speed, how often and by how much the four wheels' level
lies below the single wheel's below 1,300 rad/m (:func:`compare`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ....components.track.model import TrackModel
from ....components.track.receptance import rail_receptance
from ..style import DOUBLE, pyplot, save_png
from .growth import PASSAGES, final_spectrum, grow
from .output import save_csv

DESCRIPTION = "single wheel vs the four wheels of two bogies: spectra after 100,000 wheel passages"
SPEEDS = (20.0, 40.0)
CLASS87_OFFSETS_M = [0.0, 3.3, 10.0, 13.3]


#: Wavenumbers compared [rad/m]: those of the force harmonics kept (wavelengths above 5 mm).
K_MAX = 1300.0


def compare(k: np.ndarray, single: np.ndarray, four: np.ndarray) -> dict[str, float]:
    """How the four wheels' harmonic levels compare with the single wheel's below :data:`K_MAX`."""
    sel = k < K_MAX
    d = four[sel] - single[sel]
    lower = d < 0
    return {"harmonics": int(sel.sum()), "lower_fraction": float(lower.mean()), "mean_dB": float(d.mean()),
            "mean_where_lower_dB": float(d[lower].mean()) if lower.any() else 0.0,
            "median_dB": float(np.median(d)), "rms_dB": float(np.sqrt(np.mean(d**2)))}


def cross_receptance_ratio(params, frequency_Hz: float, distance_m: float) -> float:
    """|H(x -> x + d)| / |H(x -> x)| of the rail over a sleeper (x = 0), Sec. 2's receptance.

    How strongly a wheel ``distance_m`` behind feels another's force at ``frequency_Hz``.
    """
    model = TrackModel.from_parameters(params)
    omega = np.array([2 * np.pi * frequency_Hz])
    return float(abs(rail_receptance(model, omega, 0.0, distance_m)[0]) / abs(rail_receptance(model, omega, 0.0, 0.0)[0]))


def make(out_dir: Path, params) -> list[Path]:
    plt = pyplot()

    rows = []
    fig, axes = plt.subplots(2, 1, figsize=DOUBLE)
    for ax, c, tag in zip(axes, SPEEDS, "ab"):
        spectra = {}
        for offsets, ls in (([0.0], "-"), (CLASS87_OFFSETS_M, "--")):
            n = len(offsets)
            ds = grow(Path(out_dir) / "fig8_runs", f"speed_{c:g}_wheels_{n}",
                      {"operation.speed_m_s": c, "operation.wheel_offsets_m": offsets},
                      passages=PASSAGES // n, block=PASSAGES // (10 * n))
            k, lev = final_spectrum(ds)
            spectra[n] = (k, lev)
            rows.append(np.column_stack([np.full(k.size, c), np.full(k.size, n), k, lev]))
            ax.semilogx(k, lev, ls, color="k",
                        label="single wheel" if n == 1 else f"{n} wheels (two bogies)")
        ax.set_xlabel("Wavenumber (rad/m)")
        ax.set_ylabel("Roughness level (dB re 1 µm)")
        ax.legend()
        ax.set_title(f"({tag}) {c:g} m/s, 100,000 wheel passages")
        (k1, l1), (k4, l4) = spectra[1], spectra[len(CLASS87_OFFSETS_M)]
        common, i1, i4 = np.intersect1d(k1, k4, return_indices=True)
        r = compare(common, l1[i1], l4[i4])
        print(f"{c:g} m/s, {r['harmonics']} harmonics below {K_MAX:g} rad/m: four wheels lower at "
              f"{r['lower_fraction']:.0%}; level difference {r['mean_dB']:+.2f} dB on average "
              f"({r['mean_where_lower_dB']:+.2f} dB where lower, median {r['median_dB']:+.2f} dB, "
              f"rms {r['rms_dB']:.2f} dB)")
        f0 = c / params.sleeper.spacing_m
        ratio = cross_receptance_ratio(params, f0, CLASS87_OFFSETS_M[1])
        print(f"{c:g} m/s: cross receptance {CLASS87_OFFSETS_M[1]:g} m away / point receptance at the "
              f"sleeper-passing frequency {f0:.0f} Hz: {ratio:.1%}")
    csv = save_csv(Path(out_dir) / "fig8.csv", "speed_m_s,wheels,wavenumber_rad_m,level_dB", rows)
    png = save_png(fig, Path(out_dir) / "fig8.png")
    return [csv, png]
