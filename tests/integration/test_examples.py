"""Every example scenario and sweep is valid and says what it claims."""

import tomllib
from pathlib import Path

import pytest

from railrough.components.parameters import load_parameters
from railrough.orchestrator.cli import main

FILES = sorted((Path(__file__).parents[2] / "examples").glob("*.toml"))
SWEEPS = [p for p in FILES if {"sweep", "case"} & set(tomllib.loads(p.read_text()))]
EXAMPLES = [p for p in FILES if p not in SWEEPS]


def test_there_are_examples():
    assert len(EXAMPLES) >= 3


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_validates(path, capsys):
    assert main(["validate", str(path)]) == 0
    assert "valid" in capsys.readouterr().out
    load_parameters(path)


def test_examples_override_what_they_name():
    by_name = {p.name: load_parameters(p) for p in EXAMPLES}
    assert by_name["soft_pad.toml"].pad.stiffness_N_m == 0.7e8
    assert by_name["class87_four_wheels.toml"].operation.wheel_offsets_m == (0.0, 3.3, 10.0, 13.3)
    assert by_name["fastsim_20ms.toml"].contact.model == "fastsim"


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
