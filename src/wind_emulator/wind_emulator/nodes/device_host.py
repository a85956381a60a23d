"""Wind-generator device nodes: thin ROS 2 wrappers around the device half of the step.

Each device is its own node (name = device name, topics and services under /<device>/):
publishes `info` (transient local, once), `source` (the lockstep reply, one topic per device)
and `state` (stage 0, and 2 at an event step); serves `initialise`, `set_wind`, `brake_pulse`.
A DeviceHost advances all the devices of one process as arrays (one DeviceHalf) when a
/grid/step exchange arrives, exactly as the offline simulator does. Parameters (declared with
descriptors, read-only: they fix what the device is) come from `--params-file`.
"""
from dataclasses import dataclass
import math

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from grid_bus import qos
from grid_bus.messages import stamp
from wind_emulator import messages as dm
from wind_emulator.coupling.device_half import DeviceHalf, StepInput
from wind_emulator.model import wind_generator as wg
from wind_emulator.model.per_unit import SYSTEM_MVA
from wind_emulator.model.turbine import load_generator, load_turbine
from wind_emulator_interfaces.msg import DeviceSource, DeviceState, GridEvent, StepCommand
from wind_emulator_interfaces.srv import BrakePulse, Initialise, SetWind

STATE_STAGES = (0, 2)
COMMIT_DERIVATIVE_TOL = 1e-6   #: a committed steady state must have |dx/dt| below this


def _descriptor(description, read_only=True, fp_range=None, int_range=None):
    d = ParameterDescriptor(description=description, read_only=read_only)
    if fp_range:
        d.floating_point_range = [FloatingPointRange(from_value=fp_range[0], to_value=fp_range[1])]
    if int_range:
        d.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1], step=1)]
    return d


class DeviceNode(Node):
    """One wind generator (or park equivalent) on the ROS graph; no physics here."""

    def __init__(self, name: str, **kwargs):
        super().__init__(name, **kwargs)
        name = self.get_name()          # a `-r __node:=NAME` remapping names the device
        self.declare_parameter("bus", "", _descriptor("bus id of the terminal in the grid case"))
        self.declare_parameter("model", "two_inertia", _descriptor("turbine model: two_inertia | one_inertia"))
        self.declare_parameter("n_turbines", 1, _descriptor("turbines the device stands for [-]", int_range=(1, 100000)))
        self.declare_parameter("turbine_file", "", _descriptor("turbine data file (config/turbines/*.yaml)"))
        self.declare_parameter("generator_file", "", _descriptor("generator data file (config/generators/*.yaml)"))
        self.declare_parameter("wind_mps", 12.0, _descriptor("free wind speed at t = 0 [m/s]", fp_range=(3.0, 30.0)))
        g = lambda n: self.get_parameter(n).value
        for required in ("bus", "turbine_file", "generator_file"):
            if not g(required):
                raise ValueError(f"device node {name}: parameter {required!r} is empty (give it in the params file)")
        if g("model") not in wg.MODELS:
            raise ValueError(f"device node {name}: parameter model = {g('model')!r} is not one of {wg.MODELS}")
        self.spec = wg.DeviceSpec(name, g("bus"), g("model"), int(g("n_turbines")),
                                  load_turbine(g("turbine_file")), load_generator(g("generator_file")))
        self.wind_mps = float(g("wind_mps"))
        self.device = name
        self.source_pub = self.create_publisher(DeviceSource, f"/{name}/source", qos.LOCKSTEP)
        self.state_pub = self.create_publisher(DeviceState, f"/{name}/state", qos.OUTPUT)
        self.info_pub = self.create_publisher(dm.DeviceInfo, f"/{name}/info", qos.LATCHED_INFO)
        self.event_pub = self.create_publisher(GridEvent, "/grid/events", qos.LATCHED_EVENTS)
        # one message of each kind, refilled at every exchange
        self.state_msg = DeviceState(device=name, bus=self.spec.bus, n_turbines=self.spec.n_turbines, model=self.spec.model)
        self.source_msg = DeviceSource(device=name, bus=self.spec.bus)
        self.host = None

    def attach(self, host: "DeviceHost", index: int):
        """Serve this device's services from the host's arrays (device `index` there)."""
        self.host, self.index = host, index
        self.create_service(Initialise, f"/{self.device}/initialise", self._initialise)
        self.create_service(SetWind, f"/{self.device}/set_wind", self._set_wind)
        self.create_service(BrakePulse, f"/{self.device}/brake_pulse", self._brake_pulse)
        p = host.params
        self.info_pub.publish(dm.device_info(self.device, self.spec.bus, self.spec.model, self.spec.n_turbines,
                                             float(p.rated_mva[index])))

    # services: validate, then act through the host; a bad request changes nothing
    def _initialise(self, req, resp):
        return self.host.initialise(self.index, req, resp)

    def _set_wind(self, req, resp):
        if not (math.isfinite(req.wind_mps) and 3.0 <= req.wind_mps <= 30.0):
            return _fail(resp, f"set_wind {self.device}: wind_mps = {req.wind_mps} is outside [3, 30] m/s")
        if not (math.isfinite(req.ramp_s) and req.ramp_s >= 0.0):
            return _fail(resp, f"set_wind {self.device}: ramp_s = {req.ramp_s} must be >= 0 s")
        return self.host.schedule(self, resp, req.at_time_s, req.requester, "set_wind",
                                  f"wind of {self.device} to {req.wind_mps!r} m/s over {req.ramp_s!r} s",
                                  lambda k: self.host.half.schedule_wind(self.index, req.wind_mps,
                                                                         round(req.ramp_s / self.host.h), k))

    def _brake_pulse(self, req, resp):
        if not (math.isfinite(req.torque_pu) and 0.0 <= req.torque_pu <= 10.0):
            return _fail(resp, f"brake_pulse {self.device}: torque_pu = {req.torque_pu} is outside [0, 10] pu")
        if not (math.isfinite(req.duration_s) and req.duration_s > 0.0):
            return _fail(resp, f"brake_pulse {self.device}: duration_s = {req.duration_s} must be > 0 s")
        return self.host.schedule(self, resp, req.at_time_s, req.requester, "brake_pulse",
                                  f"brake pulse {req.torque_pu!r} pu on {self.device} for {req.duration_s!r} s",
                                  lambda k: self.host.half.schedule_brake(self.index, req.torque_pu,
                                                                          round(req.duration_s / self.host.h), k))


def _fail(resp, message):
    resp.success, resp.message = False, message
    return resp


class DeviceHost:
    """The device half of one process: DeviceHalf over its devices, driven by /grid/step."""

    def __init__(self, step_node: Node, devices: list):
        self.nodes = devices
        self.params = wg.build_params([d.spec for d in devices])
        winds = np.array([d.wind_mps for d in devices])
        v1 = np.ones(len(devices), dtype=complex)
        self.half = DeviceHalf.at_steady_state(self.params, v1, winds)   # re-initialised by `initialise`
        self.h = None
        self._map = {}
        self._last = {}          # (step, stage) -> replies already sent (a re-sent step is answered again)
        step_node.create_subscription(StepCommand, "/grid/step", self._on_step, qos.LOCKSTEP)
        for j, d in enumerate(devices):
            d.attach(self, j)

    # ------------------------------------------------------------ initialise service
    def initialise(self, j, req, resp):
        v = complex(req.v_re_pu, req.v_im_pu)
        if not (math.isfinite(v.real) and math.isfinite(v.imag)) or not 0.2 <= abs(v) <= 2.0:
            return _fail(resp, f"initialise {self.params.names[j]}: |v| = {abs(v):.4g} pu is outside [0.2, 2] pu")
        p_aero = wg.aerodynamic_power_pu(self.half.wind_mps, self.params)
        vv = np.full(self.params.n, v)
        try:
            x0, s_out = wg.initial_state(vv, p_aero, self.params)
        except ValueError as err:
            return _fail(resp, f"initialise {self.params.names[j]}: {err}")
        scale = self.params.device_mva[j] / SYSTEM_MVA
        y = self.params.y_norton_sys[j]
        i = y * complex(x0[wg.E_D, j], x0[wg.E_Q, j])
        dx = wg.derivatives(x0, vv, self.half.inputs_at(self.half.step), self.params)[:, j]
        dx = np.append(dx[[wg.W1, wg.W2, wg.E_D, wg.E_Q]], dx[0] - dx[2])   # angles matter only as the twist
        if req.commit:
            self.half.x[:, j] = x0[:, j]
        resp.success = True
        resp.message = "committed" if req.commit else "steady state"
        resp.p_pu, resp.q_pu = float(s_out[j].real * scale), float(s_out[j].imag * scale)
        resp.i_re_pu, resp.i_im_pu, resp.y_re_pu, resp.y_im_pu = float(i.real), float(i.imag), float(y.real), float(y.imag)
        resp.max_derivative = float(np.max(np.abs(dx)))
        return resp

    # ------------------------------------------------------------ device events
    def schedule(self, node, resp, at_time_s, requester, kind, description, do):
        """Schedule a device input at the next step boundary (at_time_s < 0) or at the first
        step at or after at_time_s; log it on /grid/events."""
        if self.h is None:
            return _fail(resp, f"{kind} {node.device}: the run has not started (no step received yet)")
        k_next = self.half.step
        if not math.isfinite(at_time_s):
            return _fail(resp, f"{kind} {node.device}: at_time_s = {at_time_s} is not a number")
        if at_time_s < 0:
            k = k_next
        else:
            k = math.ceil(at_time_s / self.h - 1e-9)
            if k < k_next:
                return _fail(resp, f"{kind} {node.device}: at_time_s = {at_time_s:g} s is in the past "
                                   f"(next step boundary {k_next * self.h:.6g} s)")
        do(k)
        t = k * self.h
        node.event_pub.publish(GridEvent(stamp=stamp(t), step=k, kind=kind, target=node.device,
                                         description=description, requester=requester or "unknown"))
        resp.success, resp.message, resp.applied_at_s = True, f"{description} at t = {t:.6g} s", t
        return resp

    # ------------------------------------------------------------ the exchange
    def _on_step(self, msg: StepCommand):
        key = (msg.step, msg.stage)
        if key in self._last:                      # a re-sent exchange: answer it again
            for node in self._last[key]:
                node.source_pub.publish(node.source_msg)
            return
        names = tuple(msg.devices)
        if names not in self._map:
            pos = {n: i for i, n in enumerate(names)}
            self._map[names] = np.array([pos.get(n, -1) for n in self.params.names])
        where = self._map[names]
        mine = where >= 0
        if not np.any(mine):
            return
        self.h = msg.step_s
        n = self.params.n
        take = lambda a: np.where(mine, np.asarray(a)[np.maximum(where, 0)], 0.0) if len(a) else np.zeros(n)
        v = take(msg.v_re_pu) + 1j * take(msg.v_im_pu)
        vth = take(msg.vth_re_pu) + 1j * take(msg.vth_im_pu)
        zth = take(msg.zth_re_pu) + 1j * take(msg.zth_im_pu)
        dvth = take(msg.dvth_re_pu_per_s) + 1j * take(msg.dvth_im_pu_per_s)
        x_before = self.half.x.copy()
        out, src = self.half.exchange(StepInput(msg.step, msg.stage, msg.integrate, msg.step_s, v, vth, zth, dvth))
        rows = out.tolist()
        if not np.all(mine):                        # devices the grid no longer drives stay frozen
            self.half.x[:, ~mine] = x_before[:, ~mine]
        t = msg.step * msg.step_s
        sent = []
        y = self.params.y_norton_sys
        when = msg.stamp                                # the step's sim time, shared by every reply
        for j, node in enumerate(self.nodes):
            if not mine[j]:
                continue
            if msg.stage in STATE_STAGES:
                node.state_pub.publish(dm.device_state(t, msg.step, msg.stage, node.device, node.spec.bus,
                                                       node.spec.n_turbines, node.spec.model, rows, j,
                                                       msg=node.state_msg, stamp_msg=when))
            s = dm.device_source(t, msg.step, msg.stage, node.device, node.spec.bus, src[j], y[j],
                                 msg=node.source_msg, stamp_msg=when)
            node.source_pub.publish(s)
            sent.append(node)
        self._last = {key: sent}
