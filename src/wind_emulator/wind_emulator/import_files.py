"""The files `wind-emulator import CASE.raw --dyr CASE.dyr -o NET.yaml` writes besides the network:
the turbine and generator files of the DYR file's wind generators, next to the network file (one
file per distinct data set, named after the first device that uses it), the protection files of
those with relay records, and the scenario that runs the network with those devices (docs/import.md, "Wind generators"). Every file is plain
configuration (grid_bus.yaml_text), headed by where its numbers came from.
"""
import dataclasses
from dataclasses import dataclass
import pathlib

from grid_bus.network.importers.psse_dyr import relay_text
from grid_bus.yaml_text import block, relative, scalar
from wind_emulator.dyr_wind import CP_PLACEHOLDER, WIND_AT_RATING_MPS


@dataclass(frozen=True)
class DeviceFiles:
    """Where a device's turbine, generator and protection files are (protection None: it has none)."""
    turbine: pathlib.Path
    generator: pathlib.Path
    protection: pathlib.Path | None = None


def device_files(devices, network_path) -> dict:
    """device name -> DeviceFiles next to network_path; devices with equal data share a file."""
    here, stem = pathlib.Path(network_path).parent, pathlib.Path(network_path).stem
    turbines, generators, protections, out = {}, {}, {}, {}
    for d in devices:
        key_t = (d.spec.turbine.drive_train_pu, d.spec.turbine.blade_length_m, d.spec.turbine.rated_speed_rpm)
        t = turbines.setdefault(key_t, here / f"{stem}_{d.spec.name}_turbine.yaml")
        g = generators.setdefault(d.spec.generator, here / f"{stem}_{d.spec.name}_generator.yaml")
        key_p = dataclasses.replace(d.spec.protection, name="") if d.spec.protection else None
        p = protections.setdefault(key_p, here / f"{stem}_{d.spec.name}_protection.yaml") if key_p else None
        out[d.spec.name] = DeviceFiles(t, g, p)
    return out


def render_files(devices, network_path, scenario_path, source: str, command: str) -> dict:
    """{path: text} of the turbine, generator and scenario files (the network is written apart)."""
    files = device_files(devices, network_path)
    texts = {}
    for d in devices:
        f = files[d.spec.name]
        users = [x.spec.name for x in devices if files[x.spec.name].turbine == f.turbine]
        texts.setdefault(f.turbine, _turbine(d, users, command))
        users = [x.spec.name for x in devices if files[x.spec.name].generator == f.generator]
        texts.setdefault(f.generator, _generator(d, users, command))
        if f.protection is not None:
            users = [x.spec.name for x in devices if files[x.spec.name].protection == f.protection]
            texts.setdefault(f.protection, _protection(d, users, command))
    texts[pathlib.Path(scenario_path)] = _scenario(devices, files, network_path, scenario_path, source, command)
    return texts


def _turbine(d, users, command) -> str:
    t, dt = d.spec.turbine, d.spec.turbine.drive_train_pu
    lines = [f"# Turbine of {', '.join(users)}: the WT12T1 drive train of the DYR file (docs/import.md, "
             "\"Wind generators\"):",
             "# H1 = HTFRAC H, H2 = (1 - HTFRAC) H, K_pu = 2 H1 H2 (2 pi FREQ1)^2 / (w_b (H1 + H2)), D_pu = DSHAFT,",
             f"# pu on the generator's MBASE{' (the one-inertia model: one mass)' if d.spec.model == 'one_inertia' else ''}.",
             f"# The rotor is a placeholder (a DYR file has no rotor data): a flat Cp = {CP_PLACEHOLDER:g} and the "
             f"swept area that gives",
             f"# one turbine's rating at {WIND_AT_RATING_MPS:g} m/s; the scenario's wind gives each device the "
             "aerodynamic power of its PG.",
             f"# Written by: {command}",
             "turbine:", f"  name: {scalar(t.name)}", f"  n_blades: {t.n_blades}",
             f"  blade_length_m: {scalar(t.blade_length_m)}", f"  hub_radius_m: {scalar(t.hub_radius_m)}",
             f"  rated_speed_rpm: {scalar(t.rated_speed_rpm)}", f"  air_density_kg_m3: {scalar(t.air_density_kg_m3)}",
             "  cp_table:", f"    tip_speed_ratio: [{', '.join(scalar(x) for x in t.cp_table.tip_speed_ratio)}]",
             f"    cp: [{', '.join(scalar(x) for x in t.cp_table.cp)}]",
             "  drive_train_pu:", f"    h1_s: {scalar(dt.h1_s)}", f"    h2_s: {scalar(dt.h2_s)}",
             f"    k_pu: {scalar(dt.k_pu)}", f"    d_pu: {scalar(dt.d_pu)}"]
    return "\n".join(lines) + "\n"


def _generator(d, users, command) -> str:
    g = d.spec.generator
    lines = [f"# Induction generator of {', '.join(users)}: the WT1G1 record of the DYR file (docs/import.md, "
             "\"Wind generators\"),",
             "# eq. (7a)-(7c) inverted: X_s = Xl, X_m = X - Xl, X_r = X_m (X' - Xl)/(X - X'), R_r = (X_r + X_m)/(w_b T'o);",
             "# R_s = ZR of the RAW generator record; pu on rated_mva = MBASE / n_turbines. The rotor inertia is in",
             "# the drive train (WT12T1's H); pole_pairs is not used by a turbine given in pu.",
             f"# Written by: {command}", *block("generator", g)]
    return "\n".join(lines) + "\n"


def _protection(d, users, command) -> str:
    p = d.spec.protection
    lines = [f"# Protection of {', '.join(users)}: the relay records of the DYR file (docs/import.md, \"Wind "
             "generators\"; docs/protection.md):"]
    lines += [f"#   {where}: {model}, {relay_text(model, c)}" for model, c, where in d.relays]
    lines += [f"# Written by: {command}", *block("protection", dataclasses.replace(p, name=f"{users[0]}_relays"))]
    return "\n".join(lines) + "\n"


def _scenario(devices, files, network_path, scenario_path, source, command) -> str:
    here = pathlib.Path(scenario_path).parent
    name = pathlib.Path(scenario_path).stem
    lines = [f"# Scenario of {source} as imported (docs/import.md): the network and its wind generators, no events.",
             f"# Written by: {command}"]
    for d in devices:
        lines.append(f"#   {d.spec.name} at bus {d.spec.bus}: {d.spec.n_turbines} turbine(s), P_aero = {d.p_aero_mw:.6g} MW "
                     f"({d.where})")
    lines += ["scenario:", f"  name: {scalar(name)}", f"  network: {relative(network_path, here)}",
              "  duration_s: 10.0", f"  description: {scalar(f'{source} as imported')}"]
    if devices:
        lines.append("  devices:")
        for d in devices:
            f = files[d.spec.name]
            lines.append(f"    - {{name: {scalar(d.spec.name)}, bus: {scalar(d.spec.bus)}, model: {d.spec.model}, n_turbines: "
                         f"{d.spec.n_turbines}, wind_mps: {scalar(d.wind_mps)},")
            relays = f", protection: {relative(f.protection, here)}" if f.protection else ""
            lines.append(f"       turbine: {relative(f.turbine, here)}, generator: {relative(f.generator, here)}{relays}}}")
    else:
        lines.append("  devices: []")
    return "\n".join(lines) + "\n"
