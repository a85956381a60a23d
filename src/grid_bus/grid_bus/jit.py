"""Compiled hot paths: numba's `njit` with the project's options, stated once.

The per-step kernels (device RK4, machine RK4, network updates) are plain numpy-style loops
compiled by numba. Options: `cache=True` (compiled code is kept in __pycache__, so only the
first process on a machine pays the compile time), `nogil=True` (a node's executor thread is not
blocked), `error_model="numpy"` (a division by zero gives inf/nan as numpy does, which the
simulator's finite-state check reports, instead of raising inside a kernel).

`jit(f)` also compiles an existing elementwise model function (written with numpy operators,
so the same source serves arrays from Python and scalars inside a kernel): the equation stays
in one place, its module, and a kernel calls the compiled version of it.
"""
import numba

OPTIONS = dict(cache=True, nogil=True, error_model="numpy")


def jit(fn):
    """`fn` compiled with the project's options (use as a decorator, or on a model function)."""
    return numba.njit(**OPTIONS)(fn)
