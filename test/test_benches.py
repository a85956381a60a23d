"""Every benchmark script of bench/ runs: its quick form (`<venv python> bench/X.py --quick`, a few
seconds of real measurements at reduced sizes) exits 0, which each script gives only when every
row of its tables was measured (no run failed, crashed or exited non-zero, every summary parsed).
No figure is judged: a bench fails only when something does not work, never because it is slow.
The scripts are discovered as bench/run_all.py discovers them (run_all.scripts()), so a new bench is
covered without being listed here; run_all.py itself is not run (it runs all the others) but its
discovery is checked, and bench/large_park.py (the case generator the benches import) is checked by
writing a small park and loading it. Each bench's output is printed (`pytest -s` shows the figures).
bench/multi_host.py needs root (network namespaces), as test/test_multi_host.py; skipped otherwise.
"""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from conftest import ROS_DOMAIN_ID, run_bounded

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYTHON = ROOT / ".venv" / "bin" / "python"
BENCH_TIMEOUT_S = 180.0
sys.path.insert(0, str(ROOT / "bench"))
import large_park  # noqa: E402
import run_all  # noqa: E402

NEEDS_ROOT = {"multi_host.py": os.geteuid() != 0 or shutil.which("ip") is None or shutil.which("unshare") is None}


def bench_env():
    """os.environ for a bench on this session's ROS domain (the benches that pick their own domain
    keep theirs, away from the tests' 1-100)."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(ROS_DOMAIN_ID)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return env


@pytest.mark.parametrize("script", run_all.scripts(), ids=lambda p: p.name)
def test_quick_form_runs(script):
    if NEEDS_ROOT.get(script.name):
        pytest.skip(f"{script.name} needs root, iproute2 and unshare (network namespaces)")
    cmd = [str(PYTHON), str(script), "--quick"]
    try:
        res = run_bounded(cmd, timeout_s=BENCH_TIMEOUT_S, env=bench_env(), cwd=ROOT)
    except subprocess.TimeoutExpired as err:
        print(f"$ {' '.join(cmd)}\n{err.output or ''}{err.stderr or ''}")
        raise
    print(f"$ {' '.join(cmd)}\n{res.stdout}{res.stderr}")
    assert res.returncode == 0, f"{script.name} --quick exited with status {res.returncode}:\n{res.stdout[-3000:]}" \
                                f"\n{res.stderr[-3000:]}"


def test_run_all_discovers_every_other_script():
    every = {p.name for p in (ROOT / "bench").glob("*.py")}
    assert {p.name for p in run_all.scripts()} == every - {"run_all.py", "large_park.py"}


def test_large_park_writes_a_scenario_that_loads(tmp_path):
    from wind_emulator.scenario import load_scenario
    sc = load_scenario(large_park.write_park(3, tmp_path, duration_s=2.0))
    assert [d.name for d in sc.data.devices] == ["wt0000", "wt0001", "wt0002"]
    assert sc.data.duration_s == 2.0 and len(sc.data.events) == 1
    assert {b.id for b in sc.case.buses} == {"grid", "coll", "t0", "t1", "t2"}
    short = load_scenario(large_park.scenario_copy(ROOT / "config/scenarios/example4_detailed.yaml",
                                                   tmp_path / "elsewhere.yaml", duration_s=2.0))
    assert short.data.duration_s == 2.0 and len(short.devices) == 21
