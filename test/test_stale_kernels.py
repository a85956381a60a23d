"""A compiled kernel never outlives an edit of the physics it was compiled from (grid_bus/jit.py).

numba checks a cached kernel against its own file only: `device_rates` (wind_generator.py) has
drive_train.py's shaft torque compiled into it, so after an edit of drive_train.py alone it used
to run the old equation until the cache was cleared by hand. Here a copy of the packages is run
twice in fresh processes: once as shipped, then after the shaft torque of eq. (1) in
drive_train.py is doubled. The accelerations must follow the edit, worked out by hand from the
first run's numbers: with the shaft torque T_s doubled, dw1/dt = (T_w - 2 T_s) / 2H1 and
dw2/dt = (2 T_s - T_e - T_b) / 2H2.
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
GENERATOR = ROOT / "config" / "generators" / "ig_1p68.yaml"
TURBINE = ROOT / "config" / "turbines" / "windpact_break50.yaml"
SHAFT = "    return k_pu * (th1 - th2) + d_pu * (w1 - w2)\n"

PROBE = f"""
import json
import numpy as np
from wind_emulator.model import wind_generator as wg, drive_train as dt
from wind_emulator.model.turbine import load_generator, load_turbine
p = wg.build_params([wg.DeviceSpec("d", "1", "two_inertia", 1, load_turbine({str(TURBINE)!r}),
                                   load_generator({str(GENERATOR)!r}))])
v = np.ones(1, dtype=complex)
p_aero = wg.aerodynamic_power_pu(np.array([12.0]), p)
x, _ = wg.initial_state(v, p_aero, p)
x[wg.THETA1] += 0.01                      # off equilibrium: the shaft is twisted further
u = wg.DeviceInputs(p_aero, np.zeros(1), np.array([12.0]))
dx = wg.derivatives(x, v, u, p)
j = 0
pk = p.packed
shaft = float(dt.shaft_torque_pu(x[wg.THETA1, j], x[wg.THETA2, j], x[wg.W1, j], x[wg.W2, j], pk[wg.K, j], pk[wg.D, j]))
print(json.dumps(dict(dw1=float(dx[wg.W1, j]), dw2=float(dx[wg.W2, j]), shaft=shaft, h1=float(pk[wg.H1, j]),
                      h2=float(pk[wg.H2, j]))))
"""


def probe(src):
    env = dict(os.environ, PYTHONPATH=str(src))
    env.pop("NUMBA_CACHE_DIR", None)
    res = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, timeout=300)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_an_edit_of_a_called_model_function_recompiles_the_kernels_that_call_it(tmp_path):
    src = tmp_path / "src"
    for pkg in ("grid_bus", "wind_emulator"):
        shutil.copytree(ROOT / "src" / pkg / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = probe(src)
    again = probe(src)                                     # the second process loads the cache
    assert again == before
    assert any((src / "grid_bus" / "__pycache__").glob("numba-*/**/*.nbi")), "no kernel was cached"
    drive_train = src / "wind_emulator" / "model" / "drive_train.py"
    text = drive_train.read_text()
    assert text.count(SHAFT) == 1
    drive_train.write_text(text.replace(SHAFT, "    return 2.0 * (k_pu * (th1 - th2) + d_pu * (w1 - w2))\n"))
    after = probe(src)
    s, h1, h2 = before["shaft"], before["h1"], before["h2"]
    assert after["shaft"] == pytest.approx(2 * s, rel=1e-12)
    # T_w = 2H1 dw1 + T_s and T_e + T_b = T_s - 2H2 dw2, from the first run (unchanged by the edit)
    t_w = 2 * h1 * before["dw1"] + s
    t_load = s - 2 * h2 * before["dw2"]
    assert after["dw1"] == pytest.approx((t_w - 2 * s) / (2 * h1), rel=1e-9, abs=1e-12)
    assert after["dw2"] == pytest.approx((2 * s - t_load) / (2 * h2), rel=1e-9, abs=1e-12)
    assert abs(after["dw1"] - before["dw1"]) > 1e-3        # the edit is visible (a twist of 0.01 rad)


def digest(src):
    env = dict(os.environ, PYTHONPATH=str(src))
    env.pop("NUMBA_CACHE_DIR", None)
    res = subprocess.run([sys.executable, "-c", "from grid_bus import jit; print(jit.source_digest())"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


def test_only_an_edit_of_a_kernel_source_starts_a_fresh_cache(tmp_path):
    """The cache is keyed on the kernels' sources only: an edit of the grid node or the command
    line keeps the compiled kernels (a fresh compile stalls a live run's step 0 for 7-11 s), an
    edit of a module a kernel's module imports (drive_train.py through wind_generator.py, the
    events a lockstep kernel module imports) does not."""
    src = tmp_path / "src"
    for pkg in ("grid_bus", "wind_emulator"):
        shutil.copytree(ROOT / "src" / pkg / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    first = digest(src)
    for rel in ("grid_bus/node.py", "wind_emulator/live.py", "wind_emulator/nodes/device_host.py"):
        (src / rel).write_text((src / rel).read_text() + "\n# an edit outside the kernels\n")
        assert digest(src) == first, rel
    for rel in ("wind_emulator/model/drive_train.py", "grid_bus/events/queue.py"):
        (src / rel).write_text((src / rel).read_text() + "\n# an edit of a kernel source\n")
        now = digest(src)
        assert now != first, rel
        first = now
