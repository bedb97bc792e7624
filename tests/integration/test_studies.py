"""Studies beyond the paper: ``speed-spread`` (a spread of speeds blurs frequency-fixed growth, not
wavelength-fixed) and ``sleeper-ripples`` (the ripples before the sleeper are converged)."""

import csv

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.cli import main

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

SMALL = "[numerics]\ngrid_points = 64\nmin_wavelength_m = {lam!r}\n"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("spread")
    scen = out / "small.toml"
    scen.write_text(SMALL.format(lam=0.6 / 31))
    assert main(["study", "speed-spread", "--scenario", str(scen), "--out", str(out)]) == 0
    return out


def test_the_spread_runs_every_speed_for_its_share(study):
    with xr.open_dataset(study / "speed_spread_runs" / "spread" / "results.nc") as ds:
        speeds, blocks = ds["speed_m_s"].values[1:], ds["block_size"].values[1:]
    passages = {c: blocks[speeds == c].sum() for c in np.unique(speeds)}
    assert sorted(passages) == [float(c) for c in range(34, 47)]
    assert all(abs(p - 100_000 / 13) <= 1000.0 for p in passages.values())
    with xr.open_dataset(study / "speed_spread_runs" / "single" / "results.nc") as ds:
        assert np.all(ds["speed_m_s"].values[1:] == 40.0)


def test_frequency_fixed_growth_is_blurred_and_wavelength_fixed_growth_stays(study, capsys):
    k, single, spread = np.loadtxt(study / "speed_spread_spectrum.csv", delimiter=",", skiprows=1).T
    f_pp = 1069.0  # the first pinned-pinned frequency of Table 1 (docs/track.md, railrough paper fig1)
    band = (k >= 2 * np.pi * f_pp / 46) & (k <= 2 * np.pi * f_pp / 34)
    sleeper = np.isin(np.rint(k * 0.6 / (2 * np.pi)), [1, 2, 3])
    assert band.sum() >= 4 and sleeper.sum() == 3
    change = np.abs(spread - single)
    assert np.all(change[sleeper] < 1.5)
    assert change[band].mean() > 2.0 * change[sleeper].mean()
    wavelength, b1, b2 = np.loadtxt(study / "speed_spread_bands.csv", delimiter=",", skiprows=1).T
    assert np.all(np.diff(wavelength) < 0) and np.all(np.isfinite(b1 + b2))
    # a band level is the mean square of its harmonics: the 31.5 cm band (centre 10^0.5 1/m, edges
    # 10^0.45 = 2.82 .. 10^0.55 = 3.55 1/m) holds harmonic n = 2 (n/L = 3.33 1/m) only, |r_2|^2/2
    n2 = np.argmin(np.abs(k - 2 * 2 * np.pi / 0.6))
    i31 = np.flatnonzero(wavelength == 31.5)  # its nominal name
    assert i31.size == 1 and b1[i31[0]] == pytest.approx(single[n2] - 10 * np.log10(2), abs=1e-6)
    assert (study / "speed_spread.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def ripples(tmp_path_factory):
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.studies import sleeper_ripples

    out = tmp_path_factory.mktemp("ripples")
    return sleeper_ripples.compare(out, load_parameters())


def test_the_ripples_before_the_sleeper_do_not_depend_on_the_grid_or_the_block(ripples):
    """docs/track.md: converged in grid and harmonics (the two finer grids within 2 %) and in block size (within
    3 %), and well above the same wavelengths elsewhere in the bay: not numerical."""
    rows = {(int(p), int(b)): (ripple, rest, fine) for p, _, b, ripple, rest, fine in ripples["rows"]}
    assert rows[(1200, 10_000)][0] == pytest.approx(rows[(2400, 10_000)][0], rel=0.02)
    assert rows[(600, 2_500)][0] == pytest.approx(rows[(600, 10_000)][0], rel=0.03)
    assert all(ripple > 8 * rest for ripple, rest, _ in rows.values())
    fine = [rows[(p, 10_000)][2] for p in (600, 1200, 2400)]
    assert fine[0] < fine[1] < fine[2]  # what is shorter than 5 mm grows with the resolution


def test_the_force_on_the_smooth_rail_has_its_short_wavelengths_at_the_sleeper(ripples):
    near, rest = ripples["force"]
    assert near > 5 * rest > 0


def test_the_ripples_are_in_the_wear_of_the_smooth_rail(ripples):
    """The first block, from the smooth rail, has them in the same proportion: no feedback makes them."""
    passages, ripple, rest, _ = ripples["first"]
    last = ripples["rows"][0]
    assert passages == 10_000 and ripple > 8 * rest
    assert ripple / rest == pytest.approx(last[3] / last[4], rel=0.2)


SMALL_GRID = {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 31}


def test_the_fig8_loop_is_the_co_simulation_of_four_wheels(tmp_path):
    """The study's exact variant grows what a run grows: four wheels, 64 points, 2 blocks of 2,500 passages."""
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.paper.growth import grow as run_growth
    from railrough.orchestrator.app.studies import fig8_hypotheses as f8

    offsets = f8.CLASS87_OFFSETS_M
    params = load_parameters().replace(**SMALL_GRID)
    loop = f8.grow(params, offsets, "exact", wheel_passages=20_000, blocks=2)
    assert params.contact.model == "steady2d"  # the store's implicit part too (the contact's own damping, 4 wheels)
    ds = run_growth(tmp_path, "four", {**SMALL_GRID, "operation.wheel_offsets_m": offsets,
                                       "contact.model": "steady2d"}, passages=5000, block=2500)
    np.testing.assert_allclose(loop, ds["roughness"].values[-1], rtol=0, atol=1e-9 * np.abs(loop).max())


@pytest.fixture(scope="module")
def fig8(tmp_path_factory):
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.studies import fig8_hypotheses as f8
    from railrough.orchestrator.app.studies._loop import paper_contact

    params = paper_contact(load_parameters())  # as the study's command runs it
    return {(s["speed_m_s"], s["variant"]): s for s in f8.compute(params, speeds=(40.0,))["summary"]}


def test_only_the_wear_in_the_first_wheels_frame_gives_the_papers_lower_four_wheel_spectrum(fig8):
    """docs/track.md, Fig. 8: the exact model and the roughness under the first wheel change the spectrum by
    tenths of a dB; the wear placed by each wheel's offset lowers most harmonics, cancels the sleeper-passing
    harmonics L and L/3 (offsets of 1/2, 2/3, 1/6 of a bay) and halves L/2 (|1 + 1 + 2 exp(2 pi i/3)...| = 2
    of 4: -6.02 dB)."""
    exact, frame, phase = (fig8[(40.0, v)] for v in ("exact", "wear in the first wheel's frame",
                                                     "roughness under the first wheel"))
    assert abs(exact["mean_dB"]) < 0.5 and abs(phase["mean_dB"]) < 0.5
    assert frame["lower_fraction"] > 0.8 and frame["mean_dB"] < -6.0
    L, L2, L3 = frame["sleeper_harmonics_dB"]
    assert L < -20.0 and L3 < -20.0 and L2 == pytest.approx(-6.02, abs=1.0)
    assert all(abs(v) < 1.0 for v in exact["sleeper_harmonics_dB"])


@pytest.fixture(scope="module")
def scatter(tmp_path_factory):
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.studies import sleeper_scatter as ss

    out = tmp_path_factory.mktemp("scatter")
    params = load_parameters().replace(**{"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.06})
    kwargs = dict(spacing=(0.0, 0.10), pads=(0.40,), seeds=(1, 2), bays=3, min_wavelength_m=0.06, passages=20_000,
                  blocks=2)
    return ss, params, kwargs, ss.compute(out, params, **kwargs)


def test_scatter_fills_the_bands_a_single_bay_leaves_empty(scatter):
    ss, _, _, r = scatter
    ref = np.isfinite(r["reference"]["level"])
    assert ref.any() and not ref.all()
    for s in r["summary"]:  # energy between the bay's harmonics: more bands hold roughness, none fewer
        filled = np.isfinite(s["level_dB"])
        assert np.all(filled[ref]) and filled.sum() > ref.sum(), s["kind"]


def test_the_scatter_figures_come_from_the_runs(scatter, tmp_path):
    """The 10 % spacing case of seed 2, grown again on its own, gives the band levels the study keeps; the
    differences are from the equal cell, which is the single bay repeated."""
    from railrough.components.roughness import band_levels

    ss, params, kwargs, r = scatter
    p = params.replace(**{"operation.speed_m_s": ss.SPEED_M_S, "numerics.min_wavelength_m": kwargs["min_wavelength_m"]})
    L = p.sleeper.spacing_m
    cell = ss.cell_for("spacing", 0.10, 2, L, kwargs["bays"])
    assert len(set(cell.bays_m)) == kwargs["bays"] and cell.length == pytest.approx(kwargs["bays"] * L)
    again = ss.grow_on(p, cell, None, kwargs["bays"], kwargs["passages"], kwargs["blocks"])
    np.testing.assert_allclose(band_levels(again, cell.length).level_dB, r["runs"][("spacing", 0.10, 2)]["level"],
                               rtol=1e-12)
    equal = ss.grow_on(p, None, None, kwargs["bays"], kwargs["passages"], kwargs["blocks"])
    ref = r["reference"]["level"]
    known = np.isfinite(ref)
    np.testing.assert_allclose(band_levels(equal, cell.length).level_dB[known], ref[known], rtol=1e-9)
    own = band_levels(equal[: equal.size // kwargs["bays"]], L)
    assert known.sum() == np.isfinite(own.level_dB).sum()  # the single bay's bands, no others
    (spacing,) = [s for s in r["summary"] if s["kind"] == "spacing"]
    runs = [r["runs"][("spacing", 0.10, seed)]["level"] for seed in kwargs["seeds"]]
    np.testing.assert_allclose(spacing["mean_dB"], np.mean(runs, axis=0) - r["reference"]["level"])


def test_the_scatter_study_takes_a_scenarios_settings_with_a_run_table(tmp_path):
    """The settings of a scenario with a [run] table (as `railrough study --scenario` gives them) do not break the
    study; its physics is the parameter set's (a soft pad grows less at the sleeper-passing wavelength)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.studies import sleeper_scatter as ss

    small = {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.06}
    kwargs = dict(spacing=(0.0,), pads=(), seeds=(1,), bays=2, min_wavelength_m=0.06, passages=20_000, blocks=2)
    soft = load_parameters().replace(**small, **{"pad.stiffness_N_m": 7e7})
    ss.make(tmp_path / "made", soft, {"pad.stiffness_N_m": 7e7, "run.passages": 5000.0}, **kwargs)
    assert (tmp_path / "made" / "sleeper_scatter_bands.csv").is_file()
    r = ss.compute(tmp_path / "soft", soft, **kwargs)
    table1 = ss.compute(tmp_path / "t1", load_parameters().replace(**small), **kwargs)
    assert r["reference"]["rms"] < 0.9 * table1["reference"]["rms"]


@pytest.fixture(scope="module")
def hanging(tmp_path_factory):
    from railrough.components.config.scenario import load_parameters
    from railrough.orchestrator.app.studies import hanging_sleeper as hs

    params = load_parameters(overrides={"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 15,
                                        "contact.model": "carter"})  # the study's contact (the paper's)
    out = tmp_path_factory.mktemp("hanging")
    kwargs = {"bays": 3, "min_wavelength_m": 0.6 / 15, "passages": 20_000, "blocks": 2}
    return hs, params, kwargs, hs.compute(out, params, **kwargs), out


def test_a_hanging_sleeper_raises_the_force_and_the_growth_in_its_bays(hanging):
    hs, params, kwargs, r, _ = hanging
    on, voided, hung = (r["cases"][c] for c in ("on ballast", "voided", "hanging"))
    # bay 1 starts at the varied support: its force and its roughness grow with the void
    assert on["force_ptp"][0] < voided["force_ptp"][0] < hung["force_ptp"][0]
    assert hung["force_ptp"][0] > 1.5 * on["force_ptp"][0] and hung["force_ptp"][0] > 1.2 * hung["force_ptp"][1:].max()
    assert np.argmax(hung["rms_bay"]) == 0 and hung["rms_bay"][0] > 2 * on["rms_bay"][0]
    # on ballast it is the single bay repeated: against the single bay's own operator and loop
    from railrough.components.track.interaction import WheelTrackInteraction
    from railrough.orchestrator.app.studies import _loop

    p = params.replace(**{"operation.speed_m_s": hs.SPEED_M_S, "numerics.min_wavelength_m": kwargs["min_wavelength_m"]})
    bay = WheelTrackInteraction(p)
    single = _loop.grow(p, bay, kwargs["passages"], kwargs["blocks"])
    np.testing.assert_allclose(on["rms_bay"], np.sqrt(np.mean(single**2)), rtol=1e-6)
    np.testing.assert_allclose(on["force_ptp"], np.ptp(bay.solve(np.zeros(bay.N)).force), rtol=1e-6)


def test_the_hanging_sleeper_files_hold_the_runs(hanging, tmp_path):
    hs, params, kwargs, r, out = hanging
    paths = hs.make(out, params, **kwargs)  # the operators from the fixture's cache
    assert [p.name for p in paths] == ["hanging_sleeper_bays.csv", "hanging_sleeper_bands.csv", "hanging_sleeper.png"]
    rows = np.loadtxt(paths[0], delimiter=",", comments="#", skiprows=1)
    for path in paths[:2]:  # a CSV reader finds one name per column, the note after them included
        with open(path, newline="") as f:
            names, first = next(csv.reader(f)), next(csv.reader(f))
        assert len(names) == len(first), names
    for i, case in enumerate(hs.CASES):
        mine = rows[rows[:, 0] == i]
        np.testing.assert_array_equal(mine[:, 1], [1, 2, 3])
        np.testing.assert_allclose(mine[:, 2], r["cases"][case]["force_ptp"], rtol=1e-8)  # 9 digits
        np.testing.assert_allclose(mine[:, 3], r["cases"][case]["rms_bay"] * 1e6, rtol=1e-8)
