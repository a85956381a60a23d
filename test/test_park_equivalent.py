"""Park equivalent (paper Section V; docs/model.md 7): the aggregation steps, the written files, bad
input, example 4's detailed park against its equivalent, and the mixed park's finding.

Expected values name their source: closed forms (sums, parallel combinations, an identity),
docs/model.md's tables (9.3 drive train, 9.4 generator, 5 operating points, 12 infinite-bus modes),
or, for the thresholds, the issue's limits. The example-4 and mixed-park numbers are also
checked against docs/example4_equivalent.md, so that the document reports the current runs.
"""
import dataclasses
import math
import pathlib
import re

import numpy as np
import pytest

from grid_bus.schema import ConfigError
from wind_emulator.analysis import comparison as cmp
from wind_emulator.cli import COMMANDS
from wind_emulator.equivalent import EquivalentError, plan_equivalent, render_equivalent, write_equivalent
from wind_emulator.model import park
from wind_emulator.model import wind_generator as wg
from wind_emulator.model.turbine import drive_train_pu_values, load_generator, load_turbine
from wind_emulator.park_generator import Site, mixed20_files, write_park
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"
EX3 = CONFIG / "scenarios" / "example3_two_inertia.yaml"
EX4 = CONFIG / "scenarios" / "example4_detailed.yaml"
EX4_EQ = CONFIG / "scenarios" / "example4_equivalent.yaml"
MIXED = CONFIG / "scenarios" / "park_mixed20.yaml"
DOC = ROOT / "docs" / "example4_equivalent.md"
T50 = CONFIG / "turbines" / "windpact_break50.yaml"
GEN = CONFIG / "generators" / "ig_1p68.yaml"
FIG7 = CONFIG / "networks" / "fig7.yaml"
P, V = "branch.T17-16.p_from_mw", "bus.17.v_pu"


def run_command(name, argv):
    """Run one wind-emulator subcommand as the CLI does (its module's add_arguments / run), without
    building the other subcommands' parsers."""
    import argparse
    import importlib
    module = importlib.import_module(f"wind_emulator.commands.{name}")
    parser = argparse.ArgumentParser(prog=f"wind-emulator {name}")
    module.add_arguments(parser)
    return module.run(parser.parse_args(argv))


def single_pu():
    """(H1, H2, K_pu, D_pu) and the circuit of the 50 % turbine on its own 1.68 MVA base."""
    t, g = load_turbine(T50), load_generator(GEN)
    return drive_train_pu_values(t, g), (g.rs_pu, g.xs_pu, g.xm_pu, g.rr_pu, g.xr_pu)


# --- the steps -----------------------------------------------------------------------------

def test_aggregating_one_turbine_is_the_identity():
    """Every step with one member returns that member (eq. 7, 8, docs/model.md 7.3, 7.4)."""
    (h1, h2, k_pu, d_pu), circuit = single_pu()
    s_va = 1.68e6
    sums = park.equivalent_drive_train(*park.reflected_from_pu(h1, h2, k_pu, d_pu, 3, s_va))
    assert park.pu_from_reflected(*sums, 3, s_va) == pytest.approx((h1, h2, k_pu, d_pu), rel=1e-14)
    gen, s_eq = park.equivalent_generator([1.68], *([c] for c in circuit))
    assert s_eq == 1.68 and gen == pytest.approx(circuit, rel=1e-14)
    w = park.equivalent_wind([1.225], [3515.1], [12.0], [0.32])
    assert (w["wind_mps"], w["cp"], w["area_m2"]) == pytest.approx((12.0, 0.32, 3515.1), rel=1e-14)
    z = 0.5714 + 3.4286j
    for value in (park.collector_parallel([z]), park.collector_power_weighted([z], [1.2]),
                  park.collector_loss_preserving([z], [0.01 - 0.004j]), park.collector_split([z], [0j], [1.2])):
        assert value == pytest.approx(z, rel=1e-14)


def test_one_turbine_equivalent_runs_like_the_turbine(tmp_path):
    """Example 3 (one turbine) and its equivalent: the same data in other files, the same run."""
    sc = load_scenario(EX3)
    plan = plan_equivalent(sc)
    write_equivalent(plan, tmp_path / "eq.yaml")
    eq = load_scenario(tmp_path / "eq.yaml")
    (dev,), (member,) = eq.devices, sc.devices
    assert drive_train_pu_values(dev.turbine, dev.generator) == pytest.approx(
        drive_train_pu_values(member.turbine, member.generator), rel=1e-12)
    for f in ("rated_mva", "rs_pu", "xs_pu", "xm_pu", "rr_pu", "xr_pu"):
        assert getattr(dev.generator, f) == pytest.approx(getattr(member.generator, f), rel=1e-14)
    ra, rb = simulate(sc, duration_s=2.5), simulate(eq, duration_s=2.5)
    for name in (P, V, "bus.15.v_pu"):
        a, b = cmp.series_from_run(ra, name), cmp.series_from_run(rb, name)
        assert np.max(np.abs(a.values - b.values)) < 1e-9 * max(1.0, np.max(np.abs(a.values)))
    for f in ("generator_speed_pu", "blade_tip_speed_pu", "p_mw", "q_mvar"):
        assert np.max(np.abs(ra.devices[f] - rb.devices[f])) < 1e-9


def test_identical_machines_give_the_single_machine_pu_on_the_summed_base():
    """Example 4's 21 identical turbines: eq. (7) sums are 21 x one turbine's reflected values
    (docs/model.md 9.3: J1 14.466, J2 36.223 kg m^2, K 4157.0 N m/rad_e), the pu values on
    S_eq = 21 x 1.68 MVA are the single machine's (docs/model.md 9.3: H1 1.836, H2 1.532, K_pu 2.798;
    9.4: the circuit), and P_aero is the sum of docs/model.md 5's operating points (7 x (1.438 +
    1.031 + 0.485) MW)."""
    (g,) = plan_equivalent(load_scenario(EX4)).groups
    (h1, h2, k_pu, d_pu), circuit = single_pu()
    assert g.n_turbines == 21 and g.s_mva == pytest.approx(21 * 1.68, rel=1e-14)
    assert g.drive_pu == pytest.approx((h1, h2, k_pu, d_pu), rel=1e-12)
    assert g.drive_pu[:3] == pytest.approx((1.836, 1.532, 2.798), abs=1e-3)
    assert g.generator_pu == pytest.approx(circuit, rel=1e-12)
    assert g.generator_pu == pytest.approx((0.0048, 0.090, 3.80, 0.0104, 0.090), rel=1e-12)
    j1, j2, k, d = g.reflected
    assert (j1 / 21, j2 / 21, k / 21, d) == pytest.approx((14.466, 36.223, 4157.0, 0.0), rel=2e-4, abs=1e-12)
    assert g.wind["p_aero_w"] / 1e6 == pytest.approx(7 * (1.438 + 1.031 + 0.485), abs=0.01)
    w = g.wind
    assert 0.5 * w["rho_kg_m3"] * w["area_m2"] * w["wind_mps"] ** 3 * w["cp"] == pytest.approx(w["p_aero_w"], rel=1e-12)
    # eq. (8) in closed form for equal rho and A: Cp_i = P_i / (0.5 rho A v_i^3) with docs/model.md 5's
    # P_i and A = pi 33.45^2 = 3515.14 m^2: 0.243403, 0.359776, 0.439971 (14, 11, 8 m/s); Cp_eq =
    # their mean 0.347717; v_eq = (sum v_i^3 Cp_i / sum Cp_i)^(1/3) = 10.9565 m/s. The table's 4-digit
    # powers bound the error at about 3e-4; measured 7e-6 (v) and 1.2e-4 (Cp); limits 1e-4, 5e-4.
    assert w["cp"] == pytest.approx(0.347717, rel=5e-4)
    assert w["wind_mps"] == pytest.approx(10.9565, rel=1e-4)
    # identical pu data on different ratings stay identical
    gen, s_eq = park.equivalent_generator([1.68, 3.0], *([c, c] for c in circuit))
    assert s_eq == pytest.approx(4.68) and gen == pytest.approx(circuit, rel=1e-12)


def test_steps_on_unlike_members_against_closed_forms():
    # magnetising branch, equal weights: X_m,eq = 1 / (0.5 / 3.8 + 0.5 / 3.0)
    gen, _ = park.equivalent_generator([1.0, 1.0], [0.0048] * 2, [0.09] * 2, [3.8, 3.0], [0.0104] * 2, [0.09] * 2)
    assert gen[2] == pytest.approx(1.0 / (0.5 / 3.8 + 0.5 / 3.0), rel=1e-14)
    # eq. (8): the single equivalent wind delivers the summed power
    rho, area, v, cp = [1.225, 1.225], [3515.1, 3000.0], [14.0, 8.0], [0.243, 0.44]
    w = park.equivalent_wind(rho, area, v, cp)
    p_sum = sum(0.5 * r * a * x**3 * c for r, a, x, c in zip(rho, area, v, cp))
    assert w["p_aero_w"] == pytest.approx(p_sum, rel=1e-14)
    assert 0.5 * w["rho_kg_m3"] * w["area_m2"] * w["wind_mps"] ** 3 * w["cp"] == pytest.approx(p_sum, rel=1e-12)
    # by hand: Cp_eq = (3515.1 x 0.243 + 3000 x 0.44) / 6515.1 = 2174.169 / 6515.1 = 0.3337123;
    # v_eq^3 = (3515.1 x 14^3 x 0.243 + 3000 x 8^3 x 0.44) / 2174.169 = 3,019,680.6 / 2174.169 -> 11.15722 m/s
    assert w["cp"] == pytest.approx(0.3337123, rel=1e-6)
    assert w["wind_mps"] == pytest.approx(11.15722, rel=1e-6)
    # collectors of n identical feeders carrying equal in-phase currents: Z / n
    z = 0.6 + 3.5j
    for value in (park.collector_parallel([z] * 4), park.collector_power_weighted([z] * 4, [1.0] * 4),
                  park.collector_loss_preserving([z] * 4, [0.01 - 0.005j] * 4)):
        assert value == pytest.approx(z / 4, rel=1e-14)
    # eq. (7) sums, and the free-free frequency of the sum equals the members' (docs/model.md 7.1)
    (h1, h2, k_pu, d_pu), _ = single_pu()
    r = park.reflected_from_pu(h1, h2, k_pu, d_pu, 3, 1.68e6)
    sums = park.equivalent_drive_train(*([x, 2 * x] for x in r))
    assert sums == pytest.approx(tuple(3 * x for x in r), rel=1e-14)
    assert park.free_free_frequency_hz(*park.pu_from_reflected(*sums, 3, 3 * 1.68e6)[:3]) == pytest.approx(4.0, rel=1e-12)


def test_grouping_by_frequency():
    f = [5.00, 4.60, 5.05, 4.62, float("nan"), 5.30]
    assert park.group_by_frequency(f, 0.02) == [[0, 2], [1, 3], [4], [5]]
    assert park.group_by_frequency(f, math.inf) == [[0, 1, 2, 3, 5], [4]]
    assert park.group_by_frequency(f, 0.02, keys=["a", "b", "a", "a", "a", "a"]) == [[0, 2], [1], [3], [4], [5]]
    with pytest.raises(ValueError, match="tolerance"):
        park.group_by_frequency(f, -1.0)


@pytest.mark.parametrize("break_pct, hz", [(43, 5.26), (50, 4.87), (56, 4.60)])
def test_mechanical_mode_on_an_infinite_bus(break_pct, hz):
    """docs/model.md 12: infinite bus at the terminals, 15 m/s: 5.26 / 4.87 / 4.60 Hz."""
    spec = wg.DeviceSpec("wt", "1", "two_inertia", 1, load_turbine(CONFIG / "turbines" / f"windpact_break{break_pct}.yaml"),
                         load_generator(GEN))
    assert park.mechanical_mode_hz(spec, 15.0) == pytest.approx(hz, abs=0.006)


# --- files ---------------------------------------------------------------------------------

def _same_text(path, expected):
    """The committed file equals the generated text (numbers compared to 1e-9 relative, so that
    a last-digit difference of the platform's arithmetic does not fail the check)."""
    actual = path.read_text()
    if actual == expected:
        return
    number = r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?"
    assert re.sub(number, "#", actual) == re.sub(number, "#", expected), \
        f"{path} is out of date; regenerate it (scripts/make_equivalent_doc.py)"
    for x, y in zip(re.findall(number, actual), re.findall(number, expected)):
        assert float(x) == pytest.approx(float(y), rel=1e-9, abs=1e-12), f"{path}: {x} != {y}; regenerate it"


def test_example4_equivalent_files_are_up_to_date():
    files = render_equivalent(plan_equivalent(load_scenario(EX4)), EX4_EQ)
    assert set(files) == {EX4_EQ, CONFIG / "networks" / "example4_equivalent.yaml",
                          CONFIG / "turbines" / "example4_equivalent_eq1.yaml",
                          CONFIG / "generators" / "example4_equivalent_eq1.yaml"}
    for path, text in files.items():
        _same_text(path, text)
    header = EX4_EQ.read_text()
    assert "wind-emulator equivalent example4_detailed.yaml -o example4_equivalent.yaml" in header
    assert "group 1 -> device eq1 at bus 1700: 21 devices, 21 turbines" in header


def test_mixed_park_files_are_up_to_date():
    for path, text in mixed20_files(CONFIG).items():
        _same_text(path, text)


def test_equivalent_command_writes_next_to_a_loose_output(tmp_path, capsys):
    assert "equivalent" in COMMANDS
    assert run_command("equivalent", [str(EX4), "-o", str(tmp_path / "eq.yaml"), "--collector", "parallel"]) == 0
    out = capsys.readouterr().out
    assert "21 devices lumped into 1 equivalent device" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["eq.yaml", "eq_eq1_generator.yaml",
                                                          "eq_eq1_turbine.yaml", "eq_network.yaml"]
    sc = load_scenario(tmp_path / "eq.yaml")
    assert [d.n_turbines for d in sc.devices] == [21] and "--collector parallel" in (tmp_path / "eq.yaml").read_text()


def test_park_on_a_network_without_base_is_written_flat(tmp_path):
    """Feeders in a network file without `base:` (two turbines behind 0.69/34.5 kV pad-mounts and
    lines to a collector bus with a shunt, an infinite bus behind it): the equivalent network is
    the whole case without the feeders, plus the equivalent branch; it loads and runs."""
    (tmp_path / "net.yaml").write_text("""network:
  name: flat
  buses:
    - {id: inf, base_kv: 69.0, type: infinite, v_pu: 1.0}
    - {id: c, base_kv: 34.5}
    - {id: t1, base_kv: 0.69}
    - {id: h1, base_kv: 34.5}
    - {id: t2, base_kv: 0.69}
  branches:
    - {id: park, from_bus: c, to_bus: inf, r_pu: 0.0, x_pu: 0.2}
    - {id: pad1, from_bus: t1, to_bus: h1, r_pu: 0.5714, x_pu: 3.4286}
    - {id: line1, from_bus: h1, to_bus: c, r_pu: 0.0336, x_pu: 0.0672}
    - {id: f2, from_bus: t2, to_bus: c, r_pu: 0.6050, x_pu: 3.4958}
  shunts:
    - {id: cap, bus: c, b_pu: 0.05}
""")
    (tmp_path / "park.yaml").write_text(f"""scenario:
  name: flat_park
  network: net.yaml
  duration_s: 1.0
  devices:
    - {{name: a, bus: t1, turbine: {T50}, generator: {GEN}, wind_mps: 13.0}}
    - {{name: b, bus: t2, turbine: {T50}, generator: {GEN}, wind_mps: 9.0}}
  events:
    - {{kind: apply_fault, target: c, at_s: 0.5, duration_cycles: 3, x_pu: 0.05}}
""")
    sc = load_scenario(tmp_path / "park.yaml")
    plan = plan_equivalent(sc, collector="parallel")
    assert plan.removed_buses == {"t1", "h1", "t2"} and plan.removed_branches == {"pad1", "line1", "f2"}
    (g,) = plan.groups
    z1, z2 = complex(0.5714 + 0.0336, 3.4286 + 0.0672), complex(0.6050, 3.4958)
    assert g.z_collector_pu == pytest.approx(1 / (1 / z1 + 1 / z2), rel=1e-12)
    assert g.z_alternatives_pu["split"] == pytest.approx(
        1 / (1 / complex(0.5714, 3.4286) + 1 / z2) + complex(0.0336, 0.0672) * g.members[0].s_out_pu.real ** 2
        / (g.members[0].s_out_pu.real + g.members[1].s_out_pu.real) ** 2, rel=1e-12)
    write_equivalent(plan, tmp_path / "eq.yaml")
    text = (tmp_path / "eq_network.yaml").read_text()
    assert "base:" not in text and "{id: cap, bus: c, b_pu: 0.05}" in text
    eq = load_scenario(tmp_path / "eq.yaml")
    assert [b.id for b in eq.case.buses] == ["inf", "c", "c00"]
    assert simulate(eq).status == "finished"


# --- bad input -----------------------------------------------------------------------------

def _variant_turbine(tmp_path, name, **changes):
    """The 50 % turbine with its drive train given in pu (same values) and some fields changed."""
    t, g = load_turbine(T50), load_generator(GEN)
    h1, h2, k_pu, d_pu = drive_train_pu_values(t, g)
    fields = {**dict(n_blades=t.n_blades, blade_length_m=t.blade_length_m, hub_radius_m=t.hub_radius_m,
                     rated_speed_rpm=t.rated_speed_rpm, air_density_kg_m3=t.air_density_kg_m3), **changes}
    lines = ["turbine:", f"  name: {name}"] + [f"  {k}: {v!r}" for k, v in fields.items()] + [
        "  cp_table:", f"    tip_speed_ratio: {list(t.cp_table.tip_speed_ratio)}", f"    cp: {list(t.cp_table.cp)}",
        "  drive_train_pu:", f"    h1_s: {h1!r}", f"    h2_s: {h2!r}", f"    k_pu: {k_pu!r}", f"    d_pu: {d_pu!r}"]
    path = tmp_path / f"{name}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _two_turbine_park(tmp_path, turbine_b):
    base = _variant_turbine(tmp_path, "base")
    sites = [Site(str(base), str(GEN), 11.0, 1.0), Site(str(turbine_b), str(GEN), 11.0, 2.0)]
    sp, _ = write_park(sites, tmp_path / "park.yaml", tmp_path / "park_net.yaml", FIG7)
    return load_scenario(sp)


def test_different_blade_counts_in_one_group_are_refused(tmp_path):
    sc = _two_turbine_park(tmp_path, _variant_turbine(tmp_path, "two_blades", n_blades=2))
    with pytest.raises(EquivalentError, match=r"group 1 \(wt01, wt02\): the turbines have different blade "
                                              r"count N: 3 \(wt01.*2 \(wt02"):
        plan_equivalent(sc)   # same pu mechanics: the same natural frequency, one group


def test_different_gear_ratios_in_one_group_are_refused(tmp_path, capsys):
    sc = _two_turbine_park(tmp_path, _variant_turbine(tmp_path, "slow", rated_speed_rpm=16.0))
    with pytest.raises(EquivalentError, match=r"group 1 \(wt01, wt02\): the turbines have different gear "
                                              r"ratio N_g: 197\.802 \(wt01.*; 225 \(wt02"):
        plan_equivalent(sc, one_group=True)
    assert run_command("equivalent", [str(sc.path), "-o", str(tmp_path / "eq.yaml"), "--one-group"]) == 2
    err = capsys.readouterr().err
    assert "wind-emulator equivalent: error: group 1 (wt01, wt02): the turbines have different gear ratio" in err
    assert not (tmp_path / "eq.yaml").exists()
    assert issubclass(EquivalentError, ConfigError)


@pytest.mark.parametrize("transformer, shown", [("ratio: 1.025", "1.025 at 0 deg"), ("shift_deg: 30.0", "1 at 30 deg")])
def test_a_feeder_transformer_off_nominal_is_refused(tmp_path, transformer, shown):
    """The collector reduction sums series impedances: a feeder with a tap or a phase shift is refused."""
    (tmp_path / "net.yaml").write_text(f"""network:
  name: tapped
  buses:
    - {{id: inf, base_kv: 34.5, type: infinite, v_pu: 1.0}}
    - {{id: t1, base_kv: 0.69}}
  branches:
    - {{id: pad1, from_bus: t1, to_bus: inf, r_pu: 0.5714, x_pu: 3.4286, {transformer}}}
""")
    (tmp_path / "park.yaml").write_text(f"""scenario:
  name: tapped_park
  network: net.yaml
  duration_s: 1.0
  devices:
    - {{name: a, bus: t1, turbine: {T50}, generator: {GEN}, wind_mps: 13.0}}
""")
    with pytest.raises(EquivalentError, match=rf"device a: feeder branch 'pad1' has an off-nominal ratio {shown}; "
                                              r"only 1 at 0 deg is supported"):
        plan_equivalent(load_scenario(tmp_path / "park.yaml"))


def test_events_on_a_member_are_refused(tmp_path):
    sc = load_scenario(EX3)
    data = dataclasses.replace(sc.data, events=sc.data.events + (dataclasses.replace(
        sc.data.events[0], kind="set_wind", target="wt01", at_s=2.0, wind_mps=9.0),))
    with pytest.raises(EquivalentError, match=r"events\[3\] \(set_wind wt01\) acts on one turbine"):
        plan_equivalent(dataclasses.replace(sc, data=data))


# --- example 4 and the mixed park ----------------------------------------------------------

def _doc_percent(pattern):
    """A percentage reported in docs/example4_equivalent.md (first match of `pattern`)."""
    m = re.search(pattern, DOC.read_text())
    assert m, f"{DOC} does not report {pattern!r}; regenerate it (scripts/make_equivalent_doc.py)"
    return float(m.group(1)) / 100.0


@pytest.fixture(scope="module")
def example4():
    ra, rb = simulate(load_scenario(EX4)), simulate(load_scenario(EX4_EQ))
    events = [e.t_s for e in ra.events]
    return {n: cmp.compare_series(cmp.series_from_run(ra, n), cmp.series_from_run(rb, n), events) for n in (P, V)}


def test_example4_equivalent_meets_the_limits(example4):
    """The issue's limits: NRMSE of P(17->16) <= 2 %, of |V17| <= 0.5 %, first-swing peak of P
    within 3 % (its value); the peak's deviation is the expected failure below. The document
    comparisons check that docs/example4_equivalent.md reports the current runs (a consistency
    check of the document, not of the physics)."""
    p, v = example4[P], example4[V]
    # these are the product's acceptance limits, not a method error: measured NRMSE 0.33 % (P) and
    # 0.35 % (V), peak value 1.8 %. The equivalent's own error has no closed form; the identity
    # tests above bound what is exact (identical turbines reproduce the detailed park to the
    # lockstep's error)
    assert p.nrmse <= 0.02
    assert v.nrmse <= 0.005
    assert abs(p.peak_value_error) <= 0.03
    assert p.peak_a[0] == pytest.approx(p.peak_b[0], abs=0.02)   # the same swing
    for key, measured in (("NRMSE of P\\(17->16\\), \\[0, 10\\] s", p.nrmse),
                          ("NRMSE of abs\\(V17\\), \\[0, 10\\] s", v.nrmse),
                          ("first-swing peak of P: error of the peak value", abs(p.peak_value_error)),
                          ("first-swing peak of P: error of the peak deviation", abs(p.peak_error))):
        assert _doc_percent(rf"\| {key} \| ([\d.]+) %") == pytest.approx(measured, abs=2e-5)


@pytest.mark.xfail(strict=True, reason=(
    "the paper's method misses this criterion: lumping turbines at 14, 11 and 8 m/s into one induction "
    "generator (eq. 7 data, one slip) changes the first swing; measured 4.77 % against the 3 % limit "
    "(the peak value itself is within 1.8 %; docs/example4_equivalent.md shows the running-slip variant "
    "at 0.09 %). strict: if a change makes it pass, this mark must go"))
def test_example4_first_swing_peak_deviation_within_3_percent(example4):
    """The first-swing peak's deviation from the pre-fault flow of P(17->16), equivalent against
    detailed park: the issue's 3 %."""
    assert abs(example4[P].peak_error) <= 0.03


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mixed")
    sc = load_scenario(MIXED)
    rd = simulate(sc)
    events = [e.t_s for e in rd.events]
    out = {}
    for tag, kwargs in (("per_frequency", {}), ("one_group", dict(one_group=True))):
        plan = plan_equivalent(sc, **kwargs)
        write_equivalent(plan, tmp / f"mixed_{tag}.yaml")
        rb = simulate(load_scenario(tmp / f"mixed_{tag}.yaml"))
        out[tag] = (plan, cmp.compare_series(cmp.series_from_run(rd, P), cmp.series_from_run(rb, P), events,
                                             window_s=(1.0, 4.0)))
    out["free_free"] = plan_equivalent(sc, frequency="free_free")
    return sc, out


def test_mixed_park_groups_by_break_point(mixed):
    sc, out = mixed
    plan = out["per_frequency"][0]
    assert len(plan.groups) == 2
    for g in plan.groups:
        assert len({m.spec.turbine.name for m in g.members}) == 1 and len(g.members) == 10
    assert {g.members[0].spec.turbine.name for g in plan.groups} == {"windpact_break43", "windpact_break56"}
    # the free-free frequency is 4 Hz for every break point (docs/model.md 9.3 calibrates K by eq. 2)
    assert len(out["free_free"].groups) == 1


def test_mixed_park_per_frequency_beats_one_group(mixed):
    """The paper's claim, tested as a finding: over [1, 4] s the per-frequency equivalent's
    NRMSE of P(17->16) is at least 25 % lower than the one-group equivalent's. It holds for this
    park (docs/example4_equivalent.md reports the numbers, checked here); if a change of the
    model made it fail, this test says so with the numbers instead of the method being tuned."""
    _, out = mixed
    pf, og = out["per_frequency"][1].nrmse, out["one_group"][1].nrmse
    reduction = 1.0 - pf / og
    assert _doc_percent(r"is ([\d.]+) % against [\d.]+ % for the one-group") == pytest.approx(pf, abs=2e-5)
    assert _doc_percent(r"against ([\d.]+) % for the one-group") == pytest.approx(og, abs=2e-5)
    assert reduction >= 0.25, f"finding does not hold: per frequency {pf:.4%}, one group {og:.4%}"
