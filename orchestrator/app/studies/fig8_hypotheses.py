"""Fig. 8 settled: which hypothesis would give the paper's lower four-wheel spectrum?

The paper (Sec. 4.3) finds that the four driving wheels of a Class 87 grow "reduced roughness ... compared
with a single wheel model at most wavenumbers", because "maximum wear occurs at different positions for
different wheels", with dips and peaks set by the wheel separations.  railrough's exact model gives a few
tenths of a dB (``docs/track.md``, Fig. 8).  This study grows the roughness of one wheel and of the four
wheels (0, 3.3, 10, 13.3 m; 25,000 passages of the four against 100,000 of one, blocks of a tenth) in three
ways, each a computed variant beside the exact model, never an option of a run:

- ``exact``: railrough's model, as a run computes it (the loop of the co-simulation, in-process: forces from
  the moving-load matrices of the four wheels, each wheel's wear at its own rail position, summed);
- ``wear in the first wheel's frame``: each wheel's wear placed at its position in a frame moving with the
  first wheel, shifted along the bay by its offset (3.3, 10 and 13.3 m are 5.5, 16.7 and 22.2 bays: shifts
  of 1/2, 2/3 and 1/6 of the bay, under which the sleeper-passing harmonics of the four wheels' wear add to
  zero);
- ``roughness under the first wheel``: every wheel excited by the roughness under the first wheel (its
  roughness taken with the first wheel's phase), forces and wear otherwise exact.

Per speed (20 and 40 m/s) and variant: the spectra (``fig8_hypotheses.csv``:
``speed_m_s, variant, wheels, wavenumber_rad_m, level_dB``), and against the single wheel of the same
variant, below 1,300 rad/m: the share of harmonics where the four wheels are lower, the mean difference,
and the sleeper-passing harmonics L, L/2, L/3 (``fig8_hypotheses_summary.csv``); ``fig8_hypotheses.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.roughness import harmonic_spectrum
from railrough.components.track.interaction import WheelTrackInteraction

from ..paper.fig8 import CLASS87_OFFSETS_M, K_MAX, SPEEDS, compare
from ..paper.output import save_csv
from ..style import DOUBLE, pyplot, save_png
from . import _loop as loop

DESCRIPTION = ("Fig. 8: the exact four-wheel model against the hypotheses that would give the paper's lower "
               "spectrum (wear in the first wheel's frame, roughness under the first wheel)")
VARIANTS = ("exact", "wear in the first wheel's frame", "roughness under the first wheel")
#: Wheel passages of every case, and the blocks they are grown in.
WHEEL_PASSAGES = 100_000
BLOCKS = 10


def _interaction(params, variant: str):
    interaction = WheelTrackInteraction(params)
    if variant == "roughness under the first wheel":
        first = interaction.roughness_harmonics

        def under_the_first_wheel(roughness):
            r = first(roughness)
            return np.broadcast_to(r[0], r.shape).copy()

        interaction.roughness_harmonics = under_the_first_wheel
    return interaction


def grow(params, offsets, variant: str, wheel_passages: int = WHEEL_PASSAGES, blocks: int = BLOCKS) -> np.ndarray:
    """The rail profile after ``wheel_passages`` wheel passages from a smooth rail, grown in ``blocks`` blocks
    by the loop of a run (:mod:`._loop`), in the way ``variant`` names (module notes)."""
    p = params.replace(**{"operation.wheel_offsets_m": list(offsets)})
    n, L = p.numerics.grid_points, p.sleeper.spacing_m
    shifts = np.rint(np.mod(np.asarray(offsets) / L, 1.0) * n).astype(int)
    place = (lambda w, wear: np.roll(wear, shifts[w])) if variant == "wear in the first wheel's frame" else None
    return loop.grow(p, _interaction(p, variant), wheel_passages / len(offsets), blocks, place)


def compute(params, speeds=SPEEDS, variants=VARIANTS, **kwargs) -> dict[str, Any]:
    """Spectra and comparisons of every variant at every speed."""
    L = params.sleeper.spacing_m
    out = {"spectra": {}, "summary": []}
    for c in speeds:
        pc = params.replace(**{"operation.speed_m_s": c})
        for variant in variants:
            levels = {}
            for offsets in ([0.0], CLASS87_OFFSETS_M):
                s = harmonic_spectrum(grow(pc, offsets, variant, **kwargs), L)
                levels[len(offsets)] = s.level_dB
                out["spectra"][(c, variant, len(offsets))] = (s.wavenumber_rad_m, s.level_dB)
            k = s.wavenumber_rad_m
            r = compare(k, levels[1], levels[len(CLASS87_OFFSETS_M)])
            sleeper = [float(levels[len(CLASS87_OFFSETS_M)][h] - levels[1][h]) for h in (0, 1, 2)]
            out["summary"].append({"speed_m_s": c, "variant": variant, **r, "sleeper_harmonics_dB": sleeper})
    return out


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    r = compute(loop.paper_contact(params, settings), **kwargs)  # the paper's contact, whose Fig. 8 they explain
    out = Path(out_dir)
    index = {v: i for i, v in enumerate(VARIANTS)}
    rows = [np.column_stack([np.full(k.size, c), np.full(k.size, index[v]), np.full(k.size, w), k, lev])
            for (c, v, w), (k, lev) in r["spectra"].items()]
    spectra = save_csv(out / "fig8_hypotheses.csv",
                       "speed_m_s,variant,wheels,wavenumber_rad_m,level_dB  # variant: "
                       + ", ".join(f"{i} {v}" for v, i in index.items()), rows)
    summary = save_csv(out / "fig8_hypotheses_summary.csv",
                       "speed_m_s,variant,harmonics,lower_fraction,mean_dB,mean_where_lower_dB,"
                       "sleeper_L_dB,sleeper_L2_dB,sleeper_L3_dB",
                       [np.array([[s["speed_m_s"], index[s["variant"]], s["harmonics"], s["lower_fraction"],
                                   s["mean_dB"], s["mean_where_lower_dB"], *s["sleeper_harmonics_dB"]]])
                        for s in r["summary"]])
    plt = pyplot()
    fig, axes = plt.subplots(len(VARIANTS), len(SPEEDS), figsize=(DOUBLE[0] * 1.4, DOUBLE[1] * 1.3),
                             sharex=True, sharey=True, squeeze=False)
    for j, c in enumerate(SPEEDS):
        for i, v in enumerate(VARIANTS):
            ax = axes[i, j]
            for wheels, style in ((1, {"color": "k"}), (len(CLASS87_OFFSETS_M), {"color": "tab:red", "ls": "--"})):
                k, lev = r["spectra"][(c, v, wheels)]
                ax.semilogx(k, lev, **style, label="single wheel" if wheels == 1 else "four wheels (two bogies)")
            ax.set_xlim(right=K_MAX)
            ax.set_title(f"{v}, {c:g} m/s", fontsize="small")
            if j == 0:
                ax.set_ylabel("level (dB re 1 µm)")
            if i == len(VARIANTS) - 1:
                ax.set_xlabel("wavenumber (rad/m)")
    axes[0, 0].legend(fontsize="x-small")
    png = save_png(fig, out / "fig8_hypotheses.png")
    for s in r["summary"]:
        L, L2, L3 = s["sleeper_harmonics_dB"]
        print(f"{s['speed_m_s']:g} m/s, {s['variant']}: four wheels lower than one at {s['lower_fraction']:.0%} of "
              f"{s['harmonics']} harmonics below {K_MAX:g} rad/m, by {s['mean_dB']:+.2f} dB on average "
              f"({s['mean_where_lower_dB']:+.2f} dB where lower); sleeper harmonics L, L/2, L/3: "
              f"{L:+.1f}, {L2:+.1f}, {L3:+.1f} dB")
    return [spectra, summary, png]
