"""One family of errors: every exception class railrough defines is a ``RailroughError``, and the command
line says any of them in one line while anything else is reported as a defect with its traceback."""

import importlib
import inspect
import pkgutil

import pytest

import railrough
from railrough.errors import RailroughError

PACKAGES = ("railrough.components", "railrough.fmus", "railrough.orchestrator")


def _modules():
    for name in PACKAGES:
        package = importlib.import_module(name)
        yield package
        for info in pkgutil.walk_packages(package.__path__, prefix=name + "."):
            if not info.name.endswith("__main__"):
                yield importlib.import_module(info.name)


def test_every_exception_class_of_railrough_is_in_the_family():
    found = {}
    for module in _modules():
        for name, obj in vars(module).items():
            if (inspect.isclass(obj) and issubclass(obj, BaseException) and not issubclass(obj, Warning)
                    and obj.__module__ == module.__name__):  # warnings are categories, not errors
                found[f"{module.__name__}.{name}"] = obj
    assert len(found) >= 19  # the classes there were when the family was made
    outside = sorted(name for name, cls in found.items() if not issubclass(cls, RailroughError))
    assert outside == []


def test_the_family_keeps_the_standard_bases_callers_catch():
    from railrough.components.config.parameters import ParameterError
    from railrough.orchestrator.cosim.guards import RunError
    from railrough.orchestrator.cosim.slaves import SlaveError

    assert issubclass(ParameterError, ValueError) and issubclass(RunError, RuntimeError)
    assert issubclass(SlaveError, RuntimeError)


class _NewError(RailroughError, ValueError):
    """A class the command line has never heard of."""


def _failing(exc):
    def run(args):
        raise exc
    return run


def test_a_new_railrough_error_is_said_in_one_line_per_problem(monkeypatch, capsys):
    from railrough.orchestrator.cli import main
    from railrough.orchestrator.cli.commands import parameters

    error = _NewError("pad.stiffness_N_m = -1 N/m: allowed (0, 1e10]")
    monkeypatch.setattr(parameters, "run", _failing(error))
    assert main(["parameters"]) == 1
    out = capsys.readouterr()
    assert out.out == "railrough parameters: pad.stiffness_N_m = -1 N/m: allowed (0, 1e10]\n"
    assert "Traceback" not in out.err
    listed = _NewError("two problems")
    listed.problems = ["first: allowed a", "second: allowed b"]
    listed.lead = "refused: "
    monkeypatch.setattr(parameters, "run", _failing(listed))
    assert main(["parameters"]) == 1
    assert capsys.readouterr().out.splitlines() == ["railrough parameters: refused: first: allowed a",
                                                    "railrough parameters: refused: second: allowed b"]


@pytest.mark.parametrize("error", [ValueError("shapes (3,) and (4,) not aligned"), KeyError("wheel"),
                                   ZeroDivisionError("float division by zero")])
def test_any_other_error_is_a_defect_with_its_traceback(monkeypatch, capsys, error):
    from railrough.orchestrator.cli import main
    from railrough.orchestrator.cli.commands import parameters

    monkeypatch.setattr(parameters, "run", _failing(error))
    assert main(["parameters"]) == 1
    out = capsys.readouterr()
    assert "Traceback (most recent call last)" in out.err and type(error).__name__ in out.err
    assert f"this is a defect of railrough {railrough.__version__}, not of its input: please report it" in out.err
    assert out.out == ""
