"""The layers of DESIGN.md Sec. 1, for every module (railrough/orchestrator/boundaries.py).

components import nothing of fmus/orchestrator, fmus nothing of orchestrator,
the orchestrator nothing of components/fmus but the scenario check's data
modules and the named exceptions.  Relative imports, ``import_module`` calls
and modules loaded by name (``"railrough.fmus.registry:slave_class"``,
``["-m", "railrough.fmus.build"]``) count as imports.  The physics reads no
environment variable and writes no file but through the operator cache its
caller passes in.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from railrough.orchestrator.boundaries import FORBIDDEN, SCENARIO_CHECK, exception_for

ROOT = Path(__file__).parent.parent
PACKAGES = {"components": "railrough.components", "fmus": "railrough.fmus", "orchestrator": "railrough.orchestrator"}


def _modules(folder: str) -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        rel = path.relative_to(ROOT / folder).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        out[".".join([PACKAGES[folder], *parts])] = path
    return out


def _imports(path: Path, module: str) -> list[str]:
    """Every module named by ``path`` (module ``module``): imports, import_module, strings."""
    is_package = path.name == "__init__.py"
    package = module if is_package else module.rpartition(".")[0]
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            # "from P import N": module P.N if N is a submodule, else an attribute of P; either way P.N
            # starts with P, so the name stands for what is imported.
            source = node.module or ""
            if node.level:
                base = package.split(".")
                source = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
            names += [f"{source}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) in (
                "import_module", "__import__", "find_spec"):
            names += [a.value for a in node.args[:1] if isinstance(a, ast.Constant)]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and ":" in node.value:
            spec, _, attr = node.value.partition(":")
            if spec.startswith("railrough.") and spec.replace(".", "").replace("_", "").isalnum() \
                    and attr.isidentifier():
                names.append(spec)  # an entry-point style "module:function" loaded by name
        elif isinstance(node, (ast.List, ast.Tuple)):
            items = [e.value if isinstance(e, ast.Constant) else None for e in node.elts]
            names += [b for a, b in zip(items, items[1:]) if a == "-m" and isinstance(b, str)]
    return names


def _violations(folder: str) -> dict[str, list[str]]:
    package = PACKAGES[folder]
    bad = {}
    for module, path in _modules(folder).items():
        found = [n for n in _imports(path, module)
                 if n.startswith(FORBIDDEN[package]) and not n.startswith(SCENARIO_CHECK)]
        if found and not (package == "railrough.orchestrator" and exception_for(module)):
            bad[module] = found
    return bad


@pytest.mark.parametrize("folder", list(PACKAGES))
def test_no_module_crosses_its_layer(folder):
    modules = _modules(folder)
    assert len(modules) >= 8
    assert _violations(folder) == {}


def test_the_exceptions_are_few_and_each_needs_its_exception():
    from railrough.orchestrator.boundaries import EXCEPTIONS

    assert len(EXCEPTIONS) <= 6 and all(len(reason) > 30 for reason in EXCEPTIONS.values())
    modules = _modules("orchestrator")
    for pattern in EXCEPTIONS:
        matching = [m for m in modules if exception_for(m) and (m == pattern or pattern.endswith(".*"))]
        assert matching, f"exception {pattern} names no module"
        crossing = [m for m in matching if any(n.startswith(FORBIDDEN["railrough.orchestrator"])
                                               and not n.startswith(SCENARIO_CHECK)
                                               for n in _imports(modules[m], m))]
        assert crossing, f"exception {pattern} is not needed"


def test_the_scan_sees_relative_string_and_dynamic_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("import os\nfrom ..components import track\nfrom ...fmus.build import x\n"
                 "importlib.import_module('railrough.components.receptance')\n"
                 "CMD = ['-m', 'railrough.fmus.build']\nFACTORY = 'railrough.fmus.registry:slave_class'\n")
    assert sorted(_imports(f, "railrough.orchestrator.commands.m")) == [
        "os", "railrough.components.receptance", "railrough.fmus.build", "railrough.fmus.build.x",
        "railrough.fmus.registry", "railrough.orchestrator.components.track"]


def _loaded_after(code: str) -> set[str]:
    probe = code + "\nimport sys\nprint(' '.join(sorted(sys.modules)))\n"
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return set(proc.stdout.split("\n")[-2].split())


def test_the_master_loads_no_physics_at_run_time():
    masters = [m for m in _modules("orchestrator") if not exception_for(m) and ".paper" not in m]
    loaded = _loaded_after("".join(f"import {m}\n" for m in masters))
    physics = {m for m in loaded if m.startswith(("railrough.components", "railrough.fmus"))}
    assert physics <= set(SCENARIO_CHECK) | {"railrough.components"}, physics


def test_the_scenario_check_is_pure_python():
    loaded = _loaded_after("".join(f"import {m}\n" for m in SCENARIO_CHECK))
    assert "numpy" not in loaded and "scipy" not in loaded


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["validate", "examples/soft_pad.toml"], ["validate", "examples/pad_speed_sweep.toml"],
                                  ["parameters"], ["sweep", "examples/pad_speed_sweep.toml", "--dry-run"]])
def test_light_commands_load_no_physics(argv):
    loaded = _loaded_after(f"from railrough.orchestrator.cli import main\ntry:\n    main({argv!r})\n"
                           "except SystemExit:\n    pass\n")
    assert "numpy" not in loaded, argv
    assert not {m for m in loaded if m.startswith(("railrough.fmus", "railrough.components.contact"))}


def _side_effects(path: Path) -> list[str]:
    """Reads of the environment and writes to the file system in a module's source."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute):
            owner = node.value.id if isinstance(node.value, ast.Name) else ""
            if node.attr in ("environ", "getenv", "putenv"):
                found.append(node.attr)
            elif owner == "os" and node.attr in ("replace", "rename", "remove", "unlink", "makedirs", "rmdir"):
                found.append(f"os.{node.attr}")
            elif node.attr in ("write_text", "write_bytes", "mkdir", "to_netcdf", "savez", "savetxt"):
                found.append(node.attr)
            elif owner in ("np", "numpy") and node.attr == "save":
                found.append("np.save")
        elif isinstance(node, ast.Call) and getattr(node.func, "id", "") == "open":
            modes = [a.value for a in node.args[1:2] if isinstance(a, ast.Constant)]
            modes += [k.value.value for k in node.keywords if k.arg == "mode" and isinstance(k.value, ast.Constant)]
            if any(set(str(m)) & set("wax+") for m in modes):
                found.append("open for writing")
    return found


def test_the_physics_reads_no_environment_and_writes_no_file():
    found = {m: sorted(_side_effects(p)) for m, p in _modules("components").items()}
    assert {m: f for m, f in found.items() if f} == {
        "railrough.components.operator_cache": ["mkdir", "np.save", "open for writing", "os.replace"]}


def test_the_side_effect_scan_sees_writes(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("import os\nx = os.environ['A']\nopen('f', 'w')\nopen(p, mode='ab')\nopen('r')\n"
                 "np.save(p, a)\npath.write_text('')\n")
    assert sorted(_side_effects(f)) == ["environ", "np.save", "open for writing", "open for writing", "write_text"]
