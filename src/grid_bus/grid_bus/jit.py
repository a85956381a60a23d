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
digest of the kernels' sources (kernel_sources: every module of KERNEL_PACKAGES that imports this
one, and every module of those packages they import, transitively): an edit of any of them
starts a fresh cache (a full compile, about 20 s), an edit elsewhere (the nodes, the command
line, the bag code) does not, and directories of other digests not used for an hour are removed.
"""
import ast
import hashlib
import importlib.util
import os
import pathlib
import re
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


def _imported(tree: ast.Module, module: str, is_package: bool) -> set:
    """Names of the modules an import statement of `tree` (the source of `module`) may load: each
    `import A.B`, each `from A import B` as both A and A.B, relative ones resolved."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = module if is_package else module.rpartition(".")[0]
            for _ in range(node.level - 1):
                base = base.rpartition(".")[0]
            mod = ".".join(filter(None, [base if node.level else "", node.module or ""]))
            names.add(mod)
            names.update(f"{mod}.{a.name}" for a in node.names)
    return names


def kernel_sources(packages=KERNEL_PACKAGES) -> dict:
    """{module name: its file} of the modules kernels are compiled from: those of `packages`
    that import this module, and the modules of `packages` they import, transitively."""
    files = {}
    for root in filter(None, map(_package_dir, packages)):
        for f in root.rglob("*.py"):
            parts = f.relative_to(root.parent).with_suffix("").parts
            files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    texts = {m: f.read_text() for m, f in files.items()}
    todo = [m for m, text in texts.items() if m != __name__ and re.search(r"from grid_bus\.jit import|"
                                                                           r"from grid_bus import jit", text)]
    found = {}
    while todo:
        m = todo.pop()
        if m in found:
            continue
        found[m] = files[m]
        tree = ast.parse(texts[m], filename=str(files[m]))
        todo += [n for n in _imported(tree, m, files[m].name == "__init__.py") if n in files and n not in found]
    return found


def source_digest(packages=KERNEL_PACKAGES) -> str:
    """SHA-256 (16 hex digits) over the name and text of every kernel source (kernel_sources) and
    of this module."""
    h = hashlib.sha256()
    sources = dict(kernel_sources(packages), **{__name__: pathlib.Path(__file__)})
    for name in sorted(sources):
        h.update(name.encode() + b"\0" + sources[name].read_bytes() + b"\0")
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


def inline_jit(fn):
    """`jit`, and inlined (numba IR inlining) into every kernel that calls it: for a function
    called per device in an inner loop, where a call blocks the compiler's optimisation of the
    loop (device_rates over 1,000 devices: 9.9 us a stage as a call, 4.8 us inlined, the same
    results to the bit)."""
    return numba.njit(inline="always", **OPTIONS)(fn)
