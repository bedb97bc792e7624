"""The one parameter table and everything made from it: default TOML, records, docs.

The FMUs' parameters: tests/fmu/test_fmu_parameters.py; the results' attributes: tests/integration/test_results.py.
"""

import dataclasses
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railrough.components.config import parameter_table as table
from railrough.components.config.parameters import RECORDS, Parameters
from railrough.components.config.scenario import load_parameters

ROOT = Path(__file__).parents[2]

#: Table 1 of Sheng et al., J. Sound Vib. 293 (2006), transcribed from the paper in SI units.
PAPER_TABLE1 = {
    "rail.density_kg_m3": 7850.0, "rail.youngs_modulus_Pa": 2.1e11, "rail.shear_modulus_Pa": 8.1e10,
    "rail.loss_factor": 0.01, "rail.area_m2": 7.69e-3, "rail.second_moment_m4": 3.055e-5,
    "rail.shear_coefficient": 0.4, "pad.stiffness_N_m": 3.5e8, "pad.loss_factor": 0.25,
    "sleeper.mass_kg": 162.0, "sleeper.spacing_m": 0.6, "ballast.stiffness_N_m": 5e7, "ballast.loss_factor": 1.0,
    "wheel.static_load_N": 1e5, "wheel.mass_kg": 1350.0, "wheel.radius_m": 0.575, "contact.width_m": 0.016,
    "contact.friction_coefficient": 0.3, "contact.wear_constant_kg_N_m": 2.5e-9, "contact.creepage_long": 0.001,
    "contact.stiffness_N_m": 1.4e9,
}


def test_every_row_of_table1_and_only_those_have_the_paper_as_source():
    from_table1 = {d.key: d.default for d in table.PHYSICS if d.source == "Table 1"}
    assert from_table1 == PAPER_TABLE1


def test_the_typed_default_set_is_table1():
    p = load_parameters()
    for key, value in PAPER_TABLE1.items():
        section, name = key.split(".")
        assert getattr(getattr(p, section), name) == value, key
    assert p.harmonics == 120 and math.isclose(p.poisson_ratio, 2.1e11 / (2 * 8.1e10) - 1)


def test_the_committed_default_toml_is_generated_from_the_table():
    text = (ROOT / "components" / "data" / "table1.toml").read_text()
    assert text == table.default_toml(), "regenerate: railrough parameters --toml > components/data/table1.toml"
    doc = tomllib.loads(text)
    run = doc.pop("run")
    assert doc == table.default_document() and run == table.default_run()


def test_the_parameter_reference_in_docs_is_generated_from_the_table():
    text = (ROOT / "docs" / "parameters.md").read_text()
    assert text == table.reference_markdown(), "regenerate: railrough parameters > docs/parameters.md"
    for d in table.ALL:
        assert f"| `{d.name}` | {d.unit} |" in text and d.description in text


def test_records_have_exactly_the_declared_fields_and_types():
    assert [f.name for f in dataclasses.fields(Parameters)] == list(table.PHYSICS_SECTIONS)
    for section, cls in RECORDS.items():
        decls = table.section_of(section, table.PHYSICS)
        assert [(f.name, f.type) for f in dataclasses.fields(cls)] == [(d.name, d.python_type()) for d in decls]
    with pytest.raises(dataclasses.FrozenInstanceError):
        load_parameters().pad.stiffness_N_m = 1.0


def test_declarations_are_consistent():
    from railrough.fmus._parameters import UNITS

    keys = [d.key for d in table.ALL]
    assert len(keys) == len(set(keys))
    for d in table.ALL:
        assert d.check(d.default) == [], d.key  # the default is allowed
        assert d.unit in UNITS, d.key
        assert d.description and d.source
        if d.kind in ("real", "integer", "reals"):
            lo, hi, _, _ = d.bounds()
            assert lo < hi and math.isfinite(hi), f"{d.key}: give an upper limit"
        if d.kind == "choice":
            assert d.default in d.choices


@settings(max_examples=300 * (settings.default.max_examples // 100), deadline=None)
@given(st.sampled_from([d for d in table.ALL if d.kind in ("real", "integer")]),
       st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_a_number_is_accepted_exactly_inside_its_range(decl, x):
    lo, hi, lo_open, hi_open = decl.bounds()
    value = x
    if decl.kind == "integer":
        if not math.isfinite(x) or abs(x) > 1e18:
            assert decl.check(x)  # a float is never an integer setting
            return
        value = int(x)
    inside = math.isfinite(value) and (value > lo if lo_open else value >= lo) and (
        value < hi if hi_open else value <= hi)
    problems = decl.check(value)
    assert (problems == []) == inside, (decl.key, value, problems)
    if problems:
        assert problems[0].startswith(f"{decl.key} = ") and decl.range_text() in problems[0]


def test_upper_limits_where_physics_has_them():
    for key, absurd in (("rail.density_kg_m3", 1e30), ("operation.speed_m_s", 400.0),
                        ("contact.friction_coefficient", 5.0), ("wheel.static_load_N", 1e8),
                        ("sleeper.spacing_m", 50.0)):
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            load_parameters(overrides={key: absurd})


def test_every_range_says_why():
    numbers = [d for d in table.ALL if d.kind in ("real", "integer", "reals")]
    assert [d.key for d in numbers if len(d.why) < 10] == []
    assert all(d.why in table.reference_markdown() for d in numbers)


@settings(max_examples=4 * (settings.default.max_examples // 100), deadline=None)
@given(st.floats(min_value=0.0, max_value=math.log10(150.0)))
def test_a_speed_inside_its_range_is_served_in_bounded_time(log_speed):
    """The speed range is the one the wavenumber quadrature serves: its lower bound and any speed above reach
    the tolerance in well under a second on Table 1 (0.001 m/s took 165 s)."""
    import time
    import warnings

    from railrough.components.track.interaction import WheelTrackInteraction

    for speed in (1.0, 10.0 ** log_speed):  # the bound, and one drawn inside the range
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # the quadrature's "did not reach tol" is an error here
            WheelTrackInteraction(load_parameters(overrides={"operation.speed_m_s": speed}))
        assert time.perf_counter() - start < 10.0, speed
    with pytest.raises(ValueError, match=r"operation\.speed_m_s = 0\.5: outside the allowed range \[1, 150\]"):
        load_parameters(overrides={"operation.speed_m_s": 0.5})


def test_an_undamped_track_is_refused_with_the_reason():
    with pytest.raises(ValueError, match="an undamped track, whose Bloch waves' poles lie on the real wavenumber "
                                         "axis"):
        load_parameters(overrides={"rail.loss_factor": 0.0, "pad.loss_factor": 0.0, "ballast.loss_factor": 0.0})
    load_parameters(overrides={"rail.loss_factor": 0.0, "pad.loss_factor": 0.0})  # one loss is enough
