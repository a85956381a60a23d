"""A process started by `wind-emulator run` ends by itself when `run` is gone.

`run` starts its children in sessions of their own (so that a Ctrl-C reaches them only through
it) and sets SUPERVISOR_ENV to its PID; if it is killed (kill -9) the children are re-parented,
and each one notices that its parent is no longer that PID at its next check (every wait loop
checks at least every 0.1 s, the grid once a second while it steps) and stops cleanly: the
recorder closes its bag. A process started otherwise (`ros2 run`, a launch file) has no such
variable and is never stopped by this.

`run` also tells the grid at once when its recorder process ends (RECORDER_ENDED_SIGNAL): DDS
notices a killed participant only when its lease runs out (20 s by default), so without this
the grid would find out only when its hold for the recorder times out.

What `run` reads from a child's log is named here too: the grid's progress lines start with
PROGRESS_PREFIX, and the first of them, when the devices are initialised and stepping begins,
with STARTED_PREFIX (`run` adds how long its start-up took).
"""
import os
import pathlib
import signal
import socket

SUPERVISOR_ENV = "WIND_EMULATOR_SUPERVISOR_PID"
#: how the grid's progress lines on stdout start (`run` shows them as they come)
PROGRESS_PREFIX = "progress: "
STARTED_PREFIX = PROGRESS_PREFIX + "started: "
RECORDER_ENDED_SIGNAL = signal.SIGUSR1
_recorder_ended = []


#: /proc/<pid>/stat state letter -> what it says about a process that did not answer
_STATES = {"T": "is stopped (SIGSTOP, or a debugger)", "t": "is stopped by a debugger",
           "Z": "has ended (not yet reaped)", "X": "has ended", "D": "is blocked in the kernel (disk or network I/O)"}


def silent_process_cause(machine: str, pid: int) -> tuple[bool, str]:
    """(ended, why) of a process that did not answer, when it runs on this machine (`machine` is
    its hostname); (False, '') when it is elsewhere or unknown (pid 0)."""
    if pid <= 0 or machine != socket.gethostname():
        return False, ""
    try:
        state = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return True, f"its process (PID {pid}) has ended"
    if state in ("Z", "X"):
        return True, f"its process (PID {pid}) {_STATES[state]}"
    return False, f"its process (PID {pid}) {_STATES.get(state, 'is running but did not answer in time (an overloaded or paused machine?)')}"


def watch_for_recorder_end() -> None:
    """Note RECORDER_ENDED_SIGNAL from here on (call from the main thread)."""
    signal.signal(RECORDER_ENDED_SIGNAL, lambda *_: _recorder_ended.append(True))


def ignore_recorder_end() -> None:
    """Ignore RECORDER_ENDED_SIGNAL from here on (the run is over: the recorder ends with it; an
    ignored signal stays ignored while the interpreter shuts down, a handled one would kill it)."""
    signal.signal(RECORDER_ENDED_SIGNAL, signal.SIG_IGN)


def recorder_ended() -> bool:
    """True once `run` has signalled that the run's recorder process ended."""
    return bool(_recorder_ended)


def supervisor_gone() -> bool:
    """True when this process was started by a `run` that is no longer its parent."""
    pid = os.environ.get(SUPERVISOR_ENV)
    return bool(pid) and os.getppid() != int(pid)
