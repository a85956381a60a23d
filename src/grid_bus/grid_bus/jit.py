"""Compiled hot paths: numba's `njit` with the project's options, stated once.

The per-step kernels (device RK4, machine RK4, network updates) are plain numpy-style loops
compiled by numba. Options: `cache=True` (compiled code is kept in __pycache__, so only the
first process on a machine pays the compile time), `nogil=True` (a node's executor thread is not
blocked), `error_model="numpy"` (a division by zero gives inf/nan as numpy does, which the
simulator's finite-state check reports, instead of raising inside a kernel).

`jit(f)` also compiles an existing elementwise model function (written with numpy operators,
so the same source serves arrays from Python and scalars inside a kernel): the equation stays
in one place, its module, and a kernel calls the compiled version of it.

Stale kernels: numba checks a cached kernel against its own source file only, so a kernel of
wind_generator.py cached before an edit of drive_train.py (whose function it calls, compiled
into it) would run the old physics. The cache therefore lives in a directory named after a
digest of every source file of the packages that hold kernels or the functions they call
(KERNEL_PACKAGES): any edit of them starts a fresh cache (a full compile, about 20 s), and
directories of other digests not used for an hour are removed.
"""
import hashlib
import importlib.util
import os
import pathlib
import shutil
import time

import numba

OPTIONS = dict(cache=True, nogil=True, error_model="numpy")
#: packages whose sources kernels are compiled from (kernels call across their modules)
KERNEL_PACKAGES = ("grid_bus", "wind_emulator")
#: a cache directory of another digest is removed once unused for this long [s]
STALE_CACHE_S = 3600.0


def _package_dir(name: str) -> pathlib.Path | None:
    """Where package `name` is, without importing it (None when it is not installed: the grid
    package also runs without the device package)."""
    if name == __package__:
        return pathlib.Path(__file__).resolve().parent
    spec = importlib.util.find_spec(name)
    return pathlib.Path(spec.submodule_search_locations[0]).resolve() if spec else None


def source_digest(packages=KERNEL_PACKAGES) -> str:
    """SHA-256 (16 hex digits) over the path and text of every .py file of `packages`."""
    h = hashlib.sha256()
    for root in filter(None, map(_package_dir, packages)):
        for f in sorted(root.rglob("*.py")):
            h.update(f.relative_to(root.parent).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def cache_dir(digest: str) -> pathlib.Path:
    """Where kernels compiled from sources of `digest` are kept: under NUMBA_CACHE_DIR if set,
    else this package's __pycache__ when writable, else ~/.cache/wind-emulator."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        base = pathlib.Path(os.environ["NUMBA_CACHE_DIR"])
    else:
        base = pathlib.Path(__file__).resolve().parent / "__pycache__"
        if not os.access(base if base.exists() else base.parent, os.W_OK):
            base = pathlib.Path(os.environ.get("XDG_CACHE_HOME", pathlib.Path.home() / ".cache")) / "wind-emulator"
    return base / f"numba-{digest}"


def _use_cache_dir(path: pathlib.Path):
    path.mkdir(parents=True, exist_ok=True)
    os.utime(path)                                   # in use: not stale for the next hour
    for other in path.parent.glob("numba-*"):
        if other != path and time.time() - other.stat().st_mtime > STALE_CACHE_S:
            shutil.rmtree(other, ignore_errors=True)
    numba.config.CACHE_DIR = str(path)             # read by every later njit(cache=True)


_use_cache_dir(cache_dir(source_digest()))


def jit(fn):
    """`fn` compiled with the project's options (use as a decorator, or on a model function)."""
    return numba.njit(**OPTIONS)(fn)
