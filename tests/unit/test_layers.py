"""The import rule of docs/architecture.md, for every module, without exceptions.

``components`` imports nothing of the others; ``fmus`` imports ``components``
and pythonfmu; ``orchestrator.cosim`` (the engine) imports none of railrough's
other packages and no pythonfmu; ``orchestrator.app`` may import all three;
``orchestrator.cli`` sits on ``app`` and may use the engine directly, never
the physics or the FMUs.  Relative imports, ``import_module`` calls and
modules loaded by name (``"railrough.fmus.registry:slave_class"``,
``["-m", "railrough.fmus.build"]``) count as imports.  At run time the
engine loads no physics and the light commands no numpy.  The physics reads
no environment variable and writes no file but through the operator cache
its caller passes in.

Inside ``components`` the subjects are packages on floors: ``data`` at the
bottom, then ``config``, then ``roughness``, then ``track`` and ``contact``
side by side, then ``vehicle`` and ``noise``; a package imports only those on
lower floors, and no module imports itself back through others (counting the
imports inside functions).
"""

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").is_file())
FOLDERS = {"components": "railrough.components", "fmus": "railrough.fmus", "orchestrator": "railrough.orchestrator"}

ENGINE = "railrough.orchestrator.cosim"
APP = "railrough.orchestrator.app"
CLI = "railrough.orchestrator.cli"
#: Third-party packages of the other layers that a layer must not import.
OUTPUT = ("matplotlib", "xarray", "netCDF4", "tqdm")

#: Layer (a package) -> the module prefixes it must not import; the most specific layer of a module counts.
LAYERS = {
    "railrough.components": ("railrough.fmus", "railrough.orchestrator", "pythonfmu", "fmpy") + OUTPUT,
    "railrough.fmus": ("railrough.orchestrator", "fmpy") + OUTPUT,
    "railrough.orchestrator": ("railrough.components", "railrough.fmus", "railrough.orchestrator.", "pythonfmu"),
    ENGINE: ("railrough.components", "railrough.fmus", APP, CLI, "pythonfmu"),
    APP: (CLI,),
    CLI: ("railrough.components", "railrough.fmus", "pythonfmu"),
}

#: The floor of each package of ``components`` (docs/architecture.md): a package imports only lower floors.
FLOORS = {"data": 0, "config": 1, "roughness": 2, "track": 3, "contact": 3, "vehicle": 4, "noise": 4}

#: Pure-Python data modules of the scenario check (no numpy, no physics).
SCENARIO_CHECK = ("railrough.components.config.parameter_table", "railrough.components.config.parameters",
                  "railrough.components.config.scenario")


def _modules(folder: str) -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        rel = path.relative_to(ROOT / folder).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        out[".".join([FOLDERS[folder], *parts])] = path
    return out


def _all_modules() -> dict[str, Path]:
    return {m: p for folder in FOLDERS for m, p in _modules(folder).items()}


def layer_of(module: str) -> str | None:
    """The most specific layer that holds ``module`` (None: a module of no layer)."""
    return max((layer for layer in LAYERS if module == layer or module.startswith(layer + ".")), key=len,
               default=None)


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


def crossings(module: str, imported: list[str]) -> list[str]:
    """The names in ``imported`` that the layer of ``module`` must not import (its own layer is fine)."""
    layer = layer_of(module)
    return [n for n in imported if n.startswith(LAYERS[layer]) and layer_of(n) != layer]


def _violations(layer: str) -> dict[str, list[str]]:
    bad = {}
    for module, path in _all_modules().items():
        if layer_of(module) == layer:
            found = crossings(module, _imports(path, module))
            if found:
                bad[module] = found
    return bad


@pytest.mark.parametrize("layer", list(LAYERS))
def test_no_module_crosses_its_layer(layer):
    modules = [m for m in _all_modules() if layer_of(m) == layer]
    assert len(modules) >= (1 if layer == "railrough.orchestrator" else 8), modules
    assert _violations(layer) == {}


@pytest.mark.parametrize("module,imported,crosses", [
    ("railrough.components.track.model", "railrough.fmus.registry", True),
    ("railrough.components.track.model", "railrough.orchestrator.cosim.master", True),
    ("railrough.components.track.model", "pythonfmu", True),
    ("railrough.components.track.model", "railrough.components.track.receptance", False),
    ("railrough.fmus.inprocess", "railrough.orchestrator.cosim.slaves", True),
    ("railrough.fmus.inprocess", "fmpy", True),
    ("railrough.fmus.inprocess", "railrough.components.config.scenario", False),
    ("railrough.fmus.inprocess", "pythonfmu.enums", False),
    ("railrough.orchestrator.cosim.master", "railrough.components.config.scenario", True),
    ("railrough.orchestrator.cosim.master", "railrough.components.config.parameter_table", True),
    ("railrough.orchestrator.cosim.master", "railrough.fmus.inprocess", True),
    ("railrough.orchestrator.cosim.master", "railrough.orchestrator.app.runner", True),
    ("railrough.orchestrator.cosim.master", "railrough.orchestrator.cli.main", True),
    ("railrough.orchestrator.cosim.master", "pythonfmu", True),
    ("railrough.orchestrator.cosim.master", "railrough.orchestrator.cosim.slaves", False),
    ("railrough.orchestrator.cosim.master", "fmpy.fmi2", False),
    ("railrough.orchestrator.app.runner", "railrough.components.config.scenario", False),
    ("railrough.orchestrator.app.runner", "railrough.fmus.inprocess", False),
    ("railrough.orchestrator.app.runner", "railrough.orchestrator.cosim.master", False),
    ("railrough.orchestrator.app.runner", "railrough.orchestrator.cli.main", True),
    ("railrough.orchestrator.cli.commands.run", "railrough.components.config.scenario", True),
    ("railrough.orchestrator.cli.commands.run", "railrough.fmus.build", True),
    ("railrough.orchestrator.cli.commands.run", "railrough.orchestrator.app.runner", False),
    ("railrough.orchestrator.cli.commands.run", "railrough.orchestrator.cosim.slaves", False),
    ("railrough.orchestrator", "railrough.orchestrator.cosim", True),
])
def test_each_rule_refuses_what_it_says(module, imported, crosses):
    assert bool(crossings(module, [imported])) is crosses


def test_the_scan_sees_relative_string_and_dynamic_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("import os\nfrom ...components import track\nfrom ...fmus.build import x\n"
                 "from ..app import runner\nfrom .slaves import Refs\n"
                 "importlib.import_module('railrough.components.track.receptance')\n"
                 "CMD = ['-m', 'railrough.fmus.build']\nFACTORY = 'railrough.fmus.registry:slave_class'\n")
    module = "railrough.orchestrator.cosim.m"
    found = _imports(f, module)
    assert sorted(found) == [
        "os", "railrough.components.track", "railrough.components.track.receptance", "railrough.fmus.build",
        "railrough.fmus.build.x", "railrough.fmus.registry", "railrough.orchestrator.app.runner",
        "railrough.orchestrator.cosim.slaves.Refs"]
    assert sorted(crossings(module, found)) == [
        "railrough.components.track", "railrough.components.track.receptance", "railrough.fmus.build",
        "railrough.fmus.build.x", "railrough.fmus.registry", "railrough.orchestrator.app.runner"]


def _subject(module: str) -> str | None:
    """The package of ``components`` that holds ``module`` (None: not in ``components``, or its top)."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 and parts[:2] == ["railrough", "components"] else None


def _component_graph() -> dict[str, set[str]]:
    """Module of ``components`` -> the modules of ``components`` it imports (a name ``P.N`` that is no module
    stands for ``P``)."""
    modules = _modules("components")
    graph = {}
    for module, path in modules.items():
        targets = set()
        for name in _imports(path, module):
            while name and name not in modules:
                name = name.rpartition(".")[0]
            if name and name != module and _subject(name):
                targets.add(name)
        graph[module] = targets
    return graph


def test_every_module_of_the_physics_lives_in_a_package_of_its_subject():
    modules = _modules("components")
    assert set(FLOORS) == {_subject(m) for m in modules if _subject(m)}
    assert [m for m in modules if _subject(m) is None] == ["railrough.components"]
    for subject in FLOORS:
        init = ROOT / "components" / subject / "__init__.py"
        assert ast.get_docstring(ast.parse(init.read_text())), subject


def test_the_physics_packages_import_only_lower_floors():
    bad = {m: sorted(n for n in targets if _subject(n) != _subject(m) and FLOORS[_subject(n)] >= FLOORS[_subject(m)])
           for m, targets in _component_graph().items() if _subject(m)}
    assert {m: n for m, n in bad.items() if n} == {}


def _cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import cycle of ``graph`` (empty if none), by depth-first search."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        state[node] = "done"
        stack.pop()
        return []

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return []


def test_no_module_of_the_physics_imports_itself_back():
    assert _cycle(_component_graph()) == []


@pytest.mark.parametrize("graph,cycle", [
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}}, ["a", "b", "c", "a"]),
    ({"a": {"b"}, "b": {"c"}, "c": set()}, []),
    ({"a": {"b", "c"}, "b": {"c"}, "c": {"b"}}, ["b", "c", "b"]),
])
def test_the_cycle_search_finds_what_is_there(graph, cycle):
    assert _cycle(graph) == cycle


def floor_plan() -> str:
    """The floors of ``components`` as docs/architecture.md draws them: per package (top floor first) its
    modules and the packages it imports, read from the code (``python tests/unit/test_layers.py``)."""
    graph, modules = _component_graph(), _modules("components")
    rows = []
    for subject in sorted(FLOORS, key=lambda s: (-FLOORS[s], s)):
        names = sorted(m.split(".")[3] for m in modules if _subject(m) == subject and m.count(".") == 3)
        names = names or sorted(f.name for f in (ROOT / "components" / subject).iterdir() if f.suffix in (".csv", ".toml"))
        uses = sorted({_subject(n) for m, found in graph.items() if _subject(m) == subject for n in found} - {subject})
        text = ", ".join(names) + (f"; imports {', '.join(uses)}" if uses else "; imports no other package")
        lines = textwrap.wrap(text, 96)
        rows.append(f"{FLOORS[subject]}  {subject + '/':11} {lines[0]}")
        rows += [f"{'':15}{line}" for line in lines[1:]]
    return "\n".join(rows) + "\n"


def test_the_floor_plan_of_the_docs_is_the_code_s():
    assert floor_plan() in (ROOT / "docs" / "architecture.md").read_text()


def test_the_floor_rule_refuses_an_import_upwards(tmp_path, monkeypatch):
    """A roughness module that imports the track, written to a copy of the tree, is refused by name."""
    import shutil

    copy = tmp_path / "components"
    shutil.copytree(ROOT / "components", copy)
    target = copy / "roughness" / "profile.py"
    target.write_text(target.read_text() + "\nfrom ..track.model import TrackModel  # noqa\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    graph = _component_graph()
    assert "railrough.components.track.model" in graph["railrough.components.roughness.profile"]
    with pytest.raises(AssertionError, match="railrough.components.roughness.profile"):
        test_the_physics_packages_import_only_lower_floors()


#: The most lines a class of railrough may have: a class a reader can hold in mind names one part.
MAX_CLASS_LINES = 300


def _class_lengths() -> dict[str, int]:
    return {f"{module}.{node.name}": node.end_lineno - node.lineno + 1
            for module, path in _all_modules().items() for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, ast.ClassDef)}


def test_no_class_is_longer_than_a_reader_can_hold():
    lengths = _class_lengths()
    assert len(lengths) > 100 and lengths["railrough.fmus._base.RailroughSlave"] > 50
    assert {name: n for name, n in lengths.items() if n > MAX_CLASS_LINES} == {}


def _loaded_after(code: str) -> set[str]:
    probe = code + "\nimport sys\nprint(' '.join(sorted(sys.modules)))\n"
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return set(proc.stdout.split("\n")[-2].split())


def test_the_engine_loads_no_physics_at_run_time():
    engine = [m for m in _all_modules() if layer_of(m) == ENGINE]
    loaded = _loaded_after("".join(f"import {m}\n" for m in engine))
    assert len(engine) >= 10
    foreign = {m for m in loaded if m.startswith(("railrough.components", "railrough.fmus", APP, CLI, "pythonfmu"))}
    assert foreign == set(), foreign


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
        "railrough.components.track.operator_cache": ["mkdir", "np.save", "open for writing", "os.replace"]}


def test_the_side_effect_scan_sees_writes(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("import os\nx = os.environ['A']\nopen('f', 'w')\nopen(p, mode='ab')\nopen('r')\n"
                 "np.save(p, a)\npath.write_text('')\n")
    assert sorted(_side_effects(f)) == ["environ", "np.save", "open for writing", "open for writing", "write_text"]


if __name__ == "__main__":
    print(floor_plan(), end="")
