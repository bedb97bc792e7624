"""A driven wheelset's torsion against a rigid one: does a torsional mode fix the frequency of the growth?

Table 1's track, one wheel from a smooth rail, the default contact on the profile; per mean creepage
(:data:`CREEPAGES`: traction from 0.1 % to 1 %) and speed (:data:`SPEEDS`) two runs of :data:`PASSAGES`
passages in blocks of :data:`BLOCK` (the cases of one grid sweep on ``--workers`` dask workers, in
``OUT/torsion_runs/sweep_<digest>``; the same command resumes them): the wheel on a rigid wheelset
(``wheelset.model = "rigid"``, the creepage constant along the passage) and on a driven wheelset
(``"torsion"``, :data:`DRIVE`: the ``[wheelset]`` defaults, two 110 kg m2 wheels on a 5.5 MN m/rad axle,
and a traction drive coupled to the opposite wheel, whose inertia and coupling are assumed values of a
metro traction motor behind its gear stage, stated in :data:`DRIVE`; the opposite rail smooth).

From each run (:func:`railrough.orchestrator.app.studies.grinding_interval.analyse`): the band levels at
the end, the fastest-growing wavelength among the harmonics within 30 dB of the highest (1 cm to 63 cm)
and its frequency ``V / lambda``, its growth rate in dB per 10^6 passages.  For the driven wheelset also
the creepage fluctuation at that wavelength in the last block: the loop of creepage and force solved again
on the final profile under the track's forces for it (:func:`railrough.components.vehicle.wheelset.
wheelset_passage`), its harmonic's amplitude over the mean creepage; and the wheelset's own modes
(the undamped eigenfrequencies of its matrices).

Files: ``torsion_bands.csv`` (``creepage, speed_m_s, torsion, wavelength_cm, band_level_dB``: the last
block), ``torsion_summary.csv`` (one row per run: ``creepage, speed_m_s, torsion, fastest_wavelength_cm,
fastest_frequency_Hz, fastest_growth_dB_per_1e6, creepage_fluctuation``), ``torsion.png``; the command
prints the summary and, per creepage, how far the fastest-growing frequency and wavelength spread over the
speeds with and without the torsion.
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
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.components.vehicle.wheelset import Wheelset, WheelsetError, wheelset_passage

from ..paper.output import save_csv
from ..style import PAGE, pyplot, save_png
from ..sweep import read_sweep, run_sweep
from .grinding_interval import analyse, finished_cases, spread

DESCRIPTION = ("a driven wheelset's torsion against a rigid wheelset, creepages 0.1-1 % at 30-80 m/s: the "
               "fastest-growing wavelength and frequency, the creepage fluctuation")
#: Options of ``railrough study torsion`` beside ``--out`` and ``--scenario``: (flag, type, help).
OPTIONS = (("--passages", "float", "passages of each run (default 1e6)"),
           ("--block", "float", "passages per block (default 10,000)"),
           ("--speeds", "floats", "speeds [m/s], comma-separated (default 30,40,60,80)"),
           ("--creepages", "floats", "mean creepages, comma-separated (default 0.001,0.003,0.006,0.01)"),
           ("--workers", "int", "dask workers running the cases (default: the CPUs)"))
CREEPAGES = (0.001, 0.003, 0.006, 0.01)
SPEEDS = (30.0, 40.0, 60.0, 80.0)
MODELS = ("rigid", "torsion")
PASSAGES = 1_000_000
BLOCK = 10_000
#: The driven wheelset (assumed values, not a measured bogie): a traction motor's rotor of 8 kg m2 behind a
#: gear ratio of 6.5 (8 x 6.5^2 = 338 kg m2 at the axle), coupled with 2.0 MN m/rad at the axle (a flexible
#: coupling and the gears' mesh), damping ratio 0.05; the axle and wheels are the [wheelset] defaults.
DRIVE = {"wheelset.model": "torsion", "wheelset.drive_inertia_kg_m2": 338.0,
         "wheelset.drive_stiffness_N_m_rad": 2.0e6, "wheelset.drive_damping_ratio": 0.05,
         "wheelset.opposite_rail": "smooth"}


def _sweep_document(base: dict[str, Any], creepages, speeds) -> str:
    document = {"base": apply_dotted({}, base),
                "sweep": {"mode": "grid", "backend": "local", "plots": False,
                          "keys": {"contact.creepage_long": list(creepages), "operation.speed_m_s": list(speeds),
                                   "wheelset.model": list(MODELS)}}}
    return toml_text(document)


def modes_Hz(params) -> list[float]:
    """The driven wheelset's undamped eigenfrequencies above 0 Hz (its free rotation left out) [Hz]."""
    M, _, K = Wheelset.of(params.replace(**DRIVE)).matrices()
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return sorted(float(np.sqrt(v) / (2 * np.pi)) for v in w2 if v > 1e-6 * max(w2.max(), 1.0))


def fluctuation(params, roughness: np.ndarray, creepage: float, speed: float, wavelength: float,
                track: WheelTrackInteraction | None = None) -> float:
    """The driven wheelset's creepage fluctuation at ``wavelength`` on the profile ``roughness``: the harmonic's
    amplitude over the mean creepage (the loop solved under the track's forces for that profile; ``track``:
    the interaction at ``speed``, built here if not given); NaN where the loop does not close there."""
    p = params.replace(**{**DRIVE, "operation.speed_m_s": speed, "contact.creepage_long": creepage})
    force = np.maximum((track or WheelTrackInteraction(p)).solve(roughness).force, 0.0)
    try:
        res = wheelset_passage(p, force, roughness, [creepage], [0.0], [0.0], Wheelset.of(p), "smooth")
    except WheelsetError:
        return float("nan")  # the loop does not close on that profile (a rail past the model's validity)
    n = int(round(p.period_m / wavelength))
    spectrum = np.fft.rfft(res.creepage[0]) / res.creepage.shape[1]
    return float(2.0 * abs(spectrum[n]) / abs(creepage)) if 0 < n < spectrum.size else float("nan")


def compare(out_dir: Path, params, settings: dict[str, Any] | None = None, passages: float = PASSAGES,
            block: float = BLOCK, speeds=SPEEDS, creepages=CREEPAGES, workers: int | None = None,
            quiet: bool = True) -> dict[str, Any]:
    """Run (or resume) every case and analyse it (module notes)."""
    root = Path(out_dir).resolve() / "torsion_runs"
    drive = {k: v for k, v in DRIVE.items() if k != "wheelset.model"}
    base = {**(settings or {}), **drive, "run.passages": float(passages), "run.block": float(block),
            "run.operator_cache": str(root / "operators")}
    text = _sweep_document(base, tuple(float(c) for c in creepages), tuple(float(v) for v in speeds))
    work = root / f"sweep_{hashlib.sha256(text.encode()).hexdigest()[:12]}"
    work.mkdir(parents=True, exist_ok=True)
    (work / "torsion.toml").write_text(text)
    result = run_sweep(read_sweep(work / "torsion.toml"), work, workers=workers,
                       resume=(work / "sweep.json").is_file(), quiet=quiet)
    return {**collect(work, params), "wall_time_s": result["wall_time_s"], "workers": result["workers"]}


def collect(work: Path, params) -> dict[str, Any]:
    """The study's quantities from the runs of a sweep folder ``work``."""
    plan = json.loads((Path(work) / "sweep.json").read_text())
    document = tomllib.loads((Path(work) / "torsion.toml").read_text())
    runs, tracks = {}, {}  # the track's interaction, built once per speed
    for case, ds in finished_cases(work):
        c = case["coords"]
        key = (float(c["contact.creepage_long"]), float(c["operation.speed_m_s"]), str(c["wheelset.model"]))
        run = runs[key] = analyse(ds)
        run["profile"] = ds["roughness"].values[-1]
        if key[2] == "torsion" and np.isfinite(run["fastest_wavelength_m"]):
            if key[1] not in tracks:
                tracks[key[1]] = WheelTrackInteraction(params.replace(**{"operation.speed_m_s": key[1]}))
            run["fluctuation"] = fluctuation(params, run["profile"], key[0], key[1], run["fastest_wavelength_m"],
                                             tracks[key[1]])
        else:
            run["fluctuation"] = 0.0
    values = plan["values"]
    return {"creepages": tuple(float(v) for v in values["contact.creepage_long"]),
            "speeds": tuple(float(v) for v in values["operation.speed_m_s"]), "runs": runs,
            "modes_Hz": modes_Hz(params), "passages": float(document["base"]["run"]["passages"]),
            "block": float(document["base"]["run"]["block"]), "work": Path(work), "wall_time_s": float("nan"),
            "workers": 0}


def spreads(result: dict[str, Any], creepage: float, model: str) -> tuple[float, float] | None:
    """Largest over smallest fastest-growing frequency and wavelength over the speeds (None: fewer than two)."""
    return spread([result["runs"][(creepage, v, model)] for v in result["speeds"]
                   if (creepage, v, model) in result["runs"]])


def answer(result: dict[str, Any]) -> list[str]:
    lines = [f"driven wheelset: modes at {', '.join(f'{f:.1f}' for f in result['modes_Hz'])} Hz"]
    for c in result["creepages"]:
        for model in MODELS:
            cells = [f"{v:g} m/s: {100 * r['fastest_wavelength_m']:.2f} cm, {r['fastest_frequency_Hz']:.0f} Hz"
                     for v in result["speeds"] if (r := result["runs"].get((c, v, model))) is not None]
            s = spreads(result, c, model)
            verdict = "" if s is None else (f"; frequency spread x{s[0]:.2f}, wavelength spread x{s[1]:.2f}: the "
                                            + ("frequency" if s[0] < s[1] else "wavelength") + " stays fixed")
            lines.append(f"creepage {100 * c:g} %, {model}: " + "; ".join(cells) + verdict)
    return lines


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    """Run (or resume) the study and write its files into ``out_dir`` (module notes)."""
    return write(out_dir, compare(out_dir, params, settings, quiet=kwargs.pop("quiet", False), **kwargs))


def write(out_dir: Path, r: dict[str, Any]) -> list[Path]:
    out = Path(out_dir)
    band_rows, summary_rows = [], []
    for (c, v, model), run in sorted(r["runs"].items()):
        code = float(MODELS.index(model))
        nb = run["wavelength_cm"].size
        band_rows.append(np.column_stack([np.full(nb, c), np.full(nb, v), np.full(nb, code), run["wavelength_cm"],
                                          run["levels"][-1]]))
        summary_rows.append([c, v, code, 100 * run["fastest_wavelength_m"], run["fastest_frequency_Hz"],
                             run["fastest_rate"], run["fluctuation"]])
    bands = save_csv(out / "torsion_bands.csv", "creepage,speed_m_s,torsion,wavelength_cm,band_level_dB", band_rows)
    summary = save_csv(out / "torsion_summary.csv", "creepage,speed_m_s,torsion,fastest_wavelength_cm,"
                       "fastest_frequency_Hz,fastest_growth_dB_per_1e6,creepage_fluctuation", np.array(summary_rows))
    png = _plot(out / "torsion.png", r)
    ran = (f"on {r['workers']} workers: {r['wall_time_s']:.0f} s" if np.isfinite(r["wall_time_s"]) and r["workers"]
           else f"(read from {r['work']})")
    print(f"{len(r['runs'])} runs of {r['passages']:,.0f} passages in blocks of {r['block']:,.0f} {ran}")
    print("| creepage | speed (m/s) | wheelset | fastest (cm) | V/lambda (Hz) | dB/10^6 | creepage fluctuation |")
    print("|---" * 7 + "|")
    for (c, v, model), run in sorted(r["runs"].items()):
        print(f"| {100 * c:g} % | {v:g} | {model} | {100 * run['fastest_wavelength_m']:.2f} | "
              f"{run['fastest_frequency_Hz']:.0f} | {run['fastest_rate']:.1f} | {run['fluctuation']:.3f} |")
    for line in answer(r):
        print(line)
    return [bands, summary, png]


def _plot(path: Path, r: dict[str, Any]) -> Path:
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=PAGE)
    colours = dict(zip(r["creepages"], plt.cm.viridis(np.linspace(0.0, 0.9, len(r["creepages"])))))
    for c in r["creepages"]:
        for model, style in zip(MODELS, ("--", "-")):
            vs = [v for v in r["speeds"] if (c, v, model) in r["runs"]]
            a1.plot(vs, [r["runs"][(c, v, model)]["fastest_frequency_Hz"] for v in vs], style, marker="o",
                    color=colours[c], label=f"{100 * c:g} %, {model}")
            a2.plot(vs, [100 * r["runs"][(c, v, model)]["fastest_wavelength_m"] for v in vs], style, marker="o",
                    color=colours[c])
    for f in r["modes_Hz"]:
        a1.axhline(f, color="0.6", lw=0.8)
    a1.set_xlabel("speed (m/s)")
    a1.set_ylabel("V / lambda of the fastest-growing harmonic (Hz)")
    a1.set_title("(a) Fastest-growing frequency (dashed: rigid wheelset;\ngrey: the driven wheelset's modes)")
    a1.legend(fontsize="x-small", ncol=2)
    a2.set_xlabel("speed (m/s)")
    a2.set_ylabel("fastest-growing wavelength (cm)")
    a2.set_title(f"(b) Its wavelength, after {r['passages']:,.0f} passages")
    return save_png(fig, path)
