"""The FMUs' parameters carry the parameter table's units, descriptions, sources and defaults."""

import json

import pytest

from railrough.components.config import parameter_table as table
from railrough.components.config import signal_table as signals

SMALL_GRID = 64  # the grid of the fmu_dir fixture (tests/conftest.py)
#: The keys whose values the vehicle supplies per block: inputs of the track and the contact, not parameters.
PER_BLOCK = {s.declaration for s in signals.vehicle_signals()}


@pytest.mark.parametrize("fmu,keys", [
    ("TrackDynamics", [d.key for d in table.PHYSICS if d.key not in PER_BLOCK]),
    ("ContactWear", [d.key for d in table.PHYSICS if d.key not in PER_BLOCK]),
    ("WheelsetDynamics", [d.key for d in table.PHYSICS if d.key not in PER_BLOCK]),
    ("RoughnessStore", ["sleeper.spacing_m", "numerics.grid_points", "run.initial.kind", "run.initial.file",
                        "run.initial.seed", "run.initial.level_offset_dB"]),
    ("VehicleCreepage", ["run.traffic.timetable", "run.traffic.interpolation", "run.traffic.mix"]),
])
def test_fmu_parameters_carry_the_table_s_units_descriptions_and_defaults(fmu_dir, fmu, keys):
    from fmpy import read_model_description

    md = read_model_description(str(fmu_dir / f"{fmu}.fmu"))
    params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
    for key in keys:
        d = table.by_key(key)
        names = [n for n in params if n == d.fmi or n.startswith(d.fmi + "[")]
        if d.kind == "reals" and d.empty:  # one per bay: none on one bay (three: tests/integration/test_cell_runs.py)
            assert not names, (fmu, key)
            continue
        assert names, (fmu, key)
        for name in names:
            v = params[name]
            assert v.description.startswith(d.description) and d.source in v.description, name
            assert (v.unit or "1") == d.unit, name
            start = {"Real": float, "Integer": int, "String": str}[v.type](v.start)
            expected = {"numerics.grid_points": SMALL_GRID,  # structural
                        "numerics.min_wavelength_m": 0.6 / 31,  # the finest the 64-point grid resolves
                        }.get(key, d.default[0] if d.kind == "reals" else d.default)
            if d.kind == "mix":
                expected = json.dumps(d.default)
            assert start == expected, name


@pytest.mark.parametrize("fmu", ["TrackDynamics", "ContactWear", "WheelsetDynamics"])
def test_the_vehicle_quantities_are_inputs_of_the_track_and_the_contact_not_parameters(fmu_dir, fmu):
    """One route: the vehicle's per-block quantities reach the track and the contact as inputs, whose start
    values are the scenario's defaults, and no parameter of the same meaning exists beside them."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_dir / f"{fmu}.fmu"))
    variables = {v.name: v for v in md.modelVariables}
    assert not [n for n in variables if n.partition("[")[0] in PER_BLOCK]
    for sig in signals.inputs_of(fmu):
        if sig.per_block:
            name = f"{sig.name}[1]" if sig.per_wheel else sig.name
            assert variables[name].causality == "input" and float(variables[name].start) == table.signal_start(sig), name


@pytest.mark.parametrize("fmu", ["TrackDynamics", "ContactWear", "RoughnessStore", "VehicleCreepage",
                                 "WheelsetDynamics"])
def test_the_model_description_gives_each_declared_range_as_min_and_max(fmu_dir, fmu):
    """A host sees the ranges the FMU enforces: each numeric parameter's and input's min and max are its
    declaration's bounds, an open bound as the next number inside it (so the bound itself stays refused)."""
    import math

    from fmpy import read_model_description

    md = read_model_description(str(fmu_dir / f"{fmu}.fmu"))
    checked = 0
    for v in md.modelVariables:
        base = v.name.partition("[")[0]
        if v.causality == "input":
            lo, hi, lo_open, hi_open = table.signal_bounds(signals.by_name(base))
        elif v.causality == "parameter" and v.type in ("Real", "Integer"):
            key = next((d.key for d in table.ALL if d.fmi == base), None)
            if base.startswith("vehicle."):  # the vehicle's constants: the declarations of its signals
                key = signals.by_name(base.removeprefix("vehicle.")).declaration
            if key is None or table.by_key(key).kind not in ("real", "integer", "reals"):
                continue
            lo, hi, lo_open, hi_open = table.by_key(key).bounds()
        else:
            continue
        if v.type == "Real":
            expected_min = math.nextafter(lo, math.inf) if lo_open else lo
            expected_max = math.nextafter(hi, -math.inf) if hi_open else hi
        else:
            expected_min, expected_max = lo + lo_open, hi - hi_open
        if not math.isinf(lo):
            assert float(v.min) == expected_min, v.name
        if not math.isinf(hi):
            assert float(v.max) == expected_max, v.name
        assert v.min is None or float(v.min) <= float(v.start) if v.start is not None else True, v.name
        checked += 1
    assert checked >= {"TrackDynamics": 30, "ContactWear": 30, "RoughnessStore": 5, "VehicleCreepage": 5,
                       "WheelsetDynamics": 30}[fmu]
