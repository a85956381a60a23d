"""No-load compensation at a turbine's terminals (TurbineData.capacitor_kvar, docs/protection.md):
Q = B V^2 in the power flow, the pre-fault terminal voltage of a weak connection against a network
solution worked out here (the line's voltage drop from the device's P and Q), a steady start, the
open breaker (the generator feeds its own capacitors: nothing flows to the grid), the source the
stability verdict weighs (the rest of the network with the capacitors in parallel), and the
equivalent's bank as the sum of its members'.
"""
import numpy as np
import pytest
from scipy.optimize import fsolve

from conftest import ROOT, one_turbine_scenario, turbine_with_capacitors, weak_network
from test_protection import FAULT_STEP, terminal_fault
from wind_emulator.equivalent import plan_equivalent
from wind_emulator.model import induction_generator as ig
from wind_emulator.model import wind_generator as wg
from wind_emulator.model.turbine import load_turbine
from wind_emulator.park_generator import Site, write_park
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate, start_up
from grid_bus.stability import generator_source, pull_out_slip, steady_state_torque

GEN = ROOT / "config/generators/ig_1p68.yaml"
T50 = ROOT / "config/turbines/windpact_break50.yaml"
XE_DEVICE_PU = 0.3                   # a weak connection: 0.3 pu on the turbine's 1.68 MVA


def weak_case(directory, kvar, wind_mps=15.0):
    net = weak_network(directory, XE_DEVICE_PU)
    path = one_turbine_scenario(directory / f"weak_{kvar:g}.yaml", net, [], 1.0, wind_mps=wind_mps)
    path.write_text(path.read_text().replace(f"turbine: {T50}", f"turbine: {turbine_with_capacitors(directory, kvar)}"))
    return load_scenario(path)


def hand_terminal_voltage(sc, kvar):
    """|V| at the terminals from the line alone: 1 = V - jX_e I, I = conj(S / V), S = the generator's
    steady state at V (its equivalent circuit at the operating-point rule's P_aero) + j B |V|^2
    (pu on the turbine's base)."""
    p = wg.build_params(sc.devices)
    p_aero = wg.aerodynamic_power_pu(np.array([15.0]), p)
    b = kvar / 1e3 / 1.68

    def residual(z):
        v = complex(z[0], z[1])
        _, _, i_motor = ig.steady_state(np.array([v]), p_aero, p.rs, p.xs, p.xm, p.rr, p.xr)
        s = -v * np.conj(i_motor[0]) + 1j * b * abs(v) ** 2
        mismatch = v - 1j * XE_DEVICE_PU * np.conj(s / v) - 1.0
        return [mismatch.real, mismatch.imag]

    re, im = fsolve(residual, [1.0, 0.1], xtol=1e-13)
    return abs(complex(re, im))


@pytest.mark.parametrize("kvar", [0.0, 300.0, 600.0])
def test_the_capacitors_raise_the_pre_fault_terminal_voltage_of_a_weak_connection_as_worked_out(tmp_path, kvar):
    sc = weak_case(tmp_path, kvar)
    r = simulate(sc)
    v0 = r.devices["v_pu"][0, 0]
    assert abs(v0 - hand_terminal_voltage(sc, kvar)) < 1e-8      # the power flow's 1e-10 mismatch on a weak line
    # Q = B V^2 at the power-flow solution: the output less the generator's own
    p = wg.build_params(sc.devices)
    x0 = start_up(sc).devices.x
    v = r.v_bus[0, 1]
    i_stator = p.y_transient * (v - (x0[wg.E_D] + 1j * x0[wg.E_Q]))          # eq. (6c), motor convention
    q_gen = (-v * np.conj(i_stator)).imag[0]
    assert abs(r.devices["q_pu"][0, 0] - q_gen - kvar / 1e3 / 1.68 * abs(v) ** 2) < 1e-12
    # and the run starts at its steady state
    assert np.ptp(r.devices["slip"][:, 0]) < 1e-8 and np.ptp(r.devices["v_pu"][:, 0]) < 1e-8     # the 1e-10 mismatch


def test_without_capacitors_the_weak_connection_sits_lower_by_the_hand_computed_amount(tmp_path):
    rise = hand_terminal_voltage(weak_case(tmp_path, 600.0), 600.0) - hand_terminal_voltage(weak_case(tmp_path, 0.0), 0.0)
    r0, r1 = simulate(weak_case(tmp_path, 0.0)), simulate(weak_case(tmp_path, 600.0))
    measured = r1.devices["v_pu"][0, 0] - r0.devices["v_pu"][0, 0]
    print(f"0.3 pu connection at 15 m/s: |V| {r0.devices['v_pu'][0, 0]:.5f} pu without, "
          f"{r1.devices['v_pu'][0, 0]:.5f} pu with 600 kvar (hand: +{rise:.5f} pu)")
    assert rise > 0.01 and abs(measured - rise) < 1e-8


def test_the_capacitors_leave_with_the_generator_when_its_breaker_opens(tmp_path):
    """A turbine whose capacitors stayed on its open generator would self-excite once B > 1 / X
    (X = X_s + X_m: 432 kvar here), without bound in a model without saturation; the turbine's
    controller opens them with the breaker: the terminals are at E', which decays as without them."""
    path = terminal_fault(tmp_path, 120, ["{name: uv2, quantity: voltage_pu, trips: below, level: 0.3, delay_s: 0.1}"],
                          duration_s=3.0)
    path.write_text(path.read_text().replace(f"turbine: {T50}", f"turbine: {turbine_with_capacitors(tmp_path, 1500.0)}"))
    sc = load_scenario(path)
    r = simulate(sc)
    k_open = [e.step for e in r.events if e.kind == "trip_device"][0]
    rows = np.flatnonzero((r.step > k_open) & (r.stage == 0))
    e = np.hypot(r.devices["e_d_pu"][rows, 0], r.devices["e_q_pu"][rows, 0])
    assert np.all(r.devices["v_pu"][rows, 0] == e) and np.all(np.diff(e) < 0)
    for field in ("p_pu", "q_pu", "i_re_pu", "i_im_pu"):
        assert np.all(r.devices[field][rows, 0] == 0.0), field
    # before the opening the capacitors are there: the output's Q has their B |V|^2 in it
    before = np.flatnonzero(r.step < FAULT_STEP)
    p = wg.build_params(sc.devices)
    assert p.b_cap[0] == pytest.approx(1500.0 / 1e3 / 1.68) and r.devices["q_pu"][before, 0].min() > 0


def test_the_verdict_weighs_the_generator_on_the_network_with_its_capacitors_in_parallel():
    z, v, b = 0.05 + 0.4j, 0.98 - 0.1j, 0.35
    z_cap = 1.0 / (1j * b)
    v_par, z_par = v * z_cap / (z + z_cap), z * z_cap / (z + z_cap)        # Thevenin of (V, Z) || (1 / jB)
    assert np.allclose(generator_source(v, z, b), (v_par, z_par), rtol=1e-14)
    # below resonance the parallel capacitors raise both the source's impedance (a pull-out slip
    # nearer zero) and its voltage, by 1 / (1 - B X) each: the pull-out torque, ~ |V|^2 / |Z|, grows
    c = (0.0048, 0.090, 3.80, 0.0104, 0.090)
    s_cap, s_bare = pull_out_slip(z_par, *c), pull_out_slip(z, *c)
    assert s_bare < s_cap < 0
    assert steady_state_torque(s_cap, v_par, z_par, *c) > 1.1 * steady_state_torque(s_bare, v, z, *c)


def test_the_equivalent_s_bank_is_the_sum_of_its_members(tmp_path):
    sites = [Site(str(turbine_with_capacitors(tmp_path, 200.0)), str(GEN), 11.0, 1.0),
             Site(str(turbine_with_capacitors(tmp_path, 500.0)), str(GEN), 11.0, 2.0)]
    sp, _ = write_park(sites, tmp_path / "park.yaml", tmp_path / "park_net.yaml", ROOT / "config/networks/fig7.yaml")
    plan = plan_equivalent(load_scenario(sp), one_group=True)
    (group,) = plan.groups
    assert group.n_turbines == 2 and group.capacitor_kvar * group.n_turbines == pytest.approx(700.0, rel=1e-14)
    assert load_turbine(T50).capacitor_kvar == 0.0
