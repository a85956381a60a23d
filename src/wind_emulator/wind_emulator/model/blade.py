"""Blade mass distribution -> blade-tip and blade-root inertias (docs/model.md 9.3, PROPOSED).

The paper's turbine (three 31.7 m blades) has no public blade data; the NREL WindPACT 1.5 MW
baseline blade (S3, `config/turbines/windpact_1p5mw_blade.csv`) is mapped onto it by span
fraction, with the mass per metre unchanged, starting at the hub radius. The break point is a
fraction f of the blade length measured from the root: r_b = r_hub + f L.

References
----------
[1] Trudnowski et al., "Fixed-Speed Wind-Generator and Wind-Park Modeling for Transient
    Stability Studies", IEEE TPWRS 19(4), 2004, Sec. IV (break point, Fig. 2).
[S3] NREL WindPACT 1.5 MW baseline, OpenFAST r-test WP_Baseline/Baseline_Blade.dat.
"""
from dataclasses import dataclass
import pathlib

import numpy as np


@dataclass(frozen=True)
class BladeMass:
    """Mass per metre along a blade: span fraction from the root [-] and density [kg/m]."""
    span_fraction: np.ndarray
    mass_kg_per_m: np.ndarray


def read_blade_csv(path) -> BladeMass:
    """Read span_fraction and mass_density_kg_per_m columns of a blade CSV (comment lines '#')."""
    path = pathlib.Path(path)
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    header = [h.strip() for h in lines[0].split(",")]
    try:
        i_f, i_m = header.index("span_fraction"), header.index("mass_density_kg_per_m")
    except ValueError:
        raise ValueError(f"{path}: needs columns span_fraction and mass_density_kg_per_m, has {header}") from None
    rows = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return BladeMass(rows[:, i_f], rows[:, i_m])


def _moment_on_segments(r, m, power):
    """Exact integral of m(r) r^power dr for m linear between nodes (Simpson is exact: cubic)."""
    rm = 0.5 * (r[:-1] + r[1:])
    mm = 0.5 * (m[:-1] + m[1:])
    f0, f1, f2 = m[:-1] * r[:-1] ** power, mm * rm ** power, m[1:] * r[1:] ** power
    return float(np.sum((r[1:] - r[:-1]) / 6.0 * (f0 + 4.0 * f1 + f2)))


def blade_inertias(blade: BladeMass, blade_length_m: float, hub_radius_m: float,
                   break_fraction: float):
    """Second mass moments about the rotor axis of the blade outboard and inboard of the break.

    J = integral of m(r) r^2 dr, r = r_hub + L x (x span fraction), m linear between stations;
    docs/model.md 9.3 (PROPOSED mapping). Returns (J1 tip, J_root, blade mass) [kg m^2, kg m^2, kg]
    for one blade, on the low-speed shaft.
    """
    x = blade.span_fraction
    m = blade.mass_kg_per_m
    m_b = float(np.interp(break_fraction, x, m))
    inner = x < break_fraction
    x_in = np.append(x[inner], break_fraction)
    m_in = np.append(m[inner], m_b)
    x_out = np.insert(x[~inner], 0, break_fraction)
    m_out = np.insert(m[~inner], 0, m_b)
    r_in = hub_radius_m + blade_length_m * x_in
    r_out = hub_radius_m + blade_length_m * x_out
    j_root = _moment_on_segments(r_in, m_in, 2)
    j_tip = _moment_on_segments(r_out, m_out, 2)
    mass = _moment_on_segments(r_in, m_in, 0) + _moment_on_segments(r_out, m_out, 0)
    return j_tip, j_root, mass
