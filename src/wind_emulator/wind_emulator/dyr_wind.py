"""Fixed-speed wind generators of a PSS/E dynamics data file (WT1G1 generator + WT12T1 two-mass
drive train) as the project's generator and turbine data and the devices of a scenario
(docs/import.md, "Wind generators"; grid_bus.network.importers.psse_dyr hands the records on).

Bases: WT1G1 and WT12T1 are pu on the generator's MBASE (RAW generator record) at the case's
system frequency f_b (BASFRQ), w_b = 2 pi f_b. A device of n turbines has the base n x S_gen =
MBASE, so every pu value is taken as it is (n = ceil(MBASE / MAX_TURBINE_MVA), a count that
changes no pu value and so no result).

Generator (WT1G1: T'o, T''o, X, X', X'', Xl, saturation E1, SE(E1), E2, SE(E2); stator
resistance R_s = ZR of ZSORCE): the single-cage circuit of docs/model.md 6 is eq. (7a)-(7c)
inverted,

    X_s = Xl,   X_m = X - Xl,   X_r = X_m (X' - Xl) / (X - X'),   R_r = (X_r + X_m) / (w_b T'o)

(a double cage, T''o > 0 and X'' > 0, has no counterpart: an error; saturation is not modelled:
listed).

Drive train (WT12T1: H, DAMP, HTFRAC, FREQ1, DSHAFT), the per-unit form of docs/model.md 2.4:

    H1 = HTFRAC H (turbine side),  H2 = (1 - HTFRAC) H (generator side),
    K_pu = 2 H1 H2 (2 pi FREQ1)^2 / (w_b (H1 + H2))    (FREQ1 [Hz] the free-free torsional
    frequency: (2 pi FREQ1)^2 = w_b K_pu (1/(2 H1) + 1/(2 H2)), eq. (2) in pu),
    D_pu = DSHAFT [pu torque / pu speed]

HTFRAC = 0 or 1 (one mass) is the one-inertia model, eq. (9), H1 = H2 = H/2. DAMP (damping of
the generator speed against synchronous speed) has no counterpart: listed if not 0.

Aerodynamics: constant aerodynamic power, as in every run (docs/model.md 5). A DYR file has no
rotor data, so the turbine file carries a placeholder rotor: a flat Cp = CP_PLACEHOLDER and the
swept area in which that Cp gives one turbine's rating S_gen [MW] at WIND_AT_RATING_MPS; the
device's wind speed is the one at which the rotor gives the aerodynamic power P_aero that
delivers the RAW generator's PG at the bus's solved voltage VM (PST's rule,
induction_generator.steady_state_electrical): P_aero = T_e0 (1 - s0) S_B. A set_wind on the device
then scales P_aero as v^3.

Relays (VTGTPAT, FRQTPAT records of the generator; grid_bus.network.importers.psse_dyr): each
becomes two definite-time relays of the device's protection (docs/protection.md), below the
lower and above the upper level for TP, and the device's breaker time is TB.
"""
import dataclasses
from dataclasses import dataclass, field
import math

import numpy as np

from grid_bus.per_unit import SystemBase
from grid_bus.schema import ConfigError, from_dict
from wind_emulator.model.drive_train import DriveTrainPuData, stiffness_from_natural_frequency
from wind_emulator.model.induction_generator import GeneratorData, electrical_torque, steady_state_electrical
from wind_emulator.model.protection import ProtectionData, RelaySettings
from wind_emulator.model.turbine import TurbineData
from wind_emulator.model.wind_generator import DeviceSpec

#: largest rating of one turbine's generator [MVA] (GeneratorData.rated_mva); a larger MBASE is n turbines
MAX_TURBINE_MVA = GeneratorData.__dataclass_fields__["rated_mva"].metadata["range"][1]
CP_PLACEHOLDER = 0.40          #: flat power coefficient of the placeholder rotor [-]
WIND_AT_RATING_MPS = 12.0      #: wind at which the placeholder rotor gives the rating [m/s]
TIP_SPEED_RATIO = 7.0          #: sets the placeholder's rated speed (no effect with a flat Cp) [-]
AIR_DENSITY_KG_M3 = 1.225      #: air density of the placeholder rotor [kg/m^3]
N_BLADES = 3
FREQ1_RANGE_HZ = (0.1, 20.0)   #: FREQ1 allowed [Hz] (a value in pu of f_b would be far below)


@dataclass(frozen=True)
class WindDevice:
    """A scenario device from one WT1G1 + WT12T1 pair: what it is (its DeviceSpec, in the case's
    system), its initial wind, its aerodynamic power [MW], where it came from, the notes, and the
    relay records its protection came from ((model, CONs, where), psse_dyr.WindRecord.relays)."""
    spec: DeviceSpec
    wind_mps: float
    p_aero_mw: float
    where: str
    notes: tuple = field(default_factory=tuple)
    relays: tuple = ()


def circuit_from_wt1g1(c: dict, w_b: float, where: str):
    """(R_r, X_s, X_m, X_r) [pu] of the single-cage circuit with WT1G1's X, X', T'o, Xl (module
    docstring: eq. (7a)-(7c) inverted), and the notes; ConfigError for what has no counterpart."""
    t_o, t_oo, x, x_tr, x_st, xl = (c[n] for n in ("T'o", "T''o", "X", "X'", "X''", "Xl"))
    if t_oo > 0.0 and x_st > 0.0:
        raise ConfigError(f"{where}: a double-cage generator (T''o = {t_oo:g} s, X'' = {x_st:g} pu) cannot be "
                          "represented: the project's generator has one rotor cage (docs/model.md 6); set "
                          "T''o = X'' = 0 to use the single cage of X, X', T'o")
    if not (0.0 < xl < x_tr < x):
        raise ConfigError(f"{where}: needs 0 < Xl < X' < X; got Xl = {xl:g}, X' = {x_tr:g}, X = {x:g} pu")
    if not t_o > 0.0:
        raise ConfigError(f"{where}: T'o = {t_o:g} s should be > 0 (rotor open-circuit time constant)")
    xs = xl                                   # (7b), (7c), (7a) inverted
    xm = x - xs
    xr = xm * (x_tr - xs) / (x - x_tr)
    rr = (xr + xm) / (w_b * t_o)
    notes = []
    sat = [f"{n} = {c[n]:g}" for n in ("SE(E1)", "SE(E2)") if c[n]]
    if sat:
        notes.append(f"{where}: saturation {', '.join(sat)} not modelled (the generator has no saturation)")
    return (rr, xs, xm, xr), notes


def drive_train_from_wt12t1(c: dict, w_b: float, where: str):
    """(DriveTrainPuData, model, notes) of a WT12T1 record (module docstring)."""
    h, frac, f1 = c["H"], c["HTFRAC"], c["FREQ1"]
    if not h > 0.0:
        raise ConfigError(f"{where}: H = {h:g} s should be > 0 (total inertia constant on MBASE)")
    if not 0.0 <= frac <= 1.0:
        raise ConfigError(f"{where}: HTFRAC = {frac:g} is outside [0, 1] (turbine share of H)")
    notes = []
    if c["DAMP"]:
        notes.append(f"{where}: DAMP = {c['DAMP']:g} (damping of the generator speed) not modelled: the drive "
                     "train damps only the shaft (DSHAFT)")
    one = frac in (0.0, 1.0)
    h1, h2 = (0.5 * h, 0.5 * h) if one else (frac * h, (1.0 - frac) * h)
    lo, hi = FREQ1_RANGE_HZ
    if not lo <= f1 <= hi:
        if not one:
            raise ConfigError(f"{where}: FREQ1 = {f1:g} Hz is outside [{lo:g}, {hi:g}] Hz (first shaft torsional "
                              "frequency in Hz; a value in pu of the base frequency must be multiplied by it)")
        f1 = FREQ1_RANGE_HZ[1]                              # one mass: K is not used
    if one:
        notes.append(f"{where}: HTFRAC = {frac:g}: one mass, the one-inertia model (eq. 9) with H1 + H2 = H")
    k = stiffness_from_natural_frequency(h1, h2, f1, w_b)
    return DriveTrainPuData(h1_s=h1, h2_s=h2, k_pu=k, d_pu=c["DSHAFT"]), "one_inertia" if one else "two_inertia", notes


def placeholder_rotor(s_gen_mva: float) -> dict:
    """Rotor fields of a turbine file for one turbine of rating s_gen_mva (module docstring)."""
    area = 2.0 * s_gen_mva * 1e6 / (AIR_DENSITY_KG_M3 * WIND_AT_RATING_MPS**3 * CP_PLACEHOLDER)
    radius = math.sqrt(area / math.pi)
    rpm = TIP_SPEED_RATIO * WIND_AT_RATING_MPS / radius * 60.0 / (2.0 * math.pi)
    return dict(n_blades=N_BLADES, blade_length_m=radius, hub_radius_m=0.0, rated_speed_rpm=min(max(rpm, 1.0), 100.0),
                air_density_kg_m3=AIR_DENSITY_KG_M3,
                cp_table={"tip_speed_ratio": [0.0, 30.0], "cp": [CP_PLACEHOLDER, CP_PLACEHOLDER]})


def wind_for_power(p_aero_w: float, rotor: dict) -> float:
    """The wind speed [m/s] at which the placeholder rotor gives p_aero_w [W]: v = (2 P / (rho A Cp))^(1/3)."""
    area = math.pi * (rotor["hub_radius_m"] + rotor["blade_length_m"]) ** 2
    return (2.0 * p_aero_w / (rotor["air_density_kg_m3"] * area * CP_PLACEHOLDER)) ** (1.0 / 3.0)


def wind_device(rec, stem: str) -> WindDevice:
    """The device of one psse_dyr.WindRecord (its turbine and generator data, its wind)."""
    system = SystemBase(rec.frequency_hz, rec.base_mva)
    w_b = system.w_base_rad_s
    raw = rec.raw
    mbase = raw.mbase_mva if raw.mbase_mva > 0.0 else rec.base_mva
    n = max(1, math.ceil(mbase / MAX_TURBINE_MVA - 1e-12))
    s_gen = mbase / n
    (rr, xs, xm, xr), notes = circuit_from_wt1g1(rec.generator, w_b, rec.generator_where)
    generator = from_dict(GeneratorData, dict(rated_mva=s_gen, rated_kv=raw.base_kv, pole_pairs=2, rs_pu=raw.zr_pu,
                                              xs_pu=xs, xm_pu=xm, rr_pu=rr, xr_pu=xr, rotor_inertia_kgm2=0.0),
                          source=rec.generator_where, prefix="generator")
    drive, model, more = drive_train_from_wt12t1(rec.drive_train, w_b, rec.drive_train_where)
    notes += more
    name = rec.name
    rotor = placeholder_rotor(s_gen)
    turbine = from_dict(TurbineData, dict(name=f"{stem}_{name}", **rotor,
                                          drive_train_pu={k: getattr(drive, k) for k in ("h1_s", "h2_s", "k_pu", "d_pu")}),
                        source=rec.drive_train_where, prefix="turbine")
    if not raw.p_mw > 0.0:
        raise ConfigError(f"{raw.where}: the wind generator {rec.machine_id!r} at bus {rec.bus} has PG = {raw.p_mw:g} MW; "
                          "a fixed-speed wind generator in the case must generate (PG > 0)")
    p_e = raw.p_mw / mbase
    try:
        s0, e, i = steady_state_electrical(raw.vm_pu, p_e, generator.rs_pu, xs, xm, rr, xr)
    except ValueError as err:
        raise ConfigError(f"{raw.where}: the wind generator at bus {rec.bus}: {err}") from None
    p_aero_pu = float(electrical_torque(e, i)) * (1.0 - s0)
    wind = wind_for_power(p_aero_pu * s_gen * 1e6, rotor)
    lo, hi = 3.0, 30.0
    if not lo <= wind <= hi:
        raise ConfigError(f"{raw.where}: PG = {raw.p_mw:g} MW of the wind generator at bus {rec.bus} needs a wind of "
                          f"{wind:.3g} m/s on the placeholder rotor, outside [{lo:g}, {hi:g}] m/s (PG between "
                          f"{mbase * (lo / WIND_AT_RATING_MPS) ** 3:.3g} and {mbase * (hi / WIND_AT_RATING_MPS) ** 3:.3g} "
                          "MW)")
    notes.append(f"{raw.where}: PG = {raw.p_mw:g} MW at VM = {raw.vm_pu:g} pu: slip {100 * s0:.4f} %, P_aero = "
                 f"{p_aero_pu * mbase:.6g} MW (wind {wind:.6g} m/s on the placeholder rotor); the device's Q is its own "
                 f"({float(np.imag(raw.vm_pu * np.conj(i))) * mbase:.4g} Mvar absorbed at VM), not QG = {raw.q_mvar:g} Mvar")
    return WindDevice(DeviceSpec(name, rec.bus, model, n, turbine, generator, system, protection_of(rec)), wind,
                      p_aero_pu * mbase, rec.generator_where, tuple(notes), rec.relays)


def protection_of(rec) -> ProtectionData | None:
    """The device's protection from its relay records (module docstring), None without any."""
    if not rec.relays:
        return None
    relays = []
    for k, (model, c, where) in enumerate(rec.relays, start=1):
        quantity, lo, hi, tag = (("voltage_pu", "VL", "VU", "v") if model == "VTGTPAT" else
                                 ("frequency_hz", "FL", "FU", "f"))
        for trips, level, side in (("below", c[lo], "u"), ("above", c[hi], "o")):
            relays.append(from_dict(RelaySettings, dict(name=f"{side}{tag}_{model.lower()}_{k}", quantity=quantity,
                                                       trips=trips, level=level, delay_s=c["TP"]),
                                    source=where, prefix=f"{model} ({lo if trips == 'below' else hi}, TP)"))
    breaker = from_dict(ProtectionData, dict(name=f"{rec.name}_relays", breaker_s=rec.relays[0][1]["TB"]),
                        source=rec.relays[0][2], prefix=f"{rec.relays[0][0]} (TB)")
    return dataclasses.replace(breaker, relays=tuple(relays))
