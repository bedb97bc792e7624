"""The noise quantities of a run's results, ``railrough contact-filter`` and ``railrough study pad-tradeoff``."""

import csv
import math

import numpy as np
import pytest
import xarray as xr

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.filter import contact_filter
from railrough.orchestrator.app.runner import run
from railrough.orchestrator.cli import main

WHEEL_CSV = "wavelength_cm,level_dB\n63,1.5\n31.5,-2.25\n8,3.0\n3.15,-4.5\n"


@pytest.fixture(scope="module")
def out(small_scenario, tmp_path_factory):
    directory = tmp_path_factory.mktemp("noise")
    (directory / "wheel.csv").write_text(WHEEL_CSV)
    text = small_scenario(seed=3, passages=20000)
    text += '\n[run.noise]\nwheel_roughness = "csv"\nwheel_roughness_file = "wheel.csv"\n'
    text += "\n[wheel]\nstatic_load_N = 73150.0\n"
    (directory / "s.toml").write_text(text)
    assert run(directory / "s.toml", directory / "run", backend="local", quiet=True, plots=True).finished
    return directory / "run"


def test_combined_and_effective_roughness_by_hand(out):
    with xr.open_dataset(out / "results.nc") as ds:
        level = ds["band_level"].values
        cm = ds["wavelength_cm"].values
        comb, eff = ds["band_combined_level"].values, ds["band_effective_level"].values
        flt, f = ds["band_contact_filter"].values, ds["band_frequency"].values
        wheel = ds["band_wheel_level"].values
        centre = ds["band"].values
        for name in ("band_combined_level", "band_effective_level", "band_contact_filter", "band_frequency"):
            assert ds[name].dims == ("block", "band") and ds[name].attrs["units"] in ("dB", "Hz")
    given = {63.0: 1.5, 31.5: -2.25, 8.0: 3.0, 3.15: -4.5}
    for i, c in enumerate(cm):
        if c in given:
            assert wheel[i] == given[c]
        else:
            assert np.isnan(wheel[i]) and np.isnan(comb[:, i]).all()
    # 31.5 cm: both present; an energy sum by hand in the last block
    i = int(np.flatnonzero(cm == 31.5)[0])
    hand = 10 * math.log10(10 ** (level[-1, i] / 10) + 10 ** (-2.25 / 10))
    assert comb[-1, i] == pytest.approx(hand, abs=1e-9)
    # the smooth-rail-like initial state: 30 dB under the limit, still an energy sum
    assert comb[0, i] == pytest.approx(10 * math.log10(10 ** (level[0, i] / 10) + 10 ** (-2.25 / 10)), abs=1e-9)
    # the 50 cm band holds no harmonic of the 0.6 m bay: no combined level although the wheel gives none either
    assert np.isnan(comb[:, cm == 50]).all()
    # the filter of 73.15 kN on Table 1's wheel and rail head, DPRS, and the effective level
    p = load_parameters()
    ref = contact_filter("dprs", np.rint(10 * np.log10(centre)).astype(int), 73150.0, p.wheel.radius_m,
                         p.contact.transverse_radius_m, elastic_from_params(p).e_star, p.contact.width_m).level_dB
    assert flt[-1] == pytest.approx(ref, abs=1e-12)
    assert np.allclose(eff, comb + flt, equal_nan=True)
    # f = c / lambda at 40 m/s, block 0 (no vehicle recorded) at the scenario's speed
    assert f == pytest.approx(np.broadcast_to(40.0 * centre, f.shape), rel=1e-12)


def test_summary_columns_named_like_the_band_levels(out):
    with open(out / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    with xr.open_dataset(out / "results.nc") as ds:
        eff, f = ds["band_effective_level"].values, ds["band_frequency"].values
    for prefix, unit in (("Lcombined_", "dB"), ("Leffective_", "dB"), ("A_", "dB"), ("f_", "Hz")):
        assert f"{prefix}31.5cm_{unit}" in rows[0] and f"{prefix}2cm_{unit}" in rows[0]
    assert float(rows[-1]["Leffective_31.5cm_dB"]) == pytest.approx(eff[-1, 3], abs=0)
    assert rows[-1]["Leffective_50cm_dB"] == ""  # NaN: an empty field
    assert float(rows[1]["f_8cm_Hz"]) == pytest.approx(f[1, 9])


def test_the_wheel_file_is_checked_with_the_scenario(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[run.noise]\nwheel_roughness = "csv"\n')
    assert main(["validate", str(bad)]) == 1
    assert "run.noise.wheel_roughness = 'csv': needs run.noise.wheel_roughness_file" in capsys.readouterr().out
    bad.write_text('[run.noise]\nwheel_roughness = "steel"\n')
    assert main(["validate", str(bad)]) == 1
    assert "run.noise.wheel_roughness" in capsys.readouterr().out


def test_contact_filter_command(tmp_path, capsys):
    assert main(["contact-filter", "--normal-force", "73150", "--wheel-radius", "0.4613", "--out", str(tmp_path),
                 "--cnossos"]) == 0
    text = capsys.readouterr().out
    assert "| 3.15 |" in text and "within 3 dB down to" in text and "CNOSSOS-EU" in text
    data = np.loadtxt(tmp_path / "contact_filter.csv", delimiter=",", skiprows=1)
    assert data.shape == (35, 6) and np.all(np.abs(data[:8, 1]) < 0.05)  # 0 dB at long wavelengths
    assert (tmp_path / "contact_filter.png").stat().st_size > 10_000
    assert (tmp_path / "cnossos_contact_filter.csv").is_file()


@pytest.mark.parametrize("argv, words", [
    (["--normal-force", "-5"], ["--normal-force", "(0, 500000]"]),
    (["--normal-force", "1e5", "--wheel-radius", "3"], ["--wheel-radius", "[0.2, 1.5]"]),
    (["--normal-force", "1e5", "--strips", "1"], ["--strips", "[2, 64]"]),
    (["--normal-force", "1e5", "--set", "contact.transverse_radius_m=0"], ["contact.transverse_radius_m"]),
])
def test_contact_filter_command_rejects_bad_input(argv, words, capsys):
    assert main(["contact-filter", *argv]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") >= 1 and all(w in err for w in words)


@pytest.mark.slow
def test_pad_tradeoff_numbers_come_from_the_runs(tmp_path):
    from railrough.orchestrator.app.studies import pad_tradeoff as pt

    pads = (1.1e8, 1.9e9)
    paths = pt.make(tmp_path, load_parameters(), {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 31},
                    pads=pads, passages=100_000, block=50_000, points_per_band=4, initial=("smooth",))
    assert [p.name for p in paths] == ["pad_tradeoff_decay.csv", "pad_tradeoff_bands.csv", "pad_tradeoff_overall.csv",
                                       "pad_tradeoff.png"]
    bands = np.loadtxt(tmp_path / "pad_tradeoff_bands.csv", delimiter=",", skiprows=1)
    decay = np.loadtxt(tmp_path / "pad_tradeoff_decay.csv", delimiter=",", skiprows=1)
    overall = np.loadtxt(tmp_path / "pad_tradeoff_overall.csv", delimiter=",", skiprows=1)
    for kp in (*pads, pt.REFERENCE):
        with xr.open_dataset(tmp_path / "pad_tradeoff_runs" / f"pad_{kp:g}_smooth" / "results.nc") as ds:
            rail = ds["band_level"].values[-1]
            eff = ds["band_effective_level"].values[-1]
        rows = bands[(bands[:, 0] == kp) & (bands[:, 2] == 100_000)]
        assert np.allclose(rows[:, 5], rail, equal_nan=True) and np.allclose(rows[:, 6], eff, equal_nan=True)
        # the indicator from the CSV's own numbers: L_eff + 20 lg f - 10 lg D, D of the pad in the band of f
        d = decay[decay[:, 0] == kp]
        table = {round(10 * math.log10(f)): v for f, v in zip(d[:, 1], d[:, 2])}
        for row in rows:
            n = math.floor(10 * math.log10(row[4]) + 0.5)
            if n in table and np.isfinite(row[6]):
                # the CSV keeps 9 significant digits
                assert row[7] == pytest.approx(row[6] + 20 * math.log10(row[4]) - 10 * math.log10(table[n]), abs=1e-5)
    # the decay rates differ between pads (the runs' tracks differ), and the overall difference is their sum
    ref = overall[overall[:, 0] == pt.REFERENCE]
    stiff = overall[overall[:, 0] == 1.9e9]
    assert stiff[0, 4] == pytest.approx(stiff[0, 3] - ref[0, 3], abs=1e-5)
    assert stiff[0, 4] < -1.0  # the stiff pad's higher decay rate at equal (initial) roughness


def test_sweep_results_carry_the_combined_and_effective_roughness(out, tmp_path):
    """Two cases of a sweep (the same run folder twice): sweep.nc's data and sweep.csv take the last block's levels."""
    from types import SimpleNamespace

    from railrough.orchestrator.app import sweep_results

    source = tmp_path / "sweep.toml"
    sweep = SimpleNamespace(shape=(2,), keys=("pad.stiffness_N_m",), mode="zip", source=source, base_name="",
                            backend="local", quantity="rms")
    plans = [SimpleNamespace(name=n, directory=out, coords={"pad.stiffness_N_m": kp})
             for n, kp in (("a", 1.1e8), ("b", 3.5e8))]
    ds = sweep_results.combine(sweep, plans, {"a": {"status": "finished"}, "b": {"status": "finished"}})
    with xr.open_dataset(out / "results.nc") as run_ds:
        eff = run_ds["band_effective_level"].values[-1]
        assert np.allclose(ds["band_effective_level"].values[1], eff, equal_nan=True)
        assert np.allclose(ds["band_combined_level"].values[0], run_ds["band_combined_level"].values[-1],
                           equal_nan=True)
    rows = list(csv.DictReader(sweep_results._csv_text(ds, sweep, plans).splitlines()))
    assert float(rows[0]["Leffective_31.5cm_dB"]) == pytest.approx(eff[3], abs=0)
    assert rows[1]["Lcombined_50cm_dB"] == "" and "Lcombined_2cm_dB" in rows[0]
