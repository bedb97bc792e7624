"""Every mutant of benchmarks/mutants.py still applies: its file exists and holds the mutated text exactly once,
and the tests it names exist (a mutant that no longer applies would be skipped, not caught)."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _mutants():
    spec = importlib.util.spec_from_file_location("railrough_mutants", ROOT / "benchmarks" / "mutants.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module.MUTANTS


def test_every_mutant_applies_to_one_place_and_names_existing_tests():
    mutants = _mutants()
    assert len(mutants) >= 125
    wrong = {}
    for i, m in enumerate(mutants, start=1):
        path = ROOT / m.file
        count = path.read_text().count(m.old) if path.is_file() else None
        missing = [t for t in m.tests if not (ROOT / t.split("::")[0]).exists()]
        if count != 1 or missing or m.old == m.new:
            wrong[i] = (m.file, count, missing)
    assert wrong == {}
