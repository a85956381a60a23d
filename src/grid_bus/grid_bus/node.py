"""`ros2 run grid_bus grid_bus --ros-args --params-file FILE`: the grid-bus node (docs/architecture.md section 3-4).

Owns the network, the synchronous machines and sim time. It calls the grid half of the step
(GridHalf through grid_bus.lockstep.LockstepRun, the run the offline simulator runs), publishes
every grid topic, serves the fault and switching services, and exchanges each step with the
device hosts: over /grid/_step and one /<host>/_sources reply per host, or by a direct call to
a host in its own process (grid_bus.exchange). Its parts with a job of their own are modules:
the exchange (grid_bus.exchange), the per-step outputs (grid_bus.outputs), the hold for the
recorder (grid_bus.recorder_hold). It never imports wind_emulator: the devices are known only
through their hosts' DeviceGroup (/device_hosts), initialise service and Norton sources (or the
answer function a composed process hands it).

Start-up (every wait bounded): wait until the hosts on /device_hosts cover every device of the
run, lay /grid/_step's arrays out host after host, run the power flow with each device's own P
and Q from its host's `initialise_devices` service (one call per host and iteration), commit
(telling each host where its devices start), forward the scenario's device events, then step. The run loop spins the executor while it waits, so service calls are
served between exchanges and take effect at the next step boundary (or a requested later one).
"""
import dataclasses
import sys
import time

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.signals import SignalHandlerOptions
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from grid_bus import messages as gm
from grid_bus import package_uri, qos, run_key
from grid_bus.events import Event
from grid_bus.events.queue import EventQueue, Refused
from grid_bus.exchange import DdsHosts, DirectHosts, Host, Replies, RunFailed
from grid_bus.grid_half import GridHalf
from grid_bus.latency import LatencyStats
from grid_bus.lockstep import (DEVICE_HOSTS_TOPIC, INITIALISE_SERVICE, RUN_RANGES, SOURCES_TOPIC, STEP_TOPIC,
                               LockstepRun, name_list)
from grid_bus.network.case import load_case, missing_voltage_source
from grid_bus.parameters import descriptor, from_param
from grid_bus.recorder_hold import ON_RECORD_FAILURE, RecorderHold
from grid_bus.network.power_flow import SolveError
from grid_bus.node_main import run_node_main
from grid_bus.outputs import Output
from grid_bus.schema import from_dict
from grid_bus.stability import InductionCircuits, StabilityCriteria
from grid_bus.supervision import PROGRESS_PREFIX, ignore_recorder_end, supervisor_gone
from wind_emulator_interfaces.msg import (BusVoltages, BranchFlows, DeviceGroup, GridEvent, GridStatus, Machines,
                                          StepCommand)
from wind_emulator_interfaces.srv import ApplyFault, BrakePulse, ClearFault, InitialiseDevices, SetWind, SwitchBranch
import yaml

COMMIT_DERIVATIVE_TOL = 1e-6     #: a device's committed steady state must have |dx/dt| below this
#: a free-running run whose exchange does not spin (every host in this process) serves its services
#: and subscriptions this often [s wall] (an idle spin_once costs about 0.1 ms: not every step)
SERVE_EVERY_S = 0.005
#: a step whose work takes longer than this is logged as a warning [s wall]: a stall of the machine or
#: of this process, or step kernels compiled at their first call (8.5-10.9 s at step 0 here, when
#: an edit of the sources had invalidated the compiled kernels, grid_bus.jit, and setup had not run)
LONG_STEP_S = 1.0
#: a progress line on stdout this often while stepping [s wall] (supervision.PROGRESS_PREFIX)
PROGRESS_EVERY_S = 5.0
#: a start-up call (initialise_devices; a forwarded device event, which the host answers again) not
#: answered this long is made again [s]
INIT_RESEND_S = 2.0
#: the end of a run: spin this long to let the last messages out [s], then until every reliable
#: subscriber has acknowledged the final status (sent again this often), at most FINAL_ACK_S [s]
FINAL_SPIN_S, FINAL_ACK_S = 0.5, 2.0
#: default bound of a hold for a recorder that writes nothing [s] (record_timeout_s)
RECORD_TIMEOUT_S = 10.0


def _run_fp(name, description, read_only=False):
    """The descriptor of a run setting, its range from lockstep.RUN_RANGES."""
    lo, hi, _ = RUN_RANGES[name]
    return descriptor(description, read_only, fp_range=(lo, hi))


class GridBusNode(Node):
    """direct_hosts: {host name: answer} of the device hosts in this process (wind_emulator's
    composed placement; grid_bus.exchange.DirectHosts): the exchange calls them instead of
    /grid/_step; every other host is reached over DDS."""

    def __init__(self, direct_hosts: dict | None = None):
        super().__init__("grid_bus")
        self.direct = dict(direct_hosts or {})
        ro = descriptor
        self.declare_parameter("network_file", "", ro("network case file (config/networks/*.yaml, .raw, .m), a path or a package:// URI"))
        self.declare_parameter("devices", [""], ro("names of the devices the run waits for"))
        self.declare_parameter("step_s", 1.0 / 240.0, _run_fp("step_s", "integration and exchange step h [s]", True))
        self.declare_parameter("duration_s", 10.0, _run_fp("duration_s", "simulated time of the run [s]", True))
        self.declare_parameter("real_time_factor", 1.0, _run_fp(
            "real_time_factor", "sim seconds per wall second (0 = as fast as possible); may be changed while the "
            "run steps (slow down, speed up): the pacing restarts from the next step"))
        self.declare_parameter("device_timeout_s", 1.0, _run_fp(
            "device_timeout_s", "wall time after which a silent device is declared lost [s]; may be changed "
            "while the run steps"))
        self.declare_parameter("startup_timeout_s", 30.0, _run_fp("startup_timeout_s", "bound of every start-up wait [s]",
                                                                  True))
        self.declare_parameter("events_yaml", "[]", ro("scenario events: YAML list of {step, kind, target, ...}"))
        self.declare_parameter("wait_for_ready", [""], ro("topics (std_msgs/String) to hear from before stepping, e.g. /recorder/_ready"))
        self.declare_parameter("recorder_progress_topic", "", ro(
            "RecorderProgress topic of the run's recorder: hold a step while the recorder is more than "
            "record_window_steps behind ('' = no recorder to wait for)"))
        self.declare_parameter("record_window_steps", qos.RECORD_WINDOW_STEPS, descriptor(
            "steps the recorder may lag before the run holds for it", int_range=(1, qos.OUTPUT_DEPTH // 2)))
        self.declare_parameter("record_timeout_s", RECORD_TIMEOUT_S, descriptor(
            "wall time a held run waits for a recorder that writes nothing before recording is declared failed [s]",
            fp_range=(0.1, 3600.0)))
        self.declare_parameter("on_record_failure", "stop", descriptor(
            "when recording fails (recorder gone, stalled, disk full): 'stop' the run or 'continue' without "
            "recording; either way the exit status is 4", choices=ON_RECORD_FAILURE))
        for f in dataclasses.fields(StabilityCriteria):
            self.declare_parameter(f"stability.{f.name}", f.default, from_param(StabilityCriteria, f.name))
        g = lambda n: self.get_parameter(n).value
        self.criteria = from_dict(StabilityCriteria, {f.name: g(f"stability.{f.name}")
                                                      for f in dataclasses.fields(StabilityCriteria)},
                                  source="parameters", prefix="stability")
        self.key = run_key.from_environment()     # tags this run's control messages (docs/security.md)
        if not g("network_file"):
            raise ValueError("grid_bus: parameter 'network_file' is empty")
        self.case = load_case(package_uri.resolve(g("network_file"), "network_file"))
        missing = missing_voltage_source(self.case)
        if missing:
            raise ValueError(f"grid_bus: parameter 'network_file': {missing}")
        self.device_names = [d for d in g("devices") if d]
        self.h = float(g("step_s"))
        self.n_steps = int(round(float(g("duration_s")) / self.h))
        self.rtf = float(g("real_time_factor"))
        self.timeout_s = float(g("device_timeout_s"))
        self.startup_s = float(g("startup_timeout_s"))
        self.ready_topics = [t for t in g("wait_for_ready") if t]
        self.recorder = RecorderHold(self, g("recorder_progress_topic"), int(g("record_window_steps")),
                                     float(g("record_timeout_s")), g("on_record_failure"), self.h)
        self.pace_from = (time.monotonic(), 0)   # (wall time, step) the pacing counts from
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.queue = EventQueue(self.case, self.n_steps, self.h,
                                [from_dict(Event, item, source="parameter events_yaml", prefix=f"[{k}]")
                                 for k, item in enumerate(yaml.safe_load(g("events_yaml")) or [])])
        # publishers (QoS from grid_bus.qos, chosen once)
        self.step_pub = self.create_publisher(StepCommand, STEP_TOPIC, qos.LOCKSTEP)
        # the per-step outputs (grid_bus.outputs: published while subscribed, or to a recorder in this process);
        # a case without branches or machines has no flows or machines topic
        self.bus_pub = Output(self, BusVoltages, "grid/bus_voltages", qos.OUTPUT)
        self.flow_pub = Output(self, BranchFlows, "grid/branch_flows", qos.OUTPUT) if self.case.branches else None
        self.mach_pub = Output(self, Machines, "grid/machines", qos.OUTPUT) if self.case.machines else None
        self.event_pub = self.create_publisher(GridEvent, "grid/events", qos.LATCHED_EVENTS)
        self.status_pub = self.create_publisher(GridStatus, "grid/status", qos.STATUS)
        self.clock_pub = Output(self, Clock, "clock", qos.CLOCK)
        self.groups = {}               # host name -> its DeviceGroup, as announced on /device_hosts
        self.create_subscription(DeviceGroup, DEVICE_HOSTS_TOPIC, self._on_group, qos.LATCHED_HOSTS)
        self.hosts = []                # Host, in the order of /grid/_step's arrays (set at start-up)
        self.transports = []           # DdsHosts, DirectHosts over them (grid_bus.exchange; set at start-up)
        self.ready_seen = set()
        for t in self.ready_topics:
            self.create_subscription(String, t, lambda m, t=t: self.ready_seen.add(t), qos.LATCHED_INFO)
        self.init_clients = {}
        self.wind_clients, self.brake_clients = {}, {}    # per host, made when an event needs one
        services = ((ApplyFault, "grid/apply_fault", self._srv_apply_fault),
                    (ClearFault, "grid/clear_fault", self._srv_clear_fault),
                    (SwitchBranch, "grid/trip_branch", lambda q, r: self._srv_switch(q, r, "trip_branch")),
                    (SwitchBranch, "grid/close_branch", lambda q, r: self._srv_switch(q, r, "close_branch")))
        for kind, name, handler in services:
            self.create_service(kind, name, handler, qos_profile=qos.SERVICES)
        self.k = 0                     # the step being exchanged; requests act from k + 1 on
        self.grid = None
        self.lost_hosts = []           # (Host, step, cause) of each host declared lost
        self.step_times = LatencyStats()      # wall time of each step's work (docs/architecture.md section 3)
        self.overruns = 0
        self.state = "starting"

    @property
    def outputs(self) -> list:
        """The per-step Output topics of the grid (a recorder in this process attaches to them)."""
        return [o for o in (self.bus_pub, self.flow_pub, self.mach_pub, self.clock_pub) if o is not None]

    # ------------------------------------------------------------------ callbacks
    def _on_set_parameters(self, params):
        """The parameters that may change while the run steps (the others are read-only; their
        ranges are checked by rclpy from the descriptors before this is called)."""
        for p in params:
            if p.name == "real_time_factor":
                self.rtf = float(p.value)
                self.pace_from = (time.monotonic(), self.k + 1)
                self.get_logger().info(f"real-time factor {self.rtf:g} from step {self.k + 1}")
            elif p.name == "device_timeout_s":
                self.timeout_s = float(p.value)
        return SetParametersResult(successful=True)

    def _on_group(self, msg: DeviceGroup):
        self.groups[msg.host] = msg

    @property
    def lost(self) -> list:
        """Devices declared lost, in the order they were."""
        return [d for h, _, _ in self.lost_hosts for d in h.devices]

    # ------------------------------------------------------------------ helpers
    def spin_until(self, executor, done, timeout_s, what):
        """Spin until done() or the bound passes (then RunFailed naming `what`)."""
        deadline = time.monotonic() + timeout_s
        while not done():
            if supervisor_gone():
                raise RunFailed("the wind-emulator run that started this process is gone")
            left = deadline - time.monotonic()
            if left <= 0:
                raise RunFailed(f"timed out after {timeout_s:g} s waiting for {what()}")
            executor.spin_once(timeout_sec=min(left, 0.05))

    def call_all(self, executor, clients, requests, what, resend_s=None):
        """Call each client with its request and wait (start-up bound) for every answer. With
        resend_s, a call not answered that long is made again, for idempotent requests only: a
        response is lost for good when the server answers before it has discovered the client's
        response reader, which a lossy link makes likely (measured: 1 start-up in 6 over a link
        dropping 10 % of the packets)."""
        calls = {n: [clients[n].call_async(r)] for n, r in requests.items()}
        answered = lambda n: next((f for f in calls[n] if f.done()), None)
        sent = time.monotonic()

        def all_answered():
            nonlocal sent
            waiting = [n for n in calls if answered(n) is None]
            if waiting and resend_s is not None and time.monotonic() - sent >= resend_s:
                for n in waiting:
                    calls[n].append(clients[n].call_async(requests[n]))
                sent = time.monotonic()
            return not waiting

        self.spin_until(executor, all_answered, self.startup_s,
                        lambda: f"{what} from " + ", ".join(n for n in calls if answered(n) is None))
        out = {n: answered(n).result() for n in calls}
        for n, futures in calls.items():            # the calls made again and not answered
            for f in futures:
                if not f.done():
                    clients[n].remove_pending_request(f)
        bad = {n: r.message for n, r in out.items() if not r.success}
        if bad:
            raise RunFailed(f"{what} failed: " + "; ".join(f"{n}: {m}" for n, m in bad.items()))
        return out

    def publish_event(self, ev: Event):
        self.event_pub.publish(gm.grid_event(ev, self.key))

    def let_final_messages_out(self, executor, message):
        """Spin FINAL_SPIN_S while the last status and events go out, and on while a subscriber has
        not acknowledged the final status (sent again every FINAL_SPIN_S, at most FINAL_ACK_S in
        all): the device processes end on it, and a sample the transport dropped would otherwise
        be repaired only at the writer's next heartbeat, seconds later, when this process is gone."""
        ignore_recorder_end()             # the recorder ends on this status as well: the run is over
        start, sent = time.monotonic(), 1
        now = Duration(seconds=0)
        while (waited := time.monotonic() - start) < FINAL_ACK_S:
            executor.spin_once(timeout_sec=0.05)
            if waited >= FINAL_SPIN_S * sent:
                if self.status_pub.wait_for_all_acked(now):
                    return
                sent += 1
                self.status(message)

    def status(self, message=""):
        lat = self.step_times
        wall = time.monotonic() - self.t_start if hasattr(self, "t_start") else 0.0
        self.status_pub.publish(GridStatus(
            header=gm.header(self.k * self.h), step=self.k, state=self.state,
            real_time_factor=(self.k * self.h / wall) if wall > 0 else 0.0, overruns=self.overruns,
            latency_median_ms=lat.percentile_s(50) * 1e3, latency_p99_ms=lat.percentile_s(99) * 1e3,
            latency_max_ms=lat.max_s * 1e3, devices_lost=list(self.lost), message=message,
            run_tag=run_key.status_tag(self.key, self.state, self.k, message)))

    # ------------------------------------------------------------------ start-up
    def covered(self):
        """Devices of the run that some announced host steps."""
        return {d for g in self.groups.values() for d in g.devices} & set(self.device_names)

    def lay_out_hosts(self):
        """Hosts of the run, ordered by their first device in `devices`; checks every device is
        stepped by exactly one host. Returns the device order of /grid/_step's arrays."""
        wanted = set(self.device_names)
        position = {n: j for j, n in enumerate(self.device_names)}
        mine = [g for g in self.groups.values() if set(g.devices) & wanted]
        for g in mine:
            strangers = [d for d in g.devices if d not in wanted]
            if strangers:
                raise RunFailed(f"device host {g.host} steps device(s) {', '.join(strangers)}, which are not "
                                f"devices of this run")
        seen = {}
        for g in mine:
            for d in g.devices:
                if d in seen:
                    raise RunFailed(f"device {d} is stepped by two hosts, {seen[d]} and {g.host}")
                seen[d] = g.host
        offset = 0
        for g in sorted(mine, key=lambda g: min(position[d] for d in g.devices)):
            host = Host(g, offset)
            offset = host.stop
            self.hosts.append(host)
            self.init_clients[host.name] = self.create_client(InitialiseDevices, f"{g.host}/{INITIALISE_SERVICE}")
        missing = [n for n in self.direct if n not in {h.name for h in self.hosts}]
        if missing:
            raise RunFailed(f"device host(s) {', '.join(missing)} of this process step no device of this run")
        self.replies = Replies(np.zeros(offset, dtype=complex))
        apart = [h for h in self.hosts if h.name not in self.direct]
        here = {h: self.direct[h.name] for h in self.hosts if h.name in self.direct}
        # hosts apart first: their exchange is on its way while this process steps its own
        self.transports = ([DdsHosts(self, self.step_pub, apart, self.replies, self.key, SOURCES_TOPIC, qos.LOCKSTEP)]
                           * bool(apart) + [DirectHosts(here, self.replies)] * bool(here))
        return [d for h in self.hosts for d in h.devices], [b for h in self.hosts for b in h.buses]

    def initialise_hosts(self, executor, v_dev, what, commit=False):
        """One initialise_devices call per host at device voltages v_dev (grid order)."""
        requests = {h.name: InitialiseDevices.Request(v_re_pu=gm.f64(v_dev[h.offset:h.stop].real),
                                                      v_im_pu=gm.f64(v_dev[h.offset:h.stop].imag),
                                                      commit=commit, step_offset=h.offset, last_step=self.n_steps,
                                                      step_s=self.h)
                    for h in self.hosts}
        res = self.call_all(executor, self.init_clients, requests, what, resend_s=INIT_RESEND_S)
        column = lambda f: np.concatenate([np.asarray(getattr(res[h.name], f), dtype=float) for h in self.hosts])
        for h in self.hosts:
            if len(res[h.name].p_pu) != len(h.devices):
                raise RunFailed(f"{what}: host {h.name} answered for {len(res[h.name].p_pu)} devices, it has "
                                f"{len(h.devices)}")
        return res, column

    def start(self, executor):
        names = self.device_names
        self.status("waiting for devices")
        self.spin_until(executor, lambda: len(self.covered()) == len(names), self.startup_s,
                        lambda: "a device host (on /device_hosts) for device(s) " +
                                name_list(n for n in names if n not in self.covered()))
        order, bus_of = self.lay_out_hosts()
        for h in self.hosts:
            if not self.init_clients[h.name].wait_for_service(timeout_sec=self.startup_s):
                raise RunFailed(f"device host {h.name}: service /{h.name}/{INITIALISE_SERVICE} did not appear within "
                                f"{self.startup_s:g} s (its devices: {', '.join(h.devices)})")
        _, column = self.initialise_hosts(executor, np.ones(len(order), dtype=complex), "initialise (admittance)")
        y = column("y_re_pu") + 1j * column("y_im_pu")
        self.grid = self.queue.grid = GridHalf(self.case, order, bus_of, y, self.h)

        def device_power(v_dev):
            _, col = self.initialise_hosts(executor, v_dev, "initialise (power flow)")
            return col("p_pu") + 1j * col("q_pu")

        try:
            v_bus = self.grid.initialise(device_power)
        except SolveError as err:
            raise RunFailed(f"power flow: {err}") from None
        res, column = self.initialise_hosts(executor, v_bus[self.grid.device_bus], "initialise (commit)", commit=True)
        worst = max((r.max_derivative for r in res.values()), default=0.0)
        if worst > COMMIT_DERIVATIVE_TOL:
            raise RunFailed(f"devices committed with derivatives up to {worst:.3g} (allowed {COMMIT_DERIVATIVE_TOL:g})")
        self.replies.source_i[:] = column("i_re_pu") + 1j * column("i_im_pu")
        device_mva = np.concatenate([h.device_mva for h in self.hosts])
        self.circuits = InductionCircuits.of(column("rs_pu"), column("xs_pu"), column("xm_pu"), column("rr_pu"),
                                             column("xr_pu"), self.case.system.device_to_system(device_mva))
        for t in self.ready_topics:
            self.spin_until(executor, lambda t=t: t in self.ready_seen, self.startup_s, lambda t=t: f"a message on {t}")
        self.get_logger().info(f"initialised {len(names)} devices on {len(self.hosts)} host(s) (largest |dx/dt| "
                               f"{worst:.2g}); stepping {self.n_steps} steps of {self.h:.6g} s at real-time factor "
                               f"{self.rtf:g}")

    # ------------------------------------------------------------------ services
    @staticmethod
    def _refuse_requester(resp, kind, requester):
        """Refuse a request naming a reserved requester (run_key.RESERVED_REQUESTERS); True if refused."""
        why = run_key.requester_refusal(requester)
        if why:
            resp.success, resp.message = False, f"{kind}: {why}"
        return bool(why)

    def _answer(self, resp, kind, request):
        """Queue a service request (`request()`: an EventQueue call) and answer it; the run goes on
        whatever the request was."""
        try:
            k, message = request()
        except Refused as why:
            resp.success, resp.message = False, f"{kind}: {why}"
            return resp
        resp.success, resp.message, resp.applied_at_s = True, message, k * self.h
        return resp

    def _srv_apply_fault(self, req, resp):
        if self._refuse_requester(resp, "apply_fault", req.requester):
            return resp
        return self._answer(resp, "apply_fault", lambda: self.queue.apply_fault(
            req.bus, req.r_pu, req.x_pu, req.duration_s, req.at_time_s, self.k, req.requester or "unknown"))

    def _srv_clear_fault(self, req, resp):
        if self._refuse_requester(resp, "clear_fault", req.requester):
            return resp
        return self._answer(resp, "clear_fault", lambda: self.queue.clear_fault(
            req.bus, req.at_time_s, self.k, req.requester or "unknown"))

    def _srv_switch(self, req, resp, kind):
        if self._refuse_requester(resp, kind, req.requester):
            return resp
        return self._answer(resp, kind, lambda: self.queue.switch(
            kind, req.branch, req.at_time_s, self.k, req.requester or "unknown"))

    # ------------------------------------------------------------------ the run
    def forward_device_events(self, executor):
        """The scenario's device inputs go to the hosts of their devices (/<host>/set_wind,
        /<host>/brake_pulse, the device by name: a large park's devices have no services of their
        own), which apply them at their steps."""
        host_of = {d: h.name for h in self.hosts for d in h.devices}
        for ev in self.queue.take_device_events():
            clients, kind = (self.wind_clients, SetWind) if ev.kind == "set_wind" else (self.brake_clients, BrakePulse)
            host = host_of[ev.target]
            if host not in clients:
                clients[host] = self.create_client(kind, f"{host}/{ev.kind}")
                if not clients[host].wait_for_service(timeout_sec=self.startup_s):
                    raise RunFailed(f"device host {host}: service /{host}/{ev.kind} did not appear within "
                                    f"{self.startup_s:g} s")
            if ev.kind == "set_wind":
                req = SetWind.Request(wind_mps=ev.wind_mps, ramp_s=ev.ramp_steps * self.h, at_time_s=ev.step * self.h,
                                      requester=ev.requester, device=ev.target)
            else:
                req = BrakePulse.Request(torque_pu=ev.torque_pu, duration_s=ev.duration_steps * self.h,
                                         at_time_s=ev.step * self.h, requester=ev.requester, device=ev.target)
            self.call_all(executor, clients, {host: req}, f"{ev.kind} of {ev.target}", resend_s=INIT_RESEND_S)

    def exchange(self, ex, executor):
        """One exchange: send it to every host (grid_bus.exchange), publish the solution's outputs
        while the devices compute, and wait for every reply (hosts declared lost excepted); hosts
        silent too long are declared lost. Returns the devices' Norton currents after it."""
        # the first exchange also waits for discovery (matching /grid/_step and every /<host>/_sources
        # takes seconds in a large park): it is bounded by the start-up timeout, later ones by the device timeout
        timeout_s = self.startup_s if ex.step == 0 else self.timeout_s
        for transport in self.transports:
            transport.send(ex)
        self.publish_solution(ex)                       # needs only the solution: overlaps the devices' step
        for transport in self.transports:
            for host, cause in transport.wait(ex.step, timeout_s, lambda s: executor.spin_once(timeout_sec=s)):
                self.declare_lost(host, ex.step, cause)
        return self.replies.source_i

    def declare_lost(self, host, step, cause):
        host.lost = True
        self.lost_hosts.append((host, step, cause))
        self.replies.drop(host)
        self.recorder.drop_host(host.name)            # its states are no longer waited for
        for name in host.devices:
            self.grid.apply("trip_device", name)
            text = (f"device {name} did not answer step {step} (t = {step * self.h:.4f} s; host {host.name}): "
                    f"{cause}; declared lost and tripped")
            self.get_logger().warning(text)
            self.publish_event(Event.at(step, self.h, "device_lost", name, requester="grid_bus", description=text))

    def publish_solution(self, ex):
        """The solution's outputs, those that go anywhere (grid_bus.outputs)."""
        g, sol, k, st = self.grid, ex.solution, ex.step, ex.stage
        t = k * self.h
        if self.bus_pub.wanted():
            faulted = np.zeros(len(g.bus_ids), dtype=bool)
            faulted[list(g.faults)] = True
            self.bus_pub.publish(gm.bus_voltages(t, k, st, g.bus_ids, sol.v_bus, faulted))
        if self.flow_pub is not None and self.flow_pub.wanted():
            s_f, s_t = g.branch_flows(sol.v_bus)
            self.flow_pub.publish(gm.branch_flows(t, k, st, g.branches.ids, g.branches.from_ids, g.branches.to_ids,
                                                  s_f, s_t, g.closed, base_mva=self.case.base_mva))
        if self.mach_pub is not None and self.mach_pub.wanted():
            self.mach_pub.publish(gm.machines(t, k, st, g.machines.names, g.machines.buses, g.machine_outputs(sol)))

    def run(self, executor):
        self.start(executor)
        self.forward_device_events(executor)
        r = self.replies
        run = LockstepRun(self.grid, self.queue, lambda ex: self.exchange(ex, executor), r.source_i,
                          lambda: (r.slip, r.torque), self.circuits, self.criteria, on_event=self.publish_event)
        self.state = "running"
        self.t_start = time.monotonic()
        self.pace_from = (self.t_start, 0)
        next_status = self.t_start + 1.0
        next_progress = self.t_start + PROGRESS_EVERY_S
        next_serve = self.t_start
        spins = any(isinstance(t, DdsHosts) for t in self.transports)    # the exchange spins while it waits
        while run.running:
            k = self.k = run.k
            t_step = time.monotonic()
            self.recorder.before_step(executor, k)
            if run.step() is None:                             # the network could not be solved, ...
                self.state = run.status
                return run.message
            self.clock_pub.publish(Clock(clock=gm.stamp(k * self.h)))
            if run.status in ("unstable", "failed"):          # the stop rules of grid_bus.lockstep
                self.state = run.status
                return run.message
            if time.monotonic() >= next_status:
                if supervisor_gone():
                    self.state = "failed"
                    return f"failed at t = {k * self.h:.4f} s: the wind-emulator run that started this process is gone"
                self.status()
                next_status += 1.0
            if time.monotonic() >= next_progress:
                next_progress += PROGRESS_EVERY_S
                print(self.progress_line(), flush=True)
            # step time (docs/architecture.md section 3): the step's whole work, the pacing wait excepted
            busy = time.monotonic() - t_step
            self.step_times.add(busy)
            if self.rtf > 0 and busy > self.h / self.rtf:
                self.overruns += 1
            if busy > LONG_STEP_S:
                self.get_logger().warning(f"step {k} (t = {k * self.h:.4f} s) took {busy:.3f} s of wall time"
                                          + (f"; the run catches up on the wall clock from here" if self.rtf > 0 else ""))
            if self.rtf > 0:                                   # pace to the wall clock
                t0, k0 = self.pace_from
                deadline = t0 + (k + 1 - k0) * self.h / self.rtf
                while (left := deadline - time.monotonic()) > 0:
                    executor.spin_once(timeout_sec=left)
            elif not spins and time.monotonic() >= next_serve:
                # free-running: services are served while the replies of hosts apart are awaited; a
                # run without them has no such wait
                executor.spin_once(timeout_sec=0.0)
                next_serve = time.monotonic() + SERVE_EVERY_S
        # the run is over when its recording is: every step written (the device processes of a
        # spread run end on the final status, and samples of theirs still in flight would be lost)
        self.recorder.before_step(executor, self.n_steps + self.recorder.window)
        self.state = "finished"
        return (run.message +
                "".join(f"; devices lost at t = {k * self.h:.4f} s: {name_list(h.devices)} ({cause})"
                        for h, k, cause in self.lost_hosts))

    def progress_line(self):
        """One line of how the run goes (`wind-emulator run` shows it): PROGRESS_PREFIX, then sim time,
        real-time factor so far, overruns, the p99.9 and longest step time, and the devices lost and
        holds for the recorder if any."""
        wall = time.monotonic() - self.t_start
        times = self.step_times
        return (f"{PROGRESS_PREFIX}t = {self.k * self.h:.2f} s of {self.n_steps * self.h:g} s, real-time factor "
                f"{self.k * self.h / wall if wall > 0 else 0:.3g}, overruns {self.overruns}, step time p99.9 "
                f"{times.percentile_s(99.9) * 1e3:.3f} ms, longest {times.max_s * 1e3:.3f} ms"
                + (f", {len(self.lost)} device(s) lost" if self.lost else "")
                + (f", held {self.recorder.holds} times for the recorder" if self.recorder.holds else ""))

    def summary(self, message):
        lat = self.step_times
        wall = time.monotonic() - getattr(self, "t_start", time.monotonic())
        rec = self.recorder
        held = f"; held {rec.holds} times for the recorder (longest {rec.held_s:.3f} s)" if rec.holds else ""
        failed = f"; {rec.failed}" if rec.failed and rec.failed not in message else ""
        return (f"{message}; real-time factor {self.k * self.h / wall if wall > 0 else 0:.3g}, overruns {self.overruns}, "
                f"step time median {lat.percentile_s(50) * 1e3:.3f} ms, p99 {lat.percentile_s(99) * 1e3:.3f} ms, "
                f"p99.9 {lat.percentile_s(99.9) * 1e3:.3f} ms, max {lat.max_s * 1e3:.3f} ms"
                f"{held}{failed}")


def run_grid(node: GridBusNode, executor) -> int:
    """The run of the grid node (grid_bus.node_main's `run` hook; also the composed process's,
    wind_emulator's nodes/emulator.py): run, then the final status and summary, whether the run
    finished, failed or was stopped by Ctrl-C; the exit status."""
    try:
        message = node.run(executor)
    except RunFailed as err:
        node.state, message = "failed", f"failed: {err}"
    except KeyboardInterrupt:
        node.state, message = "stopped", f"stopped by Ctrl-C (SIGINT) at t = {node.k * node.h:.4f} s"
    node.status(message)
    text = node.summary(message)
    (node.get_logger().info if node.state == "finished" else node.get_logger().error)(text)
    print(f"grid_bus: {text}", flush=True)
    node.let_final_messages_out(executor, message)
    # 4: recording failed; 3: finished without some devices; 130: Ctrl-C (as `wind-emulator run`'s statuses)
    return 4 if node.recorder.failed else {"finished": 3 if node.lost else 0, "stopped": 130}.get(node.state, 1)


def main(args=None):
    """The grid_bus executable (grid_bus.node_main: exit statuses)."""
    # Ctrl-C raises KeyboardInterrupt in run instead of shutting rclpy down (its default handler),
    # so that the grid can still tell the run's other processes, on any host, that the run is over
    return run_node_main("grid_bus", lambda add: add(GridBusNode()), run_grid, args=args,
                         signal_handler_options=SignalHandlerOptions.NO)


if __name__ == "__main__":
    sys.exit(main())
