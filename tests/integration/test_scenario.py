"""The one scenario check: every section, every problem at once, before any work, for every command."""

import subprocess
import sys
import time

import pytest

from railrough.components.config.parameters import ParameterError, apply_dotted
from railrough.components.config.scenario import ScenarioError, flatten, load_scenario, unflatten
from railrough.orchestrator.cli import main

#: One bad physics value and one bad [run] value.
BAD = "[pad]\nstiffness_N_m = -3.0\n\n[run]\nblock = 0\n"
MESSAGES = ("pad.stiffness_N_m = -3.0: outside the allowed range [1e6, 1e11]",
            "run.block = 0: outside the allowed range (0, 1e12]")


@pytest.fixture
def bad(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD)
    return path


def test_validate_names_the_physics_and_the_run_problem(bad, capsys):
    assert main(["validate", str(bad)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out == [f"railrough validate: {bad}: {m}" for m in MESSAGES]


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_run_stops_before_building_anything_with_the_same_messages(bad, tmp_path):
    out = tmp_path / "out"
    start = time.perf_counter()
    proc = _cli("run", str(bad), "--out", str(out), "--quiet")  # default backend: FMUs would be built
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stdout.splitlines() == [f"railrough run: {bad}: {m}" for m in MESSAGES]
    assert "Traceback" not in proc.stderr
    assert not out.exists()
    assert time.perf_counter() - start < 30


@pytest.mark.parametrize("command", [["export-ssp", "{bad}", "--out", "{tmp}/s.ssp"],
                                     ["paper", "fig1", "--scenario", "{bad}", "--out", "{tmp}/p"],
                                     ["build-fmus", "{bad}", "--out", "{tmp}/f"]])
def test_every_command_uses_the_same_check(command, bad, tmp_path, capsys):
    argv = [a.format(bad=bad, tmp=tmp_path) for a in command]
    assert main(argv) == 1
    out = capsys.readouterr().out
    assert all(m in out for m in MESSAGES), out
    assert not any(p.name in ("s.ssp", "p", "f") for p in tmp_path.iterdir())


def test_validate_exit_codes_and_unreadable_files(tmp_path, capsys):
    good = tmp_path / "good.toml"
    good.write_text("[operation]\nspeed_m_s = 60.0\n[run]\npassages = 5000\n")
    assert main(["validate", str(good)]) == 0
    assert capsys.readouterr().out == f"railrough validate: {good}: valid\n"
    with pytest.raises(SystemExit) as usage:
        main(["validate"])
    assert usage.value.code == 2
    for name, content, needle in (("broken.toml", "[pad\n", "not valid TOML"),
                                  ("system.ssp", "PK", "an archive, not a scenario TOML file"),
                                  ("missing.toml", None, "cannot be read")):
        path = tmp_path / name
        if content is not None:
            path.write_text(content)
        assert main(["validate", str(path)]) == 1
        line = capsys.readouterr().out.strip()
        assert line.startswith(f"railrough validate: {path}: ") and needle in line and "\n" not in line


def test_every_problem_of_every_section_at_once(tmp_path):
    with pytest.raises(ScenarioError) as err:
        load_scenario({"pad": {"stiffness_N_m": -1.0, "stifness": 1.0}, "sleeper": {"mass_kg": "heavy"},
                       "bogus": {}, "run": {"algorithm": "newton", "speed": 3, "initial": {"kind": "csv"},
                                            "traffic": 5, "creepage": {"file": "x.csv"}}})
    problems = err.value.problems
    for needle in ("unknown section [bogus]", "pad.stiffness_N_m = -1.0", "unknown key pad.stifness",
                   "sleeper.mass_kg = 'heavy': expected a number, got str", "unknown key run.speed",
                   "[run.traffic] must be a table, got int",
                   "unknown key run.creepage (now run.traffic (timetable, interpolation))"):
        assert any(needle in p for p in problems), (needle, problems)


def test_run_rules_across_keys(tmp_path):
    def problems(run):
        with pytest.raises(ScenarioError) as err:
            load_scenario({"run": run}, base_dir=tmp_path)
        return err.value.problems

    assert problems({"min_block": 10.0, "max_block": 5.0}) == [
        "run.min_block = 10.0: must not exceed run.max_block = 5.0"]
    assert problems({"initial": {"kind": "csv"}}) == ["run.initial.kind = 'csv': needs run.initial.file"]
    assert problems({"initial": {"kind": "smooth", "file": "p.csv"}})[0].startswith("run.initial.file = 'p.csv'")
    assert "no such file" in problems({"initial": {"kind": "csv", "file": "p.csv"}})[0]
    assert problems({"adaptive": 1})[0] == "run.adaptive = 1: expected true or false, got int"


def test_paths_are_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "profile.csv").write_text("0\n" * 600)
    (tmp_path / "sub" / "s.toml").write_text('[run.initial]\nkind = "csv"\nfile = "profile.csv"\n')
    sc = load_scenario(tmp_path / "sub" / "s.toml")
    assert sc.run["initial"]["file"] == str((tmp_path / "sub" / "profile.csv").resolve())
    assert sc.run["passages"] == 100000.0 and isinstance(sc.run["block"], float)


def test_overrides_are_dotted_and_checked():
    sc = load_scenario({"pad": {"loss_factor": 0.3}}, {"run.block": 500, "operation.speed_m_s": 20})
    assert sc.run["block"] == 500.0 and sc.parameters().operation.speed_m_s == 20.0
    assert sc.parameters().pad.loss_factor == 0.3
    with pytest.raises(ScenarioError, match="run.passages = -1"):
        load_scenario(None, {"run.passages": -1})
    with pytest.raises(ParameterError, match="expected SECTION.KEY"):
        apply_dotted({}, {"passages": 1})


def test_flatten_and_unflatten_are_inverse():
    doc = {"operation": {"speed_m_s": 30.0, "wheel_offsets_m": [0.0, 2.5, 10.0]}, "pad": {"loss_factor": 0.2}}
    flat = flatten(doc)
    assert flat == {"operation.speed_m_s": 30.0, "operation.wheel_offsets_m[1]": 0.0,
                    "operation.wheel_offsets_m[2]": 2.5, "operation.wheel_offsets_m[3]": 10.0,
                    "pad.loss_factor": 0.2}
    assert unflatten(flat, {"operation": {"speed_m_s": 0.0, "wheel_offsets_m": [0.0]},
                            "pad": {"loss_factor": 0.0}}) == doc


#: Files a scenario names that validate checks to the line and column, with the message of each.
FILES = {
    "a cell that is not a number": ("timetable", "passages,speed_m_s\n0,40\n5000,abc\n",
                                    "line 3, column 2: 'abc' is not a number"),
    "a speed outside its range": ("timetable", "passages,speed_m_s\n0,40\n5000,400\n",
                                  "line 3, column 2: speed_m_s = 400.0: outside the allowed range [1, 150]"),
    "passages that do not increase": ("timetable", "passages,speed_m_s\n0,40\n0,30\n",
                                      "line 3, column 1: passages 0 does not increase (the line before has 0)"),
    "a column for a second wheel": ("timetable", "passages,creepage_long[2]\n0,0.001\n",
                                    "unknown column(s) creepage_long[2] for 1 wheel(s); known: passages, speed_m_s, "
                                    "static_load_N[1], creepage_long[1], creepage_lat[1], spin[1]"),
    "heights of 2 mm": ("profile", "roughness_m\n" + "0.002\n" * 600,
                        "line 2, column 1: height 0.002 m outside the allowed range [-0.001, 0.001] m "
                        "(heights in metres)"),
    "100 heights on a grid of 600": ("profile", "1e-6\n" * 100,
                                     "100 heights, the grid has 600 points (numerics.grid_points): give one height "
                                     "per grid point, or two columns x_m, roughness_m"),
    "a position beyond the bay": ("profile", "x_m,roughness_m\n0,0\n0.3,1e-6\n0.7,0\n",
                                  "line 4, column 1: position 0.7 m outside the bay [0, 0.6) m (sleeper.spacing_m)"),
}


@pytest.mark.parametrize("case", list(FILES))
def test_validate_reads_the_files_a_scenario_names(case, tmp_path, capsys):
    kind, text, message = FILES[case]
    data = tmp_path / "data.csv"
    data.write_text(text)
    scenario = tmp_path / "s.toml"
    scenario.write_text('[run.traffic]\ntimetable = "data.csv"\n' if kind == "timetable" else
                        '[run.initial]\nkind = "csv"\nfile = "data.csv"\n')
    key = "run.traffic.timetable" if kind == "timetable" else "run.initial.file"
    assert main(["validate", str(scenario)]) == 1
    assert capsys.readouterr().out == f"railrough validate: {scenario}: {key} = 'data.csv': {message}\n"


def test_run_refuses_a_bad_file_before_any_fmu_is_built_or_folder_made(tmp_path, monkeypatch):
    from railrough.orchestrator.app import fmu_build, runner

    def no_build(*args, **kwargs):
        raise AssertionError("an FMU was built")

    monkeypatch.setattr(fmu_build, "fmus_for", no_build)
    monkeypatch.setattr(runner, "fmus_for", no_build)
    (tmp_path / "p.csv").write_text("0.002\n" * 600)
    scenario = tmp_path / "s.toml"
    scenario.write_text('[run.initial]\nkind = "csv"\nfile = "p.csv"\n')
    with pytest.raises(ScenarioError, match=r"line 1, column 1: height 0\.002 m outside"):
        runner.run(scenario, tmp_path / "out", backend="fmu", quiet=True)
    assert not (tmp_path / "out").exists()


def test_a_name_that_does_not_print_on_one_line_is_quoted():
    with pytest.raises(ScenarioError) as err:
        load_scenario({"run": {"\n": 1}, "a\nb": {}})
    assert err.value.problems[0].startswith("unknown section ['a\\nb']; known: rail,")
    assert err.value.problems[1].startswith("unknown key 'run.\\n'; known: adaptive,")
    with pytest.raises(ScenarioError) as err:
        load_scenario({"run": {"traffic": {"timetable": "\n"}, "components": {"\t": 0}}})
    assert err.value.problems[0] == "['run.components.\\t'] must be a table, got int"
    assert err.value.problems[1].startswith("run.traffic.timetable = '\\n': no such file ('") and \
        err.value.problems[1].endswith("\\n')")
