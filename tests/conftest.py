"""Shared fixtures, the markers of the test folders, and the end of the test process.

Markers follow the folders: ``unit`` (tests/unit: components and slave
classes, no FMU built), ``fmu`` (tests/fmu: built FMUs through fmpy),
``integration`` (tests/integration: orchestrated runs, paper figures,
sweeps, the command line end to end); ``slow`` marks the long ones
(``python -m pytest -m "not slow"`` while working).

Fixtures: ``fmu_dir`` (the five FMUs of the small grid, one wheel),
``built_fmus`` (the FMUs of any structure, built once per process),
``small_scenario`` (a fast growth scenario on the small grid),
``cvehicle_fmu`` and ``fault_fmu`` (the vehicle FMUs in C).

Generated input (hypothesis) is deterministic: the profile ``ci``, loaded
unless another is named, derandomises every search and keeps no example
database, so a run of the suite tries the same cases everywhere.  A longer
random search, while working::

    python -m pytest tests/fmu/test_bad_input.py --hypothesis-profile=explore

draws new cases on every run, ten times as many (each test multiplies its
count by ``settings.default.max_examples // 100``: 1 in ``ci``, 10 here), and
keeps the failing ones in ``~/.cache/railrough/hypothesis`` to try first next
time; a failure found so becomes an explicit ``@example`` of its test.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True)
settings.register_profile("explore", derandomize=False, deadline=None, max_examples=1000, print_blob=True,
                          database=DirectoryBasedExampleDatabase(
                              Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "railrough" / "hypothesis"))
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

HERE = Path(__file__).parent
# Independent reference methods the tests compare railrough against (imported only by tests and benchmarks).
sys.path.insert(0, str(HERE / "reference"))
#: Points of the small grid of :func:`small_scenario` and :func:`fmu_dir` (harmonics to L/31).
SMALL_GRID = 64
FOLDERS = ("unit", "fmu", "integration")


def pytest_configure(config):
    """The suite's own cache of built FMUs (``RAILROUGH_CACHE_DIR``), for its processes and their children."""
    if "RAILROUGH_CACHE_DIR" not in os.environ:
        os.environ["RAILROUGH_CACHE_DIR"] = tempfile.mkdtemp(prefix="railrough_test_cache_")


def pytest_collection_modifyitems(config, items):
    for item in items:
        folder = Path(item.path).resolve().relative_to(HERE).parts[0]
        if folder in FOLDERS:
            item.add_marker(folder)


@functools.lru_cache(maxsize=None)
def _built_fmus(grid_points: int = SMALL_GRID, wheels: int = 1, names: tuple[str, ...] | None = None) -> Path:
    from railrough.fmus.build import build_fmus

    out = Path(tempfile.mkdtemp(prefix=f"railrough_fmus_n{grid_points}_w{wheels}_"))
    build_fmus(out, grid_points=grid_points, wheels=wheels, names=names)
    return out


@pytest.fixture(scope="session")
def built_fmus():
    """``built_fmus(grid_points, wheels)``: the folder holding <Name>.fmu of that structure."""
    return _built_fmus


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """The five FMUs of the small grid with one wheel."""
    return _built_fmus(SMALL_GRID, 1)


def _small_scenario(seed: int, passages: float = 30000, block: float = 10000, **run) -> str:
    """A fast growth scenario: 64 points, harmonics to L/31, 3 blocks of 10,000 passages
    from a random profile 30 dB under the ISO 3095 limit; ``run`` adds [run] settings."""
    run = {"checkpoint_every": 1, **run}  # a checkpoint after every block: the resume tests interrupt anywhere
    extra = "".join(f"{k} = {json.dumps(v)}\n" for k, v in run.items())
    return f"""
[numerics]
grid_points = {SMALL_GRID}
min_wavelength_m = {0.6 / 31!r}

[run]
passages = {passages!r}
block = {block!r}
{extra}[run.initial]
kind = "random"
seed = {seed}
level_offset_dB = -30.0
"""


@pytest.fixture(scope="session")
def small_scenario():
    """``small_scenario(seed, passages=30000, block=10000, **run)``: the TOML text of a fast growth scenario."""
    return _small_scenario


def _built_with(script: Path, out_prefix: str, *args: str) -> Path:
    out = Path(tempfile.mkdtemp(prefix=out_prefix))
    proc = subprocess.run([sys.executable, str(script), *args, "--out", str(out)], capture_output=True, text=True,
                          timeout=300)
    if proc.returncode != 0:
        raise RuntimeError(proc.stdout + proc.stderr)
    return out


@pytest.fixture(scope="session")
def cvehicle_fmu() -> Path:
    """The vehicle FMU in C of examples/vehicle_fmu (no FMU state), built with the system compiler."""
    script = HERE.parent / "examples" / "vehicle_fmu" / "build.py"
    return _built_with(script, "railrough_cvehicle_w1_", "--wheels", "1") / "CVehicle.fmu"


@pytest.fixture(scope="session")
def fault_fmu() -> Path:
    """FaultVehicle.fmu of tests/fault_fmu: a one-wheel vehicle in C that injects one fault (fault.kind)."""
    return _built_with(HERE / "fault_fmu" / "build.py", "railrough_fault_fmu_") / "FaultVehicle.fmu"


def _libcosim_roughness(ssp: Path, block: float, steps: int, grid_points: int = SMALL_GRID):
    """The store's roughness after each of ``steps`` blocks of ``block`` passages as libcosim runs ``ssp``
    (libcosim counts time in nanoseconds: one of its seconds is one passage here); an array (steps, N)."""
    import numpy as np
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(block) * 10**9)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(index["store"])}
    vr = [refs[f"roughness[{i}]"] for i in range(1, grid_points + 1)]
    out = []
    for _ in range(steps):
        assert ex.step(1)
        out.append(obs.last_real_values(index["store"], vr))
    return np.array(out)


@pytest.fixture(scope="session")
def libcosim_roughness():
    """``libcosim_roughness(ssp, block, steps)``: the store's roughness per block as libcosim runs the SSP."""
    pytest.importorskip("libcosimpy.CosimExecution")
    return _libcosim_roughness
