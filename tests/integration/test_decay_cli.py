"""`railrough decay SCENARIO.toml --out DIR`: files, numbers, bad input."""

import csv
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.track.decay import track_decay_rates
from railrough.components.track.model import TrackModel
from railrough.orchestrator.cli import main

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

ROOT = Path(__file__).parents[2]
COLUMNS = ["frequency_Hz", "bloch_dB_per_m", "bloch_near_dB_per_m", "en15461_midspan_dB_per_m",
           "en15461_sleeper_dB_per_m", "iso3095_vertical_limit_dB_per_m", "far_drop_midspan_dB",
           "far_drop_sleeper_dB"]


def _read(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_decay_writes_csv_and_png_with_the_numbers(tmp_path, capsys):
    scenario = tmp_path / "stiff.toml"
    scenario.write_text("[pad]\nstiffness_N_m = 4.2e8\n")
    out = tmp_path / "new" / "dir"
    assert main(["decay", str(scenario), "--out", str(out), "--points-per-band", "6"]) == 0
    header, data = _read(out / "decay.csv")
    assert header == COLUMNS
    assert data[:, 0].tolist() == [100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600,
                                   2000, 2500, 3150, 4000, 5000]
    assert np.all(np.isnan(data[:4, 5])) and data[4:, 5].tolist() == [2, 2, 6, 6, 6, 2.19] + [0.8] * 8
    model = TrackModel.from_parameters(load_parameters())
    expected = track_decay_rates(dataclasses.replace(model, k_pad=4.2e8), points_per_band=6)
    assert np.allclose(data[:, 1], expected.bloch_dB_per_m, rtol=1e-7)
    assert np.allclose(data[:, 3], expected.en15461_midspan_dB_per_m, rtol=1e-7)
    assert np.allclose(data[:, 4], expected.en15461_sleeper_dB_per_m, rtol=1e-7)
    assert (out / "decay.png").stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "| 1000 |" in printed and str(out / "decay.csv") in printed


def test_decay_rejects_an_invalid_scenario_in_one_line(tmp_path, capsys):
    scenario = tmp_path / "bad.toml"
    scenario.write_text("[pad]\nstiffness_N_m = -3.0\nloss_factor = 9.0\n")
    assert main(["decay", str(scenario), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().out.strip()
    assert len(err.splitlines()) == 2 and all(line.startswith(f"railrough decay: {scenario}: ")
                                              for line in err.splitlines())
    assert str(scenario) in err and "pad.stiffness_N_m" in err and "pad.loss_factor" in err
    assert not (tmp_path / "o").exists()


def test_decay_names_a_missing_scenario(tmp_path, capsys):
    missing = tmp_path / "nowhere.toml"
    assert main(["decay", str(missing), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().out.strip()
    assert len(err.splitlines()) == 1 and str(missing) in err


def test_decay_names_an_output_directory_it_cannot_write(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = blocker / "sub"
    assert main(["decay", "--out", str(out)]) == 1
    err = capsys.readouterr().out.strip()
    assert err.splitlines() == [f"railrough decay: --out {out}: {blocker} is a file, not a folder"]


@pytest.mark.parametrize("argv", [["--points-per-band", "0"], ["--points-per-band", "x"], ["--bogus"],
                                  ["a.toml", "b.toml"]])
def test_decay_usage_errors_exit_2(argv, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["decay", *argv, "--out", str(tmp_path)])
    assert exc.value.code == 2


def test_decay_help_loads_no_numpy():
    probe = ("from railrough.orchestrator.cli import main\ntry:\n    main(['decay', '--help'])\n"
             "except SystemExit:\n    pass\nimport sys\nprint(' '.join(sorted(sys.modules)))\n")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert "railrough decay" in proc.stdout and "EN 15461" in proc.stdout
    assert "numpy" not in proc.stdout.split("\n")[-2].split()
