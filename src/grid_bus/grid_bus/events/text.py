"""How an applied event is described on /grid/events, and read back: one writer and one reader per
kind, so that a bag's scenario can be rebuilt from its events (wind_emulator.bag.provenance).

    apply_fault   "three-phase fault at bus B (bolted)" or "... (through R + jX pu)"
    set_wind      "wind of D to W m/s over R s"
    brake_pulse   "brake pulse T pu on D for S s"
    switch_bank   "capacitor bank K to S of N steps (from P)"

Numbers are written with repr, which reads back exactly. No ROS.
"""
import re

_NUMBER = r"([-+0-9.eEinfa]+)"
_FAULT_THROUGH = re.compile(rf"\(through {_NUMBER} \+ j{_NUMBER} pu\)$")
_SET_WIND = re.compile(rf"^wind of (\S+) to {_NUMBER} m/s over {_NUMBER} s$")
_BRAKE = re.compile(rf"^brake pulse {_NUMBER} pu on (\S+) for {_NUMBER} s$")
_BANK = re.compile(r"^capacitor bank (\S+) to ([0-9]+) of ([0-9]+) steps \(from ([0-9]+)\)$")
#: kind -> the form of its description (what an unreadable one is told it should look like)
FORMS = {"apply_fault": "three-phase fault at bus B (bolted | through R + jX pu)",
         "set_wind": "wind of D to W m/s over R s", "brake_pulse": "brake pulse T pu on D for S s",
         "switch_bank": "capacitor bank K to S of N steps (from P)"}


def fault(bus: str, r_pu: float, x_pu: float) -> str:
    what = "bolted" if r_pu == 0 and x_pu == 0 else f"through {r_pu!r} + j{x_pu!r} pu"
    return f"three-phase fault at bus {bus} ({what})"


def set_wind(device: str, wind_mps: float, ramp_s: float) -> str:
    return f"wind of {device} to {wind_mps!r} m/s over {ramp_s!r} s"


def brake_pulse(device: str, torque_pu: float, duration_s: float) -> str:
    return f"brake pulse {torque_pu!r} pu on {device} for {duration_s!r} s"


def switch_bank(bank: str, steps: int, steps_max: int, before: int) -> str:
    return f"capacitor bank {bank} to {int(steps)} of {int(steps_max)} steps (from {int(before)})"


def parse(kind: str, target: str, description: str) -> dict:
    """The values a description of `kind` on `target` gives: {r_pu, x_pu}, {wind_mps, ramp_s} or
    {torque_pu, duration_s}; ValueError (naming the form expected) when it is not of its form."""
    try:
        if kind == "apply_fault":
            if description == fault(target, 0.0, 0.0):
                return {"r_pu": 0.0, "x_pu": 0.0}
            m = _FAULT_THROUGH.search(description)
            if m and description.startswith(f"three-phase fault at bus {target} "):
                return {"r_pu": float(m.group(1)), "x_pu": float(m.group(2))}
        elif kind == "set_wind":
            m = _SET_WIND.match(description)
            if m and m.group(1) == target:
                return {"wind_mps": float(m.group(2)), "ramp_s": float(m.group(3))}
        elif kind == "brake_pulse":
            m = _BRAKE.match(description)
            if m and m.group(2) == target:
                return {"torque_pu": float(m.group(1)), "duration_s": float(m.group(3))}
        elif kind == "switch_bank":
            m = _BANK.match(description)
            if m and m.group(1) == target:
                return {"steps": int(m.group(2))}
        else:
            raise ValueError(f"{kind} events carry no values in their description")
    except ValueError as err:
        if "carry no values" in str(err):
            raise
        raise ValueError(f"a number in {description!r} is not one") from None
    raise ValueError(f"description {description!r} is not of the form {FORMS[kind]!r}")
