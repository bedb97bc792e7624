"""Every example scenario and sweep is valid and says what it claims."""

import tomllib
from pathlib import Path

import pytest

from railrough.components.config.scenario import load_parameters
from railrough.orchestrator.cli import main

ROOT = Path(__file__).parents[2]
FILES = sorted((ROOT / "examples").glob("*.toml"))
SWEEPS = [p for p in FILES if {"sweep", "case"} & set(tomllib.loads(p.read_text()))]
EXAMPLES = [p for p in FILES if p not in SWEEPS]
#: Examples that name an FMU to build first (examples/vehicle_fmu); validated and run by their own test.
WITH_FMU = [p for p in EXAMPLES if "components" in tomllib.loads(p.read_text()).get("run", {})]


def test_there_are_examples():
    assert len(EXAMPLES) >= 3


@pytest.mark.parametrize("path", [p for p in EXAMPLES if p not in WITH_FMU],
                         ids=[p.name for p in EXAMPLES if p not in WITH_FMU])
def test_example_validates(path, capsys):
    assert main(["validate", str(path)]) == 0
    assert "valid" in capsys.readouterr().out
    load_parameters(path)


def test_examples_override_what_they_name():
    by_name = {p.name: load_parameters(p) for p in EXAMPLES if p not in WITH_FMU}
    assert by_name["soft_pad.toml"].pad.stiffness_N_m == 0.7e8
    assert by_name["class87_four_wheels.toml"].operation.wheel_offsets_m == (0.0, 3.3, 10.0, 13.3)
    assert by_name["fastsim_20ms.toml"].contact.model == "fastsim"
    assert by_name["contact_on_profile.toml"].contact.model == "steady2d"
    cell = by_name["scattered_sleepers.toml"].track_cell()
    assert cell.bays == 10 and cell.length == pytest.approx(6.0) and len(set(cell.bays_m)) == 10


def test_the_pad_speed_sweep_is_every_pad_at_every_speed(capsys):
    from railrough.orchestrator.app.sweep import read_sweep

    path, = [p for p in SWEEPS if p.name == "pad_speed_sweep.toml"]
    assert main(["sweep", str(path), "--dry-run"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "12 cases (grid), every one valid"
    sweep = read_sweep(path)
    assert sweep.keys == ("pad.stiffness_N_m", "operation.speed_m_s") and sweep.base == {}
    assert sweep.values["pad.stiffness_N_m"] == [0.7e8, 3.5e8, 1.2e9]
    assert sweep.values["operation.speed_m_s"] == [20.0, 40.0, 60.0, 80.0]
    assert f"railrough sweep examples/{path.name}" in (path.parent.parent / "README.md").read_text()


@pytest.mark.parametrize("path", SWEEPS, ids=[p.name for p in SWEEPS])
def test_a_sweep_file_validates_as_its_base_and_cases(path, capsys):
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out.startswith(f"railrough validate: {path}: valid sweep, ")


def test_validate_names_the_bad_case_of_a_sweep(tmp_path, capsys):
    bad = tmp_path / "bad_sweep.toml"
    bad.write_text('[base.pad]\nstiffness_N_m = 1e20\n[sweep]\nmode = "grid"\n[sweep.keys]\n'
                   '"operation.speed_m_s" = [20.0, 5000.0]\n')
    assert main(["validate", str(bad)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2
    assert out[0].startswith(f"railrough validate: {bad}: base") and "pad.stiffness_N_m = 1e+20: outside the allowed range" in out[0]
    assert out[1].startswith(f"railrough validate: {bad}: case_001 (operation.speed_m_s = 5000.0): operation.speed_m_s = 5000.0")


def _run(path: Path, out: Path, *argv: str) -> dict:
    """``railrough run`` of an example as written, in-process slaves; the run's results."""
    import xarray as xr

    assert main(["run", str(path), "--out", str(out), "--backend", "local", "--quiet", "--no-plots", *argv]) == 0
    with xr.open_dataset(out / "results.nc") as ds:
        return {k: ds[k].values.copy() for k in ("passages", "block_size", "speed_m_s", "static_load_N",
                                                 "creepage_long")}


def test_the_traffic_mix_runs_each_vehicle_for_its_share(tmp_path):
    import numpy as np

    r = _run(ROOT / "examples" / "traffic_mix.toml", tmp_path / "mix", "--passages", "20000")
    speed, size = r["speed_m_s"][1:], r["block_size"][1:]
    assert sorted(set(speed)) == [22.0, 44.0]
    assert size[speed == 44.0].sum() == pytest.approx(0.7 * 20000, abs=2000)
    for c, load, xi in ((44.0, 65000.0, 0.001), (22.0, 110000.0, -0.0005)):
        assert np.all(r["static_load_N"][1:][speed == c] == load)
        assert np.all(r["creepage_long"][1:][speed == c] == xi)


def test_the_timetable_example_follows_its_csv(tmp_path):
    import numpy as np

    r = _run(ROOT / "examples" / "timetable.toml", tmp_path / "tt")
    start = r["passages"][1:] - r["block_size"][1:]  # each block takes the row in force at its start
    np.testing.assert_array_equal(r["speed_m_s"][1:], np.where(start < 40000, 30.0, 40.0))
    np.testing.assert_array_equal(r["static_load_N"][1:].ravel(), np.where(start < 80000, 1e5, 1.2e5))
    np.testing.assert_array_equal(r["creepage_long"][1:].ravel(), np.where(start < 80000, 0.001, 0.002))


def test_the_c_vehicle_example_runs_with_the_fmu_built_beside_it(tmp_path, capsys):
    """Built as its comment says (examples/vehicle_fmu/build.py --out beside the scenario), then validated and run:
    traction and braking alternate every 10,000 passages."""
    import shutil
    import subprocess
    import sys

    import numpy as np

    (path,) = WITH_FMU
    copy = tmp_path / "examples"
    copy.mkdir()
    shutil.copy(path, copy / path.name)
    subprocess.run([sys.executable, str(ROOT / "examples" / "vehicle_fmu" / "build.py"), "--out",
                    str(copy / "vehicle_fmu")], check=True, capture_output=True, timeout=300)
    assert main(["validate", str(copy / path.name)]) == 0
    assert "valid" in capsys.readouterr().out
    r = _run(copy / path.name, tmp_path / "cv", "--passages", "40000")
    start = r["passages"][1:] - r["block_size"][1:]
    np.testing.assert_array_equal(r["creepage_long"][1:].ravel(), np.where(start % 20000 < 10000, 0.002, -0.001))
    assert np.all(r["speed_m_s"][1:] == 40.0)


def _readme_toml_blocks(after: str) -> list[str]:
    text = (ROOT / "README.md").read_text()
    text = text[text.index(after):]
    return [block.split("```", 1)[0] for block in text.split("```toml\n")[1:3]]


def test_the_readme_sweep_works_as_written(tmp_path, capsys):
    """The README's sweep file beside a copy of the scenario it names, then with its explicit cases instead of
    [sweep.keys] and mode, as the README says: both plan their cases with every one valid."""
    import shutil

    grid, cases = _readme_toml_blocks("The sweep file:")
    shutil.copy(ROOT / "examples" / "soft_pad.toml", tmp_path / "soft_pad.toml")
    (tmp_path / "sweep.toml").write_text(grid)
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--dry-run"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "12 cases (grid), every one valid"
    head = "\n".join(line for line in grid[:grid.index("[sweep.keys]")].splitlines() if not line.startswith("mode"))
    explicit = head + "\n" + grid[grid.index("[sweep.plot]"):] + cases
    (tmp_path / "cases.toml").write_text(explicit)
    assert main(["sweep", str(tmp_path / "cases.toml"), "--dry-run"]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("2 cases")
