"""FMUs are built once per build and structure into a cache, and reused."""

import json

import pytest

from railrough.fmus import build


@pytest.fixture
def counted(monkeypatch):
    calls = []
    real = build.build_fmus

    def counting(out, *args, **kwargs):
        calls.append(out)
        return real(out, *args, **kwargs)

    monkeypatch.setattr(build, "build_fmus", counting)
    return calls


def test_a_structure_is_built_once_and_then_taken_from_the_cache(tmp_path, counted):
    first = build.cached_fmus(48, cache=tmp_path)
    again = build.cached_fmus(48, cache=tmp_path)
    assert first == again and len(counted) == 1
    assert sorted(p.name for p in first.glob("*.fmu")) == ["ContactWear.fmu", "RoughnessStore.fmu",
                                                           "TrackDynamics.fmu", "VehicleCreepage.fmu",
                                                           "WheelsetDynamics.fmu"]
    key = json.loads((first / "built.json").read_text())
    assert key["structure"]["GRID_POINTS"] == 48 and key["package"].startswith("railrough_fmu_")
    other = build.cached_fmus(48, wheel_offsets=[0.0, 2.7], cache=tmp_path)
    assert other != first and len(counted) == 2  # another structure: another build
    assert [p.name for p in tmp_path.joinpath("fmus").iterdir()] and not any(
        p.name.startswith(".") for p in tmp_path.joinpath("fmus").iterdir())  # no temporary folder left


def test_an_incomplete_folder_is_built_again(tmp_path, counted):
    folder = build.cached_fmus(48, cache=tmp_path)
    (folder / "TrackDynamics.fmu").unlink()
    assert build.cached_fmus(48, cache=tmp_path) == folder and len(counted) == 2
    assert (folder / "TrackDynamics.fmu").is_file()


def test_the_key_changes_with_the_code_the_fmus_carry(tmp_path, monkeypatch):
    structure = build.registry.structure_defaults(48)
    before = build.build_key(structure)
    files = build.embed.package_files()
    files["components/track/model.py"] += b"\n# changed\n"
    monkeypatch.setattr(build.embed, "package_files", lambda: files)
    after = build.build_key(structure)
    assert before["package"] != after["package"] and before["structure"] == after["structure"]


def test_the_cache_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILROUGH_CACHE_DIR", str(tmp_path / "a"))
    assert build.cache_root() == tmp_path / "a"
    monkeypatch.delenv("RAILROUGH_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert build.cache_root() == tmp_path / "x" / "railrough"
    assert build.cache_root(tmp_path / "given") == tmp_path / "given"


def test_runs_on_the_fmu_backend_build_their_fmus_once(tmp_path, monkeypatch, counted, small_scenario):
    from railrough.orchestrator.app.runner import run

    monkeypatch.setenv("RAILROUGH_CACHE_DIR", str(tmp_path / "cache"))
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=21, passages=10000))
    for out in ("a", "b"):
        assert run(scen, tmp_path / out, backend="fmu", quiet=True, plots=False).finished
    assert len(counted) == 1 and not (tmp_path / "a" / "fmus").exists()
