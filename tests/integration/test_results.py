"""Results of a run recomputed independently: results.nc, summary.csv, report.png, the figures' style."""

import csv
import math
import re
import struct
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.components.roughness import LEVEL_FLOOR_DB
from railrough.orchestrator.app import results, style
from railrough.orchestrator.app.runner import run
from railrough.orchestrator.cosim.records import RecordLog

ROOT = Path(__file__).resolve().parents[2]
N = SMALL_GRID
L = 0.6
#: Nominal band wavelengths (cm) of the 64-point grid over 0.6 m: bands j = 2 .. 17.
NOMINAL_CM = [63, 50, 40, 31.5, 25, 20, 16, 12.5, 10, 8, 6.3, 5, 4, 3.15, 2.5, 2]


def iso3095_table() -> dict[float, float]:
    """The limit of components/data/iso3095_limit.csv, wavelength (cm) -> level (dB re 1 um)."""
    lines = (ROOT / "components" / "data" / "iso3095_limit.csv").read_text().splitlines()
    rows = list(csv.reader(line for line in lines if line and not line.startswith("#")))
    assert rows[0] == ["wavelength_cm", "level_dB_re_1um"]
    return {float(a): float(b) for a, b in rows[1:]}


def fft_band_mean_squares(r: np.ndarray, length_m: float, centres: np.ndarray) -> np.ndarray:
    """Band mean squares (m^2) straight from numpy's FFT, harmonic n in the band of n / L; NaN: no harmonic."""
    npts = r.size
    c = np.fft.fft(r) / npts
    n = np.arange(1, npts // 2 + 1)
    ms = 2 * np.abs(c[n]) ** 2
    if npts % 2 == 0:
        ms[-1] = np.abs(c[npts // 2]) ** 2
    out = []
    for f in centres:
        j = round(10 * math.log10(f))
        inside = (n / length_m >= 10 ** ((j - 0.5) / 10)) & (n / length_m < 10 ** ((j + 0.5) / 10))
        out.append(ms[inside].sum() if inside.any() else math.nan)
    return np.array(out)


@pytest.fixture(scope="module")
def out(small_scenario, tmp_path_factory):
    directory = tmp_path_factory.mktemp("results")
    scenario = directory / "small.toml"
    scenario.write_text(small_scenario(seed=5, passages=20000))
    result = run(scenario, directory / "run", backend="local", quiet=True, plots=True)
    assert result.finished
    return directory / "run"


@pytest.fixture(scope="module")
def ds(out):
    with xr.open_dataset(out / "results.nc") as data:
        return data.load()


def read_summary(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_x_is_i_l_over_n(ds):
    x = ds["x"].values
    assert x.size == N and x[0] == 0.0
    np.testing.assert_allclose(x, np.arange(N) * L / N, rtol=1e-15, atol=0)
    assert x[-1] == pytest.approx(L - L / N, rel=1e-15)  # periodic: x = L is x = 0


def test_the_mean_wear_is_the_mean_of_each_block_s_wear(ds):
    wear = ds["wear"].values
    assert np.all(wear[1:] > 0)  # the blocks wore the rail
    np.testing.assert_allclose(ds["wear_mean"].values, wear.mean(axis=1), rtol=1e-15, atol=0)


def test_band_levels_and_spectrum_recomputed_from_the_recorded_profile(ds):
    centres = ds["band"].values
    for block in (0, ds.sizes["block"] - 1):
        r = ds["roughness"].values[block]
        expected = fft_band_mean_squares(r, L, centres)
        got = 1e-12 * 10 ** (ds["band_level"].values[block] / 10)
        # Compared as mean squares; a band without prescribed roughness holds only round-off (about -340 dB),
        # under the floor of a level (-80 dB, 0.1 nm rms: LEVEL_FLOOR_DB), where the level is NaN.
        below = expected < 1e-12 * 10 ** (LEVEL_FLOOR_DB / 10)
        assert np.all(np.isnan(got[below])) and (below.any() or block > 0)  # the initial profile has such bands
        np.testing.assert_allclose(got[~below], expected[~below], rtol=1e-9, atol=1e-12 * np.mean(r**2))
        np.testing.assert_array_equal(np.isnan(got[~below]), np.isnan(expected[~below]))
        c = np.fft.fft(r) / N
        amp = 2 * np.abs(c[1:N // 2 + 1])
        amp[-1] /= 2
        got = 1e-6 * 10 ** (ds["spectrum_level"].values[block] / 20)
        np.testing.assert_allclose(got, amp, rtol=1e-9, atol=1e-12 * np.sqrt(np.mean(r**2)))
    # n / L = 1.67 n per metre: nothing in the 50, 40 and 25 cm bands, and NaN says so.
    empty = ds["wavelength_cm"].values[np.isnan(ds["band_level"].values[-1])]
    assert list(empty) == [50.0, 40.0, 25.0]
    assert np.all(np.isnan(ds["band_level"].values[:, [1, 2, 4]]))
    for name in ("band_level", "spectrum_level", "band_exceedance"):
        values = ds[name].values
        assert not np.any(values == -200.0) and not np.any(np.isinf(values)), name


def test_bands_carry_their_nominal_wavelength_and_centre(ds):
    assert list(ds["wavelength_cm"].values) == NOMINAL_CM
    assert ds["wavelength_cm"].attrs["units"] == "cm"
    assert "wavelength_cm" in ds["band_level"].coords and "wavelength_cm" in ds["band_exceedance"].coords
    j = np.arange(2, 18)
    np.testing.assert_allclose(ds["band"].values, 10 ** (j / 10), rtol=1e-14)
    np.testing.assert_allclose(100 / ds["band"].values, NOMINAL_CM, rtol=0.012)
    by_name = ds["band_level"].swap_dims(band="wavelength_cm")
    assert by_name.sel(wavelength_cm=31.5).values[-1] == ds["band_level"].values[-1, 3]


def assert_cf_attributes(ds) -> None:
    """Every variable and coordinate has a long_name, every numeric one its units (CF)."""
    for name in list(ds.variables):
        attrs = ds[name].attrs
        assert attrs.get("long_name"), name
        if ds[name].dtype.kind in "fiub":
            assert "units" in attrs, name


def test_every_variable_and_coordinate_has_units_and_a_long_name(ds):
    assert_cf_attributes(ds)
    assert ds["block"].attrs["units"] == "1"


def test_one_wavenumber_convention_cycles_per_metre(ds):
    """The harmonics and the bands alike: cycles per metre (1 / wavelength), n / L and 10^(j/10)."""
    assert ds["harmonic"].attrs["units"] == ds["band"].attrs["units"] == "1/m"
    assert "cycles per metre" in ds["harmonic"].attrs["long_name"] and "cycles per metre" in ds["band"].attrs["long_name"]
    np.testing.assert_array_equal(ds["harmonic"].values, np.arange(1, N // 2 + 1) / L)
    np.testing.assert_allclose(1.0 / ds["band"].values * 100, ds["wavelength_cm"].values, rtol=0.13)


def test_exceedance_is_level_minus_the_iso_limit(ds):
    table = iso3095_table()
    limit = np.array([table.get(cm, np.nan) for cm in ds["wavelength_cm"].values])
    assert list(np.isnan(limit)) == [True, True] + [False] * 14  # 63 and 50 cm: ISO 3095 has no limit
    np.testing.assert_array_equal(ds["band_limit"].values, limit)
    levels, exceedance = ds["band_level"].values, ds["band_exceedance"].values
    assert exceedance.shape == levels.shape == (3, 16)
    both = ~np.isnan(levels) & ~np.isnan(limit)
    np.testing.assert_allclose(exceedance[both], (levels - limit)[both], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.isnan(exceedance), ~both)
    # The scenario starts 30 dB under the limit in every limited band that holds a harmonic.
    np.testing.assert_allclose(exceedance[0][both[0]], -30.0, atol=1e-9)


def _value(field: str) -> float:
    return math.nan if field == "" else float(field)


def test_summary_columns_match_the_netcdf(out, ds):
    rows = read_summary(out / "summary.csv")
    assert len(rows) == ds.sizes["block"]
    names = [f"L_{v:g}cm_dB" for v in ds["wavelength_cm"].values]
    assert names[:5] == ["L_63cm_dB", "L_50cm_dB", "L_40cm_dB", "L_31.5cm_dB", "L_25cm_dB"]
    header = list(rows[0])
    start = header.index("max_exceedance_band_cm") + 1  # the band levels, then the noise columns (test_noise_results)
    assert header[start:start + len(names)] == names and header[0] == "block"
    assert header[start + len(names)] == "Lcombined_63cm_dB" and header[-1] == f"f_{names[-1][2:-3]}_Hz"
    for k, row in enumerate(rows):
        got = np.array([_value(row[n]) for n in names])
        np.testing.assert_array_equal(got, ds["band_level"].values[k])
        assert row["L_40cm_dB"] == ""  # NaN: an empty field, never a number
        assert _value(row["rms_m"]) == ds["rms"].values[k]
        assert _value(row["passages"]) == ds["passages"].values[k]
        np.testing.assert_array_equal(_value(row["speed_m_s"]), ds["speed_m_s"].values[k])
        assert _value(row["max_abs_roughness_m"]) == np.abs(ds["roughness"].values[k]).max()
        exc = ds["band_exceedance"].values[k]
        assert _value(row["max_exceedance_dB"]) == np.nanmax(exc)
        assert float(row["max_exceedance_band_cm"]) == ds["wavelength_cm"].values[np.nanargmax(exc)]
    assert rows[0]["speed_m_s"] == "" and rows[0]["wear_mean_m"] == ""  # inputs: no block has used them yet
    assert "nan" not in (out / "summary.csv").read_text().lower()


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_every_run_folder_has_a_one_page_report(out):
    for name in results.PLOTS:
        assert (out / name).stat().st_size > 10_000, name
    width, height = png_size(out / "report.png")
    assert (width, height) == (int(style.PAGE[0] * style.DPI), int(style.PAGE[1] * style.DPI))


def test_a_new_run_removes_the_plots_of_an_earlier_one(small_scenario, tmp_path):
    scenario = tmp_path / "small.toml"
    scenario.write_text(small_scenario(seed=5, passages=10000))
    for name in results.PLOTS:
        (tmp_path / "o").mkdir(exist_ok=True)
        (tmp_path / "o" / name).write_bytes(b"an earlier run")
    assert run(scenario, tmp_path / "o", backend="local", quiet=True, plots=False).finished
    assert not any((tmp_path / "o" / name).exists() for name in results.PLOTS)
    assert (tmp_path / "o" / "summary.csv").exists()


def report_of(out, ds):
    """``report.png``'s figure of the run in ``out`` (results ``ds``), drawn again from its record log."""
    log = RecordLog(out, "records")
    try:
        constants = {"period": np.array([L]), "band_centre": ds["band"].values,
                     "band_limit": ds["band_limit"].values, "band_wavelength": ds["wavelength_cm"].values / 100,
                     "wavenumber": ds["harmonic"].values}
        return results.report_figure(log, constants, {"railrough": "x", "status": "finished"})
    finally:
        log.close()


def test_report_panels_show_the_results(out, ds):
    fig = report_of(out, ds)
    try:
        assert len(fig.axes) == 4
        profile, spectrum, bands, rms = fig.axes
        np.testing.assert_array_equal(profile.lines[-1].get_ydata(), ds["roughness"].values[-1] * 1e6)
        np.testing.assert_array_equal(profile.lines[-1].get_xdata(), ds["x"].values)
        np.testing.assert_array_equal(spectrum.lines[-1].get_ydata(), ds["spectrum_level"].values[-1])
        # (b) and (c) share their axis: the wavelength, decreasing to the right, ticked at the bands
        np.testing.assert_allclose(spectrum.lines[-1].get_xdata(), 100.0 * L / np.arange(1, N // 2 + 1), rtol=1e-15)
        assert spectrum.get_xlim() == bands.get_xlim()
        assert spectrum.get_xlabel() == "wavelength L / n of the harmonic (cm)"
        final, limit = bands.lines[1], bands.lines[2]
        np.testing.assert_array_equal(final.get_xdata(), NOMINAL_CM)
        np.testing.assert_array_equal(final.get_ydata(), ds["band_level"].values[-1])
        np.testing.assert_array_equal(limit.get_ydata(), ds["band_limit"].values)
        left, right = bands.get_xlim()
        assert left > right  # wavelength decreases to the right
        # 16 bands: every other one labelled (from the longest), the rest ticked
        assert [t.get_text() for t in bands.get_xticklabels()] == [f"{v:g}" for v in NOMINAL_CM[::2]]
        assert sorted(bands.xaxis.get_minorticklocs()) == sorted(NOMINAL_CM[1::2])
        for ax in (spectrum, bands):  # a legend entry for each line drawn, and only those
            assert [t.get_text() for t in ax.get_legend().get_texts()] == [line.get_label() for line in ax.lines]
        assert "50, 40, 25 cm" in bands.get_xlabel()
        worst = np.nanmax(ds["band_exceedance"].values[-1])
        assert f"{-worst:.1f} dB under" in bands.get_title()
        np.testing.assert_array_equal(rms.lines[0].get_xdata(), ds["passages"].values)
        np.testing.assert_allclose(rms.lines[0].get_ydata(), ds["rms"].values * 1e6, rtol=1e-15)
    finally:
        style.pyplot().close(fig)


def synthetic_log(directory: Path, levels: np.ndarray) -> RecordLog:
    log = RecordLog(directory, "records", {"time": 1, "step_size": 1, "max_change": 1, "roughness": 8,
                                           "rms": 1, "band_level": levels.shape[1]})
    for k, row in enumerate(levels):
        log.append({"time": 100.0 * k, "step_size": 100.0 * (k > 0), "max_change": 0.0,
                    "roughness": np.cos(np.arange(8) + k) * 1e-6, "rms": 1e-6, "band_level": row})
    return log


def test_summary_without_nominal_wavelengths_and_an_exceedance_above_the_limit(tmp_path):
    levels = np.array([[np.nan, 1.0, -5.0], [np.nan, 20.0, 3.0]])
    log = synthetic_log(tmp_path, levels)
    try:
        constants = {"band_centre": np.array([10 ** 0.4, 10 ** 0.5, 10 ** 0.6]),
                     "band_limit": np.array([17.1, 15.0, np.nan])}
        results.write_results(tmp_path, log, constants, {}, {"railrough": "x"}, plots=False)
        rows = read_summary(tmp_path / "summary.csv")
        assert list(rows[0])[-3:] == ["L_band1_dB", "L_band2_dB", "L_band3_dB"]
        assert [r["max_exceedance_dB"] for r in rows] == ["-14.0", "5.0"]
        assert [r["max_exceedance_band_cm"] for r in rows] == ["", ""]  # no nominal wavelengths recorded
        with xr.open_dataset(tmp_path / "results.nc") as ds:
            assert "wavelength_cm" not in ds
            np.testing.assert_array_equal(ds["band_exceedance"].values, [[np.nan, -14.0, np.nan],
                                                                         [np.nan, 5.0, np.nan]])
        constants["band_wavelength"] = np.array([0.4, 0.315, 0.25])
        results.write_csv(tmp_path / "named.csv", log, constants)
        rows = read_summary(tmp_path / "named.csv")
        assert list(rows[0])[-3:] == ["L_40cm_dB", "L_31.5cm_dB", "L_25cm_dB"]
        assert [r["max_exceedance_band_cm"] for r in rows] == ["31.5", "31.5"]
        fig = results.report_figure(log, constants, {"railrough": "x", "status": "failed after block 1: boom"})
        assert "above the ISO 3095 limit in 1 band, most by 5.0 dB at 31.5 cm" in fig.axes[2].get_title()
        assert "failed after block 1" in fig._suptitle.get_text()
        style.pyplot().close(fig)
        long = ("failed after block 84 (840,000 passages): contact: fmi2DoStep returned discard: contact: "
                "ValueError: rail curvature at grid point 239 gives 1/R_eff = -0.03255 1/m <= 0, so no Hertzian "
                "contact exists there; the roughness is 1.2e-05 m at its worst. Use model 'transient2d' or "
                "shorter blocks\nsecond line of a traceback")
        fig = results.report_figure(log, constants, {"railrough": "x", "status": long})
        fig.canvas.draw()
        title = fig._suptitle
        box = title.get_window_extent(fig.canvas.get_renderer())
        assert box.x0 >= 0 and box.x1 <= fig.bbox.width  # the subtitle fits the page
        assert "840,000 passages" in title.get_text() and "traceback" not in title.get_text()
        style.pyplot().close(fig)
    finally:
        log.close()


APP = ROOT / "orchestrator" / "app"
FIGURE_MODULES = sorted((APP / "paper").glob("fig*.py")) + [APP / "results.py", APP / "decay.py"]
assert len(FIGURE_MODULES) == 10, FIGURE_MODULES


@pytest.mark.parametrize("path", FIGURE_MODULES, ids=lambda p: p.name)
def test_every_figure_takes_its_look_from_the_style_module(path):
    text = path.read_text()
    assert re.search(r"from \.+style import", text), "draws through railrough.orchestrator.app.style"
    for pattern in (r"fontsize=\d", r"\blw=", r"linewidth=", r"\.grid\(", r"dpi=", r"figsize=\(", r"rcParams",
                    r"matplotlib\.use", r"savefig"):
        assert not re.search(pattern, text), f"{path.name} sets its own {pattern}"


def test_the_style_is_installed():
    plt = style.pyplot()
    for key, value in style.STYLE.items():
        assert plt.rcParams[key] == value, key


def test_results_record_every_parameter_as_the_scenario_sets_it(tmp_path, small_scenario):
    import xarray as xr

    from railrough.orchestrator.app.runner import run

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=3).replace("[run]", "[pad]\nstiffness_N_m = 2.0e8\n\n[run]"))
    run(scen, tmp_path / "o", backend="local", quiet=True, plots=False, overrides={"passages": 10000.0})
    from railrough.components.config import parameter_table as table
    from railrough.components.config.scenario import flatten, load_scenario

    flat = load_scenario(scen).flat_physics()
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:
        attrs = dict(ds.attrs)
    import railrough

    assert attrs["railrough_version"] == railrough.__version__
    from railrough.components.config import signal_table as signals

    vehicle = {s.declaration: s.name for s in signals.vehicle_signals()}
    for component in ("track", "contact"):
        for name, value in flat.items():
            key = name.partition("[")[0]
            if key in vehicle:  # the vehicle supplies it per block: the vehicle's parameter, the others' input
                assert f"{component}.{name}" not in attrs
                vname = vehicle[key] + ("[1]" if signals.by_name(vehicle[key]).per_wheel else "")
                assert attrs[f"vehicle.vehicle.{vname}"] == value, name
                continue
            got = attrs[f"{component}.{name}"]
            assert got == value or np.isclose(got, value, rtol=0, atol=0), (component, name)
    assert attrs["track.pad.stiffness_N_m"] == 2.0e8
    assert attrs["store.initial.seed"] == 3 and attrs["store.initial.kind"] == "random"
    assert attrs["vehicle.vehicle.creepage_long[1]"] == table.by_key("contact.creepage_long").default
    assert attrs["vehicle.vehicle.speed_m_s"] == 40.0 and attrs["track.cache.directory"] == ""
    per_bay = [d for d in table.PHYSICS if d.kind == "reals" and d.empty]  # empty on the paper's single bay
    assert len(per_bay) == 4 and len(flatten(table.default_document())) == len(table.PHYSICS) - len(per_bay)


def test_passages_count_vehicles_and_wheel_passages_count_their_wheels(tmp_path, small_scenario):
    """FMI time counts vehicle passages (every wheel once); the results give the wheel passages beside."""
    import csv

    import xarray as xr

    from railrough.orchestrator.app.runner import run

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=8, passages=20000).replace(
        "[run]", "[operation]\nwheel_offsets_m = [0.0, 2.7, 6.1]\n\n[run]"))
    run(scen, tmp_path / "o", backend="local", quiet=True, plots=False)
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:
        np.testing.assert_array_equal(ds["passages"].values, [0.0, 10000.0, 20000.0])
        np.testing.assert_array_equal(ds["wheel_passages"].values, [0.0, 30000.0, 60000.0])
        assert ds["static_load_N"].dims == ("block", "wheel") and ds.sizes["wheel"] == 3
        assert "vehicle passages" in ds.attrs["time_unit"]
    with open(tmp_path / "o" / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["wheel_passages"] for r in rows] == ["0.0", "30000.0", "60000.0"]


def test_every_figure_writes_its_units_in_parentheses():
    """One bracket style for units in the axis labels of every figure: "(mm)", never "[mm]"."""
    found = []
    for path in sorted((ROOT / "orchestrator" / "app").rglob("*.py")):
        for n, line in enumerate(path.read_text().splitlines(), start=1):
            if re.search(r"set_[xy]?label\(|set_label\(", line) and re.search(r"\[[^\]{}]*[A-Za-zµ/]+\]\"", line):
                found.append(f"{path.name}:{n}: {line.strip()}")
    assert found == []


def test_a_smooth_initial_rail_has_no_legend_entry_without_a_line(small_scenario, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text(small_scenario(seed=1).replace('kind = "random"', 'kind = "smooth"'))
    out = tmp_path / "o"
    assert run(scenario, out, backend="local", quiet=True, plots=False).finished
    with xr.open_dataset(out / "results.nc") as ds:
        fig = report_of(out, ds)
    try:
        _, spectrum, bands, _ = fig.axes
        for ax in (spectrum, bands):
            labels = [t.get_text() for t in ax.get_legend().get_texts()]
            assert "initial" not in labels and labels == [line.get_label() for line in ax.lines]
        assert "the initial profile has no level" in spectrum.get_title()
    finally:
        style.pyplot().close(fig)


def _readme_outputs() -> set[str]:
    """The names in the first column of the README's table "Outputs of a run"."""
    text = (ROOT / "README.md").read_text()
    table = text[text.index("## Outputs of a run"):].split("\n\n")[2]
    names = set()
    for row in table.splitlines()[2:]:
        names |= {n.rstrip("/").split("/")[0] for n in re.findall(r"`([^`]+)`", row.split("|")[1])}
    return names


def test_the_readme_lists_every_file_a_run_writes(out):
    written = {p.name for p in out.iterdir()}
    assert written and written <= _readme_outputs(), written - _readme_outputs()
