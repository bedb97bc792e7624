"""The typed parameter set: overrides, frozen records, validation naming the key and the range.

Table 1 itself and the table's products: test_parameter_table.py; the scenario check: test_scenario.py.
"""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railrough.components.config.parameters import ParameterError, default_document, validate
from railrough.components.config.scenario import load_parameters


def test_scenario_overrides_and_is_frozen(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[pad]\nstiffness_N_m = 7e7\n[operation]\nspeed_m_s = 20\nwheel_offsets_m = [0, 3.3]\n")
    p = load_parameters(f)
    assert p.pad.stiffness_N_m == 7e7 and p.pad.loss_factor == 0.25
    assert p.operation.wheel_offsets_m == (0.0, 3.3)
    with pytest.raises(AttributeError):
        p.pad.stiffness_N_m = 1.0  # frozen
    assert p.replace(**{"operation.speed_m_s": 80.0}).operation.speed_m_s == 80.0


@pytest.mark.parametrize("section,key,value,needle", [
    ("pad", "stiffness_N_m", -1.0, "pad.stiffness_N_m = -1.0: outside the allowed range [1e6, 1e11]"),
    ("sleeper", "mass_kg", 0.0, "sleeper.mass_kg = 0.0"),
    ("sleeper", "spacing_m", -0.6, "sleeper.spacing_m"),
    ("operation", "speed_m_s", 0.0, "operation.speed_m_s = 0.0"),
    ("ballast", "loss_factor", 2.5, "ballast.loss_factor = 2.5: outside the allowed range [0, 2]"),
    ("rail", "loss_factor", -0.1, "rail.loss_factor"),
    ("pad", "stiffness_N_m", "stiff", "pad.stiffness_N_m = 'stiff': expected a number, got str"),
    ("numerics", "grid_points", 600.5, "numerics.grid_points = 600.5: expected an integer"),
    ("contact", "model", "hertz", "contact.model = 'hertz': must be one of steady2d, carter, transient2d, fastsim"),
    ("pad", "stifness_N_m", 1.0, "unknown key pad.stifness_N_m"),
])
def test_invalid_values_are_named(section, key, value, needle):
    with pytest.raises(ParameterError) as err:
        load_parameters({section: {key: value}})
    assert any(needle in p for p in err.value.problems), err.value.problems


def test_grid_must_resolve_the_shortest_wavelength():
    problems = validate({**default_document(), "numerics": {
        "grid_points": 100, "min_wavelength_m": 0.005, "quadrature_tol": 1e-7}})
    assert any("numerics.grid_points = 100: must be at least 241" in p for p in problems)


@settings(max_examples=40 * (settings.default.max_examples // 100), deadline=None)
@given(st.sampled_from([("pad", "stiffness_N_m"), ("ballast", "stiffness_N_m"),
                        ("sleeper", "mass_kg"), ("wheel", "mass_kg"), ("rail", "area_m2"),
                        ("contact", "stiffness_N_m")]),
       st.one_of(st.floats(max_value=0.0, allow_nan=False), st.just(float("nan")),
                 st.just(float("inf")), st.booleans(), st.text(max_size=3)))
def test_bad_positive_quantities_never_pass(field, value):
    section, key = field
    doc = default_document()
    doc[section][key] = value
    problems = validate(doc)
    assert any(p.startswith(f"{section}.{key} = ") for p in problems), problems


def test_the_run_settings_are_a_typed_record_of_the_table_with_paths_resolved_at_load(tmp_path):
    import dataclasses

    from railrough.components.config import parameter_table as table
    from railrough.components.config.parameters import RunSettings

    profile = tmp_path / "data" / "measured.csv"
    profile.parent.mkdir()
    profile.write_text("\n".join(["1e-7"] * 600) + "\n")
    scen = tmp_path / "s.toml"
    scen.write_text('[run]\npassages = 5e4\norder = ["store", "track", "contact", "vehicle"]\n'
                    '[run.initial]\nkind = "csv"\nfile = "data/measured.csv"\n')
    from railrough.components.config.scenario import load_scenario

    settings = load_scenario(scen).settings
    assert isinstance(settings, RunSettings) and settings.passages == 5e4 and settings.block == 1e4
    assert settings.order == ("store", "track", "contact", "vehicle") and settings.initial.kind == "csv"
    assert settings.initial.file == str(profile.resolve())  # relative to the scenario, resolved once
    assert settings.observe.roughness == "store.roughness" and settings.traffic.mix == []

    def keys(record, prefix="run"):
        out = []
        for f in dataclasses.fields(record):
            value = getattr(record, f.name)
            out += keys(value, f"{prefix}.{f.name}") if dataclasses.is_dataclass(value) else [f"{prefix}.{f.name}"]
        return out

    assert sorted(keys(settings)) == sorted(d.key for d in table.RUN)
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.passages = 1.0
