"""`wind-emulator compare` and its metrics (wind_emulator.analysis.comparison).

The metrics are checked on synthetic signals with closed-form answers; the command on two
short offline runs of example 3 (two-inertia vs one-inertia turbine, the paper's Fig. 8 pair),
written as bags, against the library's numbers on the same records.
"""
import re

import numpy as np
import pytest

from wind_emulator.analysis import comparison as cmp
from wind_emulator.analysis.signals import SignalError, load_recording, select_signal, signal_names
from wind_emulator.cli import COMMANDS
from wind_emulator.commands.compare import compare_recordings, default_signals
from wind_emulator.run_bag import write_run_bag
from wind_emulator.scenario import load_scenario
from wind_emulator.simulator import simulate

from test_park_equivalent import CONFIG, run_command

H = 1.0 / 240.0


def series(name, t, y):
    return cmp.Series(name, "MW", np.asarray(t, float), np.asarray(y, float))


def test_nrmse_and_max_error_closed_form():
    """B = A + c: RMS error c, range of A 2 (a full sine period) -> NRMSE c / 2."""
    t = np.arange(0, 2401) * H
    a = series("x", t, np.sin(2 * np.pi * 0.1 * t))
    b = series("x", t, a.values + 0.01)
    c = cmp.compare_series(a, b)
    assert c.nrmse == pytest.approx(0.01 / (a.values.max() - a.values.min()), rel=1e-12)
    assert c.max_error == pytest.approx(0.01, rel=1e-12)
    assert c.window_s == (0.0, 10.0)
    # a window: the range is A's over that window only
    c2 = cmp.compare_series(a, b, window_s=(0.0, 1.0))
    keep = t <= 1.0 + 1e-9
    assert c2.nrmse == pytest.approx(0.01 / np.ptp(a.values[keep]), rel=1e-12)


def test_other_step_is_interpolated():
    """B at h/2 holding a straight line: interpolation onto A's times is exact."""
    ta, tb = np.arange(0, 241) * H, np.arange(0, 481) * H / 2
    a, b = series("x", ta, 2 * ta), series("x", tb, 2 * tb + 0.1)
    t, ya, yb = cmp.aligned(a, b, (0.0, 1.0))
    assert np.allclose(yb - ya, 0.1, atol=1e-12)
    with pytest.raises(ValueError, match="not the window"):
        cmp.aligned(a, series("x", tb[:100], tb[:100]), (0.0, 1.0))


def test_first_swing_peak():
    """Pre-event value 20; the fault (1.0 s) pulls it to 0, after clearing (1.1 s) a swing
    +10 e^-2t sin(2 pi 2 t'): the peak is the swing's first maximum, not the fault-on dip."""
    t = np.arange(0, 1201) * H
    tc = t - 1.1
    swing = np.where(tc > 0, 10 * np.exp(-2 * tc) * np.sin(2 * np.pi * 2 * tc), 0.0)
    y = np.where((t > 1.0) & (t <= 1.1), 0.0, 20.0 + swing)
    a, b = series("p", t, y), series("p", t, 20.0 + 1.1 * (y - 20.0))
    c = cmp.compare_series(a, b, event_times=[1.0, 1.1])
    k = np.argmax(np.where(tc > 0, swing, -np.inf))
    assert c.peak_a == pytest.approx((t[k], swing[k]), rel=1e-12)
    assert c.pre_a == 20.0 and c.peak_error == pytest.approx(0.1, rel=1e-9)
    assert c.peak_value_error == pytest.approx(0.1 * swing[k] / (20 + swing[k]), rel=1e-9)
    assert cmp.disturbance([5.0, 1.0, 1.1]) == (1.0, 1.1)   # 5 s is not part of the disturbance


def test_modes_side_by_side():
    """Two runs, each two damped sinusoids after the event (B's slower and better damped): the
    fit finds each run's own frequencies and damping."""
    t = np.arange(0, 2401) * H
    tr = np.clip(t - 1.0, 0, None)

    def run(f1, sigma1, f2, sigma2):
        return 1.0 + np.where(t > 1.0, np.exp(-sigma1 * tr) * np.cos(2 * np.pi * f1 * tr)
                              + 0.3 * np.exp(-sigma2 * tr) * np.cos(2 * np.pi * f2 * tr), 0.0)
    a, b = series("s", t, run(1.5, 0.4, 4.5, 1.0)), series("s", t, run(1.4, 0.6, 4.2, 1.2))
    c = cmp.compare_series(a, b, event_times=[1.0])
    for modes, (f1, sigma1, f2) in ((c.modes_a, (1.5, 0.4, 4.5)), (c.modes_b, (1.4, 0.6, 4.2))):
        assert sorted(m.frequency_hz for m in modes) == pytest.approx([f1, f2], abs=1e-3)
        slow = next(m for m in modes if abs(m.frequency_hz - f1) < 0.01)
        # zeta = sigma / |s| of s = -sigma + j 2 pi f
        assert slow.damping_ratio == pytest.approx(sigma1 / np.hypot(sigma1, 2 * np.pi * f1), abs=1e-4)


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """Example 3 two-inertia (A) and one-inertia (B), 2.5 s, as bags."""
    tmp = tmp_path_factory.mktemp("compare")
    out = []
    for tag in ("two_inertia", "one_inertia"):
        sc = load_scenario(CONFIG / "scenarios" / f"example3_{tag}.yaml")
        result = simulate(sc, duration_s=2.5)
        write_run_bag(result, tmp / tag, sc)
        out.append((tmp / tag, result))
    return out


def test_compare_command_table_and_plot(bags, tmp_path, capsys):
    assert "compare" in COMMANDS
    (dir_a, run_a), (dir_b, run_b) = bags
    plot = tmp_path / "overlay.png"
    assert run_command("compare", [str(dir_a), str(dir_b), "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    # the window is the runs' own, 2.5 s (it said [0, 10] s whatever the runs' length)
    assert "NRMSE = RMS(B - A) over [0, 2.5] s (the whole run both cover) / (max - min of A over the same window)" in out
    rec_a, rec_b = load_recording(dir_a), load_recording(dir_b)
    names = default_signals(rec_a, rec_b)
    assert names == ["branch.T17-16.p_from_mw", "bus.17.v_pu", "wt01.generator_speed_pu", "wt01.blade_tip_speed_pu"]
    results, _, _ = compare_recordings(rec_a, rec_b, names)
    # the bag's numbers are the in-memory run's numbers (same metric on the same records)
    events = [e.t_s for e in run_a.events]
    direct = cmp.compare_series(cmp.series_from_run(run_a, names[0]), cmp.series_from_run(run_b, names[0]), events)
    assert results[0].nrmse == pytest.approx(direct.nrmse, rel=1e-9)
    row = re.search(r"P\(17->16\) \[MW\]\s+([\d.]+)\s+([\d.]+)", out)
    assert float(row.group(1)) == pytest.approx(100 * results[0].nrmse, abs=6e-4)
    assert float(row.group(2)) == pytest.approx(results[0].max_error, rel=1e-4)
    assert "Modes of P(17->16) [MW], matrix pencil in [1.0875, 2.5] s" in out
    assert "wt01.blade_tip_speed_pu [pu]" in out
    assert plot.stat().st_size > 10_000 and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_command_window_and_signals(bags, capsys):
    (dir_a, _), (dir_b, _) = bags
    assert run_command("compare", [str(dir_a), str(dir_b), "--signals", "bus.17.v_pu", "--window", "1", "2",
                 "--labels", "two", "one"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("A = two\nB = one\n") and "over [1, 2] s" in out and "P(17->16)" not in out


def test_compare_command_errors(bags, tmp_path, capsys):
    (dir_a, _), (dir_b, _) = bags
    assert run_command("compare", [str(dir_a), str(dir_b), "--signals", "bus.99.v_pu"]) == 1
    assert "unknown signal 'bus.99.v_pu'" in capsys.readouterr().err
    assert run_command("compare", [str(dir_a), str(tmp_path / "missing")]) == 1
    assert "wind-emulator compare: error:" in capsys.readouterr().err


def test_the_labels_compare_shows_are_accepted_as_signals(bags, capsys):
    """`compare` prints P(17->16) and |V17|; the same labels select the signals (and mean what the
    full names do: the same table row)."""
    (dir_a, _), (dir_b, _) = bags
    assert run_command("compare", [str(dir_a), str(dir_b), "--signals", "branch.T17-16.p_from_mw", "bus.17.v_pu"]) == 0
    by_name = capsys.readouterr().out
    assert run_command("compare", [str(dir_a), str(dir_b), "--signals", "P(17->16)", "|V17|"]) == 0
    by_label = capsys.readouterr().out
    assert by_label == by_name and "P(17->16) [MW]" in by_label and "|V17| [pu]" in by_label
    # the other end of the transformer: the flow into it at bus 16, P(16->17) = p_to_mw
    rec = load_recording(dir_a)
    assert select_signal(rec, "P(16->17)").name == "branch.T17-16.p_to_mw"
    assert run_command("compare", [str(dir_a), str(dir_b), "--signals", "Q(17->16)=branch.T17-16.q_from_mvar"]) == 0
    assert "Q(17->16) [Mvar]" in capsys.readouterr().out


def test_list_signals_names_every_signal_with_unit_and_label(bags, capsys):
    (dir_a, _), _ = bags
    assert run_command("analyze", [str(dir_a), "--list-signals"]) == 0
    out = capsys.readouterr().out
    rec = load_recording(dir_a)
    rows = {ln.split()[0]: ln.split()[1:] for ln in out.splitlines()[2:]}
    assert list(rows) == signal_names(rec) and len(rows) > 100
    assert rows["branch.T17-16.p_from_mw"] == ["MW", "P(17->16)"]
    assert rows["bus.17.v_pu"] == ["pu", "|V17|"]
    assert rows["wt01.generator_speed_pu"] == ["pu"]
    # parallel circuits 15-16: no label, only their ids tell them apart
    assert rows["branch.L15-16_1.p_from_mw"] == ["MW"]
    with pytest.raises(SignalError, match=r"unknown signal 'P\(15->16\)'"):
        select_signal(rec, "P(15->16)")
