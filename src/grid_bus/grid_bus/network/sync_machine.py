"""Synchronous machines of the grid: subtransient model, type-0 exciter, tg governor.

* Machine: the voltage-behind-subtransient-reactance model as PST's `mac_sub.m` codes it
  ("PSLF model from John Undrill", after R. P. Schulz, "Synchronous machine modeling"; the same
  structure as Sauer & Pai, *Power System Dynamics and Stability*, 1998, sec. 6.3-6.4), without
  saturation. States delta [rad], omega [pu], E'q, psi_kd, E'd, psi_kq [pu, machine base].
  x"d = x"q, so the machine is a constant Norton admittance 1/(r_a + j x"d) behind the
  subtransient flux psi" (PST `red_ybus.m`).
* The classical model (a constant voltage E' behind x'_d and the swing equation; PSS/E GENCLS,
  PST `mac_em`) is this model with x_d = x'_d = x"_d = x_q = x'_q = x"_q = x'_d, x_l = 0 and no
  exciter (`classical_machine`): then mac_pot gives p6 = p7 = p10 = p11 = p12 = p15 = 0, so
  dE'q/dt = (E_fd0 - E'q) / T'd0 = 0 and dE'd/dt = -E'd / T'q0 with E'd = 0 from the start (the q
  axis is put on E'): psi" = E' is constant and the time constants do not act.
* Exciter: PST `smpexc.m` (exc_con type 0): input filter T_R, lead-lag T_C/T_B, gain K_A with
  time constant T_A and a non-windup limit on E_fd.
* Governor: PST `tg.m`: droop 1/R, limit T_max, servo T_s, governor T_c with transient gain
  T_3, reheat T_4/T_5.
All quantities per unit on the machine's own MVA base unless named `_sys` (the case's system
base S_sys, grid_bus.per_unit); mac_pot coefficients as in `mac_sub.m` flag 0. The rotor angle
moves at d(delta)/dt = w_b (omega - 1) with w_b = 2 pi f_b of the case's system frequency (PST
basrad), a parameter of the machine arrays (row W_B of MachineArrays.packed).
"""
from dataclasses import dataclass

import numpy as np

from grid_bus.jit import jit
from grid_bus.kernel_rows import pack
from grid_bus.per_unit import NOMINAL
from grid_bus.schema import ConfigError, param

W_BASE = NOMINAL.w_base_rad_s   #: electrical base speed of a 60 Hz case [rad/s] (PST basrad); a case's own: MachineArrays.w_b

#: state rows of a machine: rotor (6), exciter (3), governor (3)
DELTA, OMEGA, EQP, PSIKD, EDP, PSIKQ, V_TR, V_AS, EFD, TG1, TG2, TG3 = range(12)
N_STATES = 12
STATE_NAMES = ("delta_rad", "omega_pu", "eq_tr_pu", "psi_kd_pu", "ed_tr_pu", "psi_kq_pu",
               "v_tr_pu", "v_as_pu", "efd_pu", "tg1_pu", "tg2_pu", "tg3_pu")

#: the parameters the compiled kernels take, in the order of their rows of MachineArrays.packed
#: (float (len(MACHINE_PARAMETERS), m), grid_bus.kernel_rows): mac_pot(6..15), r_a, mac_pot(1) =
#: S_sys / S_machine, the Norton admittance on the system base, the rotor's inverse time constants
#: and 1/2H, D; 0/1 masks of the exciter, governor, transducer and lead-lag each machine has; the
#: exciter's and governor's gains, limits and inverse time constants; w_b [rad/s]
MACHINE_PARAMETERS = ("p6", "p7", "p8", "p9", "p10", "p11", "p12", "p13", "p14", "p15", "ra", "scale", "y_re",
                      "y_im", "inv_td0p", "inv_td0pp", "inv_tq0p", "inv_tq0pp", "inv_2h", "d", "m_exc", "m_gov",
                      "m_tr", "m_tb", "inv_tr", "inv_tb", "inv_ta", "ka", "lead", "efd_max", "efd_min", "r_inv",
                      "tmax", "wf", "g1", "g3", "inv_ts", "inv_tcg", "inv_t5", "w_b")
(P6, P7, P8, P9, P10, P11, P12, P13, P14, P15, RA, SCALE, Y_RE, Y_IM, INV_TD0P, INV_TD0PP, INV_TQ0P, INV_TQ0PP,
 INV_2H, D, M_EXC, M_GOV, M_TR, M_TB, INV_TR, INV_TB, INV_TA, KA, LEAD, EFD_MAX, EFD_MIN, R_INV, TMAX, WF, G1,
 G3, INV_TS, INV_TCG, INV_T5, W_B) = range(len(MACHINE_PARAMETERS))
#: the set points of MachineReferences.packed, in row order
REFERENCES = ("v_ref", "p_ref", "efd0")
V_REF, P_REF, EFD0 = range(len(REFERENCES))


@dataclass(frozen=True)
class ExciterData:
    """Simple exciter, PST smpexc (exc_con type 0)."""
    ka: float = param("pu", "gain K_A", (0.0, 1000.0))
    ta_s: float = param("s", "time constant T_A", (0.0, 10.0), open_low=True)
    efd_max_pu: float = param("pu", "field voltage upper limit", (-100.0, 100.0))
    efd_min_pu: float = param("pu", "field voltage lower limit", (-100.0, 100.0))
    tr_s: float = param("s", "voltage transducer time constant T_R (0 = none)", (0.0, 10.0), default=0.0)
    tb_s: float = param("s", "lead-lag denominator T_B (0 = none)", (0.0, 100.0), default=0.0)
    tc_s: float = param("s", "lead-lag numerator T_C", (0.0, 100.0), default=0.0)


@dataclass(frozen=True)
class GovernorData:
    """Turbine-governor, PST tg (tg_con type 1), machine base."""
    r_inv_pu: float = param("pu", "steady-state gain 1/R", (0.0, 1000.0))
    tmax_pu: float = param("pu", "maximum power order T_max", (0.0, 10.0), open_low=True)
    ts_s: float = param("s", "servo time constant T_s", (0.0, 100.0), open_low=True)
    tc_s: float = param("s", "governor time constant T_c", (0.0, 100.0), open_low=True)
    t5_s: float = param("s", "reheater time constant T_5", (0.0, 100.0), open_low=True)
    t3_s: float = param("s", "transient gain time constant T_3", (0.0, 100.0), default=0.0)
    t4_s: float = param("s", "HP section time constant T_4", (0.0, 100.0), default=0.0)
    speed_set_pu: float = param("pu", "speed set point w_f", (0.9, 1.1), default=1.0)


@dataclass(frozen=True)
class MachineData:
    """A synchronous machine (PST mac_con columns 3-17), pu on its own MVA base."""
    name: str = param("", "machine name")
    bus: str = param("", "terminal bus id")
    mva: float = param("MVA", "machine base", (1.0, 5000.0))
    xl_pu: float = param("pu", "leakage reactance x_l", (0.0, 1.0))
    ra_pu: float = param("pu", "armature resistance r_a", (0.0, 0.1))
    xd_pu: float = param("pu", "d-axis synchronous reactance x_d", (0.0, 5.0), open_low=True)
    xd_tr_pu: float = param("pu", "d-axis transient reactance x'_d", (0.0, 2.0), open_low=True)
    xd_st_pu: float = param("pu", "d-axis subtransient reactance x\"_d", (0.0, 1.0), open_low=True)
    td0_tr_s: float = param("s", "d-axis transient open-circuit time constant T'_d0", (0.0, 100.0), open_low=True)
    td0_st_s: float = param("s", "d-axis subtransient open-circuit time constant T\"_d0", (0.0, 10.0), open_low=True)
    xq_pu: float = param("pu", "q-axis synchronous reactance x_q", (0.0, 5.0), open_low=True)
    xq_tr_pu: float = param("pu", "q-axis transient reactance x'_q", (0.0, 5.0), open_low=True)
    xq_st_pu: float = param("pu", "q-axis subtransient reactance x\"_q (must equal x\"_d)", (0.0, 1.0), open_low=True)
    tq0_tr_s: float = param("s", "q-axis transient open-circuit time constant T'_q0", (0.0, 100.0), open_low=True)
    tq0_st_s: float = param("s", "q-axis subtransient open-circuit time constant T\"_q0", (0.0, 10.0), open_low=True)
    h_s: float = param("s", "inertia constant H", (0.0, 100.0), open_low=True)
    d_pu: float = param("pu", "damping torque coefficient D (PST d_o)", (0.0, 100.0), default=0.0)
    exciter: ExciterData | None = param(doc="type-0 exciter (none = constant field voltage)", default=None)
    governor: GovernorData | None = param(doc="tg governor (none = constant mechanical power)", default=None)

    def validate(self):
        if abs(self.xd_st_pu - self.xq_st_pu) > 1e-12:
            raise ConfigError(f"machine {self.name!r}: xq_st_pu = {self.xq_st_pu} must equal xd_st_pu = "
                              f"{self.xd_st_pu} (the subtransient model is a constant Norton admittance)")
        if not (self.xl_pu < self.xd_st_pu <= self.xd_tr_pu <= self.xd_pu):
            raise ConfigError(f"machine {self.name!r}: needs xl_pu < xd_st_pu <= xd_tr_pu <= xd_pu")
        if not (self.xl_pu < self.xq_st_pu <= self.xq_tr_pu <= self.xq_pu):
            raise ConfigError(f"machine {self.name!r}: needs xl_pu < xq_st_pu <= xq_tr_pu <= xq_pu")
        if self.classical and self.exciter is not None:
            raise ConfigError(f"machine {self.name!r}: a classical machine (all reactances x'_d, x_l = 0) holds its "
                              "E' constant: an exciter cannot act on it; remove the exciter or give subtransient data")

    @property
    def classical(self) -> bool:
        """Whether this is the classical model (module docstring): every reactance x'_d, x_l = 0."""
        x = self.xd_tr_pu
        return self.xl_pu == 0.0 and all(v == x for v in (self.xd_pu, self.xd_st_pu, self.xq_pu, self.xq_tr_pu,
                                                           self.xq_st_pu))

    @property
    def model(self) -> str:
        return "classical" if self.classical else "subtransient"


def classical_machine(name: str, bus: str, mva: float, h_s: float, xd_tr_pu: float, ra_pu: float = 0.0,
                      d_pu: float = 0.0) -> dict:
    """MachineData fields of a classical machine (module docstring): E' behind x'_d [pu on mva],
    inertia H [s], damping D; the four time constants are written 1 s (they do not act)."""
    x = float(xd_tr_pu)
    return {"name": name, "bus": bus, "mva": float(mva), "xl_pu": 0.0, "ra_pu": float(ra_pu), "xd_pu": x,
            "xd_tr_pu": x, "xd_st_pu": x, "td0_tr_s": 1.0, "td0_st_s": 1.0, "xq_pu": x, "xq_tr_pu": x, "xq_st_pu": x,
            "tq0_tr_s": 1.0, "tq0_st_s": 1.0, "h_s": float(h_s), "d_pu": float(d_pu)}


class MachineArrays:
    """Parameters of m machines as arrays, with PST's mac_pot coefficients computed once.

    system : grid_bus.per_unit.SystemBase  the case's system base S_sys [MVA] (mac_pot(1) =
             S_sys / S_machine) and frequency (w_b = 2 pi f_b of the swing equation [rad/s])
    """

    def __init__(self, machines, system=NOMINAL):
        a = lambda f: np.array([f(m) for m in machines], dtype=float)
        self.names = [m.name for m in machines]
        self.buses = [m.bus for m in machines]
        self.n = len(machines)
        self.system = system
        self.mva = a(lambda m: m.mva)
        self.scale = system.base_mva / self.mva                  # mac_pot(1) = basmva / mac_base
        self.w_b = np.full(self.n, system.w_base_rad_s)          # PST basrad [rad/s]
        self.xl, self.ra = a(lambda m: m.xl_pu), a(lambda m: m.ra_pu)
        self.xd, self.xdp, self.xdpp = a(lambda m: m.xd_pu), a(lambda m: m.xd_tr_pu), a(lambda m: m.xd_st_pu)
        self.xq, self.xqp, self.xqpp = a(lambda m: m.xq_pu), a(lambda m: m.xq_tr_pu), a(lambda m: m.xq_st_pu)
        self.td0p, self.td0pp = a(lambda m: m.td0_tr_s), a(lambda m: m.td0_st_s)
        self.tq0p, self.tq0pp = a(lambda m: m.tq0_tr_s), a(lambda m: m.tq0_st_s)
        self.h, self.d = a(lambda m: m.h_s), a(lambda m: m.d_pu)
        # mac_pot(8..15) of mac_sub.m
        self.p8 = self.xdp - self.xl
        self.p9 = (self.xdpp - self.xl) / self.p8
        self.p7 = (self.xd - self.xdp) * self.p9
        self.p10 = (self.xdp - self.xdpp) / self.p8
        self.p6 = (self.xd - self.xdp) / self.p8 * self.p10
        self.p13 = self.xqp - self.xl
        self.p14 = (self.xqpp - self.xl) / self.p13
        self.p12 = (self.xq - self.xqp) * self.p14
        self.p15 = (self.xqp - self.xqpp) / self.p13
        self.p11 = (self.xq - self.xqp) / self.p13 * self.p15
        self.y_sys = 1.0 / ((self.ra + 1j * self.xdpp) * self.scale)   # Norton admittance, system base
        ex = [m.exciter for m in machines]
        self.has_exc = np.array([e is not None for e in ex], dtype=bool)
        g = lambda e, f, d: f(e) if e is not None else d
        self.tr = np.array([g(e, lambda e: e.tr_s, 0.0) for e in ex])
        self.ka = np.array([g(e, lambda e: e.ka, 0.0) for e in ex])
        self.ta = np.array([g(e, lambda e: e.ta_s, 1.0) for e in ex])
        self.tb = np.array([g(e, lambda e: e.tb_s, 0.0) for e in ex])
        self.tc = np.array([g(e, lambda e: e.tc_s, 0.0) for e in ex])
        self.efd_max = np.array([g(e, lambda e: e.efd_max_pu, np.inf) for e in ex])
        self.efd_min = np.array([g(e, lambda e: e.efd_min_pu, -np.inf) for e in ex])
        self.lead = np.where(self.tb > 0, self.tc / np.where(self.tb > 0, self.tb, 1.0), 1.0)  # exc_pot(5)
        gv = [m.governor for m in machines]
        self.has_gov = np.array([v is not None for v in gv], dtype=bool)
        self.r_inv = np.array([g(v, lambda v: v.r_inv_pu, 0.0) for v in gv])
        self.tmax = np.array([g(v, lambda v: v.tmax_pu, np.inf) for v in gv])
        self.ts = np.array([g(v, lambda v: v.ts_s, 1.0) for v in gv])
        self.tcg = np.array([g(v, lambda v: v.tc_s, 1.0) for v in gv])
        self.t3 = np.array([g(v, lambda v: v.t3_s, 0.0) for v in gv])
        self.t4 = np.array([g(v, lambda v: v.t4_s, 0.0) for v in gv])
        self.t5 = np.array([g(v, lambda v: v.t5_s, 1.0) for v in gv])
        self.wf = np.array([g(v, lambda v: v.speed_set_pu, 1.0) for v in gv])
        self.g1 = self.t3 / self.tcg        # tg_pot(1)
        self.g3 = self.t4 / self.t5         # tg_pot(3)
        # the kernels' parameters by name, with inverse time constants and 0/1 masks of the parts each machine has
        self.packed = pack(MACHINE_PARAMETERS, dict(
            p6=self.p6, p7=self.p7, p8=self.p8, p9=self.p9, p10=self.p10, p11=self.p11, p12=self.p12, p13=self.p13,
            p14=self.p14, p15=self.p15, ra=self.ra, scale=self.scale, y_re=self.y_sys.real, y_im=self.y_sys.imag,
            inv_td0p=1.0 / self.td0p, inv_td0pp=1.0 / self.td0pp, inv_tq0p=1.0 / self.tq0p,
            inv_tq0pp=1.0 / self.tq0pp, inv_2h=1.0 / (2.0 * self.h), d=self.d,
            m_exc=self.has_exc, m_gov=self.has_gov, m_tr=self.has_exc & (self.tr > 0),
            m_tb=self.has_exc & (self.tb > 0),
            inv_tr=1.0 / np.where(self.tr > 0, self.tr, 1.0), inv_tb=1.0 / np.where(self.tb > 0, self.tb, 1.0),
            inv_ta=1.0 / self.ta, ka=self.ka, lead=self.lead, efd_max=self.efd_max, efd_min=self.efd_min,
            r_inv=self.r_inv, tmax=self.tmax, wf=self.wf, g1=self.g1, g3=self.g3, inv_ts=1.0 / self.ts,
            inv_tcg=1.0 / self.tcg, inv_t5=1.0 / self.t5, w_b=self.w_b), self.n)


@dataclass
class MachineReferences:
    """Set points fixed at initialisation: exciter V_ref, governor P_ref, and the held E_fd and
    P_m of machines without exciter or governor [pu, machine base]."""
    v_ref: np.ndarray
    p_ref: np.ndarray
    efd0: np.ndarray

    @property
    def packed(self):
        """Rows REFERENCES as one float array (3, m), for the kernels."""
        return pack(REFERENCES, dict(v_ref=self.v_ref, p_ref=self.p_ref, efd0=self.efd0), len(self.v_ref))


@jit
def flux_behind_subtransient(x, j, pk, rot):
    """psi" of machine j in the network frame, rot (psi"_d + j psi"_q) at rot = e^{j delta}, with
    psi"_d = p9 E'q + p10 psi_kd, psi"_q = p14 E'd + p15 psi_kq (mac_sub flag 1) [pu]."""
    return rot * complex(pk[P9, j] * x[EQP, j] + pk[P10, j] * x[PSIKD, j],
                         pk[P14, j] * x[EDP, j] + pk[P15, j] * x[PSIKQ, j])


@jit
def norton_currents(x, pk):
    """Norton source current psi" / ((r_a + j x"d) mac_pot1) of every machine, system base
    [pu] (complex (m,))."""
    out = np.empty(x.shape[1], dtype=np.complex128)
    for j in range(x.shape[1]):
        out[j] = flux_behind_subtransient(x, j, pk, np.exp(1j * x[DELTA, j])) * complex(pk[Y_RE, j], pk[Y_IM, j])
    return out


def norton_current(x, p: MachineArrays):
    """norton_currents for states x (12, m) of machines p."""
    return norton_currents(np.ascontiguousarray(x, dtype=float), p.packed)


@jit
def mechanical_power(x, j, pk, refs):
    """P_m of machine j: tg3 + (T4/T5)(tg2 + (T3/Tc) tg1) (tg.m), or the held value [pu, machine base]."""
    m_gov = pk[M_GOV, j]
    return (x[TG3, j] + pk[G3, j] * (x[TG2, j] + pk[G1, j] * x[TG1, j])) * m_gov + refs[P_REF, j] * (1.0 - m_gov)


@jit
def field_voltage(x, j, pk, refs):
    """E_fd in force on machine j: the exciter state clamped to its limits (smpexc), or the held value."""
    m_exc = pk[M_EXC, j]
    return min(max(x[EFD, j], pk[EFD_MIN, j]), pk[EFD_MAX, j]) * m_exc + refs[EFD0, j] * (1.0 - m_exc)


@jit
def stator_current(psi, v, pk, j):
    """I = (psi" - V) / ((r_a + j x"d) mac_pot1), the current machine j delivers at flux psi" and
    terminal voltage v, network frame (red_ybus's Norton admittance) [pu, system base]."""
    return (psi - v) * complex(pk[Y_RE, j], pk[Y_IM, j])


@jit
def park_current(cur, rot, scale):
    """i_d + j i_q = I j conj(e^(j delta)) mac_pot1, the stator current I in the rotor frame at
    rotation rot = e^(j delta) (PST rot) [pu, machine base]."""
    return cur * (1j * np.conj(rot)) * scale


@jit
def air_gap_torque(s_e, c, pk, j):
    """T_e = P_e mac_pot1 + r_a |i|^2 of machine j, output s_e [system base] plus armature loss at
    Park-frame current c (mac_sub flag 2) [pu, machine base]."""
    return s_e.real * pk[SCALE, j] + pk[RA, j] * (c.real * c.real + c.imag * c.imag)


@jit
def rotor_rates(x, j, c, te, efd, pm, pk, dx):
    """dx rows DELTA ... PSIKQ of machine j (mac_sub flag 2, no saturation): the four flux
    equations at Park-frame current c and field voltage efd [pu/s], and the swing
    d(delta)/dt = w_b (omega - 1) [rad/s], 2H d(omega)/dt = P_m - T_e - D (omega - 1) [pu/s]."""
    curdg, curqg = c.real, c.imag
    eqp, psikd, edp, psikq = x[EQP, j], x[PSIKD, j], x[EDP, j], x[PSIKQ, j]
    dx[EQP] = (efd - eqp - pk[P6, j] * (eqp - psikd) - pk[P7, j] * curdg) * pk[INV_TD0P, j]
    dx[PSIKD] = (eqp - psikd - pk[P8, j] * curdg) * pk[INV_TD0PP, j]
    dx[EDP] = (-edp - pk[P11, j] * (edp - psikq) - pk[P12, j] * curqg) * pk[INV_TQ0P, j]
    dx[PSIKQ] = (edp - psikq - pk[P13, j] * curqg) * pk[INV_TQ0PP, j]
    dw = x[OMEGA, j] - 1.0
    dx[DELTA] = pk[W_B, j] * dw
    dx[OMEGA] = (pm - te - pk[D, j] * dw) * pk[INV_2H, j]


@jit
def exciter_rates(x, j, vt, pk, refs, dx):
    """dx rows V_TR, V_AS, EFD of machine j at terminal voltage magnitude vt (smpexc flag 2):
    transducer T_R, lead-lag T_C/T_B, gain K_A over T_A with non-windup E_fd limits [pu/s]; rows
    of the parts a machine lacks stay 0 (masks M_TR, M_TB, M_EXC)."""
    m_tr, m_tb = pk[M_TR, j], pk[M_TB, j]
    v_tr = x[V_TR, j] * m_tr + vt * (1.0 - m_tr)
    dx[V_TR] = (vt - x[V_TR, j]) * pk[INV_TR, j] * m_tr
    err = refs[V_REF, j] - v_tr
    dx[V_AS] = (err - x[V_AS, j]) * pk[INV_TB, j] * m_tb
    v_a = err + m_tb * (1.0 - pk[LEAD, j]) * (x[V_AS, j] - err)
    defd = (pk[KA, j] * v_a - x[EFD, j]) * pk[INV_TA, j]
    held = (x[EFD, j] >= pk[EFD_MAX, j] and defd > 0) or (x[EFD, j] <= pk[EFD_MIN, j] and defd < 0)
    dx[EFD] = 0.0 if held else defd * pk[M_EXC, j]


@jit
def governor_rates(x, j, pk, refs, dx):
    """dx rows TG1, TG2, TG3 of machine j (tg flag 2): servo T_s on the droop demand
    P_ref + (w_f - omega)/R limited to [0, T_max], governor T_c with transient gain T_3, reheat
    T_4/T_5 [pu/s, machine base]; 0 without a governor (mask M_GOV)."""
    tg1, tg2, tg3 = x[TG1, j], x[TG2, j], x[TG3, j]
    g1, g3, m_gov = pk[G1, j], pk[G3, j], pk[M_GOV, j]
    demand = min(max(refs[P_REF, j] + (pk[WF, j] - x[OMEGA, j]) * pk[R_INV, j], 0.0), pk[TMAX, j])
    dx[TG1] = (demand - tg1) * pk[INV_TS, j] * m_gov
    dx[TG2] = ((1.0 - g1) * tg1 - tg2) * pk[INV_TCG, j] * m_gov
    dx[TG3] = ((tg2 + g1 * tg1) * (1.0 - g3) - tg3) * pk[INV_T5, j] * m_gov


@jit
def machine_rates(x, j, v, pk, refs, dx):
    """dx/dt of machine j into dx (12,), its states in column j of x, at terminal voltage v
    (complex, network frame): rotor_rates, exciter_rates, governor_rates; returns
    s_e = P_e + jQ_e [pu, system base]."""
    rot = np.exp(1j * x[DELTA, j])                  # e^(j delta): rotor frame to network frame
    cur = stator_current(flux_behind_subtransient(x, j, pk, rot), v, pk, j)
    c = park_current(cur, rot, pk[SCALE, j])
    s_e = v * np.conj(cur)
    rotor_rates(x, j, c, air_gap_torque(s_e, c, pk, j), field_voltage(x, j, pk, refs),
                mechanical_power(x, j, pk, refs), pk, dx)
    exciter_rates(x, j, abs(v), pk, refs, dx)
    governor_rates(x, j, pk, refs, dx)
    return s_e


@jit
def rates_and_power(x, v, pk, refs, dx, s_e):
    """machine_rates of every machine: dx (12, m) and s_e (m,) filled."""
    dj = np.empty(N_STATES)
    for j in range(x.shape[1]):
        s_e[j] = machine_rates(x, j, v[j], pk, refs, dj)
        dx[:, j] = dj


#: rows of `output_columns`, the Machines message fields (docs/architecture.md section 4), written as the OUT_ rows
OUTPUT_FIELDS = ("angle_rad", "speed_pu", "p_mw", "q_mvar", "efd_pu", "pm_pu")
OUT_ANGLE_RAD, OUT_SPEED_PU, OUT_P_MW, OUT_Q_MVAR, OUT_EFD_PU, OUT_PM_PU = range(len(OUTPUT_FIELDS))


@jit
def output_columns(x, v, pk, refs, system_mva, out):
    """OUTPUT_FIELDS rows of out (6, m): rotor angle [rad], speed [pu], electrical P, Q [MW,
    Mvar], E_fd and P_m [pu, machine base], at terminal voltages v."""
    dj = np.empty(N_STATES)
    for j in range(x.shape[1]):
        s_e = machine_rates(x, j, v[j], pk, refs, dj)
        out[OUT_ANGLE_RAD, j], out[OUT_SPEED_PU, j] = x[DELTA, j], x[OMEGA, j]
        out[OUT_P_MW, j], out[OUT_Q_MVAR, j] = s_e.real * system_mva, s_e.imag * system_mva
        out[OUT_EFD_PU, j], out[OUT_PM_PU, j] = field_voltage(x, j, pk, refs), mechanical_power(x, j, pk, refs)


def derivatives(x, v, p: MachineArrays, refs: MachineReferences):
    """dx/dt (12, m) at terminal voltages v (complex (m,), pu, network frame): machine_rates of
    every machine. Returns (dx, s_e) with s_e = P_e + jQ_e [pu, system base]."""
    dx = np.empty((N_STATES, p.n))
    s_e = np.empty(p.n, dtype=complex)
    rates_and_power(np.ascontiguousarray(x, dtype=float), np.asarray(v, dtype=complex), p.packed, refs.packed,
                    dx, s_e)
    return dx, s_e


def initial_state(v, s_gen_sys, p: MachineArrays):
    """Steady state from the power-flow solution (mac_sub, smpexc, tg flag 0).

    v : complex (m,) terminal voltages; s_gen_sys : complex (m,) generation P + jQ [pu, system
    base]. Returns (x0 (12, m), MachineReferences). Raises ValueError naming a machine whose
    mechanical power is outside its governor's range [0, T_max].
    """
    x = np.zeros((N_STATES, p.n))
    curr = np.conj(s_gen_sys / v) * p.scale                      # generator current, machine base, network frame
    ei = v + (p.ra + 1j * p.xq) * curr                          # E_Q behind r_a + j x_q locates the q axis
    delta = np.angle(ei)
    rot = 1j * np.exp(-1j * delta)
    c = curr * rot
    curdg, curqg = c.real, c.imag
    vp = v * rot
    ed, eq = vp.real, vp.imag
    pmech = s_gen_sys.real * p.scale + p.ra * np.abs(c) ** 2
    eqra = eq + p.ra * curqg
    x[PSIKD] = eqra + p.xl * curdg
    x[EQP] = eqra + p.xdp * curdg
    edra = -ed - p.ra * curdg
    x[PSIKQ] = edra + p.xl * curqg
    x[EDP] = edra + p.xqp * curqg
    x[DELTA], x[OMEGA] = delta, 1.0
    efd0 = x[EQP] + p.p6 * (x[EQP] - x[PSIKD]) + p.p7 * curdg   # vex = fldcur without saturation
    vt = np.abs(v)
    v_a = efd0 / np.where(p.has_exc, p.ka, 1.0)
    x[EFD] = np.where(p.has_exc, efd0, 0.0)
    x[V_TR] = np.where(p.has_exc & (p.tr > 0), vt, 0.0)
    x[V_AS] = np.where(p.has_exc & (p.tb > 0), v_a, 0.0)
    v_ref = vt + v_a
    bad = np.flatnonzero(p.has_gov & ((pmech < 0) | (pmech > p.tmax)))
    if bad.size:
        k = bad[0]
        raise ValueError(f"machine {p.names[k]!r}: initial mechanical power {pmech[k]:.4f} pu is outside its "
                         f"governor range [0, {p.tmax[k]:g}] pu (machine base)")
    x[TG1] = np.where(p.has_gov, pmech, 0.0)
    x[TG2] = np.where(p.has_gov, (1.0 - p.g1) * pmech, 0.0)
    x[TG3] = np.where(p.has_gov, (1.0 - p.g3) * pmech, 0.0)
    return x, MachineReferences(v_ref, pmech, efd0)
