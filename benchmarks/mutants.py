"""Does the suite catch wrong physics and wrong wiring?  Deliberate single-line mistakes, one at a time.

Each mutant replaces one exact piece of one source file (it must occur
exactly once) in a copy of the repository, then runs the tests most likely
to notice it with ``pytest -x``; a mutant that survives them is run against
the whole suite.  A mutant is caught when a test fails.  The copy is
imported from its own folder (``railrough/__init__.py`` looks beside itself
in a checkout), so the installed package is not touched.

    python benchmarks/mutants.py                 every mutant
    python benchmarks/mutants.py --only 3,7      some of them
    python benchmarks/mutants.py --list          what they are

Prints one line per mutant (caught by which test, or SURVIVED) and the count.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutant:
    what: str
    file: str
    old: str
    new: str
    tests: tuple[str, ...]


MUTANTS = (
    Mutant("the Floquet phase of another wheel's offset has the wrong sign", "components/track/moving_load.py",
           "ph_m = np.exp(-2j * np.pi * m * a[w] / L)", "ph_m = np.exp(2j * np.pi * m * a[w] / L)",
           ("tests/unit/test_multiwheel.py",)),
    Mutant("trailing wheels are placed ahead", "components/track/interaction.py",
           "self.offsets = -np.asarray(params.operation.wheel_offsets_m, dtype=float)",
           "self.offsets = np.asarray(params.operation.wheel_offsets_m, dtype=float)",
           ("tests/unit/test_multiwheel.py",)),
    Mutant("the static load is summed over the wrong wheel index", "components/track/interaction.py",
           "-A[:, :, keep, self.M].transpose(1, 0, 2).reshape(nw, nw * n)", "-A[:, :, keep, self.M].reshape(nw, nw * n)",
           ("tests/unit/test_multiwheel.py",)),
    Mutant("the Timoshenko shear coefficient is 10 % too large", "components/track/model.py",
           "kGA=r.shear_coefficient * r.shear_modulus_Pa * r.area_m2",
           "kGA=1.1 * r.shear_coefficient * r.shear_modulus_Pa * r.area_m2",
           ("tests/unit/test_track_receptance.py",)),
    Mutant("longitudinal and lateral creepage swapped in the FASTSIM wear-rate map", "components/contact/wear.py",
           "ell = hertz_ellipse(normal_force, kx, 1.0 / c.transverse_radius_m, el.e_star)\n"
           "    res = fastsim(float(ell.a), float(ell.b), normal_force, xi, eta, phi,",
           "ell = hertz_ellipse(normal_force, kx, 1.0 / c.transverse_radius_m, el.e_star)\n"
           "    res = fastsim(float(ell.a), float(ell.b), normal_force, eta, xi, phi,",
           ("tests/unit/test_contact_fastsim.py",)),
    Mutant("the store-to-contact roughness connection is shifted by one grid index",
           "orchestrator/app/scenario_system.py",
           "            out.extend(Connection(src, name, dst, name) for name in names)",
           "            out.extend(Connection(src, names[(k + 1) % len(names)] if (sig.name, dst) == ('roughness', "
           "'contact') else name, dst, name) for k, name in enumerate(names))",
           ("tests/integration/test_cosim_general.py",)),
    Mutant("the x coordinate of the results is linspace(0, L, N)", "orchestrator/app/results.py",
           'coords["x"] = np.arange(n) * (period / n)', 'coords["x"] = np.linspace(0.0, period, n)',
           ("tests/integration/test_results.py",)),
    Mutant("the mean wear of the results is computed from the profile", "orchestrator/app/results.py",
           'var[sl] = log.field(rows, "wear").mean(axis=1)', 'var[sl] = log.field(rows, "profile").mean(axis=1)',
           ("tests/integration/test_results.py", "tests/integration/test_orchestrator.py")),
    Mutant("the pad and the sleeper mass are in parallel, not in series", "components/track/model.py",
           "return kp * (kb - ms) / (kp + kb - ms)", "return kp + kb - ms",
           ("tests/unit/test_track_receptance.py",)),
    Mutant("the hysteretic loss has the wrong sign", "components/track/model.py",
           "return 1.0 + 1j * eta * np.sign(omega)", "return 1.0 - 1j * eta * np.sign(omega)",
           ("tests/unit/test_track_receptance.py", "tests/unit/test_track_damping.py")),
    Mutant("the contact spring is twice as compliant", "components/track/interaction.py",
           "own = 1.0 / self.params.contact.stiffness_N_m \\", "own = 2.0 / self.params.contact.stiffness_N_m \\",
           ("tests/unit/test_multiwheel.py", "tests/unit/test_track_interaction.py")),
    Mutant("the wheel mass has the wrong sign in the harmonic balance", "components/track/interaction.py",
           "- 1.0 / (self.params.wheel.mass_kg * (mp * self.omega_s) ** 2)",
           "+ 1.0 / (self.params.wheel.mass_kg * (mp * self.omega_s) ** 2)",
           ("tests/unit/test_multiwheel.py", "tests/unit/test_track_interaction.py")),
    Mutant("wear adds material instead of removing it", "components/roughness/profile.py",
           "new = r - h * w", "new = r + h * w", ("tests/unit/test_roughness.py", "tests/fmu/test_fmu_store.py")),
    Mutant("the mean wear is not removed", "components/roughness/profile.py",
           "        new = r - h * w\n        return new - new.mean()", "        new = r - h * w\n        return new",
           ("tests/unit/test_roughness.py", "tests/integration/test_orchestrator.py")),
    Mutant("the wear constant multiplies the density instead of dividing by it", "components/contact/wear.py",
           "    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3\n    elem = kr * dens * (2.0 * a[",
           "    kr = params.contact.wear_constant_kg_N_m * params.rail.density_kg_m3\n    elem = kr * dens * (2.0 * a[",
           ("tests/unit/test_contact_wear.py",)),
    Mutant("the Hertz half-length uses 2 P R instead of 4 P R", "components/contact/hertz.py",
           "np.sqrt(4.0 * p", "np.sqrt(2.0 * p", ("tests/unit/test_contact_normal.py",)),
    Mutant("the one-third-octave band edges are a tenth of a band too narrow", "components/roughness/bands.py",
           "return 10.0 ** ((jj - 0.5) / 10.0), 10.0 ** ((jj + 0.5) / 10.0)",
           "return 10.0 ** ((jj - 0.4) / 10.0), 10.0 ** ((jj + 0.5) / 10.0)", ("tests/unit/test_roughness.py",)),
    Mutant("Gauss-Seidel steps a state before its consumers", "orchestrator/cosim/algorithms.py",
           "        if slaves[c.source].feedthrough(c.output):", "        if not slaves[c.source].feedthrough(c.output):",
           ("tests/integration/test_cosim_general.py",)),
    Mutant("Jacobi reads the outputs after the first slave stepped", "orchestrator/cosim/algorithms.py",
           "            values = links.set_inputs(name, start)", "            values = links.set_inputs(name)",
           ("tests/integration/test_cosim_general.py", "tests/integration/test_orchestrator.py", "tests/integration/test_orchestrator_libcosim.py")),
    Mutant("a resume keeps one record too many", "orchestrator/cosim/master.py",
           'self.recorder.log.truncate(int(master["records"]))', 'self.recorder.log.truncate(int(master["records"]) + 1)',
           ("tests/integration/test_orchestrator.py",)),
    Mutant("the traffic mix runs the type furthest ahead of its share", "components/vehicle/traffic.py",
           "return max(range(len(deficits)), key=lambda k: (deficits[k], -k))",
           "return min(range(len(deficits)), key=lambda k: (deficits[k], -k))", ("tests/unit/test_traffic.py",)),
    Mutant("the replay of an FMU without state is skipped on resume", "orchestrator/cosim/master.py",
           "                    self.links.apply(name, inputs)\n                    slave.do_step(t, h)\n",
           "                    pass\n", ("tests/integration/test_cosim_general.py",)),
    Mutant("the EN 15461 decay rate uses 8.686 instead of 4.343", "components/track/decay.py",
           "EN15461_CONSTANT_DB = 4.343", "EN15461_CONSTANT_DB = 8.686", ("tests/unit/test_track_decay.py",)),
    Mutant("Carter's saturation creepage is half its value", "components/contact/carter.py",
           "return 2.0 * self.mu * self.p0 / self.e_star", "return self.mu * self.p0 / self.e_star",
           ("tests/unit/test_contact_carter.py", "tests/unit/test_contact_wear.py")),
    Mutant("the Bloch decay rate uses 10 lg e instead of 20 lg e", "components/track/decay.py",
           "DB_PER_NEPER = 20.0 / math.log(10.0)", "DB_PER_NEPER = 10.0 / math.log(10.0)",
           ("tests/unit/test_track_decay.py",)),
    Mutant("the operator cache key leaves out the speed", "components/track/interaction.py",
           '"speed": float(speed), ', "", ("tests/unit/test_track_interaction.py", "tests/integration/test_cosim_general.py")),
    Mutant("a checkpoint's checksum is not checked", "orchestrator/cosim/checkpoints.py",
           "            if _sha256(checkpoint / name) != digest:", "            if False:",
           ("tests/integration/test_guards.py", "tests/integration/test_orchestrator.py")),
    Mutant("archive entries with .. are let through", "orchestrator/cosim/archives.py",
           'if ".." in parts:', 'if "..." in parts:', ("tests/fmu/test_archives.py",)),
    Mutant("the sweep leaves its workers' environment in this process", "orchestrator/app/sweep_cluster.py",
           "            self.client = self.cluster = None\n            self._restore_environ()\n",
           "            self.client = self.cluster = None\n",
           ("tests/integration/test_sweep.py",)),
    Mutant("FMUs left alive are not ended at exit", "orchestrator/cosim/fmu_slave.py",
           "        _LIVE.add(self)\n", "", ("tests/integration/test_cosim_general.py",)),
    Mutant("errors reach the host's logger only with debug logging on", "fmus/runtime/bridge.py",
           "if status == OK and not (self.debug", "if status <= ERROR and not (self.debug",
           ("tests/unit/test_fmu_bridge.py", "tests/integration/test_packaging.py")),
    Mutant("a parameter outside its declared range is taken when it is set", "fmus/_values.py",
           "problems = self._structure_problems(name, value) + (check(value) if check is not None else [])",
           "problems = self._structure_problems(name, value)", ("tests/unit/test_fmu_bridge.py",)),
    Mutant("the inputs' start values are not checked when initialisation mode ends", "fmus/_base.py",
           "        self._ensure_initialised()\n        self.check_inputs()\n", "        self._ensure_initialised()\n",
           ("tests/unit/test_fmu_bridge.py",)),
    Mutant("every failure is a discarded step", "fmus/runtime/bridge.py",
           "        except Discarded as exc:\n", "        except Exception as exc:\n", ("tests/unit/test_fmu_bridge.py",)),
    Mutant("the FMU binary drops the messages the Python side queued", "fmus/runtime/fmi2_python.c",
           "if (code & MESSAGES_PENDING) flush_messages(inst);", "if (0) flush_messages(inst);",
           ("tests/integration/test_packaging.py", "tests/fmu/test_fmu_store.py")),
    Mutant("the results count wheel passages as vehicle passages", "orchestrator/app/results.py",
           'var[sl] = log.field(rows, "time")[:, 0] * wheels', 'var[sl] = log.field(rows, "time")[:, 0]',
           ("tests/integration/test_results.py",)),
    Mutant("renamed components are not looked up by the model their FMU runs", "orchestrator/app/system.py",
           '        if len(same) != 1 and info.get("model"):', "        if False:",
           ("tests/integration/test_cosim_general.py",)),
    Mutant("a system without railrough's annotation records only railrough's roles", "orchestrator/app/system.py",
           "    roles.update({role: target for role, target in every_output(slaves).items() if target not in taken})",
           "    pass", ("tests/integration/test_cosim_general.py",)),
    Mutant("the FMU cache is never reused", "fmus/build.py",
           "    if complete():\n        return folder\n", "", ("tests/fmu/test_fmu_cache.py",)),
    Mutant("an input at 0 counts as given (the old sentinel range)", "components/config/signal_table.py",
           'declaration="operation.speed_m_s", result="speed_m_s"',
           'interval="[0, 150]", result="speed_m_s"', ("tests/unit/test_signal_table.py",)),
    Mutant("a wheel presses with no force when its input is unconnected", "components/config/signal_table.py",
           ', start="wheel.static_load_N"),', "),", ("tests/integration/test_packaging.py",)),
    Mutant("the wear is connected to the store shifted by one point", "orchestrator/app/scenario_system.py",
           "            out.extend(Connection(src, name, dst, name) for name in names)",
           "            out.extend(Connection(src, name, dst, names[(k + 1) % len(names)] if sig.name == 'wear' "
           "else name) for k, name in enumerate(names))", ("tests/integration/test_cosim_general.py",)),
    Mutant("the support reactions push the rail down in the direct lattice solution", "components/track/lattice.py",
           '    return direct - np.einsum("frs,fs->fr", through, k * ws)',
           '    return direct + np.einsum("frs,fs->fr", through, k * ws)', ("tests/unit/test_lattice.py",)),
    Mutant("the four wheels' comparison of Fig. 8 takes every harmonic", "orchestrator/app/paper/fig8.py",
           "    sel = k < K_MAX\n", "    sel = k < np.inf\n", ("tests/integration/test_paper_growth_figures.py",)),
    Mutant("the FMU binary finalises Python from a destructor at exit", "fmus/runtime/fmi2_python.c",
           "static int we_started_python = 0;\n",
           "static int we_started_python = 0;\n"
           "__attribute__((destructor)) static void finalise_at_exit(void) {\n"
           "    void (*finalize)(void);\n"
           "    *(void **)&finalize = dlsym(RTLD_DEFAULT, \"Py_Finalize\");\n"
           "    if (py.ready && finalize && py.IsInitialized()) { py.GILStateEnsure(); finalize(); }\n"
           "}\n", ("tests/fmu/test_fmu_hosts.py",)),
    Mutant("fmi2FreeInstance frees the instance twice", "fmus/runtime/fmi2_python.c",
           "    free(inst->string_values);\n    free(inst->name);\n    free(inst);\n",
           "    free(inst->string_values);\n    free(inst->name);\n"
           "    Instance *volatile again = inst; /* unseen by the compiler's use-after-free check */\n"
           "    free(inst);\n    free(again);\n",
           ("tests/fmu/test_fmu_hosts.py",)),
    Mutant("the FMU binary reads memory at exit that an earlier destructor freed", "fmus/runtime/fmi2_python.c",
           "static int we_started_python = 0;\n",
           "static int we_started_python = 0;\n"
           "static char *scratch;\n"
           "__attribute__((constructor)) static void scratch_make(void) { scratch = strdup(\"railrough\"); }\n"
           "__attribute__((destructor(102))) static void scratch_drop(void) { free(scratch); }\n"
           "__attribute__((destructor(101))) static void scratch_read(void) {\n"
           "    if (scratch) { volatile char c = scratch[1]; (void)c; }\n"
           "}\n", ("tests/fmu/test_fmu_hosts.py",)),
    Mutant("an FMU needs the pythonfmu of the Python that loads it", "fmus/runtime/bridge.py",
           '    runtime = load_runtime(resources)\n    model = runtime["model"]\n',
           '    import pythonfmu  # noqa: F401\n    runtime = load_runtime(resources)\n    model = runtime["model"]\n',
           ("tests/fmu/test_fmu_hosts.py",)),
    Mutant("the ecos and libcosim comparisons read the roughness one grid point over", "tests/fmu/test_fmu_hosts.py",
           'ROUGHNESS = [f"roughness[{i}]" for i in range(1, N + 1)]',
           'ROUGHNESS = [f"roughness[{i % N + 1}]" for i in range(1, N + 1)]', ("tests/fmu/test_fmu_hosts.py",)),
    Mutant("the DPRS filter is J1(ka)/ka, not 2 J1(ka)/ka", "components/contact/filter.py",
           "2.0 * j1(np.where(small, 1.0, x)) / np.where(small, 1.0, x)", "j1(np.where(small, 1.0, x)) / np.where(small, 1.0, x)",
           ("tests/unit/test_contact_filter.py",)),
    Mutant("uncorrelated strips add their amplitudes' shares, not their squares", "components/contact/filter.py",
           "return np.tensordot(w**2, _sinc(", "return np.tensordot(w, _sinc(", ("tests/unit/test_contact_filter.py",)),
    Mutant("the first harmonic of the non-Hertzian approach is half its amplitude", "components/contact/filter.py",
           "out[i] = (2.0 * abs(np.mean(delta * np.exp(-1j * phi))) / amp) ** 2",
           "out[i] = (abs(np.mean(delta * np.exp(-1j * phi))) / amp) ** 2", ("tests/unit/test_contact_filter.py",)),
    Mutant("the solved DPRS bed has linear springs along the centre line (force u, not u^1.5)",
           "components/contact/filter.py", "        power = 1.5\n", "        power = 1.0\n",
           ("tests/unit/test_contact_filter.py",)),
    Mutant("the band wavenumbers are in cycles per metre, not rad/m", "components/contact/filter.py",
           "return 2.0 * np.pi * (lo[:, None] + t[None, :] * (hi - lo)[:, None])",
           "return (lo[:, None] + t[None, :] * (hi - lo)[:, None])", ("tests/unit/test_contact_filter.py",)),
    Mutant("the wheel's level enters the energy sum as an amplitude level", "components/noise/indicator.py",
           "total = p_rail + 10.0 ** (wheel / 10.0)", "total = p_rail + 10.0 ** (wheel / 20.0)",
           ("tests/unit/test_noise.py", "tests/integration/test_noise_results.py")),
    Mutant("the effective roughness subtracts the contact filter", "components/noise/indicator.py",
           "return np.asarray(combined_dB, dtype=float) + np.asarray(filter_dB, dtype=float)",
           "return np.asarray(combined_dB, dtype=float) - np.asarray(filter_dB, dtype=float)",
           ("tests/unit/test_noise.py", "tests/integration/test_noise_results.py")),
    Mutant("the track's sound power falls as 20 lg D, not 10 lg D", "components/noise/indicator.py",
           "- 10.0 * np.log10(np.asarray(decay_dB_per_m, dtype=float)))",
           "- 20.0 * np.log10(np.asarray(decay_dB_per_m, dtype=float)))", ("tests/unit/test_noise.py",)),
    Mutant("the published wheel spectra are read one column over", "components/noise/indicator.py",
           "col = header.index(WHEEL_TYPES[kind])", "col = header.index(WHEEL_TYPES[kind]) % 3 + 1",
           ("tests/unit/test_noise.py",)),
    Mutant("results.nc records the effective roughness as the combined one", "orchestrator/app/noise.py",
           'return {"band_wheel_level": self.wheel, "band_combined_level": self.combined,',
           'return {"band_wheel_level": self.wheel, "band_combined_level": self.effective,',
           ("tests/integration/test_noise_results.py",)),
    Mutant("the pad trade-off compares with the softest pad, not Table 1's", "orchestrator/app/studies/pad_tradeoff.py",
           'ref = out["runs"][(REFERENCE, init)]', 'ref = out["runs"][(pads[0], init)]',
           ("tests/integration/test_noise_results.py",)),
    Mutant("the pad trade-off takes the decay rate above a sleeper", "orchestrator/app/studies/pad_tradeoff.py",
           "table = dict(zip(rates.bands.j.tolist(), rates.en15461_midspan_dB_per_m.tolist()))",
           "table = dict(zip(rates.bands.j.tolist(), rates.en15461_sleeper_dB_per_m.tolist()))",
           ("tests/integration/test_noise_results.py",)),
    Mutant("a cell's Bloch matrix takes the reactions behind a support at the distance of those ahead",
           "components/track/cell_moving_load.py", "_phi(bb + gp, rest, Lc, s_rest, p_rest)",
           "_phi(bb + gp, delta, Lc, s_delta, p_delta)",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("a cell's support phases have the wrong sign", "components/track/cell_moving_load.py",
           "    return np.exp(2j * np.pi * np.outer(m, cell.supports) / cell.length)",
           "    return np.exp(-2j * np.pi * np.outer(m, cell.supports) / cell.length)", ("tests/unit/test_cell_moving_load.py",)),
    Mutant("a cell's row and column of harmonic 0 are swapped", "components/track/cell_moving_load.py",
           "return _Factors(dinv, W, reg0, E, k * y * share, zt * share)",
           "return _Factors(dinv, W, reg0, E, zt * share, k * y * share)",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("a cell's supports take each other's pads", "components/track/model.py",
           "enumerate(zip(cell.pad_factors, cell.ballast_factors", "enumerate(zip(cell.pad_factors[::-1], cell.ballast_factors",
           ("tests/unit/test_cell.py",)),
    Mutant("a scattered cell is not rescaled to its nominal length", "components/config/cell.py",
           "lengths = lengths * (bays * spacing / lengths.sum())",
           "lengths = lengths * 1.0", ("tests/unit/test_cell.py",)),
    Mutant("the Fig. 8 variant leaves each wheel's wear where it is", "orchestrator/app/studies/fig8_hypotheses.py",
           "place = (lambda w, wear: np.roll(wear, shifts[w]))", "place = (lambda w, wear: wear)",
           ("tests/integration/test_studies.py",)),
    Mutant("the sleeper-scatter study keeps the first seed's change as the mean", "orchestrator/app/studies/sleeper_scatter.py",
           '"mean_dB": diff.mean(axis=0)', '"mean_dB": diff[0]', ("tests/integration/test_studies.py",)),
    Mutant("the store's period is one bay on a cell", "fmus/roughness_store.py",
           'length = self.BAYS * p["sleeper.spacing_m"]', 'length = p["sleeper.spacing_m"]',
           ("tests/integration/test_cell_runs.py",)),
    Mutant("the contact's wear takes one bay's period on a cell", "components/contact/wear.py",
           "period = params.period_m if period_m is None else float(period_m)",
           "period = params.sleeper.spacing_m if period_m is None else float(period_m)",
           ("tests/integration/test_cell_runs.py",)),
    Mutant("the system connects one bay's points of a cell", "orchestrator/app/scenario_system.py",
           "connections(n * bays, w)", "connections(n, w)", ("tests/integration/test_cell_runs.py",)),
    Mutant("a cell given bay by bay takes its loss factors as its pads", "components/config/cell.py",
           "pad_base = np.asarray(pad_factors, dtype=float) if len(pad_factors)",
           "pad_base = np.asarray(loss_factors, dtype=float) if len(loss_factors)",
           ("tests/integration/test_cell_runs.py",)),
    Mutant("the hanging-sleeper study voids every support", "orchestrator/app/studies/hanging_sleeper.py",
           "(ballast,) + (1.0,) * (bays - 1)", "(ballast,) * bays", ("tests/integration/test_studies.py",)),
    Mutant("the cell's scatter ignores its seed", "components/config/parameters.py",
           "c.spacing_sd, c.pad_sd, c.seed,", "c.spacing_sd, c.pad_sd, 0,", ("tests/integration/test_cell_runs.py",)),
    Mutant("an interval's near rows lose their far columns", "components/track/far_harmonics.py",
           "        acc[N, :] += rows[i].reshape(nn, r * n) @ yh", "        acc[N, :] -= rows[i].reshape(nn, r * n) @ yh",
           ("tests/unit/test_far_harmonics.py",)),
    Mutant("a harmonic counts as far when its interpolant misses by 1e4 eps", "components/track/far_harmonics.py",
           "> eps**2 * size2(exact)", "> 1e8 * eps**2 * size2(exact)", ("tests/unit/test_far_harmonics.py",)),
    Mutant("a cell's column m = 0 takes the phases unconjugated", "components/track/cell_moving_load.py",
           "* self.E.conj()).sum(axis=1)", "* self.E).sum(axis=1)", ("tests/unit/test_cell_moving_load.py",)),
    Mutant("the cell's rule checks every 4n-th harmonic", "components/track/cell_moving_load.py",
           "return int(max(1, min(bays // _STRIDE_BAYS, _STRIDE)))", "return max(1, 4 * bays)",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("a panel's window of checked harmonics shrinks beyond the harmonics", "components/track/cell_moving_load.py",
           "first = np.clip(first, -harmonics, harmonics - span)", "first = np.clip(first, -harmonics, harmonics)",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("the separations behind a support wrap like those ahead", "components/track/cell_moving_load.py",
           "parts = ((x / Lc, -x / Lc, upper), (-x / Lc, x / Lc, ~upper))",
           "parts = ((x / Lc, -x / Lc, upper), (-x / Lc, x / Lc, upper))", ("tests/unit/test_cell_moving_load.py",)),
    Mutant("the bisection sums each held entry's L1 into the next entry's", "components/track/quadrature.py",
           "return np.bincount(cols.ravel(), weights=values.ravel(), minlength=ncols + 1)[:ncols]",
           "return np.bincount(np.minimum(cols.ravel() + 1, ncols), weights=values.ravel(), minlength=ncols + 1)[:ncols]",
           ("tests/unit/test_bisect_panels.py",)),
    Mutant("a panel's off-diagonal proxies are read from its diagonals' columns", "components/track/cell_moving_load.py",
           "within = np.where(self.kind == 0, index - first[0], counts[0] + index - first[1])",
           "within = np.where(self.kind == 0, index - first[0], index - first[1])",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("an interval's near harmonics keep their interpolants as well", "components/track/far_harmonics.py",
           "    at_points[:, near] = 0.0\n", "    pass\n", ("tests/unit/test_far_harmonics.py",)),
    Mutant("the near-near products take the separations' weights conjugated", "components/track/far_harmonics.py",
           "out += H[sl].T @ np.matmul(v[sl], y)", "out += H[sl].T.conj() @ np.matmul(v[sl], y)",
           ("tests/unit/test_far_harmonics.py",)),
    Mutant("the wheel pairs that share a separation take its phases unconjugated", "components/track/interaction.py",
           "block(v, w)[...] *= phase[w].conj()[None, :]", "block(v, w)[...] *= phase[w][None, :]",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("a cached cell system is factorised in the cache", "components/track/interaction.py",
           "S = P[:nw * n] if cache is None else P[:nw * n].copy()", "S = P[:nw * n]",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("the mirrored half of a cell's block is not conjugated", "components/track/cell_moving_load.py",
           "B[n - j:n - i] = top[::-1, ::-1].conj()", "B[n - j:n - i] = top[::-1, ::-1]",
           ("tests/unit/test_cell_moving_load.py",)),
    Mutant("the factors of the transposed system solve it untransposed", "components/track/interaction.py",
           "self._rhs(roughness, loads), trans=1, check_finite=False)", "self._rhs(roughness, loads), check_finite=False)",
           ("tests/unit/test_track_interaction.py", "tests/unit/test_multiwheel.py")),
    Mutant("the store's implicit part is forward, not backward, Euler", "components/roughness/profile.py",
           "/ (1.0 + h * T)", "/ (1.0 - h * T)", ("tests/unit/test_block_relaxation.py",)),
    Mutant("the probe of the contact's own response is shifted the wrong way", "components/contact/wear.py",
           "shift = np.exp(2j * np.pi * n * i0 / N)", "shift = np.exp(-2j * np.pi * n * i0 / N)",
           ("tests/unit/test_block_relaxation.py",)),
    Mutant("the harmonics the contact makes grow are integrated implicitly too", "components/roughness/profile.py",
           "T = np.where(T.real > 0.0, T, 0.0)", "T = T", ("tests/unit/test_block_relaxation.py",)),
    Mutant("the store ignores the contact's own response", "fmus/roughness_store.py",
           "relaxation if relaxation.any() else None", "None", ("tests/fmu/test_fmu_store.py",)),
    Mutant("the store swaps the real and imaginary parts of the response", "fmus/roughness_store.py",
           "self.wear_relaxation_re + 1j * self.wear_relaxation_im",
           "self.wear_relaxation_im + 1j * self.wear_relaxation_re", ("tests/fmu/test_fmu_store.py",)),
    Mutant("the contact sends the conjugate of its response", "fmus/contact_wear.py",
           "self.relaxation_im[:] = T.imag", "self.relaxation_im[:] = -T.imag", ("tests/fmu/test_fmu_store.py",)),
    Mutant("the corrective load of the adhesion zone is doubled", "components/contact/chebyshev2d.py",
           "P_star = np.pi * e_star * ww * a_st[:, 1] / 4.0", "P_star = np.pi * e_star * ww * a_st[:, 1] / 2.0",
           ("tests/unit/test_contact_chebyshev2d.py",)),
    Mutant("the slip of the slip zone has the wrong sign", "components/contact/chebyshev2d.py",
           "return creepage + sigma * mu * (h0s - _outside_series(a_st, ts))",
           "return creepage - sigma * mu * (h0s - _outside_series(a_st, ts))", ("tests/unit/test_contact_chebyshev2d.py",)),
    Mutant("a wheel position's work falls on the cell half of the other position's", "components/contact/wear.py",
           "lo = j[None, :] * h - position[good][:, None] - 0.5 * d",
           "lo = j[None, :] * h + position[good][:, None] - 0.5 * d",
           ("tests/unit/test_contact_steady2d.py",)),
    Mutant("one wheel position per grid cell", "components/contact/wear.py", "STEADY_POSITIONS = 2",
           "STEADY_POSITIONS = 1", ("tests/unit/test_contact_steady2d.py",)),
    Mutant("the holes of a patch in pieces are added, not taken away", "components/contact/steady2d.py",
           "        out -= np.take(CS, holes, axis=1) @ np.linalg.solve(",
           "        out += np.take(CS, holes, axis=1) @ np.linalg.solve(",
           ("tests/unit/test_contact_steady2d.py",)),
    Mutant("the rail points receive the patch's work mirrored", "components/contact/wear.py",
           "wear += np.bincount(idx.ravel(), weights=kr * work.ravel(), minlength=N)",
           "wear += np.bincount(idx.ravel()[::-1], weights=kr * work.ravel(), minlength=N)",
           ("tests/unit/test_contact_steady2d.py",)),
    Mutant("the profile's slope takes the cubic's first coefficient with the wrong sign",
           "components/contact/chebyshev2d.py", "np.stack([p1, 0.5 * (p2 - p0),", "np.stack([p1, 0.5 * (p0 - p2),",
           ("tests/unit/test_contact_chebyshev2d.py",)),
    Mutant("the studies' loop damps as one wheel whatever the wheels", "orchestrator/app/studies/_loop.py",
           "        return wheels * T", "        return T", ("tests/integration/test_studies.py",)),
    Mutant("the studies' loop places the damping the other way", "orchestrator/app/studies/_loop.py",
           "return sum(np.fft.rfft(place(w, unit))[1:]", "return sum(np.conj(np.fft.rfft(place(w, unit))[1:])",
           ("tests/unit/test_block_relaxation.py",)),
    Mutant("a stopped run's status runs off the report's title", "orchestrator/app/results.py",
           'title += "\\n" + _subtitle(str(status))', 'title += f" ({status})"',
           ("tests/integration/test_results.py",)),
    Mutant("adaptive blocks ignore the relative limit", "orchestrator/cosim/master.py",
           "        return min(1.0, self.config.max_change / (relative * scale))",
           "        return 1.0", ("tests/integration/test_orchestrator.py",)),
    Mutant("adaptive blocks take the looser limit the wrong way", "orchestrator/cosim/master.py",
           "        return min(1.0, self.config.max_change / (relative * scale))",
           "        return max(1.0, self.config.max_change / (relative * scale))",
           ("tests/integration/test_orchestrator.py",)),
    Mutant("band levels keep the solvers' numbers under a tenth of a nanometre", "components/roughness/bands.py",
           "level = _level(ms / R0_M**2, LEVEL_FLOOR_DB)", "level = _level(ms / R0_M**2)",
           ("tests/unit/test_roughness.py",)),
    Mutant("the track takes the wheels' static loads in reverse order", "fmus/track_dynamics.py",
           'speed, loads = float(self._scalars["speed_m_s"]), self.static_load.copy()',
           'speed, loads = float(self._scalars["speed_m_s"]), self.static_load[::-1].copy()',
           ("tests/integration/test_wheel_order.py",)),
    Mutant("the contact takes the wheels' creepages in reverse order", "fmus/contact_wear.py",
           "self.variation if self.variation.any() else self.creepage_long\n",
           "self.variation if self.variation.any() else self.creepage_long[::-1]\n",
           ("tests/integration/test_wheel_order.py",)),
    Mutant("the contact's own response takes the wheels' loads in reverse order", "fmus/contact_wear.py",
           "static_load=loads.copy())", "static_load=loads[::-1].copy())",
           ("tests/integration/test_wheel_order.py",)),
    Mutant("a timetable's per-wheel columns are read in reverse order", "components/vehicle/traffic.py",
           "np.column_stack([data[:, col[n]] for n in names])", "np.column_stack([data[:, col[n]] for n in names[::-1]])",
           ("tests/integration/test_wheel_order.py",)),
    Mutant("every wheel takes the first wheel's load in the track", "fmus/track_dynamics.py",
           'speed, loads = float(self._scalars["speed_m_s"]), self.static_load.copy()',
           'speed, loads = float(self._scalars["speed_m_s"]), np.full_like(self.static_load, self.static_load[0])',
           ("tests/integration/test_wheel_order.py",)),
    Mutant("the contact takes the wheels' lateral creepages in reverse order", "fmus/contact_wear.py",
           "res = contact_wear.passage_contact(self.params, force, self.roughness, creepage, self.creepage_lat,",
           "res = contact_wear.passage_contact(self.params, force, self.roughness, creepage, self.creepage_lat[::-1],",
           ("tests/integration/test_wheel_order.py",)),
    Mutant("the contact takes the wheels' spins in reverse order", "fmus/contact_wear.py",
           "                            self.spin, speed=speed, static_load=loads)",
           "                            self.spin[::-1], speed=speed, static_load=loads)",
           ("tests/integration/test_wheel_order.py",)),
    Mutant("a harmonic on a range's edge goes to the lower range", "components/roughness/bands.py",
           "keep = (wavelength >= lo * edge) & (wavelength < hi * edge) & (n > 0)",
           "keep = (wavelength > lo / edge) & (wavelength <= hi / edge) & (n > 0)",
           ("tests/unit/test_roughness.py",)),
    Mutant("the peak-to-valley is taken on the grid's own samples", "components/roughness/bands.py",
           "M = max(N, int(np.ceil(PTV_SAMPLES * length_m / lo)))", "M = N",
           ("tests/unit/test_roughness.py",)),
    Mutant("the Nyquist harmonic counts twice on the finer grid", "components/roughness/bands.py",
           "        spec[..., -1] *= 0.5  # the Nyquist harmonic split between its two images on the finer grid\n",
           "        spec[..., -1] *= 1.0\n",
           ("tests/unit/test_roughness.py",)),
    Mutant("the growth rate's slope is not centred on the passages", "orchestrator/app/studies/grinding_interval.py",
           "sxy = (np.where(ok, (x[:, None] - mx) * (y - my), 0.0)).sum(axis=0)",
           "sxy = (np.where(ok, x[:, None] * (y - my) - mx, 0.0)).sum(axis=0)",
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("the linear range is the second half before the loss of contact", "orchestrator/app/studies/grinding_interval.py",
           "WINDOW = (0.25, 0.5)", "WINDOW = (0.5, 1.0)",
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("the axle load is the wheel load", "orchestrator/app/studies/grinding_interval.py",
           'axle_t = 2.0 * ds["static_load_N"].values.mean(axis=-1) / G / 1e3',
           'axle_t = ds["static_load_N"].values.mean(axis=-1) / G / 1e3',
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("a band at the ISO 3095 limit counts as over it", "orchestrator/app/studies/grinding_interval.py",
           "                         > ISO_MARGIN_DB)", "                         > 0.0)",
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("the fastest-growing harmonic may be one worn down to nothing", "orchestrator/app/studies/grinding_interval.py",
           "search = inside & np.isfinite(spectrum_rate) & (spectrum[last] >= top - SIGNIFICANT_DB)",
           "search = inside & np.isfinite(spectrum_rate)",
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("each range is held to the next range's limit", "orchestrator/app/studies/grinding_interval.py",
           "over = {r: first_passages(passages, ptv[:, i] > limits[r])",
           "over = {r: first_passages(passages, ptv[:, (i + 1) % len(RANGES_MM)] > limits[r])",
           ("tests/integration/test_grinding_interval.py",)),
    Mutant("the command line no longer knows the error family", "orchestrator/cli/main.py",
           "    except RailroughError as exc:  # what railrough cannot use or do: every problem, one line each",
           "    except NotImplementedError as exc:",
           ("tests/unit/test_errors.py", "tests/integration/test_scenario.py")),
    Mutant("the profile slope is gathered one interval late from the wrapped table", "components/contact/chebyshev2d.py",
           "        k += self._wrap\n", "        k += self._wrap + 1\n",
           ("tests/unit/test_contact_chebyshev2d.py",)),

    Mutant("the opposite wheel's force enters the gain with the wrong sign", "components/vehicle/wheelset.py",
           "G[1:] = R * R / speed * (Y[:, 0, 0] + s * Y[:, 0, 1])", "G[1:] = R * R / speed * (Y[:, 0, 0] - s * Y[:, 0, 1])",
           ("tests/unit/test_wheelset.py",)),
    Mutant("the opposite rail's creep damper sits on the modelled wheel", "components/vehicle/wheelset.py",
           "Y = wheelset.mobility(omega, (0.0, damper))", "Y = wheelset.mobility(omega, (damper, 0.0))",
           ("tests/unit/test_wheelset.py",)),
    Mutant("the creepage gain takes the radius once, not squared", "components/vehicle/wheelset.py",
           "G[1:] = R * R / speed *", "G[1:] = R / speed *", ("tests/unit/test_wheelset.py",)),
    Mutant("the wheelset responds to the force's harmonics conjugated (a lead for a lag)",
           "components/vehicle/wheelset.py", "return np.fft.irfft(gain * np.fft.rfft(F), n=F.size)",
           "return np.fft.irfft(np.conj(gain) * np.fft.rfft(F), n=F.size)", ("tests/unit/test_wheelset.py",)),
    Mutant("the loop's preconditioner has the creep slope's sign reversed", "components/vehicle/wheelset.py",
           "precondition = 1.0 - gain * float(slopes.mean())", "precondition = 1.0 + gain * float(slopes.mean())",
           ("tests/unit/test_wheelset.py",)),
    Mutant("a position takes its neighbour's creepage along the passage", "components/contact/wear.py",
           "    return xi[k_idx] if np.ndim(xi) else xi", "    return xi[(k_idx + 1) % xi.size] if np.ndim(xi) else xi",
           ("tests/unit/test_contact_along.py",)),
    Mutant("the positions of a cell take the creepages of the cells in turn", "components/contact/wear.py",
           "np.tile(x_k, J) if np.ndim(x_k) else x_k, mu)", "np.repeat(x_k, J) if np.ndim(x_k) else x_k, mu)",
           ("tests/unit/test_contact_along.py",)),
    Mutant("Carter's force grows with the adhesion fraction, not its square", "components/contact/wear.py",
           "force[k_idx] = -np.sign(x_k) * mu * F_w[k_idx] * (1.0 - gamma**2)",
           "force[k_idx] = -np.sign(x_k) * mu * F_w[k_idx] * (1.0 - gamma)", ("tests/unit/test_contact_along.py",)),
    Mutant("the creep slope on a smooth rail is half Carter's", "components/contact/wear.py",
           "return -2.0 * params.contact.friction_coefficient * F * gamma / xi_s",
           "return -1.0 * params.contact.friction_coefficient * F * gamma / xi_s", ("tests/unit/test_contact_along.py",)),
    Mutant("the contact takes the wheelset's gains conjugated", "fmus/contact_wear.py",
           "self.gain_re + 1j * self.gain_im], axis=1)", "self.gain_re - 1j * self.gain_im], axis=1)",
           ("tests/unit/test_wheelset_fmu.py",)),
    Mutant("the contact reports its tangential force with the creepage's sign", "fmus/contact_wear.py",
           "self.tangential[:] = 0.0 if traction is None else traction",
           "self.tangential[:] = 0.0 if traction is None else -traction", ("tests/unit/test_wheelset_fmu.py",)),
    Mutant("the wheels' gains damp the opposite wheel only when its rail is the same", "components/vehicle/wheelset.py",
           'float(creep_slope(params, load, xi)) if opposite == "smooth" else 0.0)',
           'float(creep_slope(params, load, xi)) if opposite == "same" else 0.0)', ("tests/unit/test_wheelset.py",)),
    Mutant("the wheels' gains take the wheels' loads in reverse order", "components/vehicle/wheelset.py",
           "for load, xi in zip(loads, creepages)])", "for load, xi in zip(loads[::-1], creepages)])",
           ("tests/unit/test_wheelset.py",)),
    Mutant("an optional signal another tool's FMU lacks stays connected", "orchestrator/app/scenario_system.py",
           "if optional_connection(c) and c.source in slaves and c.output not in slaves[c.source].variables:",
           "if False and optional_connection(c) and c.source in slaves:",
           ("tests/integration/test_cosim_general.py::test_the_c_vehicle_drives_the_wear_block_by_block",)),
    Mutant("the wheelset loop keeps the creep slopes of the operating point", "components/vehicle/wheelset.py",
           "        if change > previous / 3.0:", "        if False:", ("tests/unit/test_wheelset.py",)),
    Mutant("FASTSIM on the profile turns the spin about the wheel's position", "components/contact/fastsim_profile.py",
           "    x = x[None, :] - ((p * x[None, :]).sum(axis=1) / p.sum(axis=1))[:, None]",
           "    x = x[None, :] + 0.0 * p", ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM on the profile starts a patch at the centre of the element before it",
           "components/contact/fastsim_profile.py",
           "    f = np.where(entering, u / np.where(entering, u - u_up, 1.0), 1.0)",
           "    f = np.ones_like(u)", ("tests/unit/test_fastsim_profile.py", "tests/unit/test_contact_wear.py")),
    Mutant("the foundation's force across the rail misses its 4/3", "components/contact/fastsim_profile.py",
           "        return (4.0 / 3.0) * np.sqrt(2.0 * self.lateral_radius) / self.compliance",
           "        return np.sqrt(2.0 * self.lateral_radius) / self.compliance", ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM returns the wear of the wavelengths it does not see", "components/contact/wear.py",
           "    spec[n * shortest > period] = 0.0\n    spec /= np.sinc(n / N) ** 3",
           "    spec /= np.sinc(n / N) ** 3", ("tests/unit/test_fastsim_profile.py",)),
    Mutant("the store reports the bands below the contact's shortest wavelength", "fmus/roughness_store.py",
           'shortest_m=float(self._scalars["shortest_wavelength"])).level_dB', "shortest_m=0.0).level_dB",
           ("tests/integration/test_fastsim_runs.py",)),
    Mutant("the lateral radius of the foundation is the rail's", "components/contact/fastsim_profile.py",
           "    return Foundation(a0=a0, b0=b0, lateral_radius=b0**2 / (2.0 * delta0),",
           "    return Foundation(a0=a0, b0=b0, lateral_radius=transverse_radius + 0.0 * b0,",
           ("tests/unit/test_fastsim_profile.py",)),
    Mutant("the track FMU gives its cell's loss factors as the pad factors", "fmus/track_dynamics.py",
           'values = {"support_x": cell.supports, "bay_length": cell.bays_m, "pad_factor": cell.pad_factors,',
           'values = {"support_x": cell.supports, "bay_length": cell.bays_m, "pad_factor": cell.loss_factors,',
           ("tests/integration/test_cell_runs.py",)),
    Mutant("the results write the cell's layout one bay late", "orchestrator/app/results.py",
           "        define(ds, name, (\"bay\",), unit, long_name)[:] = layout[name]",
           "        define(ds, name, (\"bay\",), unit, long_name)[:] = np.roll(layout[name], 1)",
           ("tests/integration/test_cell_runs.py",)),
    Mutant("a number's problem names the range of the parameter's text, not of its bounds",
           "components/config/parameter_table.py",
           "            return [Problem(f\"{label} = {value!r}: {text}\", label, value, interval)]",
           "            return [Problem(f\"{label} = {value!r}: {text}\", label, value, None)]",
           ("tests/unit/test_problems.py",)),
    Mutant("FASTSIM on the profile places each interval's work at the centre of the element it ends on",
           "components/contact/fastsim_profile.py",
           "    offset = np.where(leaving, (1.0 - 0.5 * span) * dx, 0.5 * (1.0 - tau) * f * dx)",
           "    offset = 0.0 * span", ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM on the profile places the start of sliding at the element's centre",
           "components/contact/fastsim_profile.py",
           "    tau = np.where(onset, np.clip((g_up - q_up) / np.where(onset, rise, 1.0), 0.0, 1.0), 0.0)",
           "    tau = np.zeros(u.shape)", ("tests/unit/test_fastsim_profile.py",)),
    Mutant("the wear of a point goes to the nearest grid point (the point value, not the B-spline)",
           "components/contact/wear.py",
           "    for shift, weight in ((-1, 0.5 * (0.5 - f) ** 2), (0, 0.75 - f * f), (1, 0.5 * (0.5 + f) ** 2)):",
           "    for shift, weight in ((-1, 0.0 * f), (0, 1.0 + 0.0 * f), (1, 0.0 * f)):",
           ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM on the profile slides from the traction of the element before where sliding starts",
           "components/contact/fastsim_profile.py",
           "    dens += kslip[:, None] * tau * (", "    dens += 0.0 * kslip[:, None] * tau * (",
           ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM on the profile counts the start of sliding's traction twice", "components/contact/fastsim_profile.py",
           "    dens += kslip[:, None] * tau * (", "    dens += 2.0 * kslip[:, None] * tau * (",
           ("tests/unit/test_fastsim_profile.py",)),
    Mutant("the patch's wear is summed over one cell half a cell late (a box), not the rail cells' hat", "components/contact/wear.py",
           "    contrib = np.maximum((at[:, 2:] - 2.0 * at[:, 1:-1] + at[:, :-2]) / h, 0.0)",
           "    contrib = np.maximum((at[:, 2:] - at[:, 1:-1]) * 0.0 + np.diff(np.take_along_axis(cum, i0, axis=1)"
           " + frac * (np.take_along_axis(cum, i0 + 1, axis=1) - np.take_along_axis(cum, i0, axis=1)), axis=1)"
           "[:, 1:], 0.0)",
           ("tests/unit/test_contact_wear.py",)),
    Mutant("FASTSIM's wear of a point goes to its two neighbours (the rail cell's mean, a hat)",
           "components/contact/wear.py",
           "    for shift, weight in ((-1, 0.5 * (0.5 - f) ** 2), (0, 0.75 - f * f), (1, 0.5 * (0.5 + f) ** 2)):",
           "    for shift, weight in ((-1, np.clip(-f, 0, None)), (0, 1.0 - np.abs(f)), (1, np.clip(f, 0, None))):",
           ("tests/unit/test_fastsim_profile.py",)),
    Mutant("FASTSIM's wear keeps its spreading's transfer", "components/contact/wear.py",
           "    spec /= np.sinc(n / N) ** 3", "    spec /= np.sinc(n / N) ** 0",
           ("tests/unit/test_fastsim_profile.py",)),)


def _copy(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)


def _pytest(copy: Path, tests: list[str], timeout: float) -> tuple[bool, str]:
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    try:
        proc = subprocess.run(cmd, cwd=copy, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return True, "timeout (counted as caught: the suite stops)"
    failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", proc.stdout, flags=re.M)
    if proc.returncode in (4, 5):  # a usage error or no test collected: nothing was tested
        return False, f"no test ran (pytest exit {proc.returncode}: {' '.join(tests)})"
    return proc.returncode != 0, failed[0] if failed else proc.stdout.strip().splitlines()[-1:][0] if proc.stdout else ""


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", help="comma-separated mutant numbers (1-based)")
    p.add_argument("--list", action="store_true", help="list the mutants and stop")
    p.add_argument("--timeout", type=float, default=1800.0, help="seconds per pytest run")
    args = p.parse_args(argv)
    chosen = [int(i) for i in args.only.split(",")] if args.only else range(1, len(MUTANTS) + 1)
    if args.list:
        for i, m in enumerate(MUTANTS, start=1):
            print(f"{i:2d}. {m.what} ({m.file})")
        return 0
    caught = tried = 0
    with tempfile.TemporaryDirectory(prefix="railrough_mutants_") as tmp:
        base = Path(tmp) / "repo"
        _copy(base)
        for i in chosen:
            m = MUTANTS[i - 1]
            source = (base / m.file).read_text()
            if source.count(m.old) != 1:
                print(f"{i:2d}. NOT APPLIED ({source.count(m.old)} matches): {m.what}")
                continue
            tried += 1
            (base / m.file).write_text(source.replace(m.old, m.new))
            start = time.perf_counter()
            try:
                hit, by = _pytest(base, list(m.tests), args.timeout)
                if not hit:
                    hit, by = _pytest(base, ["tests"], args.timeout)
            finally:
                (base / m.file).write_text(source)
            caught += hit
            print(f"{i:2d}. {'caught' if hit else 'SURVIVED'} in {time.perf_counter() - start:5.0f} s: {m.what}"
                  + (f"  [{by}]" if hit else ""), flush=True)
    print(f"{caught} of {tried} mutants caught")
    return 0 if caught == tried else 1


if __name__ == "__main__":
    sys.exit(main())
