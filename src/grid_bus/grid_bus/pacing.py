"""Pacing and step time of a live run (docs/architecture.md section 3).

The step time is a step's whole work in the grid's process (the exchange, the grid half, the
outputs, recording in this process), the wait for the wall clock excepted; a paced step whose
work takes longer than its budget h / real-time factor is an overrun. `StepClock` paces the run
to the wall clock and keeps these figures for the progress line, the status and the summary.
"""
import time

from grid_bus.latency import LatencyStats
from grid_bus.supervision import PROGRESS_PREFIX

#: a step whose work takes longer than this is logged as a warning [s wall]: a stall of the machine or
#: of this process, or step kernels compiled at their first call (8.5-10.9 s at step 0 here, when
#: an edit of the sources had invalidated the compiled kernels, grid_bus.jit, and setup had not run)
LONG_STEP_S = 1.0
#: a progress line on stdout this often while stepping [s wall]
PROGRESS_EVERY_S = 5.0


class StepClock:
    """The wall clock of a run of n_steps steps of h [s] at real-time factor rtf (0 = as fast as
    possible; may change while the run steps: `set_rate`). `start()` when step 0 begins; per step,
    `begin()`, its work, `end(k)` (the step time and overruns), `pace(k, wait)`."""

    def __init__(self, h: float, n_steps: int, rtf: float, logger):
        self.h, self.n_steps, self.rtf, self.logger = h, n_steps, rtf, logger
        self.times = LatencyStats()
        self.overruns = 0
        self.t_start = None
        self.pace_from = (time.monotonic(), 0)   # (wall time, step) the pacing counts from
        self.t_step = 0.0
        self.next_progress = 0.0

    def start(self):
        self.t_start = time.monotonic()
        self.pace_from = (self.t_start, 0)
        self.next_progress = self.t_start + PROGRESS_EVERY_S

    def set_rate(self, rtf: float, from_step: int):
        """A new real-time factor from step `from_step` on: the pacing restarts there."""
        self.rtf = rtf
        self.pace_from = (time.monotonic(), from_step)

    def begin(self):
        self.t_step = time.monotonic()

    def end(self, k: int):
        """Step k's work is done: its step time, an overrun if it passed its budget, a warning if
        it took longer than LONG_STEP_S."""
        busy = time.monotonic() - self.t_step
        self.times.add(busy)
        if self.rtf > 0 and busy > self.h / self.rtf:
            self.overruns += 1
        if busy > LONG_STEP_S:
            self.logger.warning(f"step {k} (t = {k * self.h:.4f} s) took {busy:.3f} s of wall time"
                                + ("; the run catches up on the wall clock from here" if self.rtf > 0 else ""))

    def pace(self, k: int, wait):
        """After step k of a paced run, wait(seconds) (spinning) until its end on the wall clock."""
        if self.rtf <= 0:
            return
        t0, k0 = self.pace_from
        deadline = t0 + (k + 1 - k0) * self.h / self.rtf
        while (left := deadline - time.monotonic()) > 0:
            wait(left)

    def progress_due(self) -> bool:
        """Whether a progress line is due (every PROGRESS_EVERY_S of wall time)."""
        if time.monotonic() < self.next_progress:
            return False
        self.next_progress += PROGRESS_EVERY_S
        return True

    def real_time_factor(self, k: int) -> float:
        """Sim time of steps 0 .. k-1 per wall second since step 0 began (0 before)."""
        wall = time.monotonic() - self.t_start if self.t_start is not None else 0.0
        return k * self.h / wall if wall > 0 else 0.0

    def progress_line(self, k: int, extra: str = "") -> str:
        """One line of how the run goes (`wind-emulator run` shows it): PROGRESS_PREFIX, then sim
        time, real-time factor so far, overruns, the p99.9 and longest step time, then `extra`."""
        return (f"{PROGRESS_PREFIX}t = {k * self.h:.2f} s of {self.n_steps * self.h:g} s, real-time factor "
                f"{self.real_time_factor(k):.3g}, overruns {self.overruns}, step time p99.9 "
                f"{self.times.percentile_s(99.9) * 1e3:.3f} ms, longest {self.times.max_s * 1e3:.3f} ms{extra}")

    def figures(self, k: int) -> str:
        """The summary's figures: real-time factor, overruns, step time median, p99, p99.9, max."""
        t = self.times
        return (f"real-time factor {self.real_time_factor(k):.3g}, overruns {self.overruns}, "
                f"step time median {t.percentile_s(50) * 1e3:.3f} ms, p99 {t.percentile_s(99) * 1e3:.3f} ms, "
                f"p99.9 {t.percentile_s(99.9) * 1e3:.3f} ms, max {t.max_s * 1e3:.3f} ms")
