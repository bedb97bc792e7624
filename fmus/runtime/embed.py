"""The code an FMU carries: railrough's physics and FMU adapters and pythonfmu's Python part.

The files are copied into the FMU's resources as one package with a private
name, ``railrough_fmu_<digest>`` (the digest of the files' content): its
``components``, ``fmus`` and ``errors`` are this package's (all their imports
are relative), its ``_vendor/pythonfmu`` the installed pythonfmu's Python files
(no binaries, no tests).  The name keeps FMUs of different builds apart in
one Python process and leaves the host's own ``railrough`` and ``pythonfmu``
(or their absence) alone.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from ... import __version__, components, errors

__all__ = ["package_files", "package_name", "boot_module", "REQUIREMENTS"]

#: What the embedded code needs of the Python that loads the FMU (pip requirement strings).
REQUIREMENTS = ("numpy>=1.26", "scipy>=1.12")

_DATA = {".py", ".toml", ".csv"}


def _files(root: Path, prefix: str, skip: tuple[str, ...] = ()) -> dict[str, bytes]:
    out = {}
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        if not path.is_file() or path.suffix not in _DATA or "__pycache__" in rel.parts \
                or any(rel.parts[0] == s for s in skip):
            continue
        out[f"{prefix}/{rel.as_posix()}"] = path.read_bytes()
    return out


def package_files() -> dict[str, bytes]:
    """Path inside the package -> content, for every file an FMU carries."""
    import pythonfmu  # the installed one, read when FMUs are built: an FMU's own copy of this module never asks

    fmus = Path(__file__).resolve().parent.parent
    files = {"__init__.py": (f'"""railrough {__version__} as carried by an FMU (its components and FMU '
                             f'adapters)."""\n\n__version__ = "{__version__}"\n').encode()}
    files["errors.py"] = Path(errors.__file__).read_bytes()
    files.update(_files(Path(components.__file__).resolve().parent, "components"))
    files.update(_files(fmus, "fmus"))
    files["_vendor/__init__.py"] = b'"""Third-party code an FMU carries."""\n'
    files.update(_files(Path(pythonfmu.__file__).resolve().parent, "_vendor/pythonfmu", skip=("tests", "resources")))
    return files


def package_name(files: dict[str, bytes]) -> str:
    """The private package name of these files."""
    digest = hashlib.sha1()
    for name in sorted(files):
        digest.update(name.encode() + b"\0" + files[name] + b"\0")
    return f"railrough_fmu_{digest.hexdigest()[:12]}"


_BOOT = '''"""Loads the package {package} of this FMU and makes an instance (called by the FMU binary).

Every FMU built together carries the same package; the first one loaded
serves all.  If the folder it was loaded from is gone (a host that extracted
an FMU, ran it and deleted the copy), the package is loaded anew from the
resources of the FMU being instantiated.
"""

import importlib
import os
import sys

PACKAGE = "{package}"


def _stale() -> bool:
    loaded = sys.modules.get(PACKAGE)
    return loaded is not None and not os.path.isfile(getattr(loaded, "__file__", "") or "")


def instantiate(name, guid, resources, visible=0, logging_on=0, started_python=0):
    if _stale():
        for key in [k for k in sys.modules if k == PACKAGE or k.startswith(PACKAGE + ".")]:
            del sys.modules[key]
    sys.path.insert(0, resources)
    try:
        bridge = importlib.import_module(PACKAGE + ".fmus.runtime.bridge")
    finally:
        sys.path.remove(resources)
    return bridge.instantiate(name, guid, resources, visible, logging_on, started_python)
'''


def boot_module(package: str) -> tuple[str, bytes]:
    """The name and the source of the module the binary imports first (resources/<name>.py)."""
    return f"{package}_boot", _BOOT.format(package=package).encode()
