"""Switched capacitor banks of a park (docs/protection.md, "Switched banks"): N steps of Q at a
bus, switched by hand (a `switch_bank` event: a scenario's, or the /grid/switch_bank service's)
or by the bank's voltage controller.

A bank of n steps of Q_step [Mvar at 1 pu] with s steps in is the shunt susceptance
B = s Q_step / S_sys at its bus [pu, system base] (Q = B |V|^2), in the power flow (its initial
steps) and in the dynamics. Its controller, if it has one, watches |V| at its bus (or another)
at each step's last solution, a deadband [v_low, v_high] and a time delay: after |V| has stayed
below v_low for delay_s it switches one step in (if one is left), above v_high for delay_s one
step out; the timer restarts after each switching and while a switching is pending. A decision
at step k acts at step k + 1 (a switch_bank event, requester "bank_controller").
"""
from dataclasses import dataclass

import numpy as np

from grid_bus.events import text as event_text
from grid_bus.jit import jit
from grid_bus.schema import ConfigError, param

#: the requester of the switchings a bank's own controller asks for
BANK_CONTROLLER = "bank_controller"


@dataclass(frozen=True)
class BankController:
    """A bank's voltage controller: deadband and time delay."""
    v_low_pu: float = param("pu", "switch a step in after |V| has stayed below this for delay_s", (0.5, 1.5))
    v_high_pu: float = param("pu", "switch a step out after |V| has stayed above this for delay_s", (0.5, 1.5))
    delay_s: float = param("s", "time delay of each switching", (0.0, 600.0))
    bus: str = param("", "bus whose voltage it controls (empty: the bank's own)", default="")

    def validate(self):
        if not self.v_low_pu < self.v_high_pu:
            raise ConfigError(f"controller: v_low_pu = {self.v_low_pu:g} must be below v_high_pu = {self.v_high_pu:g}")


@dataclass(frozen=True)
class CapacitorBank:
    """A switched capacitor bank: `steps` steps of `step_mvar` at `bus`, `steps_on` in at t = 0."""
    id: str = param("", "bank id")
    bus: str = param("", "bus id")
    steps: int = param("-", "number of steps", (1, 100))
    step_mvar: float = param("Mvar", "reactive power of one step at 1 pu voltage", (0.0, 10000.0), open_low=True)
    steps_on: int = param("-", "steps in at t = 0", (0, 100), default=0)
    controller: BankController | None = param(doc="voltage controller (none: switched by hand only)", default=None)

    def validate(self):
        if self.steps_on > self.steps:
            raise ConfigError(f"capacitor bank {self.id!r}: steps_on = {self.steps_on} is more than its {self.steps} steps")


@jit
def control(k, h, v_bus, bus, v_low, v_high, delay, on, steps_max, since_low, since_high, pending, decided):
    """The controllers at step k (module docstring) on the bus voltages v_bus: decided[b] = the
    steps bank b is to have (-1: none); returns how many decided. Arrays over banks; a bank
    without a controller has a nan delay."""
    n = 0
    for b in range(bus.size):
        decided[b] = -1
        if not np.isfinite(delay[b]) or pending[b]:
            since_low[b] = since_high[b] = -1
            continue
        v = abs(v_bus[bus[b]])
        if v < v_low[b] and on[b] < steps_max[b]:
            if since_low[b] < 0:
                since_low[b] = k
            if (k - since_low[b]) * h >= delay[b] - 1e-9:
                decided[b] = on[b] + 1
        else:
            since_low[b] = -1
        if v > v_high[b] and on[b] > 0:
            if since_high[b] < 0:
                since_high[b] = k
            if (k - since_high[b]) * h >= delay[b] - 1e-9:
                decided[b] = on[b] - 1
        else:
            since_high[b] = -1
        if decided[b] >= 0:               # the timers start again once it has acted
            pending[b] = True
            since_low[b] = since_high[b] = -1
            n += 1
    return n


class Banks:
    """The banks of a case in a run: their steps in, their susceptances, their controllers' state."""

    def __init__(self, case, idx: dict):
        banks = case.capacitor_banks
        self.ids = [b.id for b in banks]
        self.index = {b.id: j for j, b in enumerate(banks)}
        self.bus = np.array([idx[b.bus] for b in banks], dtype=np.int64)
        self.step_b = np.array([b.step_mvar / case.base_mva for b in banks], dtype=float)
        self.steps_max = np.array([b.steps for b in banks], dtype=np.int64)
        self.on = np.array([b.steps_on for b in banks], dtype=np.int64)
        ctl = [b.controller for b in banks]
        self.controlled = any(c is not None for c in ctl)
        self.settings = (
            np.array([idx[c.bus or b.bus] if c else 0 for b, c in zip(banks, ctl)], dtype=np.int64),
            np.array([c.v_low_pu if c else 0.0 for c in ctl], dtype=float),
            np.array([c.v_high_pu if c else 0.0 for c in ctl], dtype=float),
            np.array([c.delay_s if c else np.nan for c in ctl], dtype=float))
        n = len(banks)
        self.state = (np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64), np.zeros(n, dtype=np.bool_),
                      np.full(n, -1, dtype=np.int64))

    def shunts(self, n_bus: int) -> np.ndarray:
        """The banks' admittance jB per bus with their steps in now (complex (n_bus,)) [pu]."""
        y = np.zeros(n_bus, dtype=complex)
        np.add.at(y, self.bus, 1j * self.on * self.step_b)
        return y

    def switch(self, bank: str, steps: int) -> str:
        """Set a bank's steps in (checked here: EventError-worthy text as ValueError); its description."""
        j = self.index.get(bank)
        if j is None:
            raise ValueError(f"{bank!r} is not a capacitor bank of this case (banks: {', '.join(self.ids) or 'none'})")
        if not 0 <= steps <= self.steps_max[j]:
            raise ValueError(f"bank {bank!r}: steps = {steps} is outside [0, {int(self.steps_max[j])}]")
        before = int(self.on[j])
        self.on[j] = steps
        self.state[2][j] = False                 # pending: the decision acted
        if steps == before:
            return f"capacitor bank {bank} already at {steps} of {int(self.steps_max[j])} steps: no change"
        return event_text.switch_bank(bank, steps, int(self.steps_max[j]), before)

    def decide(self, k: int, h: float, v_bus) -> list:
        """[(bank id, steps)] its controllers decide at step k (to act at k + 1)."""
        if not self.controlled:
            return []
        since_low, since_high, pending, decided = self.state
        control(k, h, v_bus, *self.settings, self.on, self.steps_max, since_low, since_high, pending, decided)
        return self.decisions()

    def decisions(self) -> list:
        """[(bank id, steps)] of the controllers' last decisions (`control`)."""
        decided = self.state[3]
        return [(self.ids[b], int(decided[b])) for b in np.flatnonzero(decided >= 0)]

    def kernel(self) -> tuple:
        """(controlled, settings, on, steps_max, state) for `control` in a compiled loop."""
        return self.controlled, self.settings, self.on, self.steps_max, self.state
