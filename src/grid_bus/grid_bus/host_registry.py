"""The grid node's device hosts at start-up and between steps (docs/architecture.md section 3):
who announced which devices on /device_hosts, the layout of /grid/_step's arrays host after host,
the transports of the exchange over them (grid_bus.exchange), and the start-up calls into the
hosts (`initialise_devices`, the scenario's device events), each bounded by the start-up timeout.
"""
import time

import numpy as np

from grid_bus import messages as gm
from grid_bus import qos, run_key
from grid_bus.exchange import DdsHosts, DirectHosts, Host, Replies, RunFailed
from grid_bus.lockstep import DEVICE_HOSTS_TOPIC, INITIALISE_SERVICE, SOURCES_TOPIC, counted, name_list
from grid_bus.supervision import supervisor_gone
from wind_emulator_interfaces.msg import DeviceGroup
from wind_emulator_interfaces.srv import BrakePulse, InitialiseDevices, SetWind

#: a start-up call (initialise_devices; a forwarded device event, which the host answers again) not
#: answered this long is made again [s]
INIT_RESEND_S = 2.0


class HostRegistry:
    """The device hosts of one run, as the grid node `node` sees them. device_names: the run's
    devices, in the order the grid was given; direct: {host name: answer} of the hosts in this
    process (grid_bus.exchange.DirectHosts); startup_s: the bound of every start-up wait [s];
    key: the run key of the StepCommands (docs/security.md)."""

    def __init__(self, node, device_names: list, direct: dict, startup_s: float, key, step_pub):
        self.node, self.device_names, self.direct, self.startup_s = node, list(device_names), dict(direct), startup_s
        self.key, self.step_pub = key, step_pub
        self.groups = {}               # host name -> its DeviceGroup, as announced on /device_hosts
        self.forged_groups = run_key.Dropped()   # host name given -> announcements not tagged with the run key
        self.hosts = []                # Host, in the order of /grid/_step's arrays (set by lay_out)
        self.transports = []           # DdsHosts, DirectHosts over them (set by lay_out)
        self.replies = None            # grid_bus.exchange.Replies (set by lay_out)
        self.init_clients = {}
        self.event_clients = {}        # (host, kind) -> client, made when an event needs one
        node.create_subscription(DeviceGroup, DEVICE_HOSTS_TOPIC, self._on_group, qos.LATCHED_HOSTS)

    def _on_group(self, msg: DeviceGroup):
        """A host's announcement; one not tagged with the run key is ignored (counted, logged:
        run_key.Dropped): a stranger's claim of a device of the run would otherwise block its start-up."""
        if not run_key.genuine(self.key, run_key.group_tag(self.key, msg), msg.run_tag):
            if self.forged_groups.note(msg.host):
                self.node.get_logger().warning(
                    f"ignored a {DEVICE_HOSTS_TOPIC} announcement of host {msg.host!r} (devices "
                    f"{name_list(msg.devices)}) not tagged with this run's key (docs/security.md)")
            return
        self.groups[msg.host] = msg

    def forged(self) -> str:
        """What was dropped for a tag not of this run (the run's summary), '' if nothing."""
        replies = sum(t.forged.total for t in self.transports if isinstance(t, DdsHosts))
        parts = [counted(n, noun) for n, noun in ((replies, ("lockstep reply", "lockstep replies")),
                                                  (self.forged_groups.total, ("host announcement", "host announcements"))) if n]
        return f"{' and '.join(parts)} not from this run dropped" if parts else ""

    def covered(self) -> set:
        """Devices of the run that some announced host steps."""
        return {d for g in self.groups.values() for d in g.devices} & set(self.device_names)

    def wait_for_hosts(self, executor):
        """Spin until the announced hosts cover every device of the run."""
        names = self.device_names
        self.spin_until(executor, lambda: len(self.covered()) == len(names),
                        lambda: "a device host (on /device_hosts) for device(s) " +
                                name_list(n for n in names if n not in self.covered()) +
                                (f" (ignored the announcements of {name_list(sorted(self.forged_groups))}: not tagged "
                                 "with this run's key; a process started with another run key, or without one)"
                                 if self.forged_groups else ""))

    def lay_out(self):
        """The hosts of the run, ordered by their first device in `device_names`, each device
        stepped by exactly one; makes the transports and waits for every host's initialise
        service. Returns (device order, device buses) of /grid/_step's arrays."""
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
            self.init_clients[host.name] = self.node.create_client(InitialiseDevices, f"{g.host}/{INITIALISE_SERVICE}")
        missing = [n for n in self.direct if n not in {h.name for h in self.hosts}]
        if missing:
            raise RunFailed(f"device host(s) {', '.join(missing)} of this process step no device of this run")
        self.replies = Replies(np.zeros(offset, dtype=complex))
        apart = [h for h in self.hosts if h.name not in self.direct]
        here = {h: self.direct[h.name] for h in self.hosts if h.name in self.direct}
        # hosts apart first: their exchange is on its way while this process steps its own
        self.transports = ([DdsHosts(self.node, self.step_pub, apart, self.replies, self.key, SOURCES_TOPIC,
                                     qos.LOCKSTEP)] * bool(apart) + [DirectHosts(here, self.replies)] * bool(here))
        for h in self.hosts:
            if not self.init_clients[h.name].wait_for_service(timeout_sec=self.startup_s):
                raise RunFailed(f"device host {h.name}: service /{h.name}/{INITIALISE_SERVICE} did not appear within "
                                f"{self.startup_s:g} s (its devices: {', '.join(h.devices)})")
        return [d for h in self.hosts for d in h.devices], [b for h in self.hosts for b in h.buses]

    @property
    def spins(self) -> bool:
        """Whether the exchange spins the executor while it waits (some host is apart)."""
        return any(isinstance(t, DdsHosts) for t in self.transports)

    @property
    def device_mva(self) -> np.ndarray:
        """Each device's rating [MVA] (n_turbines x rated_mva), in /grid/_step's order."""
        return np.concatenate([np.zeros(0)] + [h.device_mva for h in self.hosts])

    def initialise(self, executor, v_dev, what, n_steps: int, h: float, commit=False):
        """One initialise_devices call per host at device voltages v_dev (grid order); (the
        answers by host, column(field): a field of every answer, concatenated in grid order)."""
        requests = {x.name: InitialiseDevices.Request(v_re_pu=gm.f64(v_dev[x.offset:x.stop].real),
                                                      v_im_pu=gm.f64(v_dev[x.offset:x.stop].imag),
                                                      commit=commit, step_offset=x.offset, last_step=n_steps,
                                                      step_s=h)
                    for x in self.hosts}
        res = self.call_all(executor, self.init_clients, requests, what)
        for x in self.hosts:
            if len(res[x.name].p_pu) != len(x.devices):
                raise RunFailed(f"{what}: host {x.name} answered for {len(res[x.name].p_pu)} devices, it has "
                                f"{len(x.devices)}")
        column = lambda f: np.concatenate([np.zeros(0)] + [np.asarray(getattr(res[x.name], f), dtype=float)
                                                           for x in self.hosts])
        return res, column

    def forward_device_events(self, executor, events, h: float):
        """The scenario's device inputs (grid_bus.events.Event: set_wind, brake_pulse) go to the
        hosts of their devices (/<host>/set_wind, /<host>/brake_pulse, the device by name: a large
        park's devices have no services of their own), which apply them at their steps."""
        host_of = {d: x.name for x in self.hosts for d in x.devices}
        for ev in events:
            host = host_of[ev.target]
            kind = SetWind if ev.kind == "set_wind" else BrakePulse
            if (host, ev.kind) not in self.event_clients:
                client = self.node.create_client(kind, f"{host}/{ev.kind}")
                if not client.wait_for_service(timeout_sec=self.startup_s):
                    raise RunFailed(f"device host {host}: service /{host}/{ev.kind} did not appear within "
                                    f"{self.startup_s:g} s")
                self.event_clients[host, ev.kind] = client
            if ev.kind == "set_wind":
                req = SetWind.Request(wind_mps=ev.wind_mps, ramp_s=ev.ramp_steps * h, at_time_s=ev.step * h,
                                      requester=ev.requester, device=ev.target)
            else:
                req = BrakePulse.Request(torque_pu=ev.torque_pu, duration_s=ev.duration_steps * h,
                                         at_time_s=ev.step * h, requester=ev.requester, device=ev.target)
            self.call_all(executor, {host: self.event_clients[host, ev.kind]}, {host: req}, f"{ev.kind} of {ev.target}")

    # ------------------------------------------------------------------ bounded waits
    def spin_until(self, executor, done, what, timeout_s=None):
        """Spin until done() or the start-up bound (timeout_s) passes (then RunFailed naming what())."""
        timeout_s = self.startup_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + timeout_s
        while not done():
            if supervisor_gone():
                raise RunFailed("the wind-emulator run that started this process is gone")
            left = deadline - time.monotonic()
            if left <= 0:
                raise RunFailed(f"timed out after {timeout_s:g} s waiting for {what()}")
            executor.spin_once(timeout_sec=min(left, 0.05))

    def call_all(self, executor, clients, requests, what):
        """Call each client with its (idempotent) request and wait (start-up bound) for every
        answer; a call not answered for INIT_RESEND_S is made again: a response is lost for good
        when the server answers before it has discovered the client's response reader, which a
        lossy link makes likely (measured: 1 start-up in 6 over a link dropping 10 % of the
        packets). The answers by name; RunFailed when one was not a success."""
        calls = {n: [clients[n].call_async(r)] for n, r in requests.items()}
        answered = lambda n: next((f for f in calls[n] if f.done()), None)
        sent = time.monotonic()

        def all_answered():
            nonlocal sent
            waiting = [n for n in calls if answered(n) is None]
            if waiting and time.monotonic() - sent >= INIT_RESEND_S:
                for n in waiting:
                    calls[n].append(clients[n].call_async(requests[n]))
                sent = time.monotonic()
            return not waiting

        self.spin_until(executor, all_answered, lambda: f"{what} from " + ", ".join(n for n in calls if answered(n) is None))
        out = {n: answered(n).result() for n in calls}
        for n, futures in calls.items():            # the calls made again and not answered
            for f in futures:
                if not f.done():
                    clients[n].remove_pending_request(f)
        bad = {n: r.message for n, r in out.items() if not r.success}
        if bad:
            raise RunFailed(f"{what} failed: " + "; ".join(f"{n}: {m}" for n, m in bad.items()))
        return out
