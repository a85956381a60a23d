"""The one-inertia model (eq. 9) is the two-inertia model (eq. 1) with an infinitely stiff shaft,
also in `eig`.

Independent of how `eig` linearises either model: the two-inertia electromechanical mode
converges to the one-inertia one as O(1/K) (the shaft mode's frequency grows as sqrt(K)), so its
Richardson extrapolation from K = 100 and K = 1000 pu (first-order in 1/K: f_1000 + (f_1000 - f_100) / 9)
is the one-inertia mode. Measured: the extrapolation agrees with the one-inertia mode to 1e-5
relative in frequency and damping ratio; the tolerance is 1e-4 (the O(1/K^2) remainder at
K = 100 is of order (2 Hz / 24 Hz)^4, below 1e-4). A linearisation that holds the one-inertia
wind torque P_aero / w1 at its initial speed (theta1 and w1 frozen instead of following w2)
misses by 0.33 % in frequency.
"""
import pathlib

import pytest
import yaml

from wind_emulator.model.turbine import drive_train_pu_values, load_generator, load_turbine
from wind_emulator.scenario import load_scenario
from wind_emulator.small_signal import linearise, modes

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"
BASE = CONFIG / "scenarios" / "xe0065_one_inertia.yaml"     # one turbine behind X_e = 0.065 pu, 12 m/s
TURBINE = CONFIG / "turbines" / "windpact_break50.yaml"
GENERATOR = CONFIG / "generators" / "ig_1p68.yaml"
STIFF_K_PU = (100.0, 1000.0)
REL_TOL = 1e-4


def electromechanical_mode(scenario_path):
    """(frequency [Hz], damping ratio) of the slowest oscillatory mode (the 1.9 Hz swing)."""
    oscillatory = [m for m in modes(*linearise(load_scenario(scenario_path))) if m.frequency_hz > 0.1]
    m = min(oscillatory, key=lambda m: m.frequency_hz)
    return m.frequency_hz, m.damping_ratio


def two_inertia_copy(tmp_path, k_pu):
    """The base scenario with a two-inertia turbine of the same H1, H2 and shaft stiffness k_pu."""
    h1, h2, _, _ = drive_train_pu_values(load_turbine(TURBINE), load_generator(GENERATOR))
    turbine = yaml.safe_load(TURBINE.read_text())
    turbine["turbine"].pop("drive_train_physical")
    turbine["turbine"]["drive_train_pu"] = dict(h1_s=float(h1), h2_s=float(h2), k_pu=k_pu, d_pu=0.0)
    t_path = tmp_path / f"stiff_{k_pu:g}.yaml"
    t_path.write_text(yaml.safe_dump(turbine))
    doc = yaml.safe_load(BASE.read_text())
    sc = doc["scenario"]
    sc["network"] = str((BASE.parent / sc["network"]).resolve())
    sc["devices"][0].update(model="two_inertia", turbine=str(t_path), generator=str(GENERATOR))
    path = tmp_path / f"two_inertia_k{k_pu:g}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_one_inertia_eig_is_the_stiff_shaft_limit_of_the_two_inertia_eig(tmp_path):
    (f_soft, z_soft), (f_stiff, z_stiff) = (electromechanical_mode(two_inertia_copy(tmp_path, k)) for k in STIFF_K_PU)
    f_limit, z_limit = f_stiff + (f_stiff - f_soft) / 9.0, z_stiff + (z_stiff - z_soft) / 9.0
    f_one, z_one = electromechanical_mode(BASE)
    assert f_one == pytest.approx(f_limit, rel=REL_TOL), (f_one, f_limit, f_soft, f_stiff)
    assert z_one == pytest.approx(z_limit, rel=REL_TOL), (z_one, z_limit, z_soft, z_stiff)
    # the stiff-shaft runs are themselves converging (not two equal wrong numbers)
    assert abs(f_stiff - f_limit) < abs(f_soft - f_limit) / 5.0
