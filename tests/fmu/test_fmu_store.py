"""RoughnessStore and VehicleCreepage FMUs driven through fmpy against their components."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from railrough.components import roughness as rg
from railrough.components.vehicle.traffic import Timetable, Vehicle
from railrough.orchestrator.app.slaves import FmuSlave, SlaveError, open_local
from railrough.orchestrator.cosim.system import Component

N = 64
L = 0.6
NAMES = ("RoughnessStore", "TrackDynamics", "ContactWear", "VehicleCreepage", "WheelsetDynamics")


def names(base, n):
    return [f"{base}[{i}]" for i in range(1, n + 1)]


def start_store(path, name="store", **params):
    s = FmuSlave(name, path / "RoughnessStore.fmu")
    s.setup(0.0)
    s.set_parameters(params)
    s.exit_initialization()
    return s


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problem(fmu_dir, name):
    assert validate_fmu(str(fmu_dir / f"{name}.fmu")) == []


def test_model_description_has_units_and_initial_unknowns(fmu_dir):
    s = FmuSlave("s", fmu_dir / "RoughnessStore.fmu")
    try:
        assert s.units["roughness[1]"] == "m" and s.units["wear[64]"] == "m"
        assert s.units["band_level[1]"] == "dB" and s.units["sleeper.spacing_m"] == "m"
        assert len(s.md.initialUnknowns) > N
        p = next(v for v in s.md.modelVariables if v.name == "sleeper.spacing_m")
        assert p.causality == "parameter" and float(p.start) == L and p.description
    finally:
        s.terminate()


def test_store_matches_component(fmu_dir):
    s = start_store(fmu_dir, **{"initial.kind": "random", "initial.seed": 7})
    try:
        r0 = s.get(names("roughness", N))
        expected = rg.initial_roughness("random", N, L, seed=7)
        np.testing.assert_allclose(r0, expected, rtol=1e-12, atol=0)
        wear = np.linspace(1e-12, 3e-12, N) ** 1.5
        s.set(names("wear", N), wear)
        s.do_step(0.0, 5000.0)
        r1 = s.get(names("roughness", N))
        np.testing.assert_allclose(r1, rg.integrate_block(expected, wear, 5000.0), rtol=1e-12, atol=0)
        n_bands = sum(1 for v in s.variables if v.startswith("band_level["))
        lev = s.get(names("band_level", n_bands))
        centre = s.get(names("band_centre", n_bands))
        j = np.rint(10 * np.log10(centre)).astype(int)
        np.testing.assert_allclose(lev, rg.band_levels(r1, L, j).level_dB, rtol=1e-12)
        np.testing.assert_allclose(s.get(names("spectrum_level", N // 2)),
                                   rg.harmonic_spectrum(r1, L).level_dB, rtol=1e-12)
        assert s.get(["rms"])[0] == pytest.approx(rg.rms(r1), rel=1e-12)
        assert s.get(["passages"])[0] == 5000.0
        limit = s.get(names("band_limit", n_bands))
        np.testing.assert_array_equal(np.isnan(limit), np.isnan(rg.iso3095_limit_for_bands(j)))
    finally:
        s.terminate()


#: Nominal wavelengths (cm) of the store's bands j = 2 .. 27 (EN 15610 / ISO 3095 band names).
NOMINAL_CM = (63, 50, 40, 31.5, 25, 20, 16, 12.5, 10, 8, 6.3, 5, 4, 3.15, 2.5, 2, 1.6, 1.25, 1, 0.8, 0.63, 0.5, 0.4,
              0.315, 0.25, 0.2)


def bands_of(slave):
    return sum(1 for v in slave.variables if v.startswith("band_level["))


def test_bands_are_named_by_their_nominal_wavelength(fmu_dir):
    s = start_store(fmu_dir)
    try:
        b = bands_of(s)
        assert b == 16  # 64 points: harmonics to n / L = 53 1/m, bands j = 2 .. 17 (63 cm .. 2 cm)
        np.testing.assert_allclose(s.get(names("band_wavelength", b)) * 100, NOMINAL_CM[:b], rtol=1e-15)
        np.testing.assert_allclose(1 / s.get(names("band_centre", b)) * 100, NOMINAL_CM[:b], rtol=0.012)
        assert s.units["band_wavelength[1]"] == "m"
        described = {v.name: v.description for v in s.md.modelVariables}
        for k, cm in enumerate(NOMINAL_CM[:b], start=1):
            for base in ("band_level", "band_centre", "band_limit", "band_wavelength"):
                assert f" {cm:g} cm band (j = {k + 1}," in described[f"{base}[{k}]"], (base, k)
        assert "NaN" in described["band_level[1]"] and "NaN" in described["spectrum_level[1]"]
        assert not any("-200" in text for text in described.values())
    finally:
        s.terminate()


def test_missing_levels_are_nan_through_fmi(fmu_dir):
    # Harmonics at n / L = 1.67 n per metre: none in the 50 cm, 40 cm and 25 cm bands; the 63 cm band, where
    # ISO 3095 gives no limit, has no roughness but round-off, under the floor of a level (LEVEL_FLOOR_DB).
    s = start_store(fmu_dir, **{"initial.kind": "random", "initial.seed": 4})
    smooth = start_store(fmu_dir, name="smooth")
    try:
        b = bands_of(s)
        lev = s.get(names("band_level", b))
        assert [cm for cm, v in zip(NOMINAL_CM, lev) if np.isnan(v)] == [63, 50, 40, 25]
        limit = s.get(names("band_limit", b))
        assert [cm for cm, v in zip(NOMINAL_CM, limit) if np.isnan(v)] == [63, 50]
        assert np.all(np.isnan(smooth.get(names("spectrum_level", N // 2))))
        assert np.all(np.isnan(smooth.get(names("band_level", b))))
        smooth.set(names("wear", N), 1e-12 * np.cos(2 * np.pi * 3 * np.arange(N) / N))
        smooth.do_step(0.0, 1000.0)
        spec = smooth.get(names("spectrum_level", N // 2))
        assert spec[2] == pytest.approx(20 * np.log10(1e-9 / 1e-6), abs=1e-9)
        assert not np.any(np.isinf(spec))
    finally:
        s.terminate()
        smooth.terminate()


def test_store_state_save_change_restore_and_serialize(fmu_dir):
    s = start_store(fmu_dir, **{"initial.kind": "random", "initial.seed": 1})
    other = start_store(fmu_dir, name="other")
    try:
        w1, w2 = np.full(N, 1e-12), np.sin(np.arange(N)) * 1e-12
        s.set(names("wear", N), w1)
        s.do_step(0.0, 100.0)
        saved = s.get_state()
        assert saved.startswith(b"{")  # JSON, no pickle
        s.set(names("wear", N), w2)
        s.do_step(100.0, 100.0)
        after = s.get(names("roughness", N))
        s.set(names("wear", N), -w2)  # change the state
        s.do_step(200.0, 50.0)
        s.set_state(saved)
        s.set(names("wear", N), w2)
        s.do_step(100.0, 100.0)
        np.testing.assert_array_equal(s.get(names("roughness", N)), after)
        other.set_state(saved)  # into another instance
        other.set(names("wear", N), w2)
        other.do_step(100.0, 100.0)
        np.testing.assert_array_equal(other.get(names("roughness", N)), after)
        assert other.get(["passages"])[0] == 200.0
    finally:
        s.terminate()
        other.terminate()


def test_bad_input_gives_an_error_status_not_a_crash(fmu_dir):
    s = start_store(fmu_dir)
    try:
        w = np.zeros(N)
        w[2] = np.nan
        s.set(names("wear", N), w)
        with pytest.raises(SlaveError) as info:
            s.do_step(0.0, 10.0)
        assert info.value.status == "error"  # an input out of range: no step can use it
        assert any("wear[3] = nan" in m for m in info.value.messages)
        with pytest.raises(SlaveError, match="after an earlier error"):
            s.do_step(0.0, 1.0)
    finally:
        s.terminate()
    s = start_store(fmu_dir)
    try:
        with pytest.raises(SlaveError, match="step size = -1.0"):
            s.do_step(0.0, -1.0)
    finally:
        s.terminate()


def test_invalid_parameters_are_refused_when_set_or_at_initialisation(fmu_dir, tmp_path):
    """A value outside its declared range is refused when it is set; a file that cannot be read
    when initialisation mode ends (the earliest call that can know); fmi2Error, the message logged."""
    for params, expected in (({"initial.kind": "wavy"}, "initial.kind = 'wavy': must be one of smooth"),
                             ({"numerics.grid_points": 65}, "numerics.grid_points = 65: this FMU was built for 64")):
        s = FmuSlave("store", fmu_dir / "RoughnessStore.fmu")
        try:
            s.setup(0.0)
            with pytest.raises(SlaveError) as info:
                s.set_parameters(params)
            assert info.value.status == "error" and info.value.call.startswith("fmi2Set")
            assert any(expected in m for m in info.value.messages), info.value.messages
        finally:
            s.terminate()
    s = FmuSlave("store", fmu_dir / "RoughnessStore.fmu")
    try:
        s.setup(0.0)
        s.set_parameters({"initial.kind": "csv", "initial.file": str(tmp_path / "missing.csv")})
        with pytest.raises(SlaveError, match="missing.csv") as info:
            s.exit_initialization()
        assert info.value.call == "fmi2ExitInitializationMode" and info.value.status == "error"
    finally:
        s.terminate()


def test_local_slave_equals_fmu(fmu_dir):
    s = start_store(fmu_dir, **{"initial.kind": "random", "initial.seed": 3})
    loc = open_local(Component("loc", "RoughnessStore"), structure={"grid_points": N, "wheels": 1})
    loc.setup(0.0)
    loc.set_parameters({"initial.kind": "random", "initial.seed": 3})
    loc.exit_initialization()
    try:
        assert list(loc.variables) == list(s.variables)
        w = np.cos(np.arange(N)) * 1e-12
        for slave in (s, loc):
            slave.set(names("wear", N), w)
            slave.do_step(0.0, 1e4)
        np.testing.assert_array_equal(s.get(names("roughness", N)), loc.get(names("roughness", N)))
        assert s.get_state() == loc.get_state()
    finally:
        s.terminate()


OUT = ["creepage_long[1]", "creepage_lat[1]", "spin[1]", "speed_m_s", "static_load_N[1]"]


def _vehicle_values(v: Vehicle) -> list[float]:
    return [v.creepage_long[0], v.creepage_lat[0], v.spin[0], v.speed_m_s, v.static_load_N[0]]


def test_vehicle_constant_and_timetable(fmu_dir, tmp_path):
    v = FmuSlave("veh", fmu_dir / "VehicleCreepage.fmu")
    v.setup(0.0)
    v.exit_initialization()
    np.testing.assert_array_equal(v.get(OUT), [0.001, 0.0, 0.0, 40.0, 1e5])  # Table 1 and the paper's speed
    v.terminate()
    table = tmp_path / "timetable.csv"
    table.write_text("passages,speed_m_s,static_load_N[1],creepage_long[1],creepage_lat[1],spin[1]\n"
                     "0,40,1e5,0.001,0,0\n1000,25,8e4,0.004,0.002,0.5\n")
    expected = Timetable.from_csv(table, Vehicle.of(1, speed_m_s=40.0, static_load_N=1e5, creepage_long=0.001,
                                                    creepage_lat=0.0, spin=0.0), "linear")
    v = FmuSlave("veh2", fmu_dir / "VehicleCreepage.fmu")
    v.setup(0.0)
    v.set_parameters({"traffic.timetable": str(table), "traffic.interpolation": "linear"})
    v.exit_initialization()
    try:
        t = 0.0
        for h in (250.0, 350.0, 1000.0):
            np.testing.assert_allclose(v.get(OUT), _vehicle_values(expected.at(t)), rtol=1e-12, atol=0)
            v.do_step(t, h)
            t += h
        saved = v.get_state()
        v.do_step(t, 10.0)
        v.set_state(saved)
        np.testing.assert_allclose(v.get(OUT), [0.004, 0.002, 0.5, 25.0, 8e4], rtol=1e-12)
    finally:
        v.terminate()


def test_vehicle_traffic_mix_through_fmi(fmu_dir):
    import json

    v = FmuSlave("mix", fmu_dir / "VehicleCreepage.fmu")
    v.setup(0.0)
    v.set_parameters({"traffic.mix": json.dumps([{"share": 0.25, "speed_m_s": 20.0, "creepage_long": 0.002},
                                                 {"share": 0.75}])})
    v.exit_initialization()
    try:
        speeds, t = [], 0.0
        for _ in range(8):
            speeds.append(v.get(["speed_m_s"])[0])
            if len(speeds) == 4:
                saved = v.get_state()
            v.do_step(t, 100.0)
            t += 100.0
        assert speeds == [20.0, 40.0, 40.0, 40.0, 20.0, 40.0, 40.0, 40.0]
        v.set_state(saved)  # the passages done per type are the state
        assert v.get(["speed_m_s"])[0] == 40.0 and v.get(["creepage_long[1]"])[0] == 0.001
    finally:
        v.terminate()
    bad = FmuSlave("bad", fmu_dir / "VehicleCreepage.fmu")
    bad.setup(0.0)
    try:
        with pytest.raises(SlaveError) as info:  # refused when set: fmi2SetString returns fmi2Error
            bad.set_parameters({"traffic.mix": json.dumps([{"share": 0.5, "speed_m_s": 20.0}])})
        assert info.value.status == "error" and any("shares sum to 0.5" in m for m in info.value.messages)
    finally:
        bad.terminate()


def test_wrong_calls_and_bad_states_fail_without_crashing(fmu_dir):
    from fmpy.fmi1 import FMICallException

    s = start_store(fmu_dir)
    try:
        vr = s.variables["initial.kind"].vr  # a String variable
        with pytest.raises(FMICallException):
            s.fmu.setReal([vr], [1.0])  # wrong type through fmpy: fmi2Error at once
        assert any("is not a Real variable" in m for m in s.messages), s.messages
        with pytest.raises(SlaveError, match="after an earlier error"):
            s.do_step(0.0, 1.0)
    finally:
        s.terminate()
    import pickle
    for blob in (b"not json", pickle.dumps({"format": "railrough-fmu-state/1"})):
        s = start_store(fmu_dir, name="s2")
        try:
            with pytest.raises(SlaveError, match="not a state of this FMU") as info:
                s.set_state(blob)
            assert info.value.call == "fmi2SetFMUstate" and info.value.status == "error"
        finally:
            s.terminate()




def test_store_integrates_the_contacts_own_response_implicitly(fmu_dir):
    """The store's inputs wear_relaxation_re/_im (harmonics n = 1 .. N/2, unequal values) reach
    integrate_block in order: a long block damps the harmonics they name and no others."""
    s = start_store(fmu_dir, **{"initial.kind": "random", "initial.seed": 5})
    try:
        r0 = np.asarray(s.get(names("roughness", N)))
        T = np.zeros(N // 2, dtype=complex)
        T[[2, 9, 20]] = [3e-5 + 1e-5j, 7e-5 - 2e-5j, -4e-5 + 1e-5j]  # the last grows: explicit
        # a wear whose harmonics 3, 10 and 21 are the contact's own response T_n r_n
        wear = np.linspace(1e-12, 3e-12, N) ** 1.5 + np.fft.irfft(np.concatenate([[0], T]) * np.fft.rfft(r0), n=N)
        s.set(names("wear", N), wear)
        s.set(names("wear_relaxation_re", N // 2), T.real)
        s.set(names("wear_relaxation_im", N // 2), T.imag)
        s.do_step(0.0, 2e5)
        r1 = s.get(names("roughness", N))
        np.testing.assert_allclose(r1, rg.integrate_block(r0, wear, 2e5, T), rtol=1e-10, atol=1e-22)
        implicit, explicit = np.fft.rfft(r1), np.fft.rfft(rg.integrate_block(r0, wear, 2e5))
        for n in (3, 10):  # damped, where explicit they would grow (|1 - h T| > 1)
            assert abs(implicit[n]) < abs(np.fft.rfft(r0)[n]) < abs(explicit[n])
        assert implicit[21] == pytest.approx(explicit[21], rel=1e-9)
        assert implicit[5] == pytest.approx(explicit[5], rel=1e-9)
    finally:
        s.terminate()


def test_the_contact_on_the_profile_outputs_its_own_response(fmu_dir):
    """ContactWear with steady2d: wear_relaxation_re/_im are wear_relaxation's T_n, harmonic by harmonic."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import wear_relaxation

    c = FmuSlave("contact", fmu_dir / "ContactWear.fmu")
    try:
        c.setup(0.0)
        c.set_parameters({"contact.model": "steady2d"})
        c.exit_initialization()
        re = np.array(c.get(names("wear_relaxation_re", N // 2)))
        im = np.array(c.get(names("wear_relaxation_im", N // 2)))
    finally:
        c.terminate()
    params = load_parameters(overrides={"contact.model": "steady2d", "numerics.grid_points": N,
                                        "numerics.min_wavelength_m": L / 31})
    T = wear_relaxation(params, [params.contact.creepage_long], [0.0], [0.0])
    assert np.abs(T.real).max() > 0
    np.testing.assert_allclose(re + 1j * im, T, rtol=1e-9, atol=1e-12 * np.abs(T).max())
