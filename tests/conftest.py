"""The test process ends as the ``railrough`` command does.

The suite runs pythonfmu FMUs in this process; their binaries read freed memory in their exit
destructor, which now and then aborts the finished test run with ``corrupted double-linked list``
(exit 134) after every test passed.  After the session (its summary printed), the process ends with
pytest's exit status past that teardown (:func:`railrough.orchestrator.backends.exit_past_fmu_teardown`).
"""

import sys

import pytest

_STATUS = {}


@pytest.hookimpl(trylast=True)
def pytest_sessionfinish(session, exitstatus):
    _STATUS["code"] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    backends = sys.modules.get("railrough.orchestrator.backends")
    if backends is not None and backends.pythonfmu_loaded() and "code" in _STATUS:
        backends.exit_past_fmu_teardown(_STATUS["code"])
