"""Shared test helpers: a ROS environment for child processes and a bounded subprocess runner.

- `ros_env` (fixture): a fresh copy of `os.environ` for a child process, with this session's
  own `ROS_DOMAIN_ID` (so that concurrent test runs on one machine do not hear each other) and
  without `_ROS_WHEELS_BOOTSTRAP_COMPLETE` (so that the child's ROS wheels bootstrap sets up
  its own library path). Modify it freely: every test gets its own copy.
- `run_bounded(cmd, timeout_s=..., env=..., cwd=...)`: run a command to completion, capturing
  text output; on timeout kill it and everything it started (by its process-group id, which
  is its PID) and raise `subprocess.TimeoutExpired` carrying the output so far. Import it
  (`from conftest import run_bounded`) or take the `bounded_run` fixture, which returns it.
"""
import os
import pathlib
import signal
import subprocess

import pytest
import yaml

from wind_emulator.live import kill_by_argument, processes_with_argument  # noqa: F401  (used by the tests)

#: This session's ROS domain, 1-100, derived from the pytest process's PID.
ROS_DOMAIN_ID = 1 + os.getpid() % 100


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
    for d in sc["devices"]:
        d["turbine"] = str((here / d["turbine"]).resolve())
        d["generator"] = str((here / d["generator"]).resolve())
    sc.update({k: v for k, v in changes.items() if v is not None})
    pathlib.Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))
    return pathlib.Path(path)
