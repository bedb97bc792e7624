"""The rail-pad trade-off: a stiff pad lowers track noise for a given roughness, but grows roughness faster?

For each pad stiffness (:data:`PADS`, 50 MN/m to 2 GN/m, Table 1's among them),
at 40 m/s: the vertical track decay rate per band (EN 15461, reference at
mid-span and above a sleeper; :mod:`railrough.components.track.decay`), and two
co-simulation runs of 10^6 passages in blocks of 2,500 (in-process slaves,
the default contact on the profile, one wheel, Table 1 or the scenario
given), one from a smooth rail and one from a random rail at the ISO 3095
limit (``run.initial.kind = "random"``, seed 0).  A run that stops keeps the
blocks it completed.

From each block: the rail band levels, the effective roughness with the
wheel (``run.noise.wheel_roughness``, disc-braked treads unless the scenario
says otherwise; the DPRS contact filter of the wheel's static load), and the
track-noise indicator per band and overall
(:func:`railrough.components.noise.track_noise_indicator`: ``L_eff + 20 lg f
- 10 lg D``, ``D`` the EN 15461 mid-span decay rate in the band of ``f = c /
lambda``), linear and A-weighted, as a difference from Table 1's pad after
the same passages from the same initial rail.  The answer: for each pad, the
first block after which its indicator crosses Table 1's (the stiffer pad's
advantage eaten, or the softer pad's disadvantage made up), if any.

Files: ``pad_tradeoff_decay.csv`` (``pad_stiffness_N_m, frequency_Hz,
en15461_midspan_dB_per_m, en15461_sleeper_dB_per_m``),
``pad_tradeoff_bands.csv`` (``pad_stiffness_N_m, initial, passages,
wavelength_cm, frequency_Hz, rail_dB, effective_dB, indicator_dB,
indicator_re_table1_dB``; ``initial`` 0 smooth, 1 random; after 10^5 and
10^6 passages, NaN where a run stopped before, and after the last block of a
run that stopped),
``pad_tradeoff_overall.csv`` (``pad_stiffness_N_m, initial, passages,
overall_dB, overall_re_table1_dB, overall_A_dB, overall_A_re_table1_dB``,
every block) and ``pad_tradeoff.png``; the command prints the tables and the
answer.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.noise import frequency_band, track_noise_indicator
from railrough.components.track.decay import track_decay_rates
from railrough.components.track.model import TrackModel

from ...cosim.guards import RunError
from ...cosim.slaves import SlaveError
from ..paper.growth import scenario_text
from ..paper.output import save_csv
from ..runner import run as run_scenario
from ..style import PAGE, pyplot, save_png, wavelength_axis

DESCRIPTION = ("pad stiffness 50 MN/m to 2 GN/m at 40 m/s: decay rate, roughness after 10^5 and 10^6 passages, "
               "effective roughness and a track-noise indicator against Table 1's pad")
PADS = (5.0e7, 1.0e8, 2.0e8, 3.5e8, 7.0e8, 1.2e9, 2.0e9)
REFERENCE = 3.5e8
SPEED = 40.0
PASSAGES = 1_000_000
BLOCK = 2_500
REPORTED = (100_000, 1_000_000)
INITIAL = ("smooth", "random")
WHEEL = "disc"


def _run(work: Path, name: str, settings: dict[str, Any]):
    """One growth run in ``work/name``; its results (all blocks) and the reason it stopped (None if it finished)."""
    # xarray/netCDF4, loaded when results are read or written
    import xarray as xr

    out = Path(work) / name
    out.mkdir(parents=True, exist_ok=True)
    scenario = out / "scenario.toml"
    scenario.write_text(scenario_text(settings))
    stopped = None
    try:
        run_scenario(scenario, out, backend="local", quiet=True, plots=False)
    except (RunError, SlaveError) as exc:
        stopped = str(exc).splitlines()[0]
    with xr.open_dataset(out / "results.nc") as ds:
        return ds.load(), stopped


def decay_rates(params, pad: float, points_per_band: int):
    """EN 15461 decay rates of the track with the pad ``pad`` [N/m]."""
    return track_decay_rates(TrackModel.from_parameters(params.replace(**{"pad.stiffness_N_m": pad})),
                             points_per_band=points_per_band)


def _decay_at(rates, f_Hz: np.ndarray) -> np.ndarray:
    """The mid-span EN 15461 rate in the frequency band of each ``f`` (NaN outside 100 Hz - 5 kHz)."""
    table = dict(zip(rates.bands.j.tolist(), rates.en15461_midspan_dB_per_m.tolist()))
    n = frequency_band(f_Hz)
    return np.array([table.get(int(b), np.nan) if np.isfinite(b) else np.nan
                     for b in np.ravel(n)]).reshape(np.shape(f_Hz))


def compare(out_dir: Path, params, settings: dict[str, Any] | None = None, pads=PADS, passages: int = PASSAGES,
            block: int = BLOCK, points_per_band: int = 48, initial=INITIAL) -> dict[str, Any]:
    """Every run and decay rate of the study, and the indicators (module notes)."""
    given = dict(settings or {})
    wheel = given.get("run.noise.wheel_roughness", WHEEL)
    work = Path(out_dir) / "pad_tradeoff_runs"
    base = {**given, "run.operator_cache": str(work / "operators"), "operation.speed_m_s": SPEED,
            "run.noise.wheel_roughness": wheel, "run.passages": passages, "run.block": block}
    pads = tuple(sorted(set(float(p) for p in pads) | {REFERENCE}))
    out: dict[str, Any] = {"pads": pads, "wheel": wheel, "decay": {}, "runs": {}}
    for kp in pads:
        out["decay"][kp] = decay_rates(params, kp, points_per_band)
        for init in initial:
            ds, stopped = _run(work, f"pad_{kp:g}_{init}", {**base, "pad.stiffness_N_m": kp,
                                                            "run.initial.kind": init})
            f = ds["band_frequency"].values
            d = _decay_at(out["decay"][kp], f)
            eff = ds["band_effective_level"].values
            per_band, overall = track_noise_indicator(eff, f, d)
            _, overall_a = track_noise_indicator(eff, f, d, a_weighted=True)
            out["runs"][(kp, init)] = {"passages": ds["passages"].values, "wavelength_cm": ds["wavelength_cm"].values,
                                       "rail": ds["band_level"].values, "effective": eff, "frequency": f,
                                       "indicator": per_band, "overall": overall, "overall_A": overall_a,
                                       "stopped": stopped}
    for (kp, init), r in out["runs"].items():
        ref = out["runs"][(REFERENCE, init)]
        n = min(r["passages"].size, ref["passages"].size)
        r["overall_re"] = np.full(r["passages"].size, np.nan)
        r["overall_A_re"] = np.full(r["passages"].size, np.nan)
        r["indicator_re"] = np.full(r["indicator"].shape, np.nan)
        r["overall_re"][:n] = r["overall"][:n] - ref["overall"][:n]
        r["overall_A_re"][:n] = r["overall_A"][:n] - ref["overall_A"][:n]
        r["indicator_re"][:n] = r["indicator"][:n] - ref["indicator"][:n]
        r["crossing"] = _crossing(r["passages"][:n], r["overall_re"][:n])
        r["crossing_A"] = _crossing(r["passages"][:n], r["overall_A_re"][:n])
    return out


def _crossing(passages: np.ndarray, difference: np.ndarray) -> float | None:
    """The passages of the first block whose difference has the other sign than at the start (None: never)."""
    known = np.isfinite(difference)
    if not known.any() or abs(difference[known][0]) < 1e-12:
        return None
    sign = np.sign(difference[known][0])
    flipped = np.flatnonzero(known & (np.sign(difference) != sign))
    return float(passages[flipped[0]]) if flipped.size else None


def _at(r: dict[str, Any], key: str, passages: float) -> np.ndarray:
    """``r[key]`` of the block at ``passages`` (NaN if the run stopped before)."""
    hit = np.flatnonzero(np.isclose(r["passages"], passages))
    return r[key][hit[0]] if hit.size else np.full(r[key].shape[1:], np.nan)


def _reported(run: dict[str, Any]) -> list[float]:
    """The passages of the band tables: :data:`REPORTED`, and the last block of a run that stopped before."""
    last = float(run["passages"][-1])
    return list(REPORTED) + ([last] if last < REPORTED[-1] and last not in REPORTED else [])


def answer(result: dict[str, Any]) -> list[str]:
    """The answer lines: per pad and initial rail, the overall indicator against Table 1's and its crossing."""
    lines = []
    for init in INITIAL:
        for kp in result["pads"]:
            r = result["runs"].get((kp, init))
            if r is None or kp == REFERENCE:
                continue
            start = r["overall_re"][0]
            side = "stiffer" if kp > REFERENCE else "softer"
            at = "; ".join(f"{p:,.0f}: {v:+.2f} dB" for p, v in
                           ((p, float(_at(r, 'overall_re', p))) for p in REPORTED) if np.isfinite(v))
            end = r["passages"][np.isfinite(r["overall_re"])][-1] if np.isfinite(r["overall_re"]).any() else 0
            cross = (f"crosses Table 1's after {r['crossing']:,.0f} passages" if r["crossing"] is not None else
                     f"does not cross Table 1's within {end:,.0f} passages")
            cross += (f" (A-weighted: {r['overall_A_re'][0]:+.2f} dB, crosses after {r['crossing_A']:,.0f})"
                      if r["crossing_A"] is not None else
                      f" (A-weighted: {r['overall_A_re'][0]:+.2f} dB, does not cross)")
            stopped = f" (run stopped at {r['passages'][-1]:,.0f} passages: no Hertzian contact)" if r["stopped"] else ""
            lines.append(f"{init} rail, pad {kp:.3g} N/m ({side}): {start:+.2f} dB at equal roughness; {at}; "
                         f"{cross}{stopped}")
    return lines


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    t0 = time.perf_counter()
    r = compare(out_dir, params, settings, **kwargs)
    out = Path(out_dir)
    pads = r["pads"]
    rows = []
    for kp in pads:
        d = r["decay"][kp]
        rows.append(np.column_stack([np.full(d.bands.nominal_Hz.size, kp), d.bands.nominal_Hz,
                                     d.en15461_midspan_dB_per_m, d.en15461_sleeper_dB_per_m]))
    decay = save_csv(out / "pad_tradeoff_decay.csv",
                     "pad_stiffness_N_m,frequency_Hz,en15461_midspan_dB_per_m,en15461_sleeper_dB_per_m", rows)
    band_rows, overall_rows = [], []
    for (kp, init), run in r["runs"].items():
        code = float(INITIAL.index(init))
        for p in _reported(run):
            cols = [_at(run, k, p) for k in ("frequency", "rail", "effective", "indicator", "indicator_re")]
            band_rows.append(np.column_stack([np.full(run["wavelength_cm"].size, kp), np.full(run["wavelength_cm"].size, code),
                                              np.full(run["wavelength_cm"].size, p), run["wavelength_cm"], *cols]))
        overall_rows.append(np.column_stack([np.full(run["passages"].size, kp), np.full(run["passages"].size, code),
                                             run["passages"], run["overall"], run["overall_re"], run["overall_A"],
                                             run["overall_A_re"]]))
    bands = save_csv(out / "pad_tradeoff_bands.csv", "pad_stiffness_N_m,initial,passages,wavelength_cm,frequency_Hz,"
                     "rail_dB,effective_dB,indicator_dB,indicator_re_table1_dB", band_rows)
    overall = save_csv(out / "pad_tradeoff_overall.csv", "pad_stiffness_N_m,initial,passages,overall_dB,"
                       "overall_re_table1_dB,overall_A_dB,overall_A_re_table1_dB", overall_rows)
    png = _plot(out / "pad_tradeoff.png", r)
    _print(r)
    print(f"study time {time.perf_counter() - t0:.0f} s")
    return [decay, bands, overall, png]


def _print(r: dict[str, Any]) -> None:
    pads = r["pads"]
    d0 = r["decay"][pads[0]]
    print("EN 15461 decay rate, reference at mid-span / above a sleeper (dB/m)")
    print("| band (Hz) | " + " | ".join(f"{kp:.3g} N/m" for kp in pads) + " |")
    print("|---|" + "---|" * len(pads))
    for i, f in enumerate(d0.bands.nominal_Hz):
        print(f"| {f:g} | " + " | ".join(f"{r['decay'][kp].en15461_midspan_dB_per_m[i]:.2f} / "
                                         f"{r['decay'][kp].en15461_sleeper_dB_per_m[i]:.2f}" for kp in pads) + " |")
    for init in INITIAL:
        if (pads[0], init) not in r["runs"]:
            continue
        cm = r["runs"][(pads[0], init)]["wavelength_cm"]
        for p in REPORTED + (None,):
            runs = [r["runs"][(kp, init)] for kp in pads]
            at = [p if p is not None else float(run["passages"][-1]) for run in runs]
            if p is None and all(a >= REPORTED[-1] for a in at):
                continue
            when = f"after {p:,} passages" if p is not None else "after the last block of each run"
            print(f"\n{init} rail {when}: rail band level / effective roughness with the {r['wheel']} wheel "
                  "(dB re 1 um) / indicator re Table 1 (dB)")
            print("| band (cm) | " + " | ".join(f"{kp:.3g} N/m" + ("" if p is not None else f", {a:,.0f}")
                                             for kp, a in zip(pads, at)) + " |")
            print("|---|" + "---|" * len(pads))
            for i, c in enumerate(cm):
                cells = []
                for run, a in zip(runs, at):
                    rail, eff, rel = (_at(run, k, a)[i] for k in ("rail", "effective", "indicator_re"))
                    cells.append(" / ".join("-" if not np.isfinite(v) else f"{v:{fmt}}"
                                            for v, fmt in ((rail, ".1f"), (eff, ".1f"), (rel, "+.1f"))))
                print(f"| {c:g} | " + " | ".join(cells) + " |")
    print(f"\noverall track-noise indicator against Table 1's pad ({REFERENCE:.3g} N/m), {r['wheel']} wheel, "
          "linear (A-weighted in pad_tradeoff_overall.csv):")
    for line in answer(r):
        print(line)


def _plot(path: Path, r: dict[str, Any]) -> Path:
    plt = pyplot()
    pads = r["pads"]
    fig, ((a1, a2), (a3, a4)) = plt.subplots(2, 2, figsize=PAGE)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(pads)))
    for kp, c in zip(pads, colours):
        d = r["decay"][kp]
        a1.semilogy(np.arange(d.bands.nominal_Hz.size), d.en15461_midspan_dB_per_m, "o-", color=c,
                    label=f"{kp:.3g} N/m")
    d0 = r["decay"][pads[0]]
    a1.set_xticks(np.arange(d0.bands.nominal_Hz.size))
    a1.set_xticklabels([f"{f:g}" for f in d0.bands.nominal_Hz], rotation=60)
    a1.set_xlabel("one-third-octave band (Hz)")
    a1.set_ylabel("EN 15461 decay rate, mid-span (dB/m)")
    a1.set_title("(a) Track decay rate per pad")
    a1.legend(fontsize="small")
    for ax, init, title in ((a2, "smooth", "(b) From a smooth rail"), (a3, "random", "(c) From the ISO 3095 limit")):
        if (pads[0], init) not in r["runs"]:
            continue
        x = r["runs"][(pads[0], init)]["wavelength_cm"]
        for kp, c in zip(pads, colours):
            run = r["runs"][(kp, init)]
            last = float(run["passages"][-1])
            for p, ls in ((REPORTED[0], "--"), (last, "-")):
                y = _at(run, "rail", p)
                ok = np.isfinite(y)
                if ok.any():
                    ax.plot(x[ok], y[ok], ls, color=c, label=f"{kp:.3g} N/m, {p:,.0f}" if kp in (pads[0], pads[-1])
                            else None)
        wavelength_axis(ax, x)
        ax.set_ylabel("rail band level re 1 µm (dB)")
        ax.set_title(f"{title}: rail roughness after {REPORTED[0]:,} passages (dashed)\nand after the last block "
                     "of each run (solid)")
        ax.legend(fontsize="small")
    for init, ls in zip(INITIAL, ("-", "--")):
        for kp, c in zip(pads, colours):
            run = r["runs"].get((kp, init))
            if run is not None:
                a4.plot(run["passages"], run["overall_re"], ls, color=c,
                        label=f"{kp:.3g} N/m" if init == INITIAL[0] else None)
    a4.axhline(0.0, color="0.5", lw=0.8)
    a4.set_xlabel("passages")
    a4.set_ylabel(f"track-noise indicator re {REFERENCE:.3g} N/m (dB)")
    a4.set_title(f"(d) Overall indicator, {r['wheel']} wheel (solid: smooth rail, dashed: ISO 3095 limit)")
    a4.legend(fontsize="small")
    fig.suptitle("Rail pad trade-off at 40 m/s")
    return save_png(fig, path)
