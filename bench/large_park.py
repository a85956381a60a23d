"""Generated benchmark cases: a park of N turbines on an infinite bus through a park
transformer and a collector sized to the park (for the offline-speed figures of 100 and 1,000
turbines), and shortened copies of a scenario (the benches' quick forms).

write_park(N, DIR): infinite bus "grid" (69 kV, 1.0 pu) - park transformer 69/34.5 kV rated
1.1 x N x 1.68 MVA, 8 % (x = 0.08 x 100 MVA / S_T on 100 MVA) - collector bus "coll" - for each
turbine k its 1 km 34.5 kV feeder and 1.75 MVA pad-mount (0.5714 + 0.0168 + j(3.4286 + 0.0336)
pu) to its 0.69 kV bus; winds cycle through 8 ... 15 m/s; a bolted fault at the collector bus at
1.0 s for 5 cycles; 10 s long (duration_s: at least 1 s, the fault's time).
scenario_copy(SRC, DST, key=value, ...): a copy of scenario SRC at DST with absolute data paths
(so DST may be anywhere) and the given `scenario:` keys replaced (e.g. duration_s, step_s, name).
Usage: python bench/large_park.py N OUT_DIR   (writes OUT_DIR/park<N>.yaml and its network)
"""
import pathlib
import sys

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
WINDS = (8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0)


def write_park(n: int, out_dir, duration_s: float = 10.0) -> pathlib.Path:
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s_t = 1.1 * n * 1.68
    net = [f"# {n}-turbine benchmark park (bench/large_park.py)", "network:", f"  name: park{n}", "  buses:",
           '    - {id: "grid", base_kv: 69.0, type: infinite, v_pu: 1.0}',
           '    - {id: "coll", base_kv: 34.5}']
    net += [f'    - {{id: "t{k}", base_kv: 0.69}}' for k in range(n)]
    net += ["  branches:", f'    - {{id: "TP", from_bus: "coll", to_bus: "grid", r_pu: 0.0, x_pu: {0.08 * 100.0 / s_t:.8g}}}']
    net += [f'    - {{id: "F{k}", from_bus: "t{k}", to_bus: "coll", r_pu: 0.5882, x_pu: 3.4622}}' for k in range(n)]
    (out / f"park{n}_network.yaml").write_text("\n".join(net) + "\n")
    sc = [f"# {n}-turbine benchmark park (bench/large_park.py): bolted collector fault for 5 cycles at 1 s", "scenario:",
          f"  name: park{n}", f"  network: park{n}_network.yaml", f"  duration_s: {duration_s!r}", "  devices:"]
    for k in range(n):
        sc.append(f'    - {{name: wt{k:04d}, bus: "t{k}", turbine: {ROOT}/config/turbines/windpact_break50.yaml, '
                  f'generator: {ROOT}/config/generators/ig_1p68.yaml, wind_mps: {WINDS[k % len(WINDS)]}}}')
    sc += ["  events:", '    - {kind: apply_fault, target: "coll", at_s: 1.0, duration_cycles: 5, r_pu: 0.0, x_pu: 0.0}']
    path = out / f"park{n}.yaml"
    path.write_text("\n".join(sc) + "\n")
    return path


def scenario_copy(src, dst, **changes) -> pathlib.Path:
    """A copy of scenario `src` at `dst`, its network, turbine and generator paths made absolute,
    with the `scenario:` keys in `changes` replaced; returns `dst`."""
    src, dst = pathlib.Path(src), pathlib.Path(dst)
    doc = yaml.safe_load(src.read_text())
    sc = doc["scenario"]
    sc["network"] = str((src.parent / sc["network"]).resolve())
    for d in sc["devices"]:
        d["turbine"] = str((src.parent / d["turbine"]).resolve())
        d["generator"] = str((src.parent / d["generator"]).resolve())
    sc.update(changes)
    dst.write_text(yaml.safe_dump(doc, sort_keys=False))
    return dst


if __name__ == "__main__":
    print(write_park(int(sys.argv[1]), sys.argv[2]))
