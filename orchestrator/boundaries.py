"""The import boundary of the orchestrator (checked by tests/test_orchestrator_imports.py).

The co-simulation master talks to the physics only through FMI variables:
the modules in :data:`MASTER_MODULES` import neither ``components`` nor
``fmus``.  The one way in is the in-process "local" backend, which loads the
slave factory by name (:data:`orchestrator.backends.LOCAL_FACTORY`), and the
FMU build, which runs ``python -m fmus.build`` in a subprocess.
"""

MASTER_MODULES = (
    "orchestrator.backends",
    "orchestrator.boundaries",
    "orchestrator.master",
    "orchestrator.results",
    "orchestrator.runner",
    "orchestrator.system",
    "orchestrator.commands.run",
    "orchestrator.commands.export_ssp",
    "orchestrator.commands.build_fmus",
)

#: Packages the master modules must not import.
FORBIDDEN = ("components", "fmus")
