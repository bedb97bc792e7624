"""The scenario check and the parameter table, as the command line uses them (pure Python, no numpy).

What a command needs of :mod:`railrough.components.config.scenario`,
:mod:`railrough.components.config.parameters` and the parameter table
(:mod:`railrough.components.config.parameter_table`), named here so that the
command line sits on the application alone.
"""

from __future__ import annotations

from typing import Any

from railrough.components.config import parameter_table as _table
from railrough.components.config.parameters import MAX_WHEELS, ParameterError, structure_problems
from railrough.components.config.scenario import (Scenario, ScenarioError, dotted_keys, load_scenario, read_scenario,
                                                  saturation_warning)

__all__ = ["MAX_WHEELS", "ParameterError", "Scenario", "ScenarioError", "dotted_keys", "load_scenario",
           "read_scenario", "saturation_warning", "structure_problems", "reference", "choices", "default", "check", "shown"]

shown = _table.shown


def reference(toml: bool = False) -> str:
    """Every scenario key with its unit, default, range and source (Markdown), or the default scenario as TOML."""
    return _table.default_toml() if toml else _table.reference_markdown()


def choices(key: str) -> tuple[str, ...]:
    """The values the key ``key`` allows."""
    return _table.by_key(key).choices


def default(key: str) -> Any:
    """The default of the key ``key``."""
    return _table.by_key(key).default


def check(key: str, value: Any, label: str) -> list[str]:
    """What is wrong with ``value`` for the key ``key`` (``label`` names it in the messages); empty: nothing."""
    return _table.by_key(key).check(value, label=label)
