"""How rough a rail gets between two grindings: 10^7 passages per pad, speed and initial rail.

For the pads :data:`PADS` (a soft 100 MN/m, Table 1's or the scenario's, a
stiff 1.2 GN/m), the speeds :data:`SPEEDS` (30, 40, 60, 80 m/s) and two
initial rails (smooth, and random at the ISO 3095 limit: ``run.initial.kind =
"random"``, seed 0), one co-simulation run each (in-process slaves, the
default contact on the profile) of :data:`PASSAGES` passages in blocks of
:data:`BLOCK`, the cases of one grid sweep on ``--workers`` dask workers
(:mod:`..sweep`) in ``OUT/grinding_interval_runs/sweep_<digest>``, one folder per set of
runs (the options and the scenario): the same command again resumes its cases
where they stopped, other options leave the earlier runs where they are.

From each run:

- the band levels against passages and MGT (wheel passages times the axle
  load, twice the block's mean static wheel load over ``g``, in 10^6 t);
- the growth rate per band (dB per 10^6 passages), the least-squares slope of
  the band level over the blocks of the *linear range*: from a quarter to half
  of the passages before the first block in which a wheel loses contact (the
  linear track model holds to there; the whole run if it never does).  The
  second half is left out because there the corrugation is large enough for
  the contact to make its harmonics, which in dB grow faster than the
  corrugation itself (``docs/grinding.md``);
- the fastest-growing wavelength: the harmonic of the bay between 1 cm and
  63 cm whose level grows fastest over the same blocks, among those whose
  level at the window's end is within :data:`SIGNIFICANT_DB` of the highest
  (a harmonic worn down towards nothing has a steep dB slope, but no
  roughness), and its frequency ``V / lambda``; the growth is called unstable
  where that rate is at least :data:`UNSTABLE` times the rate of a harmonic
  growing in proportion to the passages over the window (``20 lg(N2 / N1)``
  over ``N2 - N1``: the forced wear from a smooth rail);
- the passages until a band first exceeds the ISO 3095 limit by more than
  :data:`ISO_MARGIN_DB` (the random rail starts on it);
- the peak-to-valley height in the wavelength ranges of the acceptance of
  rail reprofiling (:data:`RANGES_MM`: 10-30, 30-100, 100-300 and 300-1000 mm,
  EN 13231-3:2012 / EN 13231-2:2020), by
  :func:`railrough.components.roughness.range_peak_to_valley`, and with
  ``--limits FILE`` (CSV ``wavelength_min_mm, wavelength_max_mm, limit_mm``:
  the peak-to-valley limits of the acceptance class the user works to) the
  passages until each range first exceeds its limit.  The standards' values
  are not embedded: the study uses the ones the user gives.

Files: ``grinding_interval_bands.csv`` (``pad_stiffness_N_m, speed_m_s,
initial, passages, mgt, wavelength_cm, band_level_dB, exceedance_dB,
growth_dB_per_1e6``; ``initial`` 0 smooth, 1 random; the blocks at
:data:`REPORTED` passages and the last), ``grinding_interval_ptv.csv``
(``pad_stiffness_N_m, speed_m_s, initial, passages, mgt, ptv_<lo>_<hi>_mm_um``
per range, every recorded block), ``grinding_interval_summary.csv`` (one row
per run: its fastest-growing wavelength, frequency and growth rate, the
passages to the ISO 3095 exceedance, to the first loss of contact and to each
range's limit, NaN for never), ``grinding_interval.png``; the command prints
the summary and whether the fastest-growing frequency or wavelength stays
fixed as the speed changes.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.config.parameters import apply_dotted
from railrough.components.config.scenario import toml_text
from railrough.components.roughness import range_peak_to_valley

from ...cosim.guards import RunError
from ..paper.growth import pinned_pinned_Hz
from ..paper.output import save_csv
from ..style import PAGE, pyplot, save_png
from ..sweep import read_sweep, run_sweep

DESCRIPTION = ("a grinding cycle: 10^7 passages for a soft, Table 1's and a stiff pad at 30-80 m/s from a smooth "
               "and an ISO 3095 rail; growth rates, fastest-growing wavelength, passages to the limits")
#: Options of ``railrough study grinding-interval`` beside ``--out`` and ``--scenario``: (flag, type, help).
OPTIONS = (("--passages", "float", "passages of each run (default 1e7)"),
           ("--block", "float", "passages per block (default 10,000)"),
           ("--speeds", "floats", "speeds [m/s], comma-separated (default 30,40,60,80)"),
           ("--pads", "floats", "pad stiffnesses [N/m], comma-separated (default 1e8,<the scenario's>,1.2e9)"),
           ("--initial", "strs", "initial rails, comma-separated: smooth, random (default both)"),
           ("--workers", "int", "dask workers running the cases (default: the CPUs)"),
           ("--limits", "str", "CSV of peak-to-valley limits: wavelength_min_mm, wavelength_max_mm, limit_mm"))
SOFT, STIFF = 1.0e8, 1.2e9
SPEEDS = (30.0, 40.0, 60.0, 80.0)
INITIAL = ("smooth", "random")
PASSAGES = 10_000_000
BLOCK = 10_000
REPORTED = (100_000, 300_000, 1_000_000, 3_000_000, 10_000_000)
RANGES_MM = ((10.0, 30.0), (30.0, 100.0), (100.0, 300.0), (300.0, 1000.0))
ISO_MARGIN_DB = 1.0
#: The wavelengths the fastest-growing harmonic is sought among [m] (the bands the results report).
SEARCH_M = (0.01, 0.63)
#: ... and only among the harmonics whose level at the window's end is at most this far below the highest
#: there [dB]: a harmonic worn down to almost nothing has a dB slope that says nothing of growth.
SIGNIFICANT_DB = 30.0
#: A harmonic grows by itself (an instability, not the wear it is forced to) where its rate is at least this
#: many times that of a harmonic growing in proportion to the passages over the same window.
UNSTABLE = 1.2
G = 9.81


def read_limits(path: str | Path) -> dict[tuple[float, float], float]:
    """Peak-to-valley limits [m] by wavelength range [mm] from a CSV of ``wavelength_min_mm,
    wavelength_max_mm, limit_mm`` (a header line; ranges among :data:`RANGES_MM`).

    Raises
    ------
    RunError
        A file that cannot be read, a range that is not one of :data:`RANGES_MM`, a limit outside (0, 1] mm.
    """
    path = Path(path)
    try:
        rows = np.atleast_2d(np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2))
    except (OSError, ValueError) as exc:
        raise RunError(f"--limits {path}: not a readable CSV of wavelength_min_mm, wavelength_max_mm, "
                       f"limit_mm ({exc})") from None
    if rows.shape[1] != 3:
        raise RunError(f"--limits {path}: {rows.shape[1]} columns; expected 3 (wavelength_min_mm, "
                       "wavelength_max_mm, limit_mm)")
    out = {}
    for i, (lo, hi, lim) in enumerate(rows, start=2):
        if (lo, hi) not in RANGES_MM:
            raise RunError(f"--limits {path}, line {i}: range {lo:g}-{hi:g} mm is not one of "
                           + ", ".join(f"{a:g}-{b:g}" for a, b in RANGES_MM) + " mm")
        if not (np.isfinite(lim) and 0.0 < lim <= 1.0):
            raise RunError(f"--limits {path}, line {i}: limit_mm = {float(lim)!r}; allowed (0, 1] mm")
        out[(float(lo), float(hi))] = float(lim) * 1e-3
    return out


#: The part of the passages before the first loss of contact over which the growth rates are fitted.
WINDOW = (0.25, 0.5)


def linear_range(passages: np.ndarray, loss: np.ndarray) -> np.ndarray:
    """The blocks of the linear range (module notes) as a boolean mask."""
    lost = np.flatnonzero(np.asarray(loss) > 0)
    end = float(passages[lost[0] - 1]) if lost.size and lost[0] > 0 else (0.0 if lost.size else passages[-1])
    return (passages >= WINDOW[0] * end) & (passages <= WINDOW[1] * end) & (passages > 0)


def growth_rate(passages: np.ndarray, levels: np.ndarray, window: np.ndarray) -> np.ndarray:
    """Least-squares slope of ``levels`` (blocks, m) over the blocks of ``window`` [dB per 10^6 passages];
    NaN where fewer than three blocks of the window have a level."""
    x = np.asarray(passages, dtype=float)[window] / 1e6
    y = np.asarray(levels, dtype=float)[window]
    ok = np.isfinite(y)
    n = ok.sum(axis=0)
    xm = np.where(ok, x[:, None], 0.0)
    ym = np.where(ok, y, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mx, my = xm.sum(axis=0) / n, ym.sum(axis=0) / n
        sxy = (np.where(ok, (x[:, None] - mx) * (y - my), 0.0)).sum(axis=0)
        sxx = (np.where(ok, (x[:, None] - mx) ** 2, 0.0)).sum(axis=0)
        slope = sxy / sxx
    return np.where((n >= 3) & (sxx > 0), slope, np.nan)


def first_passages(passages: np.ndarray, over: np.ndarray) -> float:
    """The passages of the first block where ``over`` is true (NaN: never)."""
    hit = np.flatnonzero(over)
    return float(passages[hit[0]]) if hit.size else float("nan")


def analyse(ds, limits: dict[tuple[float, float], float] | None = None) -> dict[str, Any]:
    """The study's quantities of one run's results (an xarray Dataset of ``results.nc``)."""
    passages = ds["passages"].values.astype(float)
    speed = float(ds["speed_m_s"].values[-1])
    axle_t = 2.0 * ds["static_load_N"].values.mean(axis=-1) / G / 1e3  # per block [t]; NaN before the first
    wheel_passages = ds["wheel_passages"].values
    mgt = np.where(wheel_passages > 0, wheel_passages * axle_t / 1e6, 0.0)
    loss = ds["loss_of_contact"].values
    window = linear_range(passages, loss)
    levels = ds["band_level"].values
    band_rate = growth_rate(passages, levels, window)
    wavelength = 1.0 / ds["harmonic"].values  # the coordinate is n / L, cycles per metre
    spectrum = ds["spectrum_level"].values
    spectrum_rate = growth_rate(passages, spectrum, window)
    last = np.flatnonzero(window)[-1] if window.any() else 0
    inside = (wavelength >= SEARCH_M[0]) & (wavelength <= SEARCH_M[1])
    top = np.nanmax(np.where(inside, spectrum[last], np.nan)) if np.isfinite(spectrum[last][inside]).any() else np.nan
    search = inside & np.isfinite(spectrum_rate) & (spectrum[last] >= top - SIGNIFICANT_DB)
    if search.any():
        n = int(np.flatnonzero(search)[np.argmax(spectrum_rate[search])])
        fastest = (float(wavelength[n]), float(speed / wavelength[n]), float(spectrum_rate[n]))
    else:
        fastest = (np.nan, np.nan, np.nan)
    x = ds["x"].values
    length = float(x[1] - x[0]) * x.size
    ptv = range_peak_to_valley(ds["roughness"].values, length, [(a * 1e-3, b * 1e-3) for a, b in RANGES_MM])
    exceed = ds["band_exceedance"].values
    iso = first_passages(passages, np.nanmax(np.where(np.isfinite(exceed), exceed, -np.inf), axis=1)
                         > ISO_MARGIN_DB)
    over = {r: first_passages(passages, ptv[:, i] > limits[r]) if limits and r in limits else float("nan")
            for i, r in enumerate(RANGES_MM)}
    p_window = passages[window]
    proportional = (20.0 * np.log10(p_window[-1] / p_window[0]) / ((p_window[-1] - p_window[0]) / 1e6)
                    if p_window.size >= 2 else np.nan)
    return {"passages": passages, "mgt": mgt, "mgt_per_passage": float(mgt[-1] / max(passages[-1], 1.0)),
            "speed": speed, "wavelength_cm": ds["wavelength_cm"].values, "levels": levels, "exceedance": exceed,
            "band_rate": band_rate, "window": window, "fastest_wavelength_m": fastest[0],
            "fastest_frequency_Hz": fastest[1], "fastest_rate": fastest[2],
            "proportional_rate": float(proportional),
            "unstable": bool(np.isfinite(proportional) and fastest[2] >= UNSTABLE * proportional),
            "iso_passages": iso, "loss_passages": first_passages(passages, loss > 0), "ptv": ptv,
            "limit_passages": over, "rms": ds["rms"].values}


def _sweep_document(base: dict[str, Any], pads, speeds, initial) -> str:
    document = {"base": apply_dotted({}, base),
                "sweep": {"mode": "grid", "backend": "local", "plots": False,
                          "keys": {"pad.stiffness_N_m": list(pads), "operation.speed_m_s": list(speeds),
                                   "run.initial.kind": list(initial)}}}
    return toml_text(document)


def compare(out_dir: Path, params, settings: dict[str, Any] | None = None, passages: float = PASSAGES,
            block: float = BLOCK, speeds=SPEEDS, pads=None, initial=INITIAL, workers: int | None = None,
            limits: str | None = None, quiet: bool = True) -> dict[str, Any]:
    """Run (or resume) every case of the study and analyse it (module notes)."""
    table1 = float(params.pad.stiffness_N_m)
    pads = tuple(sorted({float(p) for p in (pads if pads is not None else (SOFT, table1, STIFF))}))
    speeds, initial = tuple(float(v) for v in speeds), tuple(initial)
    bad = [i for i in initial if i not in INITIAL]
    if bad:
        raise RunError(f"--initial {','.join(bad)}: allowed {', '.join(INITIAL)}")
    given = read_limits(limits) if limits else {}
    root = Path(out_dir).resolve() / "grinding_interval_runs"
    base = {**(settings or {}), "run.passages": float(passages), "run.block": float(block),
            "run.initial.seed": int((settings or {}).get("run.initial.seed", 0)),
            "run.operator_cache": str(root / "operators")}
    text = _sweep_document(base, pads, speeds, initial)
    # one folder per set of runs: other options never clear the runs of earlier ones, the same resume them
    work = root / f"sweep_{hashlib.sha256(text.encode()).hexdigest()[:12]}"
    work.mkdir(parents=True, exist_ok=True)
    sweep_file = work / "grinding_interval.toml"
    sweep_file.write_text(text)
    result = run_sweep(read_sweep(sweep_file), work, workers=workers, resume=(work / "sweep.json").is_file(),
                       quiet=quiet)
    return {**collect(work, params, given, failed=result["failed"]), "wall_time_s": result["wall_time_s"],
            "workers": result["workers"]}


def collect(work: Path, params, limits: dict[tuple[float, float], float] | None = None,
            failed: dict[str, str] | None = None) -> dict[str, Any]:
    """The study's quantities from the runs of a sweep folder ``work`` (its ``sweep.json`` and cases' results)."""
    plan = json.loads((Path(work) / "sweep.json").read_text())
    values = plan["values"]
    document = tomllib.loads((Path(work) / "grinding_interval.toml").read_text())
    runs = {}
    for case, ds in finished_cases(work):
        c = case["coords"]
        key = (float(c["pad.stiffness_N_m"]), float(c["operation.speed_m_s"]), str(c["run.initial.kind"]))
        runs[key] = analyse(ds, limits)
        runs[key]["failed"] = (failed or {}).get(case["name"])
    pads = tuple(float(v) for v in values["pad.stiffness_N_m"])
    pp = {kp: pinned_pinned_Hz(params.replace(**{"pad.stiffness_N_m": kp})) for kp in pads}
    return {"pads": pads, "speeds": tuple(float(v) for v in values["operation.speed_m_s"]),
            "initial": tuple(values["run.initial.kind"]), "runs": runs, "limits": dict(limits or {}),
            "table1_pad": float(params.pad.stiffness_N_m), "pinned_pinned_Hz": pp, "wall_time_s": float("nan"),
            "workers": 0, "passages": float(document["base"]["run"]["passages"]),
            "block": float(document["base"]["run"]["block"]), "work": Path(work)}


def finished_cases(work: Path):
    """Each case of the sweep folder ``work`` that has results: its entry of ``sweep.json`` and its
    ``results.nc`` loaded (an xarray Dataset)."""
    # xarray/netCDF4, loaded when results are read or written
    import xarray as xr

    for case in json.loads((Path(work) / "sweep.json").read_text())["cases"]:
        nc = Path(work) / case["name"] / "results.nc"
        if nc.is_file():
            with xr.open_dataset(nc) as ds:
                yield case, ds.load()


def _at(run: dict[str, Any], passages: float) -> int | None:
    hit = np.flatnonzero(np.isclose(run["passages"], passages))
    return int(hit[0]) if hit.size else None


def fixed_what(result: dict[str, Any], pad: float, initial: str) -> tuple[float, float] | None:
    """The spread (largest over smallest) of the fastest-growing frequency and of its wavelength
    over the speeds at which the growth is unstable, for one pad and initial rail (None: fewer than two)."""
    return spread([result["runs"][(pad, v, initial)] for v in result["speeds"]
                   if (pad, v, initial) in result["runs"] and result["runs"][(pad, v, initial)]["unstable"]])


def spread(rows) -> tuple[float, float] | None:
    """Largest over smallest fastest-growing frequency and wavelength of the runs ``rows`` (None: fewer than
    two with both)."""
    f = np.array([r["fastest_frequency_Hz"] for r in rows])
    lam = np.array([r["fastest_wavelength_m"] for r in rows])
    ok = np.isfinite(f) & np.isfinite(lam)
    if ok.sum() < 2:
        return None
    return float(f[ok].max() / f[ok].min()), float(lam[ok].max() / lam[ok].min())


def answer(result: dict[str, Any]) -> list[str]:
    """Per pad and initial rail: the fastest-growing wavelength and frequency at each speed, and which stays fixed."""
    lines = []
    for init in result["initial"]:
        for kp in result["pads"]:
            cells = []
            for v in result["speeds"]:
                r = result["runs"].get((kp, v, init))
                if r is not None:
                    cells.append(f"{v:g} m/s: {100 * r['fastest_wavelength_m']:.2f} cm, "
                                 f"{r['fastest_frequency_Hz']:.0f} Hz" + ("" if r["unstable"] else " (not unstable)"))
            spread = fixed_what(result, kp, init)
            verdict = ("; fewer than two speeds grow unstably" if spread is None else
                       f"; frequency spread x{spread[0]:.2f}, wavelength spread x{spread[1]:.2f}: the "
                       + ("frequency" if spread[0] < spread[1] else "wavelength") + " stays fixed")
            lines.append(f"{init} rail, pad {kp:.3g} N/m (pinned-pinned {result['pinned_pinned_Hz'][kp]:.0f} Hz): "
                         + "; ".join(cells) + verdict)
    return lines


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    """Run (or resume) the study and write its files into ``out_dir`` (module notes)."""
    return write(out_dir, compare(out_dir, params, settings, quiet=kwargs.pop("quiet", False), **kwargs))


def write(out_dir: Path, r: dict[str, Any]) -> list[Path]:
    """The study's files from its quantities (:func:`compare` or :func:`collect`), and its printed tables."""
    out = Path(out_dir)
    band_rows, ptv_rows, summary_rows = [], [], []
    for (kp, v, init), run in sorted(r["runs"].items()):
        code = float(INITIAL.index(init))
        nb = run["wavelength_cm"].size
        shown = sorted({i for i in (_at(run, p) for p in REPORTED) if i is not None} | {run["passages"].size - 1})
        for i in shown:
            band_rows.append(np.column_stack([np.full(nb, kp), np.full(nb, v), np.full(nb, code),
                                              np.full(nb, run["passages"][i]), np.full(nb, run["mgt"][i]),
                                              run["wavelength_cm"], run["levels"][i], run["exceedance"][i],
                                              run["band_rate"]]))
        nk = run["passages"].size
        ptv_rows.append(np.column_stack([np.full(nk, kp), np.full(nk, v), np.full(nk, code), run["passages"],
                                         run["mgt"], run["ptv"] * 1e6]))
        summary_rows.append([kp, v, code, 100 * run["fastest_wavelength_m"], run["fastest_frequency_Hz"],
                             run["fastest_rate"], run["proportional_rate"], float(run["unstable"]), run["iso_passages"], run["loss_passages"],
                             *[run["limit_passages"][rg] for rg in RANGES_MM], run["passages"][-1],
                             run["rms"][-1] * 1e6])
    ranges = ",".join(f"ptv_{a:g}_{b:g}_mm_um" for a, b in RANGES_MM)
    bands = save_csv(out / "grinding_interval_bands.csv", "pad_stiffness_N_m,speed_m_s,initial,passages,mgt,"
                     "wavelength_cm,band_level_dB,exceedance_dB,growth_dB_per_1e6", band_rows)
    ptv = save_csv(out / "grinding_interval_ptv.csv", "pad_stiffness_N_m,speed_m_s,initial,passages,mgt," + ranges,
                   ptv_rows)
    limits = ",".join(f"passages_to_limit_{a:g}_{b:g}_mm" for a, b in RANGES_MM)
    summary = save_csv(out / "grinding_interval_summary.csv",
                       "pad_stiffness_N_m,speed_m_s,initial,fastest_wavelength_cm,fastest_frequency_Hz,"
                       "fastest_growth_dB_per_1e6,proportional_growth_dB_per_1e6,unstable,"
                       f"passages_to_iso3095,passages_to_loss_of_contact,{limits},"
                       "passages_run,rms_um", np.array(summary_rows))
    png = _plot(out / "grinding_interval.png", r)
    _print(r)
    return [bands, ptv, summary, png]


def _print(r: dict[str, Any]) -> None:
    def passages(p):
        return "never" if not np.isfinite(p) else f"{p:,.0f}"

    if np.isfinite(r["wall_time_s"]):
        ran = (f"on {r['workers']} workers" if r["workers"] else "(every case had finished before)")
        ran += f": {r['wall_time_s']:.0f} s"
    else:
        ran = f"(read from {r['work']})"
    print(f"{len(r['runs'])} runs of {r['passages']:,.0f} passages in blocks of {r['block']:,.0f} {ran}")
    head = " / ".join(f"{a:g}-{b:g} mm" for a, b in RANGES_MM)
    print("| initial | pad (N/m) | speed (m/s) | fastest (cm) | V/lambda (Hz) | dB/10^6 (in proportion) | to ISO 3095 +"
          f"{ISO_MARGIN_DB:g} dB (MGT) | to loss of contact | peak-to-valley at the end (um): {head} | rms (um) |")
    print("|---" * 10 + "|")
    for (kp, v, init), run in sorted(r["runs"].items(), key=lambda t: (INITIAL.index(t[0][2]), t[0][0], t[0][1])):
        stopped = f" (stopped at {run['passages'][-1]:,.0f})" if run["failed"] else ""
        iso = run["iso_passages"]
        print(f"| {init} | {kp:.3g} | {v:g} | {100 * run['fastest_wavelength_m']:.2f} | "
              f"{run['fastest_frequency_Hz']:.0f} | {run['fastest_rate']:.1f} ({run['proportional_rate']:.1f})"
              + ("" if run["unstable"] else ", not unstable") + f" | {passages(iso)}"
              + (f" ({iso * run['mgt_per_passage']:.1f})" if np.isfinite(iso) else "")
              + f" | {passages(run['loss_passages'])} | "
              + " / ".join(f"{p:.1f}" for p in run["ptv"][-1] * 1e6) + f" | {run['rms'][-1] * 1e6:.1f}{stopped} |")
    if r["limits"]:
        print("passages until the peak-to-valley height first exceeds the given limit:")
        for (kp, v, init), run in sorted(r["runs"].items()):
            print(f"  {init}, {kp:.3g} N/m, {v:g} m/s: " + "; ".join(
                f"{a:g}-{b:g} mm ({r['limits'][(a, b)] * 1e3:g} mm): {passages(run['limit_passages'][(a, b)])}"
                for a, b in RANGES_MM if (a, b) in r["limits"]))
    for line in answer(r):
        print(line)


def _plot(path: Path, r: dict[str, Any]) -> Path:
    plt = pyplot()
    fig, ((a1, a2), (a3, a4)) = plt.subplots(2, 2, figsize=PAGE)
    colours = dict(zip(r["speeds"], plt.cm.viridis(np.linspace(0.0, 0.9, len(r["speeds"])))))
    styles = dict(zip(r["pads"], ("--", "-", ":", "-.")))
    markers = {"smooth": "o", "random": "s"}
    for (kp, v, init), run in sorted(r["runs"].items()):
        ax = a1 if init == "smooth" else a2
        ax.semilogy(run["mgt"][1:], run["rms"][1:] * 1e6, styles.get(kp, "-"), color=colours[v],
                    label=f"{kp:.3g} N/m, {v:g} m/s" if init == "smooth" else None)
    for ax, init in ((a1, "smooth"), (a2, "random")):
        ax.set_xlabel("MGT (passages x axle load)")
        ax.set_ylabel("rms roughness (µm)")
        ax.set_title(f"({'a' if init == 'smooth' else 'b'}) From a {'smooth rail' if init == 'smooth' else 'rail at the ISO 3095 limit'}")
    a1.legend(fontsize="x-small", ncol=2)
    for kp in r["pads"]:
        for init in r["initial"]:
            vs = [v for v in r["speeds"] if (kp, v, init) in r["runs"]]
            f = [r["runs"][(kp, v, init)]["fastest_frequency_Hz"] for v in vs]
            iso = [r["runs"][(kp, v, init)]["iso_passages"] * r["runs"][(kp, v, init)]["mgt_per_passage"] for v in vs]
            line, = a3.plot(vs, f, styles.get(kp, "-"), marker=markers[init], label=f"{kp:.3g} N/m, {init}")
            calm = [(v, fv) for v, fv in zip(vs, f) if not r["runs"][(kp, v, init)]["unstable"]]
            if calm:
                a3.plot(*zip(*calm), linestyle="none", marker=markers[init], markersize=9, markerfacecolor="white",
                        color=line.get_color())
            a4.plot(vs, iso, styles.get(kp, "-"), marker=markers[init], label=f"{kp:.3g} N/m, {init}")
        a3.axhline(r["pinned_pinned_Hz"][kp], color="0.6", lw=0.8, ls=styles.get(kp, "-"))
    v = np.array(r["speeds"])
    for lam in (0.03, 0.05, 0.1):
        a3.plot(v, v / lam, color="0.8", lw=0.8)
        a3.annotate(f"{100 * lam:g} cm", (v[-1], v[-1] / lam), fontsize="x-small", color="0.5")
    a3.set_xlabel("speed (m/s)")
    a3.set_ylabel("V / lambda of the fastest-growing harmonic (Hz)")
    a3.set_title("(c) Fastest-growing frequency (open: not unstable; grey: fixed\nwavelengths; horizontal: each pad's pinned-pinned)")
    a3.legend(fontsize="x-small")
    a4.set_xlabel("speed (m/s)")
    a4.set_ylabel(f"MGT until a band exceeds ISO 3095 by {ISO_MARGIN_DB:g} dB")
    a4.set_title("(d) Until the ISO 3095 limit (missing: never within the run)")
    a4.legend(fontsize="x-small")
    fig.suptitle(f"A grinding cycle: {r['passages']:,.0f} passages in blocks of {r['block']:,.0f}")
    return save_png(fig, path)
