"""The distribution: one top-level package, a version everywhere, old FMUs refused."""

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import railrough

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.orchestrator.cli import main

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

ROOT = Path(__file__).parents[2]


def test_a_wheel_holds_one_top_level_package(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", ".venv", "out", "build", "dist", "*.egg-info",
                                                              "__pycache__", ".pytest_cache", ".hypothesis"))
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path / "w"),
                           str(src)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    wheel, = (tmp_path / "w").glob("railrough-*.whl")
    assert wheel.name.startswith(f"railrough-{railrough.__version__}-")
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names}
    assert top == {"railrough", f"railrough-{railrough.__version__}.dist-info"}
    for required in ("railrough/__init__.py", "railrough/components/data/table1.toml",
                     "railrough/components/data/kalker_coefficients.csv", "railrough/fmus/build.py",
                     "railrough/fmus/runtime/fmi2_python.c", "railrough/fmus/runtime/bridge.py",
                     "railrough/orchestrator/cli/main.py", "railrough/orchestrator/app/paper/fig8.py",
                     "railrough/orchestrator/cosim/master.py", "railrough/fmus/inprocess.py"):
        assert required in names
    entry = zipfile.ZipFile(wheel).read(f"railrough-{railrough.__version__}.dist-info/entry_points.txt").decode()
    assert "railrough = railrough.orchestrator.cli.main:entry" in entry


def test_version_on_the_command_line(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"railrough {railrough.__version__}"
    assert re.fullmatch(r"\d+\.\d+\.\d+", railrough.__version__)


def test_fmus_record_the_version_and_carry_their_code(fmu_dir):
    """An FMU says what it needs (numpy, scipy) and carries the railrough code it runs, byte for byte,
    under a private package name, with railrough's FMI binary (no pythonfmu binary)."""
    import json

    from fmpy import read_model_description

    from railrough.orchestrator.app.slaves import railrough_build

    fmu = fmu_dir / "TrackDynamics.fmu"
    build = railrough_build(fmu)
    assert build["version"] == railrough.__version__ and build["package"] == "railrough.fmus.track_dynamics"
    md = read_model_description(str(fmu))
    assert md.version == railrough.__version__ and md.defaultExperiment.stopTime == "10000.0"
    assert "numpy>=1.26, scipy>=1.12" in md.description and f"railrough {railrough.__version__} code" in md.description
    with zipfile.ZipFile(fmu) as zf:
        names = zf.namelist()
        runtime = json.loads(zf.read("resources/runtime.json"))
        package = runtime["slave"].partition(".")[0]
        assert re.fullmatch(r"railrough_fmu_[0-9a-f]{12}", package)
        carried = zf.read(f"resources/{package}/components/track/model.py")
        assert f"resources/{package}/_vendor/pythonfmu/fmi2slave.py" in names
        assert f"resources/{package}/components/data/kalker_coefficients.csv" in names
    assert carried == (ROOT / "components" / "track" / "model.py").read_bytes()
    assert runtime["requires"] == ["numpy>=1.26", "scipy>=1.12"] and runtime["guid"] == md.guid
    assert [n for n in names if n.startswith("binaries/")] == ["binaries/linux64/TrackDynamics.so"]
    assert not any("pythonfmu-export" in n for n in names)


def _as_built_before_the_package(fmu: Path, out: Path) -> Path:
    """A copy of ``fmu`` as railrough 0.1 built it: no build annotation, ``fmus.*`` imports."""
    with zipfile.ZipFile(fmu) as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    md = members["modelDescription.xml"].decode()
    md = re.sub(r"<VendorAnnotations>.*?</VendorAnnotations>", "", md, flags=re.S)
    md = md.replace(f'version="{railrough.__version__}"', 'version="0.1.0"')
    members["modelDescription.xml"] = md.encode()
    for name in members:
        if name.startswith("resources/") and name.endswith(".py"):
            members[name] = members[name].replace(b"from railrough.fmus.", b"from fmus.")
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return out


def test_fmus_built_on_pythonfmus_binary_are_refused_with_the_fix(tmp_path, fmu_dir):
    """An FMU of railrough 0.2 (its build annotation, pythonfmu's binary) ran the railrough installed where
    it was loaded: refused, saying how to rebuild it."""
    from railrough.orchestrator.app.slaves import FmuRefused, FmuSlave

    with zipfile.ZipFile(fmu_dir / "RoughnessStore.fmu") as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    md = members["modelDescription.xml"].decode().replace(f'version="{railrough.__version__}"', 'version="0.2.0"')
    members["modelDescription.xml"] = md.encode()
    old = tmp_path / "RoughnessStore.fmu"
    with zipfile.ZipFile(old, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    with pytest.raises(FmuRefused, match=r"store: .*RoughnessStore.fmu was built by railrough 0\.2\.0 on pythonfmu's "
                                         r"binary .*rebuild it with `railrough build-fmus`"):
        FmuSlave("store", old)


def test_fmus_built_before_the_package_are_refused_with_the_fix(tmp_path, capsys, fmu_dir):
    from railrough.orchestrator.app.slaves import FmuRefused, FmuSlave

    fresh = fmu_dir
    old = tmp_path / "old"
    for name in ("RoughnessStore", "TrackDynamics", "ContactWear", "VehicleCreepage"):
        _as_built_before_the_package(fresh / f"{name}.fmu", old / f"{name}.fmu")
    with pytest.raises(FmuRefused, match=r"store: .*RoughnessStore.fmu was built by railrough 0\.1\.0 .*"
                                         r"rebuild it with `railrough build-fmus`"):
        FmuSlave("store", old / "RoughnessStore.fmu")
    scen = tmp_path / "s.toml"
    scen.write_text(f"[numerics]\ngrid_points = {SMALL_GRID}\nmin_wavelength_m = {0.6 / 31!r}\n")
    assert main(["run", str(scen), "--fmus", str(old), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "railrough run: refused:" in out and "rebuild it with `railrough build-fmus`" in out


@pytest.mark.parametrize("name, output", [("RoughnessStore", "rms"), ("TrackDynamics", "force[1,1]"),
                                          ("ContactWear", "wear_mean"), ("VehicleCreepage", "speed_m_s")])
def test_fmpy_simulate_runs_each_fmu_for_its_default_experiment(name, output, fmu_dir):
    """``fmpy simulate X.fmu``: one block of 10,000 passages with the FMU's start values."""
    from fmpy import simulate_fmu

    result = simulate_fmu(str(fmu_dir / f"{name}.fmu"), output=[output])
    assert result["time"][0] == 0.0 and result["time"][-1] == 10000.0
    values = result[output]
    assert np.all(np.isfinite(values))
    if name == "ContactWear":
        # unconnected: each wheel presses with its static load on a smooth rail, at Table 1's creepage
        from railrough.components.config.scenario import load_parameters
        from railrough.components.contact.wear import passage_wear

        params = load_parameters(overrides={"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 31})
        n = params.numerics.grid_points
        wear = passage_wear(params, np.full((1, n), 1e5), np.zeros(n), [1e-3], [0.0], [0.0])
        assert values[-1] == pytest.approx(wear.mean(), rel=1e-12) and values[-1] > 0
        return
    expected = {"TrackDynamics": (0.9e5, 1.1e5), "VehicleCreepage": (40.0, 40.0), "RoughnessStore": (0.0, 0.0)}[name]
    assert expected[0] <= values[-1] <= expected[1]  # unconnected: static load, the paper's speed, a smooth rail


_HIDDEN = (
    "import sys, fmpy\n"
    "class Hide:\n"
    "    def find_spec(self, name, path=None, target=None):\n"
    "        if name.split('.')[0] in sys.argv[2].split(','):\n"
    "            raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
    "sys.meta_path.insert(0, Hide())\n"
    "log = []\n"
    "try:\n"
    "    r = fmpy.simulate_fmu(sys.argv[1], logger=lambda *a: log.append(a[-1].decode()), debug_logging=False)\n"
    "    print('RAN', r[-1][0])\n"
    "except Exception as exc:\n"
    "    print('FAILED', exc)\n"
    "print('LOGGED', ' | '.join(log))\n")


def test_an_fmu_runs_without_railrough_and_pythonfmu_in_the_python_that_loads_it(fmu_dir):
    fmu = fmu_dir / "RoughnessStore.fmu"
    proc = subprocess.run([sys.executable, "-c", _HIDDEN, str(fmu), "railrough,pythonfmu"], capture_output=True,
                          text=True, timeout=120)
    assert "RAN 10000.0" in proc.stdout, proc.stdout + proc.stderr


def test_an_fmu_without_a_package_it_needs_names_it(fmu_dir):
    """With debug logging off, the host's logger gets the package, the requirement and the interpreter."""
    fmu = fmu_dir / "TrackDynamics.fmu"
    proc = subprocess.run([sys.executable, "-c", _HIDDEN, str(fmu), "scipy"], capture_output=True, text=True,
                          timeout=120)
    assert "FAILED" in proc.stdout, proc.stdout + proc.stderr
    logged = proc.stdout[proc.stdout.index("LOGGED"):]
    assert "the TrackDynamics FMU needs the Python package scipy>=1.12 in the Python that loads it" in logged
    assert sys.executable in logged and "No module named 'scipy" in logged
