"""Per-unit conventions and bases of the whole project (docs/model.md section 1), stated once.

* Electrical base frequency f_b = 60 Hz, w_b = 2 pi 60 rad/s (electrical). Speeds in pu of
  synchronous speed; angles in electrical radians (rad_e).
* Device (machine) base: S_B = one turbine generator's rated MVA times the number of turbines a
  device stands for (n x S_dev); V_B = the terminal bus's base kV (the generator's rated voltage).
  Torque base in reflected coordinates T_B = S_B / w_b [N m per rad_e/s]. Inertia constant of a
  reflected inertia J: H = J w_b^2 / (2 S_B) [s].
* Network (system) base: 100 MVA and each bus's base kV; device quantities enter the network
  scaled by S_B / 100 MVA (PST's basmva / mach_base).
* Generator convention at the boundary (P, Q > 0 delivered to the grid); the induction-machine
  equations themselves are written in PST's motor convention (currents into the machine).
"""
import math

from grid_bus.network.case import SYSTEM_MVA  # noqa: F401  (network base, stated with the case data)

F_BASE_HZ = 60.0                       #: electrical base frequency f_b [Hz]
W_BASE = 2.0 * math.pi * F_BASE_HZ     #: electrical base speed w_b [rad_e/s]


def inertia_constant_s(j_kgm2, s_base_va):
    """H = J w_b^2 / (2 S_B) [s] of an inertia J [kg m^2] reflected to electrical radians."""
    return j_kgm2 * W_BASE**2 / (2.0 * s_base_va)


def torque_base_nm(s_base_va):
    """T_B = S_B / w_b [N m per rad_e] in reflected coordinates."""
    return s_base_va / W_BASE


def to_system_base(device_mva):
    """Factor that turns a device-base pu current or admittance into system-base pu."""
    return device_mva / SYSTEM_MVA
