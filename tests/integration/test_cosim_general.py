"""The master runs the system it is given: other FMUs, other names, FMUs without state, one evaluation per block.

The vehicle FMU in C (examples/vehicle_fmu, built here with the system compiler; it cannot get or set its
state) takes VehicleCreepage's place through ``[run.components.vehicle]``, under the railrough master with
both algorithms and under libcosim.
"""

import json
import re
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.orchestrator.app.runner import export_ssp, resume, run
from railrough.orchestrator.app.slaves import FmuRefused
from railrough.orchestrator.cosim.algorithms import SystemRefused

N = SMALL_GRID
CYCLE, LAG, TRACTION, BRAKING = 20000.0, 0.0, 0.002, -0.001
BLOCK = 7000.0  # not a divisor of the half cycle: blocks start in either phase


def vehicle_scenario(small_scenario, fmu, **run) -> str:
    """Six blocks of 7,000 passages with the C vehicle alternating traction and braking every 10,000."""
    params = {"schedule.cycle_passages": CYCLE, "schedule.wheel_lag_passages": LAG,
              "schedule.traction_creepage": TRACTION, "schedule.braking_creepage": BRAKING,
              "schedule.speed_m_s": 40.0, "schedule.static_load_N": 1e5}
    text = small_scenario(seed=21, passages=6 * BLOCK, block=BLOCK, **run)
    text += f"\n[run.components.vehicle]\nfmu = {str(fmu)!r}\n[run.components.vehicle.parameters]\n"
    return text + "".join(f'"{k}" = {v!r}\n' for k, v in params.items())


def expected_creepage(t: float) -> float:
    """The README's rule for wheel 1, written another way: the phase of t within the cycle."""
    return TRACTION if (t % CYCLE) < CYCLE / 2 else BRAKING


def load(directory):
    with xr.open_dataset(directory / "results.nc") as ds:
        return {k: ds[k].values.copy() for k in ds.data_vars}, dict(ds.attrs)


@pytest.fixture(scope="module")
def scenario(cvehicle_fmu, tmp_path_factory, small_scenario):
    path = tmp_path_factory.mktemp("cv") / "cvehicle_fmu.toml"
    path.write_text(vehicle_scenario(small_scenario, cvehicle_fmu))
    return path


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("cv_gs")
    result = run(scenario, out, backend="local", quiet=True, plots=False)
    return out, result


def test_the_c_vehicle_drives_the_wear_block_by_block(reference):
    """Each block's creepage is the C vehicle's, and its wear is what the components give for it."""
    from railrough.components.config.scenario import load_scenario
    from railrough.components.contact.wear import passage_wear
    from railrough.components.track.interaction import WheelTrackInteraction

    out, result = reference
    assert result.finished and result.blocks == 6
    r, attrs = load(out)
    starts = r["passages"][:-1]
    np.testing.assert_array_equal(r["creepage_long"][1:, 0], [expected_creepage(t) for t in starts])
    assert {TRACTION, BRAKING} == set(r["creepage_long"][1:, 0])
    params = load_scenario(None, {"numerics.grid_points": N, "numerics.min_wavelength_m": 0.6 / 31}).parameters()
    sim = WheelTrackInteraction(params)
    for k in range(1, 7):  # Gauss-Seidel: block k's wear from the profile at its start
        force = sim.solve(r["roughness"][k - 1]).force
        wear = passage_wear(params, force, r["roughness"][k - 1], [r["creepage_long"][k, 0]], [0.0], [0.0])
        np.testing.assert_allclose(r["wear"][k], wear, rtol=1e-10, atol=0)
    traction = [k for k in range(1, 7) if r["creepage_long"][k, 0] == TRACTION]
    braking = [k for k in range(1, 7) if r["creepage_long"][k, 0] == BRAKING]
    assert np.mean(r["wear_mean"][traction]) > 1.5 * np.mean(r["wear_mean"][braking])  # |xi| 0.002 vs 0.001
    assert "CVehicle" in json.loads(attrs["run_settings"])["components"]["vehicle"]["fmu"]


@pytest.mark.slow
def test_both_algorithms_and_backends_with_the_c_vehicle(scenario, reference, tmp_path):
    a, _ = load(reference[0])
    fmu = run(scenario, tmp_path / "fmu", backend="fmu", quiet=True, plots=False)
    b, _ = load(tmp_path / "fmu")
    np.testing.assert_array_equal(a["roughness"], b["roughness"])
    jac = run(scenario, tmp_path / "jacobi", backend="local", quiet=True, plots=False,
              overrides={"algorithm": "jacobi"})
    c, _ = load(tmp_path / "jacobi")
    assert fmu.finished and jac.finished
    assert not np.array_equal(c["roughness"][-1], a["roughness"][-1])
    # Jacobi: the wear reaching the store lags one block, so block k integrates block k-1's contact wear
    np.testing.assert_allclose(np.abs(c["roughness"][-1]).max(), np.abs(a["roughness"][-1]).max(), rtol=0.3)


@pytest.mark.slow
def test_libcosim_runs_the_system_with_the_c_vehicle_like_the_jacobi_master(scenario, tmp_path, libcosim_roughness):
    ssp = export_ssp(scenario, tmp_path / "system.ssp")
    mine = run(ssp, tmp_path / "jacobi", backend="fmu", quiet=True, plots=False, overrides={"algorithm": "jacobi"})
    assert mine.finished
    r, _ = load(tmp_path / "jacobi")
    theirs = libcosim_roughness(ssp, BLOCK, 6)
    for k in range(1, 7):
        assert np.max(np.abs(theirs[k - 1] - r["roughness"][k])) <= 1e-9 * np.max(np.abs(r["roughness"][k])), k


@pytest.mark.parametrize("backend", ["local", "fmu"])
@pytest.mark.slow
def test_resume_replays_the_fmu_without_state_to_the_uninterrupted_result(scenario, reference, tmp_path, backend):
    first = run(scenario, tmp_path, backend=backend, quiet=True, plots=False, max_blocks=4,
                overrides={"checkpoint_every": 3})
    assert not first.finished and any("replays" in n for n in first.notices)
    assert (tmp_path / "checkpoints" / "latest").read_text() == "00000003"
    assert not (tmp_path / "checkpoints" / "00000003" / "vehicle.state").exists()
    done = resume(tmp_path, quiet=True, plots=False)
    assert done.finished
    a, _ = load(tmp_path)
    b, _ = load(reference[0])
    np.testing.assert_array_equal(a["roughness"], b["roughness"])
    np.testing.assert_array_equal(a["creepage_long"], b["creepage_long"])


def test_adaptive_blocks_with_an_fmu_without_state_say_so_and_repeat_nothing(scenario, reference, tmp_path):
    ref, _ = load(reference[0])
    limit = float(np.max(np.abs(ref["roughness"][1] - ref["roughness"][0]))) / 3
    result = run(scenario, tmp_path, backend="local", quiet=True, plots=False,
                 overrides={"adaptive": True, "max_change_m": limit})
    assert result.finished and result.rejected_blocks == 0
    assert sum("no block is repeated" in n for n in result.notices) == 1
    r, _ = load(tmp_path)
    assert r["block_size"][2] < BLOCK  # sized down after the first block's change


def _rewrite_ssp(ssp, out, edit):
    with zipfile.ZipFile(ssp) as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    edit(members)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return out


@pytest.mark.slow
def test_other_instance_names_run_to_the_same_result(small_scenario, tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=11))
    ssp = export_ssp(scen, tmp_path / "system.ssp")
    names = {"store": "rail_profile", "track": "vertical_dynamics", "contact": "tribology", "vehicle": "train"}

    def rename(members):
        ssd = members["SystemStructure.ssd"].decode()
        for old, new in names.items():
            ssd = re.sub(rf'(name|startElement|endElement)="{old}"', rf'\1="{new}"', ssd)
            ssd = ssd.replace(f"resources/{old}.ssv", f"resources/{new}.ssv")
            members[f"resources/{new}.ssv"] = members.pop(f"resources/{old}.ssv")
        members["SystemStructure.ssd"] = ssd.encode()

    renamed = _rewrite_ssp(ssp, tmp_path / "renamed.ssp", rename)
    a = run(renamed, tmp_path / "a", backend="fmu", quiet=True, plots=False)
    b = run(ssp, tmp_path / "b", backend="local", quiet=True, plots=False)
    assert a.finished and b.finished
    ra, attrs = load(tmp_path / "a")
    rb, _ = load(tmp_path / "b")
    np.testing.assert_array_equal(ra["roughness"], rb["roughness"])
    assert attrs["rail_profile.initial.seed"] == 11 and "train.vehicle.speed_m_s" in attrs


NAMES = {"store": "rail_profile", "track": "vertical_dynamics", "contact": "tribology", "vehicle": "train"}


def _renamed_everywhere(members, annotation=True):
    """Another SSP tool's copy: every instance and every FMU file renamed, with or without railrough's
    annotation."""
    ssd = members["SystemStructure.ssd"].decode()
    for old, new in NAMES.items():
        ssd = re.sub(rf'(name|startElement|endElement)="{old}"', rf'\1="{new}"', ssd)
        ssd = ssd.replace(f"resources/{old}.ssv", f"resources/{new}.ssv")
        members[f"resources/{new}.ssv"] = members.pop(f"resources/{old}.ssv")
    for member in [m for m in members if m.endswith(".fmu")]:
        members[member.replace(".fmu", "_2.fmu")] = members.pop(member)
        ssd = ssd.replace(member, member.replace(".fmu", "_2.fmu"))
    if not annotation:
        ssd = re.sub(r"<ssc:Annotations>.*?</ssc:Annotations>", "", ssd, flags=re.S)
    members["SystemStructure.ssd"] = ssd.encode()


@pytest.mark.slow
def test_renamed_instances_and_files_are_found_by_their_model_and_an_unannotated_system_records_every_output(
        small_scenario, tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=12, passages=20000))
    ssp = export_ssp(scen, tmp_path / "system.ssp")
    base = run(ssp, tmp_path / "base", backend="local", quiet=True, plots=False)
    renamed = _rewrite_ssp(ssp, tmp_path / "renamed.ssp", _renamed_everywhere)
    plain = _rewrite_ssp(ssp, tmp_path / "plain.ssp", lambda m: _renamed_everywhere(m, annotation=False))
    assert base.finished and run(renamed, tmp_path / "r", backend="local", quiet=True, plots=False).finished
    assert run(plain, tmp_path / "p", backend="local", quiet=True, plots=False).finished
    rb, _ = load(tmp_path / "base")
    rr, attrs = load(tmp_path / "r")
    np.testing.assert_array_equal(rr["roughness"], rb["roughness"])  # the annotation's roles, renamed by model
    assert attrs["rail_profile.initial.seed"] == 12
    with xr.open_dataset(tmp_path / "p" / "results.nc") as ds:
        outputs = set(ds.data_vars)
        np.testing.assert_array_equal(ds["roughness"].values, rb["roughness"])  # found by the model it runs
        force = ds["vertical_dynamics.force"].values
    assert {"vertical_dynamics.force", "tribology.wear_mean", "train.creepage_long", "rail_profile.passages"} <= outputs
    assert force.shape == (3, N) and np.all(force[1:] > 5e4)  # every output, as fmpy records them


def test_an_annotation_naming_a_component_the_system_lacks_is_refused_in_one_line(small_scenario, tmp_path):
    from railrough.orchestrator.app.scenarios import ScenarioError

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=13, passages=20000))
    ssp = export_ssp(scen, tmp_path / "system.ssp")

    def drop_vehicle(members):
        ssd = members["SystemStructure.ssd"].decode()
        ssd = re.sub(r'<ssd:Component name="vehicle".*?</ssd:Component>', "", ssd, flags=re.S)
        ssd = re.sub(r'<ssd:Connection startElement="vehicle"[^>]*/>', "", ssd)
        members["SystemStructure.ssd"] = ssd.encode()

    broken = _rewrite_ssp(ssp, tmp_path / "broken.ssp", drop_vehicle)
    with pytest.raises(ScenarioError) as err:
        run(broken, tmp_path / "b", backend="local", quiet=True, plots=False)
    assert err.value.problems == [
        "annotation org.railrough.run names the component 'vehicle' (model VehicleCreepage, FMU VehicleCreepage.fmu), "
        "which is not in the system and runs in none of its components: contact, store, track, wheelset"]


def test_the_variables_a_user_names_are_recorded_alone(small_scenario, tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=14, passages=20000))
    run(scen, tmp_path / "o", backend="local", quiet=True, plots=False,
        observe=["vehicle.speed_m_s", "track.force"])
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:
        assert set(ds.data_vars) == {"passages", "block_size", "max_change", "wheel_passages", "vehicle.speed_m_s",
                                     "track.force"}
        assert ds["track.force"].shape == (3, N) and np.all(ds["vehicle.speed_m_s"].values == 40.0)


def test_an_fmu_that_does_not_fit_is_refused_before_the_run(small_scenario, tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=11))
    ssp = export_ssp(scen, tmp_path / "system.ssp")

    def wrong_connector(members):
        members["SystemStructure.ssd"] = members["SystemStructure.ssd"].replace(
            b'startConnector="wear[3]"', b'startConnector="wearing[3]"')

    bad = _rewrite_ssp(ssp, tmp_path / "bad.ssp", wrong_connector)
    with pytest.raises(SystemRefused) as err:
        run(bad, tmp_path / "o", backend="local", quiet=True, plots=False)
    assert "contact: no variable 'wearing[3]'" in str(err.value)
    assert not (tmp_path / "o" / "records.bin").exists()


@pytest.mark.parametrize("edit, needle", [
    (lambda md: md.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"'), "is an FMI 1.0 FMU"),
    (lambda md: md.replace(b'fmiVersion="2.0"', b'fmiVersion="3.0"'), "is an FMI 3.0 FMU"),
    (lambda md: re.sub(rb"<CoSimulation[^>]*/>", b'<ModelExchange modelIdentifier="VehicleCreepage"/>', md),
     "no co-simulation interface (Model Exchange only)"),
])
def test_fmi1_and_model_exchange_fmus_are_refused_naming_the_component(tmp_path, edit, needle, fmu_dir):
    from railrough.orchestrator.app.slaves import FmuSlave

    fresh = fmu_dir / "VehicleCreepage.fmu"

    def change(members):
        members["modelDescription.xml"] = edit(members["modelDescription.xml"])

    crafted = _rewrite_ssp(fresh, tmp_path / "VehicleCreepage.fmu", change)
    with pytest.raises(FmuRefused) as err:
        FmuSlave("train", crafted)
    assert str(err.value).startswith("train: ") and needle in str(err.value)


@pytest.mark.slow
def test_files_travel_inside_the_exported_ssp(small_scenario, tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    x = np.arange(N) * 0.6 / N
    (src / "measured.csv").write_text("\n".join(repr(float(v)) for v in 2e-7 * np.sin(2 * np.pi * 5 * x / 0.6)))
    (src / "timetable.csv").write_text("passages,creepage_long[1]\n0,0.001\n15000,0.0015\n")
    text = small_scenario(seed=0).replace('kind = "random"', 'kind = "csv"\nfile = "measured.csv"')
    text = re.sub(r"seed = 0\nlevel_offset_dB = -30.0\n", "", text)
    (src / "s.toml").write_text(text + '\n[run.traffic]\ntimetable = "timetable.csv"\n')
    ssp = export_ssp(src / "s.toml", tmp_path / "system.ssp")
    b = run(src / "s.toml", tmp_path / "direct", backend="local", quiet=True, plots=False)
    moved = tmp_path / "elsewhere" / "system.ssp"
    moved.parent.mkdir()
    shutil.move(ssp, moved)
    shutil.rmtree(src)
    a = run(moved, tmp_path / "moved", backend="fmu", quiet=True, plots=False)
    assert a.finished and b.finished
    ra, attrs = load(tmp_path / "moved")
    rb, _ = load(tmp_path / "direct")
    np.testing.assert_array_equal(ra["roughness"], rb["roughness"])
    assert ra["creepage_long"][-1, 0] == 0.0015
    with zipfile.ZipFile(moved) as zf:
        assert {"resources/files/store/measured.csv", "resources/files/vehicle/timetable.csv"} <= set(zf.namelist())
        ssv = zf.read("resources/store.ssv").decode()
    assert 'value="resources/files/store/measured.csv"' in ssv


def _count_calls(monkeypatch, package: str = "railrough"):
    """Count the track solves and wear evaluations of ``package``'s components (an FMU runs the copy it
    carries, ``railrough_fmu_<digest>``)."""
    import importlib

    interaction = importlib.import_module(f"{package}.components.track.interaction")
    wear = importlib.import_module(f"{package}.components.contact.wear")
    counts = {"solve": 0, "wear": 0, "relaxation": 0}
    solve, passage_contact, own_response = (interaction.WheelTrackInteraction.solve, wear.passage_contact,
                                            wear.own_response)
    probing = []

    def counted_solve(self, *a, **k):
        counts["solve"] += 1
        return solve(self, *a, **k)

    def counted_wear(*a, **k):
        counts["wear"] += 0 if probing else 1
        return passage_contact(*a, **k)

    def counted_relaxation(*a, **k):
        counts["relaxation"] += 1
        probing.append(True)
        try:
            return own_response(*a, **k)
        finally:
            probing.pop()

    monkeypatch.setattr(interaction.WheelTrackInteraction, "solve", counted_solve)
    monkeypatch.setattr(wear, "passage_contact", counted_wear)
    monkeypatch.setattr(wear, "own_response", counted_relaxation)
    return counts


def _carried_package(fmu: Path) -> str:
    with zipfile.ZipFile(fmu) as zf:
        return json.loads(zf.read("resources/runtime.json"))["slave"].partition(".")[0]


@pytest.mark.parametrize("backend", ["local", "fmu"])
def test_one_track_solve_and_one_wear_evaluation_per_block(small_scenario, backend, tmp_path, monkeypatch, fmu_dir):
    """Gauss-Seidel: one solve and one wear evaluation per block (the first block's at initialisation)."""
    from railrough.orchestrator.app.runner import master_for
    from railrough.orchestrator.app.scenario_system import system_from_scenario
    from railrough.orchestrator.app.slaves import open_slaves

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=4, passages=40000))
    system = system_from_scenario(scen, fmu_dir=fmu_dir if backend == "fmu" else None)
    slaves = open_slaves(system, backend, tmp_path)
    counts = _count_calls(monkeypatch, "railrough" if backend == "local" else
                          _carried_package(fmu_dir / "TrackDynamics.fmu"))
    master = master_for(system, slaves, tmp_path)
    try:
        master.initialise()
        assert counts == {"solve": 1, "wear": 1, "relaxation": 1}
        per_block = []
        while not master.finished():
            before = dict(counts)
            master.step()
            per_block.append((counts["solve"] - before["solve"], counts["wear"] - before["wear"]))
    finally:
        master.terminate()
    assert per_block == [(0, 0), (1, 1), (1, 1), (1, 1)]  # block 1 has the initial profile: its evaluation
    assert counts["relaxation"] == 1  # the contact's own response: once for the run's one speed and creepage


def test_the_vehicle_supplies_speed_and_loads_and_operators_are_built_once_per_speed(small_scenario, tmp_path, monkeypatch):
    from railrough.components.track import moving_load

    builds = {"n": 0}
    real = moving_load.moving_receptance_matrices

    def counted(*a, **k):
        builds["n"] += 1
        return real(*a, **k)

    monkeypatch.setattr(moving_load, "moving_receptance_matrices", counted)
    import railrough.components.track.interaction as interaction
    monkeypatch.setattr(interaction, "moving_receptance_matrices", counted)
    cache = tmp_path / "operators"
    table = tmp_path / "timetable.csv"
    table.write_text("passages,speed_m_s,static_load_N[1]\n0,40,1e5\n5000,30,8e4\n10000,40,1e5\n15000,30,8e4\n")
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=2, passages=20000, block=5000)
                    + '\n[run.traffic]\ntimetable = "timetable.csv"\n')
    first = run(scen, tmp_path / "a", backend="local", quiet=True, plots=False,
                overrides={"operator_cache": str(cache)})
    assert first.finished and builds["n"] == 2  # 40 and 30 m/s, each once
    r, _ = load(tmp_path / "a")
    np.testing.assert_array_equal(r["speed_m_s"][1:], [40.0, 30.0, 40.0, 30.0])
    second = run(scen, tmp_path / "b", backend="local", quiet=True, plots=False,
                 overrides={"operator_cache": str(cache)})
    assert second.finished and builds["n"] == 2  # across runs: from the disk cache
    assert len(list(cache.glob("moving_receptance_*.npy"))) == 2
    # the loads supplied change the forces: blocks at 8e4 N wear less than at 1e5 N, at 30 vs 40 m/s apart
    assert r["wear_mean"][2] < r["wear_mean"][1]


@pytest.mark.parametrize("backend", ["local", "fmu"])
def test_the_gauss_seidel_order_is_derived_from_the_output_dependencies(small_scenario, backend, tmp_path, fmu_dir):
    """Feedthroughs (forces, wear) before their consumers; states (profile, vehicle) after theirs."""
    from railrough.orchestrator.app.scenario_system import system_from_scenario
    from railrough.orchestrator.app.slaves import open_slaves
    from railrough.orchestrator.cosim.algorithms import derive_order

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=1))
    system = system_from_scenario(scen, fmu_dir=fmu_dir if backend == "fmu" else None)
    slaves = open_slaves(system, backend, tmp_path)
    try:
        assert {n: s.feedthrough(o) for n, s, o in [("track", slaves["track"], "force[1,1]"),
                                                     ("contact", slaves["contact"], "wear[1]"),
                                                     ("store", slaves["store"], "roughness[1]"),
                                                     ("vehicle", slaves["vehicle"], "speed_m_s"),
                                                     ("wheelset", slaves["wheelset"], "creepage_gain_re[1,1]")]} == {
            "track": True, "contact": True, "store": False, "vehicle": False, "wheelset": True}
        names = [c.name for c in system.components]
        # the feedthrough components after those that feed them (the wheelset's gains before the contact)
        assert derive_order(names, system.connections, slaves) == ["track", "wheelset", "contact", "store", "vehicle"]
        assert derive_order(names[::-1], system.connections, slaves) == ["wheelset", "track", "contact", "vehicle",
                                                                         "store"]
    finally:
        for s in slaves.values():
            s.terminate()


def test_a_loop_of_direct_dependencies_is_refused():
    from railrough.orchestrator.cosim.algorithms import derive_order
    from railrough.orchestrator.cosim.system import Connection

    class Feedthrough:
        def feedthrough(self, name):
            return True

    slaves = {"a": Feedthrough(), "b": Feedthrough(), "c": Feedthrough()}
    loop = [Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u"), Connection("b", "y", "c", "u")]
    with pytest.raises(SystemRefused, match="a, b, c form a loop of direct dependencies; give the Gauss-Seidel "
                                            "order as run.order"):
        derive_order(["a", "b", "c"], loop, slaves, "run.order")
    with pytest.raises(SystemRefused, match="give the Gauss-Seidel order as order$"):
        derive_order(["a", "b", "c"], loop, slaves)
    assert derive_order(["c", "b", "a"], loop[1:], slaves) == ["b", "c", "a"]


def test_fmus_left_alive_are_ended_at_exit(tmp_path, fmu_dir):
    """FMU instances a script forgot to terminate are terminated and freed by an exit handler, while
    the interpreter is still whole, and only once."""
    from railrough.orchestrator.app.slaves import FmuSlave
    from railrough.orchestrator.cosim import fmu_slave


    slave = FmuSlave("left_alive", fmu_dir / "RoughnessStore.fmu", tmp_path / "unzip")
    slave.setup(0.0)
    assert slave in fmu_slave._LIVE
    calls = []
    free = slave.fmu.freeInstance
    slave.fmu.freeInstance = lambda: calls.append("free") or free()
    fmu_slave._terminate_live()
    assert calls == ["free"] and slave not in fmu_slave._LIVE
    slave.terminate()  # a later terminate by the script is harmless
    assert calls == ["free"]


@pytest.mark.slow
def test_an_fmu_leaves_the_imports_of_its_host_alone(tmp_path, fmu_dir):
    """Run in a fresh interpreter: instantiating and stepping a railrough FMU leaves sys.path as it was and
    imports neither the installed railrough physics nor pythonfmu (it runs the copies it carries)."""
    import subprocess
    import sys

    script = (
        "import sys\n"
        "path = list(sys.path)\n"
        "from railrough.orchestrator.app.slaves import FmuSlave\n"
        f"s = FmuSlave('store', {str(fmu_dir / 'RoughnessStore.fmu')!r}, {str(tmp_path / 'u')!r})\n"
        "s.setup(0.0)\n"
        "s.exit_initialization()\n"
        "s.do_step(0.0, 10.0)\n"
        "print(sys.path == path, 'pythonfmu' in sys.modules, 'railrough.components' in sys.modules,\n"
        "      any(m.startswith('railrough_fmu_') and m.endswith('.components.roughness') for m in sys.modules))\n"
        "s.terminate()\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["True", "False", "False", "True"]
