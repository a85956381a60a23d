"""A process started by `wind-emulator run` ends by itself when `run` is gone.

`run` starts its children in sessions of their own (so that a Ctrl-C reaches them only through
it) and sets SUPERVISOR_ENV to its PID; if it is killed (kill -9) the children are re-parented,
and each one notices that its parent is no longer that PID at its next check (every wait loop
checks at least every 0.1 s, the grid once a second while it steps) and stops cleanly: the
recorder closes its bag. A process started otherwise (`ros2 run`, a launch file) has no such
variable and is never stopped by this.
"""
import os

SUPERVISOR_ENV = "WIND_EMULATOR_SUPERVISOR_PID"


def supervisor_gone() -> bool:
    """True when this process was started by a `run` that is no longer its parent."""
    pid = os.environ.get(SUPERVISOR_ENV)
    return bool(pid) and os.getppid() != int(pid)
