"""Bad input never crashes or passes silently: generated scenarios, profiles, timetables and FMU inputs.

Property-based (hypothesis).  Each test states its number of generated cases
(``CASES``); the sum is the number of bad inputs tried per run of the suite.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from railrough.components import roughness as rg
from railrough.components.config import parameter_table as table
from railrough.components.config.scenario import ScenarioError, load_scenario
from railrough.components.vehicle.traffic import Timetable, Vehicle

#: ``--hypothesis-profile=explore`` (tests/conftest.py) multiplies them by ten.
SCALE = settings.default.max_examples // 100
CASES = {k: n * SCALE for k, n in {"scenario": 400, "profile": 250, "timetable": 250, "fmu_inputs": 120}.items()}

#: Anything a TOML file can hold, and then some.
ANY = st.one_of(st.none(), st.booleans(), st.integers(min_value=-10**20, max_value=10**20),
                st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                st.lists(st.floats(allow_nan=True), max_size=3), st.dictionaries(st.text(max_size=4), st.integers(),
                                                                                 max_size=2))


def _nested(key: str, value):
    doc: dict = {}
    node = doc
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value
    return doc


@settings(max_examples=CASES["scenario"], deadline=None)
@given(st.dictionaries(st.sampled_from([d.key for d in table.ALL]), ANY, min_size=1, max_size=4))
@example({"run.traffic.timetable": "\n"})  # found by a random search: the path printed raw, over two lines
@example({"run.components": {"\n": 0}})  # found so too: a table key printed raw
@example({"operation.speed_m_s": 1.3e-4})  # found so too: accepted, then 2 minutes in the quadrature
def test_a_generated_scenario_is_valid_or_refused_naming_each_bad_key(given_values):
    from railrough.components.config.parameters import merge

    entries = list(given_values.items())
    doc: dict = {}
    for key, value in entries:
        doc = merge(doc, _nested(key, value))
    try:
        sc = load_scenario(doc)
    except ScenarioError as exc:
        assert exc.problems and all(isinstance(p, str) and "\n" not in p for p in exc.problems)
        named = " ".join(exc.problems)
        for key, value in entries:
            ok = not table.by_key(key).check(value) if table.by_key(key).kind not in (
                "path", "components", "mix") else None
            if ok is False:
                assert key.rpartition(".")[0] in named or key in named, (key, value, exc.problems)
        return
    for key, value in entries:  # accepted: every value was allowed, and kept
        assert table.by_key(key).check(value) == [] or table.by_key(key).kind == "path"
    p = sc.parameters()
    assert math.isfinite(p.operation.speed_m_s) and p.operation.speed_m_s > 0


CSV_ROW = st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(max_size=5)),
                   min_size=0, max_size=3).map(",".join)


@settings(max_examples=CASES["profile"], deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(CSV_ROW, max_size=12), st.booleans())
def test_a_profile_file_gives_a_finite_profile_or_an_error_naming_the_file(tmp_path, rows, binary):
    path = tmp_path / "p\n.csv"  # a name that does not print on one line is quoted
    if binary:
        path.write_bytes(b"\xff\xfe\x00" + "\n".join(rows).encode("utf-8", "replace"))
    else:
        path.write_text("\n".join(rows))
    try:
        r = rg.profile_from_csv(path, 8, 0.6)
    except ValueError as exc:
        assert str(exc).startswith(repr(str(path))) and "\n" not in str(exc)
        return
    assert r.shape == (8,) and np.all(np.isfinite(r)) and np.max(np.abs(r)) <= 2 * rg.MAX_HEIGHT_M


BASE = Vehicle.of(1, speed_m_s=40.0, static_load_N=1e5, creepage_long=0.001, creepage_lat=0.0, spin=0.0)
COLUMNS = st.lists(st.sampled_from(["passages", "speed_m_s", "static_load_N[1]", "creepage_long[1]",
                                    "creepage_lat[1]", "spin[1]", "speed", "creepage_long[2]", ""]),
                   min_size=1, max_size=4)


@settings(max_examples=CASES["timetable"], deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(COLUMNS, st.lists(CSV_ROW, max_size=5))
def test_a_timetable_gives_valid_vehicles_or_an_error_naming_the_file(tmp_path, header, rows):
    path = tmp_path / "t.csv"
    path.write_text(",".join(header) + "\n" + "\n".join(rows))
    try:
        tt = Timetable.from_csv(path, BASE)
    except ValueError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)
        return
    for row in tt.rows:  # every vehicle it gives is within the declared ranges
        assert 0 < row.speed_m_s <= 150 and np.all(np.abs(row.creepage_long) <= 1)
        assert np.all(row.static_load_N > 0)


VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(min_value=-1e-3, max_value=1e-3), st.just(0.0))


@settings(max_examples=CASES["fmu_inputs"], deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(["ContactWear", "TrackDynamics", "RoughnessStore"]), st.data())
@pytest.mark.slow
def test_fmu_inputs_through_fmpy_give_a_result_or_an_error_naming_the_input(fmu_dir, name, data):
    from railrough.orchestrator.app.slaves import FmuSlave, SlaveError

    slave = FmuSlave(name.lower(), fmu_dir / f"{name}.fmu")
    try:
        slave.setup(0.0)
        slave.set_parameters({"numerics.min_wavelength_m": 0.6 / 31} if name != "RoughnessStore" else {})
        slave.exit_initialization()
        inputs = [v.name for v in slave.variables.values() if v.causality == "input"]
        chosen = data.draw(st.lists(st.sampled_from(inputs), min_size=1, max_size=6, unique=True))
        values = [data.draw(VALUES) for _ in chosen]
        slave.set(chosen, values)
        try:
            slave.do_step(0.0, 100.0)
        except SlaveError as exc:
            text = " ".join(exc.messages)
            assert any(n.split("[")[0] in text for n in chosen) or "force" in text or "roughness" in text, text
            return
        outputs = [v.name for v in slave.variables.values() if v.causality == "output" and v.type == "Real"]
        got = slave.get(outputs)
        # accepted inputs give finite outputs (NaN only in band levels of empty bands)
        finite = [o for o in outputs if not o.startswith(("band_level", "spectrum_level"))]
        assert np.all(np.isfinite(slave.get(finite))), dict(zip(chosen, values))
        assert got.size
    finally:
        slave.terminate()
