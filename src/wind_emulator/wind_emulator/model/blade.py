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

from grid_bus.schema import ConfigError


@dataclass(frozen=True)
class BladeMass:
    """Mass per metre along a blade: span fraction from the root [-] and density [kg/m]."""
    span_fraction: np.ndarray
    mass_kg_per_m: np.ndarray


def read_blade_csv(path) -> BladeMass:
    """Read span_fraction and mass_density_kg_per_m columns of a blade CSV (comment lines '#');
    a ConfigError names the file, the line and what is wrong (a missing column, a value that is
    not a number, span fractions not increasing in [0, 1], a negative mass, fewer than 2 rows)."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{path}: cannot read ({err.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a CSV text file (not UTF-8)") from None
    lines = [(n, ln) for n, ln in enumerate(text.splitlines(), 1) if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise ConfigError(f"{path}: no header line (columns span_fraction, mass_density_kg_per_m)")
    header = [h.strip() for h in lines[0][1].split(",")]
    try:
        i_f, i_m = header.index("span_fraction"), header.index("mass_density_kg_per_m")
    except ValueError:
        raise ConfigError(f"{path}: line {lines[0][0]}: needs columns span_fraction and mass_density_kg_per_m, "
                          f"has {', '.join(header)}") from None
    rows = []
    for n, ln in lines[1:]:
        cells = ln.split(",")
        if len(cells) != len(header):
            raise ConfigError(f"{path}: line {n}: {len(cells)} values, the header has {len(header)} columns")
        try:
            rows.append((float(cells[i_f]), float(cells[i_m])))
        except ValueError:
            raise ConfigError(f"{path}: line {n}: span_fraction {cells[i_f].strip()!r} or mass_density_kg_per_m "
                              f"{cells[i_m].strip()!r} is not a number") from None
    x, m = (np.array(c, dtype=float) for c in zip(*rows)) if len(rows) >= 2 else (None, None)
    if x is None:
        raise ConfigError(f"{path}: {len(rows)} data row(s); a blade needs at least 2 stations")
    if not (np.all(np.isfinite(x)) and x[0] >= 0.0 and x[-1] <= 1.0 and np.all(np.diff(x) > 0)):
        raise ConfigError(f"{path}: span_fraction must increase strictly within [0, 1] (has {x[0]:g} ... {x[-1]:g})")
    if not (np.all(np.isfinite(m)) and np.all(m >= 0.0)):
        raise ConfigError(f"{path}: mass_density_kg_per_m must be finite and >= 0 kg/m")
    return BladeMass(x, m)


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
