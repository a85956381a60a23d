"""Loads in the dynamic network: shares of constant impedance, current and power, converted at
the initial point as PST's `nc_load.m` does.

At the initial voltage V0 a load draws S0 = P + jQ. The constant-impedance share becomes a shunt
admittance conj(S_z) / |V0|^2; the constant-current share draws a current of fixed magnitude
|S_i| / |V0| at a fixed angle to its voltage, I = conj(S_i) / |V0| x V / |V|; the constant-power
share draws I = conj(S_p / V). Below V_LOW the current and power shares turn into constant
impedance (continuous at V_LOW), so a fault at a load bus stays solvable. pu on the system base.
"""
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from grid_bus.jit import jit

V_LOW = 0.5   #: [pu] below this, constant-current and constant-power shares act as impedances


@jit
def load_current(v, c, s):
    """Current drawn by one load at bus voltage v [pu]: c V/|V| + s / conj(V), with
    c = conj(S_i)/|V0| (constant current) and s = conj(S_p) (constant power); below V_LOW the
    admittance it has at V_LOW, (c / V_LOW + s / V_LOW^2) V (continuous there)."""
    mag = abs(v)
    if mag < V_LOW:
        return (c / V_LOW + s / V_LOW**2) * v
    return c * v / mag + s / np.conj(v)


@jit
def load_currents(v, c, s):
    """load_current of every load (complex (l,))."""
    out = np.empty(v.size, dtype=np.complex128)
    for k in range(v.size):
        out[k] = load_current(v[k], c[k], s[k])
    return out


@dataclass
class NonlinearLoads:
    bus: np.ndarray       # (l,) bus index
    s_i: np.ndarray       # (l,) constant-current share of S at V0 [pu]
    s_p: np.ndarray       # (l,) constant-power share [pu]
    v0: np.ndarray        # (l,) |V0| [pu]

    @property
    def empty(self):
        return self.bus.size == 0

    @cached_property
    def c(self):
        """conj(S_i) / |V0|: the constant-current coefficient of `load_current` [pu]."""
        return np.conj(self.s_i) / self.v0

    @cached_property
    def s(self):
        """conj(S_p): the constant-power coefficient of `load_current` [pu]."""
        return np.conj(self.s_p)

    def current(self, v):
        """Current drawn by the loads (complex (l,)) at their bus voltages v (complex (l,)) [pu]."""
        return load_currents(np.asarray(v, dtype=complex), self.c, self.s)

    def current_and_derivatives(self, v):
        """(I, dI/dV, dI/dconj(V)) at the load buses (Wirtinger derivatives, complex (l,) each).

        Constant current: I = c V/|V|: dI/dV = c/(2|V|), dI/dV* = -c V^2/(2|V|^3).
        Constant power: I = s / conj(V): dI/dV = 0, dI/dV* = -s / conj(V)^2.
        Below V_LOW both act as the admittance they have at V_LOW.
        """
        v = np.asarray(v, dtype=complex)
        c, s = self.c, self.s
        mag = np.abs(v)
        low = mag < V_LOW
        safe = np.where(low, 1.0, mag)
        vs = np.where(low, 1.0, v)
        a_hi = c / (2.0 * safe)
        b_hi = -c * vs**2 / (2.0 * safe**3) - s / np.conj(vs) ** 2
        y_low = c / V_LOW + s / V_LOW**2
        return self.current(v), np.where(low, y_low, a_hi), np.where(low, 0.0, b_hi)


def convert_loads(case, v0_bus):
    """Split the case's loads at the initial voltages: (shunt admittance per bus, NonlinearLoads)."""
    idx = case.bus_index()
    y = np.zeros(len(case.buses), dtype=complex)
    bus, s_i, s_p, v0 = [], [], [], []
    for ld in case.loads:
        k = idx[ld.bus]
        vm = abs(v0_bus[k])
        s_z = complex(ld.p_pu * ld.p_impedance_share, ld.q_pu * ld.q_impedance_share)
        si = complex(ld.p_pu * ld.p_current_share, ld.q_pu * ld.q_current_share)
        sp = complex(ld.p_pu, ld.q_pu) - s_z - si
        y[k] += np.conj(s_z) / vm**2
        if si != 0 or sp != 0:
            bus.append(k)
            s_i.append(si)
            s_p.append(sp)
            v0.append(vm)
    return y, NonlinearLoads(np.array(bus, dtype=int), np.array(s_i, dtype=complex),
                             np.array(s_p, dtype=complex), np.array(v0))
