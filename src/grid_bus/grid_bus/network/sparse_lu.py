"""Sparse LU factors of the network matrix, solved by compiled triangular sweeps.

SuperLU (scipy.sparse.linalg.splu) factorises once per topology, Pr A Pc = L U; its own
`solve` costs tens of microseconds of overhead per call, which is most of a step's network
solve. The sweeps here use the same factors (CSC arrays) directly: a forward sweep over the
unit lower triangle, a backward sweep over the upper one, skipping zeros, so a right-hand
side with a single non-zero (a unit current injection, for a driving-point impedance Z_jj)
touches only the columns it reaches.
"""
import numpy as np
import scipy.sparse.linalg as spla

from grid_bus.jit import jit


class SparseLU:
    """Factors of a square sparse complex matrix A: A^-1 B (`solve_columns`, or `lu_solve` with
    `factors` inside a kernel) and diagonal entries of A^-1 (`inverse_diagonal`)."""

    def __init__(self, a):
        lu = spla.splu(a.tocsc())
        lower, upper = lu.L.tocsc(), lu.U.tocsc()
        lower.sort_indices()
        upper.sort_indices()
        self.n = a.shape[0]
        self._l = (lower.indptr.astype(np.int64), lower.indices.astype(np.int64), lower.data.astype(complex))
        self._u = (upper.indptr.astype(np.int64), upper.indices.astype(np.int64), upper.data.astype(complex))
        self._row_of = lu.perm_r.astype(np.int64)      # (Pr b)[perm_r[i]] = b[i]
        self._col_of = lu.perm_c.astype(np.int64)      # x[i] = z[perm_c[i]], z = U^-1 L^-1 Pr b

    @property
    def factors(self):
        """(lp, li, lx, up, ui, ux, row_of, col_of): what `lu_solve` takes."""
        return (*self._l, *self._u, self._row_of, self._col_of)

    def solve_columns(self, b):
        """A^-1 B for B complex (n, k)."""
        b = np.asarray(b, dtype=complex)
        out = np.empty_like(b)
        for c in range(b.shape[1]):
            lu_solve(*self.factors, np.ascontiguousarray(b[:, c]), out[:, c])
        return out

    def inverse_diagonal(self, positions):
        """(A^-1)_jj for each j of positions (int array) [the driving-point impedances]."""
        out = np.empty(len(positions), dtype=complex)
        _inverse_diagonal(*self._l, *self._u, self._row_of, self._col_of, np.asarray(positions, dtype=np.int64), out)
        return out


@jit
def _sweeps(lp, li, lx, up, ui, ux, z):
    """z <- U^-1 L^-1 z in place (L unit lower, U upper, CSC with sorted row indices)."""
    n = z.size
    for k in range(n):                          # forward: L has its unit diagonal first in each column
        zk = z[k]
        if zk != 0:
            for p in range(lp[k], lp[k + 1]):
                if li[p] > k:
                    z[li[p]] -= lx[p] * zk
    for k in range(n - 1, -1, -1):              # backward: U has its diagonal last in each column
        if z[k] != 0:
            z[k] /= ux[up[k + 1] - 1]
            zk = z[k]
            for p in range(up[k], up[k + 1] - 1):
                z[ui[p]] -= ux[p] * zk


@jit
def lu_solve(lp, li, lx, up, ui, ux, row_of, col_of, b, x):
    """x = A^-1 b from the factors of SparseLU.factors (x may be a strided view)."""
    z = np.empty(b.size, dtype=np.complex128)
    for i in range(b.size):
        z[row_of[i]] = b[i]
    _sweeps(lp, li, lx, up, ui, ux, z)
    for i in range(b.size):
        x[i] = z[col_of[i]]


@jit
def _inverse_diagonal(lp, li, lx, up, ui, ux, row_of, col_of, positions, out):
    """(A^-1)_jj = z[col_of[j]] with z = U^-1 L^-1 e_(row_of[j]): the forward sweep starts at
    the unit entry (z is zero before it), the backward sweep stops at the entry wanted (it does
    not depend on those below)."""
    n = row_of.size
    z = np.zeros(n, dtype=np.complex128)
    for m in range(positions.size):
        j = positions[m]
        start, want = row_of[j], col_of[j]
        z[start] = 1.0
        for k in range(start, n):
            zk = z[k]
            if zk != 0:
                for p in range(lp[k], lp[k + 1]):
                    if li[p] > k:
                        z[li[p]] -= lx[p] * zk
        for k in range(n - 1, want - 1, -1):
            if z[k] != 0:
                z[k] /= ux[up[k + 1] - 1]
                zk = z[k]
                if k > want:
                    for p in range(up[k], up[k + 1] - 1):
                        z[ui[p]] -= ux[p] * zk
        out[m] = z[want]
        z[:] = 0.0
