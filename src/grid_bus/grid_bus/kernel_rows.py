"""Named rows of the compiled kernels' arrays: one tuple of names declares a set and its order.

A kernel takes a parameter set as one float array (len(names), n), row r holding parameter
names[r] of every element, and writes an output set into the rows of an array by the same rule.
The module declaring a tuple spells its rows as int constants, the names upper-cased
(`H1, H2, ... = range(len(DEVICE_PARAMETERS))`; outputs prefixed OUT_), because numba freezes
module globals into compiled code where a lookup by name would cost a dict access per use; the
tests check every constant against its tuple. A parameter set is packed by name with `pack`,
which refuses values that lack a declared name or hold an undeclared one.
"""
import numpy as np


def pack(names, values, n):
    """float (len(names), n) with row r = values[names[r]] (an array (n,) or a scalar);
    ValueError naming the declared names missing from `values` and the undeclared ones in it."""
    missing, extra = [k for k in names if k not in values], [k for k in values if k not in names]
    if missing or extra:
        raise ValueError(f"packing {len(names)} named rows: missing {missing}, not declared {extra}")
    pk = np.empty((len(names), n))
    for row, name in enumerate(names):
        pk[row] = values[name]
    return pk
