"""Shared test helpers: a ROS environment for child processes and a bounded subprocess runner.

- `ros_env` (fixture): a fresh copy of `os.environ` for a child process, with this session's
  own `ROS_DOMAIN_ID` (so that concurrent test runs on one machine do not hear each other) and
  without `_ROS_WHEELS_BOOTSTRAP_COMPLETE` (so that the child's ROS wheels bootstrap sets up
  its own library path). Modify it freely: every test gets its own copy.
- `one_turbine_scenario(path, network, events, duration_s, ...)` and `weak_connection(dir, fault_steps,
  ...)`: scenario files of one turbine at bus `gen` (the verdict's tests, offline and live).
- `assert_no_crash_in_logs(run_dir)`: no process log of a live run holds a crash of the
  interpreter or of C++ under it (CRASH_SIGNS); the live tests' run helpers call it after every run.
- `run_bounded(cmd, timeout_s=..., env=..., cwd=...)`: run a command to completion, capturing
  text output; on timeout kill it and everything it started (by its process-group id, which
  is its PID) and raise `subprocess.TimeoutExpired` carrying the output so far. Import it
  (`from conftest import run_bounded`) or take the `bounded_run` fixture, which returns it.
"""
import itertools
import os
import pathlib
import re
import signal
import subprocess

import pytest
import yaml

from wind_emulator.live import kill_by_argument, processes_with_argument  # noqa: F401  (used by the tests)

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: This session's ROS domain, 1-100, derived from the pytest process's PID.
ROS_DOMAIN_ID = 1 + os.getpid() % 100
#: what a crashed process leaves in its log: faulthandler's dump (rclpy's EventsExecutor enables
#: it), an uncaught C++ exception, a segmentation fault
CRASH_SIGNS = ("Fatal Python error", "terminate called", "Segmentation fault")


def assert_no_crash_in_logs(run_dir):
    """No *.log of a live run's directory holds one of CRASH_SIGNS (a process that crashed at its
    end still exits with the status its run earned, so the status alone does not show it)."""
    crashes = [f"{log.name}: {line.strip()}" for log in sorted(pathlib.Path(run_dir).glob("*.log"))
               for line in log.read_text(errors="replace").splitlines() if any(s in line for s in CRASH_SIGNS)]
    assert not crashes, "a process of the run crashed:\n" + "\n".join(crashes)


def run_bounded(cmd, *, timeout_s, env=None, cwd=None):
    """Run `cmd` (a list) and wait at most `timeout_s` [s] for it to end.

    Returns a `subprocess.CompletedProcess` with text `stdout` and `stderr`. The child runs in a
    new session, so on timeout `os.killpg(pid, SIGKILL)` ends it and its own children; then
    `subprocess.TimeoutExpired` is raised with the output collected until then.
    """
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=cwd, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        try:
            out, err = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:  # a grandchild left the group and holds the pipes
            proc.kill()
            out, err = "", ""
        raise subprocess.TimeoutExpired(cmd, timeout_s, output=out, stderr=err) from None
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


@pytest.fixture
def ros_env():
    """A copy of os.environ for ROS child processes (see the module docstring)."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(ROS_DOMAIN_ID)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    return env


def raises_at(path, text):
    """pytest.raises for a ConfigError whose message contains 'PATH: text' literally."""
    from grid_bus.schema import ConfigError
    return pytest.raises(ConfigError, match=re.escape(f"{path}: {text}"))


_test_domains = itertools.count()


def unique_domain() -> int:
    """A ROS domain for one test alone: 101-232 (the session's own, ROS_DOMAIN_ID, is 1-100),
    different for every call of this session (one counter for every test file)."""
    return 101 + (os.getpid() * 31 + next(_test_domains)) % 132


@pytest.fixture
def env(ros_env):
    """ros_env on a ROS domain of this test alone (unique_domain)."""
    return dict(ros_env, ROS_DOMAIN_ID=str(unique_domain()))


@pytest.fixture
def bounded_run():
    """The `run_bounded` function, for tests that prefer a fixture to an import."""
    return run_bounded


def derived_scenario(base, path, **changes):
    """A copy of scenario `base` at `path` with absolute data paths and the `scenario:` keys in
    `changes` that are not None replaced (e.g. name, duration_s, events); returns the path."""
    doc = yaml.safe_load(pathlib.Path(base).read_text())
    sc = doc["scenario"]
    here = pathlib.Path(base).parent
    sc["network"] = str((here / sc["network"]).resolve())
    for d in sc.get("devices") or []:
        for data_file in ("turbine", "generator", "protection"):
            if d.get(data_file):
                d[data_file] = str((here / d[data_file]).resolve())
    sc.update({k: v for k, v in changes.items() if v is not None})
    pathlib.Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))
    return pathlib.Path(path)


def one_turbine_scenario(path, network, events, duration_s, wind_mps=15.0, extra="", protection=None):
    """A scenario of one two-inertia turbine wt01 (config/turbines/windpact_break50.yaml,
    config/generators/ig_1p68.yaml) at bus `gen` of `network`; events: YAML flow mappings;
    extra: more `scenario:` lines (e.g. a stability section); protection: its protection file.
    Returns the path."""
    relays = f", protection: {protection}" if protection else ""
    lines = ["scenario:", f"  name: {pathlib.Path(path).stem}", f"  network: {network}", f"  duration_s: {duration_s}",
             "  devices:",
             f"    - {{name: wt01, bus: gen, turbine: {ROOT / 'config/turbines/windpact_break50.yaml'}, "
             f"generator: {ROOT / 'config/generators/ig_1p68.yaml'}, wind_mps: {wind_mps}{relays}}}",
             "  events:" if events else "  events: []"] + [f"    - {e}" for e in events]
    pathlib.Path(path).write_text("\n".join(lines) + "\n" + extra)
    return pathlib.Path(path)


def weak_network(directory, xe=0.15):
    """A 1 pu infinite bus `inf` and the generator terminals `gen` (0.69 kV) joined by X_e [pu on a
    1.68 MVA turbine's base; 0.15 pu is 8.9286 pu on 100 MVA]; returns the network file."""
    net = pathlib.Path(directory) / f"weak_{xe:g}.yaml"
    net.write_text(f"""network:
  name: weak
  buses:
    - {{id: "inf", name: infinite bus, base_kv: 0.69, type: infinite, v_pu: 1.0}}
    - {{id: "gen", name: generator terminals, base_kv: 0.69, type: pq}}
  branches:
    - {{id: "xe", from_bus: "inf", to_bus: "gen", r_pu: 0.0, x_pu: {xe * 100.0 / 1.68!r}}}
""")
    return net


def weak_connection(directory, fault_steps, duration_s=15.0, xe=0.15, h=1.0 / 240.0):
    """One turbine at 15 m/s behind X_e (weak_network) from a 1 pu infinite bus, a bolted terminal
    fault at t = 1 s for fault_steps steps of h."""
    directory = pathlib.Path(directory)
    net = weak_network(directory, xe)
    return one_turbine_scenario(directory / f"weak_{xe:g}_{fault_steps}.yaml", net,
                                [f"{{kind: apply_fault, target: gen, at_s: 1.0, duration_s: {fault_steps * h!r}}}"],
                                duration_s)


def turbine_with_capacitors(directory, kvar):
    """config/turbines/windpact_break50.yaml with capacitor_kvar (its blade table by absolute path)."""
    text = (ROOT / "config/turbines/windpact_break50.yaml").read_text().replace(
        "blade_csv: windpact_1p5mw_blade.csv", f"blade_csv: {ROOT / 'config/turbines/windpact_1p5mw_blade.csv'}")
    assert "capacitor_kvar" not in text and str(ROOT) in text
    path = directory / f"turbine_{kvar:g}kvar.yaml"
    path.write_text(text.replace("turbine:\n", f"turbine:\n  capacitor_kvar: {kvar!r}\n", 1))
    return path
