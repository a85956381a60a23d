"""Device-side messages (architecture section 4) from the device half's output arrays.

The turbine/park nodes publish these and the offline bag writer records the same, so live and
offline bags decode to the same fields.
"""
from wind_emulator_interfaces.msg import DeviceInfo, DeviceSource, DeviceState

from grid_bus.messages import stamp
from wind_emulator.model.wind_generator import OUT

#: DeviceState float fields, in message order; each is a row of wind_generator.OUTPUT_FIELDS.
STATE_FIELDS = ("p_mw", "q_mvar", "p_pu", "q_pu", "v_pu", "generator_speed_pu", "blade_tip_speed_pu", "slip",
                "electrical_torque_pu", "aero_torque_pu", "shaft_twist_rad", "e_d_pu", "e_q_pu", "wind_mps",
                "p_aero_mw")
_ROWS = tuple((f, OUT[f]) for f in STATE_FIELDS)


def device_state(t_s, step, stage, name, bus, n_turbines, model, out, j: int, msg=None, stamp_msg=None) -> DeviceState:
    """DeviceState of device j from the device half's outputs (rows wg.OUT[field]; an array, or
    its .tolist(), which a node takes once per step: list lookups are cheaper than numpy's).

    msg : a DeviceState to fill instead of a new one (the live nodes reuse one per device: a
    message's constructor costs several times what filling it does); stamp_msg : a prebuilt
    builtin_interfaces/Time for t_s, shared by the messages of one step.
    """
    if msg is None:
        msg = DeviceState(device=name, bus=bus, n_turbines=int(n_turbines), model=model)
    msg.stamp = stamp(t_s) if stamp_msg is None else stamp_msg
    msg.step, msg.stage = int(step), int(stage)
    for f, row in _ROWS:
        setattr(msg, f, float(out[row][j]))
    return msg


def device_source(t_s, step, stage, name, bus, i_sys: complex, y_sys: complex, msg=None, stamp_msg=None) -> DeviceSource:
    """DeviceSource (the Norton source, system base); msg and stamp_msg as for device_state."""
    if msg is None:
        msg = DeviceSource(device=name, bus=bus)
    msg.stamp = stamp(t_s) if stamp_msg is None else stamp_msg
    msg.step, msg.stage = int(step), int(stage)
    msg.i_re_pu, msg.i_im_pu = float(i_sys.real), float(i_sys.imag)
    msg.y_re_pu, msg.y_im_pu = float(y_sys.real), float(y_sys.imag)
    return msg


def device_info(name, bus, model, n_turbines, rated_mva) -> DeviceInfo:
    return DeviceInfo(device=name, bus=bus, model=model, n_turbines=int(n_turbines), rated_mva=float(rated_mva))
