"""The native driver's compiled module (examples/study/driver/, `ja_study_driver`): where a
process finds it.

scripts/setup.sh builds the module and installs it in the project's venv. The study's own
process uses that installed copy. A Dask worker uses the copy the engine shipped to it with
the FMU (the bytes of the client's installed file, identified by their SHA-256, in the
worker's local directory), so that every worker runs the client's binary and a worker needs
nothing installed for it beyond the study's Python packages; only a worker without that
shipped copy falls back to a module installed in its own environment with the same hash.
The module is built for the stable ABI of CPython 3.11 and later: the shipped copy loads on
any such interpreter of the client's operating system and processor.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import threading

MODULE = "ja_study_driver"
#: the drivers of the study's simulations (simulate.py): this module's, and FMPy
DRIVERS = ("native", "fmpy")

#: per process: driver hash -> module, and where it was loaded from (for the tests)
_MODULES: dict = {}
LOADED_FROM: dict[str, str] = {}
_LOCK = threading.Lock()
_INSTALLED: dict = {}


class DriverMissing(RuntimeError):
    """The native driver is not available in this process."""


def installed_file() -> str | None:
    """The compiled module installed in this environment (the package's extension file), or
    None; found without importing it."""
    if "path" not in _INSTALLED:
        path = None
        spec = importlib.util.find_spec(MODULE)
        if spec is not None:
            folders = list(spec.submodule_search_locations or [])
            if spec.origin and spec.origin.endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES)):
                path = spec.origin
            for folder in folders:
                for name in sorted(os.listdir(folder)):
                    if name.startswith(MODULE + ".") and name.endswith(
                            tuple(importlib.machinery.EXTENSION_SUFFIXES)):
                        path = os.path.join(folder, name)
                        break
        _INSTALLED["path"] = path
    return _INSTALLED["path"]


def installed_data() -> bytes | None:
    path = installed_file()
    if path is None:
        return None
    with open(path, "rb") as fh:
        return fh.read()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def installed_sha() -> str | None:
    if "sha" not in _INSTALLED:
        data = installed_data()
        _INSTALLED["sha"] = None if data is None else sha256(data)
    return _INSTALLED["sha"]


def shipped_name(key: str, installed: str | None = None) -> str:
    """The file name of the shipped copy in a worker's local directory."""
    suffix = ".abi3.so"
    if installed:
        suffix = os.path.basename(installed)[len(MODULE):]
    return f"ja-study-driver-{key[:16]}{suffix}"


def _shipped_path(key: str) -> str | None:
    try:
        from distributed import get_worker

        local = get_worker().local_directory
    except (ImportError, ValueError):  # not in a Dask worker
        return None
    for name in os.listdir(local):
        if name.startswith(f"ja-study-driver-{key[:16]}"):
            return os.path.join(local, name)
    return None


def _load(path: str):
    spec = importlib.util.spec_from_file_location(MODULE, path)
    if spec is None:
        raise DriverMissing(f"{path}: not a loadable module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def module_for(key: str | None):
    """The driver module with this hash (None: the installed one), loaded once per process."""
    if key is None:
        key = installed_sha()
        if key is None:
            raise DriverMissing(f"the native driver ({MODULE}) is not installed here: "
                                "scripts/setup.sh builds it; --driver fmpy runs without it")
    module = _MODULES.get(key)
    if module is not None:
        return module
    with _LOCK:
        module = _MODULES.get(key)
        if module is not None:
            return module
        path = _shipped_path(key)
        if path is not None:
            with open(path, "rb") as fh:
                if sha256(fh.read()) != key:
                    raise DriverMissing(f"{path}: not the native driver {key[:12]}")
            try:
                module = _load(path)
            except (ImportError, OSError) as e:
                import platform

                raise DriverMissing(
                    f"the native driver shipped from the study's machine does not load on "
                    f"this worker ({platform.system()} {platform.machine()}, Python "
                    f"{platform.python_version()}): {e}; install the driver here "
                    "(examples/study/driver/) or run with --driver fmpy") from None
        elif installed_sha() == key:
            path = installed_file()
            module = _load(path)
        else:
            raise DriverMissing(
                f"the native driver {key[:12]} is neither shipped to this process nor "
                f"installed here (installed: {(installed_sha() or 'none')[:12]}); "
                "--driver fmpy runs without it")
        _MODULES[key] = module
        LOADED_FROM[key] = path
        return module
