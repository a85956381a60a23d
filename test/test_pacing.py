"""grid_bus.pacing.StepClock: the step time, overruns, the pacing deadlines and the progress line of
a live run, against a wall clock faked by hand (no sleeping, no processes)."""
import pytest

from grid_bus import pacing
from grid_bus.pacing import StepClock

H = 1.0 / 240.0


class FakeTime:
    def __init__(self):
        self.now = 100.0

    def monotonic(self):
        return self.now


class Logger:
    def __init__(self):
        self.warnings = []

    def warning(self, text):
        self.warnings.append(text)


@pytest.fixture
def wall(monkeypatch):
    fake = FakeTime()
    monkeypatch.setattr(pacing, "time", fake)
    return fake


def step(clock, wall, k, busy_s):
    clock.begin()
    wall.now += busy_s
    clock.end(k)


def test_a_paced_run_waits_to_each_step_end_and_counts_steps_over_budget(wall):
    log = Logger()
    clock = StepClock(H, 240, 1.0, log)
    clock.start()
    waits = []

    def wait(seconds):                 # the executor's spin: the fake wall moves on by what it was given
        waits.append(seconds)
        wall.now += seconds

    for k, busy in enumerate([0.001, 0.005, 0.001, 1.5]):     # 5 ms > h = 4.17 ms: an overrun; 1.5 s: a warning
        step(clock, wall, k, busy)
        clock.pace(k, wait)
    assert clock.overruns == 2
    # step 0 ends at t0 + h; step 1 (5 ms) overran and does not wait; step 2 waits to t0 + 3h, which
    # it reached 1 ms after t0 + h + 5 ms; step 3 overran
    assert waits == [pytest.approx(H - 0.001), pytest.approx(3 * H - (H + 0.005 + 0.001))]
    assert wall.now == pytest.approx(100.0 + 3 * H + 1.5)
    assert len(log.warnings) == 1 and "step 3" in log.warnings[0] and "took 1.500 s" in log.warnings[0]
    assert clock.times.n == 4 and clock.times.max_s == pytest.approx(1.5)


def test_a_new_rate_restarts_the_pacing_from_the_step_it_applies_to(wall):
    clock = StepClock(H, 2400, 1.0, Logger())
    clock.start()
    wall.now += 10.0                                           # far behind the wall clock at rate 1
    clock.set_rate(0.5, 7)
    waits = []
    clock.pace(7, lambda s: (waits.append(s), setattr(wall, "now", wall.now + s)))
    assert waits == [pytest.approx(H / 0.5)]                   # one step at half speed from now, not a catch-up


def test_free_running_never_waits_and_has_no_overruns(wall):
    clock = StepClock(H, 2400, 0.0, Logger())
    clock.start()
    step(clock, wall, 0, 0.5)
    clock.pace(0, lambda s: pytest.fail("a free-running run waited"))
    assert clock.overruns == 0


def test_progress_every_five_wall_seconds_with_the_tail_of_the_step_time(wall):
    clock = StepClock(H, 2400, 1.0, Logger())
    clock.start()
    assert not clock.progress_due()
    for k in range(1000):
        step(clock, wall, k, 0.002 if k % 100 else 0.02)
    wall.now = 100.0 + pacing.PROGRESS_EVERY_S
    assert clock.progress_due() and not clock.progress_due()
    line = clock.progress_line(1000, ", 1 device(s) lost")
    assert line.startswith("progress: t = 4.17 s of 10 s, real-time factor 0.833, overruns 10, step time p99.9 ")
    assert line.endswith("longest 20.000 ms, 1 device(s) lost")
    assert "p99 " in clock.figures(1000) and "max 20.000 ms" in clock.figures(1000)
