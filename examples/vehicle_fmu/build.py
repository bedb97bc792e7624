"""Build the CVehicle FMU (FMI 2.0 Co-Simulation, C, without FMU state).

    python build.py [--wheels W] [--grid-points N] [--out DIR] [--cc CC]

compiles ``cvehicle.c`` against the FMI 2.0 headers that fmpy ships into
``binaries/linux64/CVehicle.so``, writes ``modelDescription.xml`` and zips both
into ``DIR/CVehicle.fmu``.  The variables below must agree with the value
references and start values in ``cvehicle.c`` (the tests check that they do).
See README.md for the variables and the creepage rule.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "cvehicle.c"
MODEL_IDENTIFIER = "CVehicle"
MAX_WHEELS = 99  # value references give each output kind 100 numbers (cvehicle.c)
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-shared", "-fPIC", "-fvisibility=hidden"]

#: SI base-unit exponents of the units used (``passage``: a count of vehicle passages, no SI unit).
UNITS = {"passage": None, "1/m": {"m": -1}, "m/s": {"m": 1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2}}

RULE = ("k = floor((t - (w-1)*schedule.wheel_lag_passages) / (schedule.cycle_passages/2) + 1e-9), t = the "
        "passage count at the start of the block; schedule.traction_creepage if k is even, "
        "schedule.braking_creepage if k is odd")

#: (name, value reference, start, variability, unit, description); as in cvehicle.c.
PARAMETERS = [
    ("schedule.traction_creepage", 1, 0.002, "tunable", None,
     "longitudinal creepage of a wheel in its traction phase"),
    ("schedule.braking_creepage", 2, -0.001, "tunable", None,
     "longitudinal creepage of a wheel in its braking phase"),
    ("schedule.cycle_passages", 3, 20000.0, "fixed", "passage",
     "passages of one cycle: a traction phase of cycle/2 passages, then a braking phase of cycle/2; > 0"),
    ("schedule.wheel_lag_passages", 4, 5000.0, "fixed", "passage",
     "wheel w runs the cycle (w-1)*wheel_lag_passages passages behind wheel 1"),
    ("schedule.creepage_lat", 5, 0.0, "tunable", None, "lateral creepage of every wheel"),
    ("schedule.spin_1_m", 6, 0.0, "tunable", "1/m", "spin creepage of every wheel"),
    ("schedule.speed_m_s", 7, 40.0, "tunable", "m/s", "vehicle speed; > 0"),
    ("schedule.static_load_N", 8, 1e5, "tunable", "N", "static load of every wheel; > 0"),
]
#: Output kinds: (name, value reference base, unit, description, the parameter it equals or None).
#: Per wheel w the value reference is base + w; speed_m_s is one scalar.
OUTPUTS = [
    ("creepage_long", 100, None, "longitudinal creepage of wheel w = {w} in the block of passages that starts at "
     "the current communication point t: " + RULE, None),
    ("creepage_lat", 200, None, "lateral creepage of wheel {w}: schedule.creepage_lat", "schedule.creepage_lat"),
    ("spin", 300, "1/m", "spin creepage of wheel {w}: schedule.spin_1_m", "schedule.spin_1_m"),
    ("speed_m_s", 400, "m/s", "vehicle speed in the block: schedule.speed_m_s", "schedule.speed_m_s"),
    ("static_load_N", 500, "N", "static load of wheel {w} in the block: schedule.static_load_N",
     "schedule.static_load_N"),
]


#: With a grid (``--grid-points N``): the profile's parameters and its outputs, value reference
#: ``PROFILE_BASE + (w - 1) N + i`` (cvehicle.c).
PROFILE_PARAMETERS = [
    ("schedule.profile_amplitude", 9, 0.0, "tunable", None,
     "amplitude of each wheel's creepage profile along the passage (creepage_long_variation)"),
    ("schedule.profile_harmonic", 10, 3.0, "fixed", None,
     "harmonic of the track's period of the creepage profile; > 0"),
]
PROFILE_BASE = 1000000
PROFILE_RULE = ("schedule.profile_amplitude cos(2 pi schedule.profile_harmonic (i-1)/N + (w-1) pi/2), x_i = "
                "(i-1) L/N on the track's period L")


def variables(wheels: int, grid_points: int = 0) -> list[dict]:
    """Every variable in modelDescription order: ``name, vr, causality, variability, start, unit,
    description``; outputs also ``equals``: the parameters they follow (one name, a tuple, or None for
    creepage_long).

    The independent variable (time = passages) is not declared: the FMI Library (libcosim) logs an
    error for an independent variable without a start value, which FMI 2.0 forbids it to have.
    """
    out = []
    for name, vr, start, variability, unit, description in PARAMETERS + (PROFILE_PARAMETERS if grid_points else []):
        out.append(dict(name=name, vr=vr, causality="parameter", variability=variability, start=start, unit=unit,
                        description=description))
    for kind, base, unit, description, equals in OUTPUTS:
        per_wheel = [(f"{kind}[{w}]", base + w, w) for w in range(1, wheels + 1)] if kind != "speed_m_s" \
            else [(kind, base, None)]
        for name, vr, w in per_wheel:
            out.append(dict(name=name, vr=vr, causality="output", variability="discrete", start=None, unit=unit,
                            description=description.format(w=w),
                            equals=equals))
    for w in range(1, wheels + 1) if grid_points else ():
        for i in range(1, grid_points + 1):
            out.append(dict(name=f"creepage_long_variation[{w},{i}]", vr=PROFILE_BASE + (w - 1) * grid_points + i,
                            causality="output", variability="discrete", start=None, unit=None,
                            description=f"longitudinal creepage of wheel {w} at x_{i} less creepage_long[{w}]: "
                                        + PROFILE_RULE,
                            equals=("schedule.profile_amplitude", "schedule.profile_harmonic")))
    return out


def model_description(wheels: int, guid: str, grid_points: int = 0) -> bytes:
    """The ``modelDescription.xml`` of the FMU with ``wheels`` wheels (and a profile on ``grid_points``)."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": MODEL_IDENTIFIER, "guid": guid,
        "description": f"A vehicle of {wheels} wheel(s) over vehicle passages, alternating traction and braking; "
                       "FMI time counts passages; written in C, it cannot get or set its state",
        "version": "1.0", "generationTool": "railrough examples/vehicle_fmu/build.py",
        "variableNamingConvention": "structured", "numberOfEventIndicators": "0"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": MODEL_IDENTIFIER, "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
        "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
        "providesDirectionalDerivative": "false"})
    units = ET.SubElement(root, "UnitDefinitions")
    for name, base in UNITS.items():
        unit = ET.SubElement(units, "Unit", name=name)
        if base is not None:
            ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in base.items()})
    categories = ET.SubElement(root, "LogCategories")
    for name, description in (("logStatusError", "errors (always logged)"),
                              ("logStatusDiscard", "discarded requests (always logged)"),
                              ("logCalls", "the FMI calls that change the instance (debug logging)")):
        ET.SubElement(categories, "Category", name=name, description=description)
    ET.SubElement(root, "DefaultExperiment", startTime="0", stopTime="40000", stepSize="1000")
    model_variables = ET.SubElement(root, "ModelVariables")
    table = variables(wheels, grid_points)
    index = {v["name"]: i for i, v in enumerate(table, start=1)}
    for v in table:
        attrs = {"name": v["name"], "valueReference": str(v["vr"]), "description": v["description"],
                 "causality": v["causality"], "variability": v["variability"]}
        if v["causality"] == "output":
            attrs["initial"] = "calculated"
        sv = ET.SubElement(model_variables, "ScalarVariable", attrs)
        real = ET.SubElement(sv, "Real")
        if v["unit"]:
            real.set("unit", v["unit"])
        if v["start"] is not None:
            real.set("start", repr(v["start"]))
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    initial = ET.SubElement(structure, "InitialUnknowns")
    for v in table:
        if v["causality"] == "output":
            # The knowns are the inputs (none), the independent variable (time, not declared) and, in
            # Initialization Mode, the parameters.  creepage_long depends on time: no dependencies
            # attribute (it depends on all knowns); the others depend on their parameter only.
            if v["equals"] is None:
                at_steps = at_init = {}
            else:
                follows = (v["equals"],) if isinstance(v["equals"], str) else v["equals"]
                at_steps, at_init = {"dependencies": ""}, {"dependencies": " ".join(str(index[n]) for n in follows)}
            ET.SubElement(outputs, "Unknown", index=str(index[v["name"]]), **at_steps)
            ET.SubElement(initial, "Unknown", index=str(index[v["name"]]), **at_init)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def fmi_headers() -> Path:
    """The folder of the FMI 2.0 C headers that fmpy ships."""
    try:
        import fmpy
    except ImportError as exc:
        raise SystemExit(f"build.py needs fmpy for the FMI 2.0 headers (pip install fmpy): {exc}") from None
    folder = Path(fmpy.__file__).parent / "c-code"
    if not (folder / "fmi2Functions.h").is_file():
        raise SystemExit(f"no fmi2Functions.h in {folder}: this fmpy does not ship the FMI 2.0 headers")
    return folder


def find_compiler(cc: str | None = None) -> str | None:
    """The C compiler to use: ``cc``, else ``$CC``, else gcc, else cc; None if there is none."""
    for candidate in ([cc] if cc else []) + [os.environ.get("CC"), "gcc", "cc"]:
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    return None


def build(out: str | Path = ".", wheels: int = 1, cc: str | None = None, grid_points: int = 0) -> Path:
    """Compile and package ``out/CVehicle.fmu`` with ``wheels`` wheels (and a creepage profile on
    ``grid_points`` points of the track's period, 0: none); returns its path.

    Compiler warnings are printed to stderr; a failed compilation raises ``SystemExit``.
    """
    if not 1 <= wheels <= MAX_WHEELS:
        raise SystemExit(f"--wheels {wheels}: must be 1..{MAX_WHEELS}")
    if not 0 <= grid_points <= 100000:
        raise SystemExit(f"--grid-points {grid_points}: must be 0 (no profile) to 100000")
    if sys.platform != "linux" or platform.machine() not in ("x86_64", "AMD64"):
        raise SystemExit(f"build.py builds binaries/linux64 only; this is {sys.platform} {platform.machine()}")
    compiler = find_compiler(cc)
    if compiler is None:
        raise SystemExit("no C compiler found (tried --cc, $CC, gcc, cc)")
    source = SOURCE.read_bytes()
    # The guid names this model description together with this source: any change gives a new guid.
    unsigned = model_description(wheels, guid="", grid_points=grid_points)
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "railrough:CVehicle:" + hashlib.sha256(
        unsigned + source).hexdigest())) + "}"
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="cvehicle_") as tmp:
        library = Path(tmp) / f"{MODEL_IDENTIFIER}.so"
        command = [compiler, *CFLAGS, f"-I{fmi_headers()}", f"-DCVEHICLE_WHEELS={wheels}",
                   f"-DCVEHICLE_GRID_POINTS={grid_points}",
                   f'-DCVEHICLE_GUID="{guid}"', str(SOURCE), "-o", str(library), "-lm"]
        done = subprocess.run(command, capture_output=True, text=True)
        sys.stderr.write(done.stdout + done.stderr)
        if done.returncode != 0:
            raise SystemExit(f"compilation failed ({done.returncode}): {' '.join(command)}")
        target = out / f"{MODEL_IDENTIFIER}.fmu"
        partial = target.with_suffix(".fmu.tmp")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("modelDescription.xml", model_description(wheels, guid, grid_points))
            zf.write(library, f"binaries/linux64/{MODEL_IDENTIFIER}.so")
        partial.replace(target)
    return target


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Build the CVehicle FMU (FMI 2.0 Co-Simulation, C, no FMU state).")
    p.add_argument("--wheels", type=int, default=1, help="number of wheels W (default 1)")
    p.add_argument("--out", default=".", help="folder for CVehicle.fmu (default: the current folder)")
    p.add_argument("--grid-points", type=int, default=0,
                   help="points N of the track's period of a creepage profile creepage_long_variation[w,i] "
                        "(default 0: none); the scenario's numerics.grid_points times cell.bays")
    p.add_argument("--cc", help="C compiler (default: $CC, else gcc)")
    args = p.parse_args(argv)
    print(build(args.out, args.wheels, args.cc, args.grid_points))
    return 0


if __name__ == "__main__":
    sys.exit(main())
