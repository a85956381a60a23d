"""Squirrel-cage induction generator, two-axis transient (third-order) model, eq. (6)-(7) of [1].

Written as PST codes it (S2 `mac_ind.m` / `mac_igen.m`, Brereton-Lewis-Young model; docs/model.md 6,
FOUND): motor convention, i = i_d + j i_q flows INTO the machine, d = real and q = imaginary
axis of the synchronously rotating network frame, E' = E'_d + j E'_q, all pu on the machine
base (S_B, V_B). The rotor's swing equation is not here: the drive train supplies the slip
s = 1 - w2 (docs/model.md 2.4). Network interface: a Norton source E'/(R_s + jX') with shunt
admittance 1/(R_s + jX') (S2 `red_ybus.m`).

References
----------
[1] Trudnowski et al., IEEE TPWRS 19(4), 2004, eq. (6a)-(6c), (7a)-(7c).
[S2] G. Rogers, Power System Toolbox, `mac_igen.m`, `mac_ind.m`, `red_ybus.m`.
"""
from dataclasses import dataclass

import numpy as np

from grid_bus.schema import param
from wind_emulator.model.per_unit import W_BASE


@dataclass(frozen=True)
class GeneratorData:
    """Equivalent-circuit data of one generator, pu on its own rating (docs/model.md 9.4)."""
    rated_mva: float = param("MVA", "rated apparent power S_B of one generator", (0.001, 20.0))
    rated_kv: float = param("kV", "rated line-to-line voltage V_B", (0.1, 40.0))
    pole_pairs: int = param("-", "pole pairs p (2 = 1800 rpm at 60 Hz, 1500 rpm at 50 Hz)", (1, 50))
    rs_pu: float = param("pu", "stator resistance R_s", (0.0, 0.2))
    xs_pu: float = param("pu", "stator leakage reactance X_s", (0.0, 1.0), open_low=True)
    xm_pu: float = param("pu", "magnetising reactance X_m", (0.1, 50.0))
    rr_pu: float = param("pu", "rotor resistance R_r", (0.0, 0.2), open_low=True)
    xr_pu: float = param("pu", "rotor leakage reactance X_r", (0.0, 1.0), open_low=True)
    rotor_inertia_kgm2: float = param("kg m^2", "generator rotor inertia on its own (high-speed) shaft", (0.0, 1e4))


def synchronous_reactance(xs, xm):
    """X = X_s + X_m, eq. (7b) [pu]."""
    return xs + xm


def transient_reactance(xs, xm, xr):
    """X' = X_s + X_m X_r / (X_m + X_r), eq. (7c) [pu]."""
    return xs + xm * xr / (xm + xr)


def open_circuit_time_constant(xm, xr, rr, w_b=W_BASE):
    """T0' = (X_r + X_m) / (w_s R_r), eq. (7a) [s], w_s = w_b [rad/s] (the system's electrical
    base speed 2 pi f_b) since R_r and X are pu."""
    return (xr + xm) / (w_b * rr)


def transient_admittance(rs, x_tr):
    """y' = 1 / (R_s + jX'), the admittance behind which E' acts [pu, machine base]."""
    return 1.0 / (rs + 1j * x_tr)


def stator_current(e, v, y_tr):
    """Stator current behind the transient impedance, eq. (6c): V - E' = (R_s + jX') i, i.e.
    i = (V - E') y' with y' = transient_admittance(R_s, X').

    e, v : complex  E', terminal voltage [pu, machine base]
    Returns the motor-convention current i = i_d + j i_q [pu] (into the machine).
    """
    return (v - e) * y_tr


def flux_derivatives(e, i, s, x, x_tr, t0_tr, w_b):
    """dE'_d/dt and dE'_q/dt, eq. (6a) as PST codes it [pu/s]:

    dE'_d/dt = -(E'_d + (X - X') i_q) / T0' + s w_b E'_q
    dE'_q/dt = -(E'_q - (X - X') i_d) / T0' - s w_b E'_d

    e, i : complex (n,) E', motor-convention current; s : (n,) slip (< 0 generating);
    w_b [rad/s] the electrical base speed 2 pi f_b ("slip speed" s w_b).
    Returned as one complex array dE'_d/dt + j dE'_q/dt.
    """
    dx = x - x_tr
    inv_t0 = 1.0 / t0_tr
    de_d = -(e.real + dx * i.imag) * inv_t0 + s * w_b * e.imag
    de_q = -(e.imag - dx * i.real) * inv_t0 - s * w_b * e.real
    return de_d + 1j * de_q


def electrical_torque(e, i):
    """Air-gap torque, generator convention: T_e = -(E'_d i_d + E'_q i_q), eq. (6b) [pu]."""
    return -(e.real * i.real + e.imag * i.imag)


def steady_state_impedance(s, rs, xs, xm, rr, xr):
    """Z(s) = R_s + jX_s + jX_m (R_r/s + jX_r) / (R_r/s + j(X_m + X_r)) [pu] (docs/model.md 6)."""
    rotor = rr / s + 1j * xr
    return rs + 1j * xs + 1j * xm * rotor / (rotor + 1j * xm)


def steady_state(v, p_shaft_pu, rs, xs, xm, rr, xr, tol=1e-13, max_iter=50):
    """Steady state at terminal voltage v delivering shaft power p_shaft_pu (docs/model.md 5 and 6).

    Newton-solves the slip s of T_e(s) (1 - s) = P_aero / S_B (the MANDATED operating-point
    rule: the shaft power balances the held aerodynamic power) with i = V / Z(s),
    E' = V - (R_s + jX') i, T_e = -Re{E' conj(i)}, as PST's `mac_igen.m` does for P.
    Vectorised over devices. Returns (s, e, i): slip [pu], E' [pu], motor current [pu].
    Raises ValueError naming the devices (indices) whose power is beyond pull-out.
    """
    v = np.asarray(v, dtype=complex)
    p = np.asarray(p_shaft_pu, dtype=float)
    x_tr = transient_reactance(xs, xm, xr)

    def shaft_power(s):
        i = v / steady_state_impedance(s, rs, xs, xm, rr, xr)
        e = v - (rs + 1j * x_tr) * i
        return electrical_torque(e, i) * (1.0 - s), e, i

    s = -np.maximum(p, 1e-3) * rr / np.maximum(np.abs(v) ** 2, 1e-6)   # linear torque-slip guess
    for _ in range(max_iter):
        f = shaft_power(s)[0] - p
        ds = 1e-7
        slope = (shaft_power(s + ds)[0] - shaft_power(s - ds)[0]) / (2 * ds)
        step = f / slope
        s = s - np.clip(step, -0.02, 0.02)
        if np.all(np.abs(step) < tol):
            break
    resid = shaft_power(s)[0] - p
    bad = np.flatnonzero((np.abs(resid) > 1e-9) | (s >= 0) & (p > 0) | (s < -0.5))
    if bad.size:
        raise ValueError(f"no steady state for devices {bad.tolist()}: shaft power "
                         f"{p[bad].tolist()} pu at |V| = {np.abs(v[bad]).tolist()} pu is beyond pull-out")
    _, e, i = shaft_power(s)
    return s, e, i


def steady_state_electrical(v, p_e_pu, rs, xs, xm, rr, xr, tol=1e-14, max_iter=60):
    """Steady state at terminal voltage v delivering the electrical power p_e_pu (one device).

    PST's `mac_igen.m` rule (docs/model.md 5 and 6: "holding the electrical P"): the slip s < 0
    of Re{V conj(i_g)} = P_e, i_g = -V / Z(s) (generator convention), by Newton from the linear
    torque-slip guess. What an imported generator of given PG at its solved voltage needs
    (wind_emulator.dyr_wind); the emulator's own operating point is `steady_state` (shaft power).
    Returns (s, e, i) as `steady_state` (E', motor current [pu, machine base]); ValueError when
    P_e is beyond what the machine can deliver at |v|.
    """
    v = complex(v)

    def delivered(s):
        i = v / steady_state_impedance(s, rs, xs, xm, rr, xr)
        return -(v * np.conj(i)).real

    s = -max(p_e_pu, 1e-3) * rr / max(abs(v) ** 2, 1e-6)
    for _ in range(max_iter):
        ds = 1e-7
        slope = (delivered(s + ds) - delivered(s - ds)) / (2 * ds)
        step = (delivered(s) - p_e_pu) / slope
        s -= float(np.clip(step, -0.02, 0.02))
        if abs(step) < tol:
            break
    if abs(delivered(s) - p_e_pu) > 1e-10 or not -0.5 < s < 0.0:
        raise ValueError(f"no steady state delivering P_e = {p_e_pu:.6g} pu at |V| = {abs(v):.6g} pu: beyond the "
                         "generator's pull-out")
    i = v / steady_state_impedance(s, rs, xs, xm, rr, xr)
    return s, v - (rs + 1j * transient_reactance(xs, xm, xr)) * i, i
