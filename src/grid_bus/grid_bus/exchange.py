"""How the grid-bus node reaches its device hosts at every exchange of the lockstep: one interface,
two implementations (docs/architecture.md section 3).

A host (`Host`) steps a block of devices, a contiguous block of /grid/_step's arrays. At each
exchange the node `send`s the Exchange to every transport, publishes the solution's outputs
meanwhile, and `wait`s on each for its hosts' replies, which land in `Replies` (the devices'
Norton currents, slips and driving torques, in /grid/_step's device order):

- `DdsHosts`: hosts in other processes (`wind-emulator run --separate-processes`, the K-1 other
  park processes, `--process-per-device`, a run spread over machines): one StepCommand on
  /grid/_step, one DeviceSources from each host on /<host>/_sources; re-sent while unanswered,
  and a host silent for the device timeout is declared lost.
- `DirectHosts`: hosts in the grid's own process (the composed placement `wind-emulator run`
  starts by default on one machine): a call into each (the same content, no DDS); such a host
  cannot be silent, and an error in it fails the run.
"""
import array
import time

import numpy as np

from grid_bus import messages as gm
from grid_bus import run_key
from grid_bus.supervision import silent_process_cause, supervisor_gone
from wind_emulator_interfaces.msg import DeviceGroup, DeviceSources, StepCommand

#: the first exchange is re-sent this often until answered (discovery) [s]
RESEND_S = 0.5
#: a later exchange not answered this long is re-sent (hosts answer a repeated exchange again): a
#: sample the shared-memory transport dropped is otherwise recovered only at the writer's next
#: heartbeat, seconds later, and a large park was declared lost that way (measured: 1,000 devices)
RESEND_LATE_S = 0.1
#: longest gap between two looks at the replies that counts as the hosts' silence [s]: the loop looks
#: every 20 ms; a longer gap means this process was not running (a VM or scheduler stall), and the
#: replies that came meanwhile are waiting to be read, so the excess does not count against the hosts
LISTEN_GAP_S = 0.1


def _devices_out(device_on) -> array.array:
    """StepCommand.devices_out: the indices of the devices out of the network (array('I'), what rclpy stores)."""
    out = array.array("I")
    if not device_on.all():
        out.frombytes(np.flatnonzero(~device_on).astype(np.uint32).tobytes())
    return out


class RunFailed(RuntimeError):
    """The run cannot go on (a device missing at start-up, a failed power flow, `run` gone, ...)."""


class Host:
    """One device host as the grid sees it: its devices (a block of /grid/_step's arrays from
    `offset`), where it runs, and whether it has been declared lost."""

    def __init__(self, group: DeviceGroup, offset: int):
        self.name, self.devices, self.buses = group.host, list(group.devices), list(group.buses)
        self.machine, self.pid = group.machine, group.pid
        self.device_mva = np.asarray(group.n_turbines, dtype=float) * np.asarray(group.rated_mva, dtype=float)
        self.offset = offset
        self.stop = offset + len(self.devices)
        self.lost = False


class Replies:
    """What the hosts answered at the latest exchange, in /grid/_step's device order: Norton
    currents after it (complex, system base), slips and driving torques at t_k (pu, device
    base; nan for a device out of the run), and whose breakers their protection opens at the
    next step boundary (`breakers_opening`)."""

    def __init__(self, source_i: np.ndarray):
        n = source_i.size
        self.source_i, self.slip, self.torque = source_i, np.zeros(n), np.zeros(n)
        self.opening = np.zeros(n, dtype=bool)

    def take(self, host: Host, source_i, slip, torque, opening=()):
        """A host's reply; opening: indices of its devices (in its block) whose breakers open next."""
        a, b = host.offset, host.stop
        self.source_i[a:b], self.slip[a:b], self.torque[a:b] = source_i, slip, torque
        self.opening[a:b] = False
        self.opening[a + np.asarray(opening, dtype=np.int64)] = True

    def breakers_opening(self) -> np.ndarray:
        """The devices whose breakers open at the next step boundary, as the latest replies said."""
        return np.flatnonzero(self.opening)

    def drop(self, host: Host):
        """A host out of the run: its devices are never judged again (grid_bus.stability)."""
        self.slip[host.offset:host.stop] = np.nan
        self.torque[host.offset:host.stop] = np.nan
        self.opening[host.offset:host.stop] = False


class DirectHosts:
    """Hosts in this process: `hosts` {Host: answer}, answer(Exchange) -> (Norton currents,
    slips, driving torques) of its devices (their block of the Exchange's arrays)."""

    def __init__(self, hosts: dict, replies: Replies):
        self.hosts, self.replies = hosts, replies

    def send(self, ex) -> None:
        for host, answer in self.hosts.items():
            self.replies.take(host, *answer(ex))

    def wait(self, step: int, timeout_s: float, spin) -> list:
        return []


class DdsHosts:
    """Hosts in other processes, over /grid/_step and their /<host>/_sources.

    node: the grid node (it owns the publisher and subscriptions); key: the run key its
    StepCommands are tagged with (docs/security.md)."""

    def __init__(self, node, step_pub, hosts: list, replies: Replies, key, sources_topic: str, qos_profile):
        self.node, self.step_pub, self.hosts, self.replies, self.key = node, step_pub, hosts, replies, key
        self.awaiting, self.waiting, self.msg = None, set(), None
        self.misshapen = run_key.Dropped()   # host name -> replies dropped for arrays of the wrong length
        self.forged = run_key.Dropped()      # host name -> replies dropped for a tag not of this run's key
        for host in hosts:
            node.create_subscription(DeviceSources, f"{host.name}/{sources_topic}",
                                     lambda m, host=host: self._on_sources(host, m), qos_profile)

    def _on_sources(self, host: Host, msg: DeviceSources):
        """A host's reply for the exchange being awaited (stale ones dropped; one whose arrays are
        not one float64 per device of the host is dropped too: numpy would broadcast it into the
        host's block; and one not tagged with the run key; each counted and logged (run_key.Dropped))."""
        if (msg.step, msg.stage) == self.awaiting and host.name in self.waiting:
            n = host.stop - host.offset
            raws = (msg.i_re_pu, msg.i_im_pu, msg.slip, msg.driving_torque_pu)
            i_re, i_im, slip, torque = (np.frombuffer(raw, dtype=np.float64) for raw in raws)
            flags = bytes(msg.breaker_opening)           # uint8[]: rclpy hands over a list or an array('B')
            opening = np.frombuffer(flags, dtype=np.uint8)
            if not (i_re.size == i_im.size == slip.size == torque.size == n and opening.size in (0, n)):
                if self.misshapen.note(host.name):
                    self.node.get_logger().warning(
                        f"dropped a reply on /{host.name}/_sources for step {msg.step}: its arrays hold "
                        f"{i_re.size}, {i_im.size}, {slip.size}, {torque.size} and {opening.size} (breaker_opening: "
                        f"0 or one per device) values, the host has {n} devices (a stranger on the domain, or a host "
                        "of another run)")
                return
            if opening.size:
                raws += (flags,)
            tag = run_key.sources_tag(self.key, host.name, msg.step, msg.stage, raws)
            if not run_key.genuine(self.key, tag, msg.run_tag):
                if self.forged.note(host.name):
                    self.node.get_logger().warning(
                        f"dropped a reply on /{host.name}/_sources for step {msg.step}: not tagged with this run's "
                        "key (a stranger on the domain, or a host of another run; docs/security.md)")
                return
            self.replies.take(host, i_re + 1j * i_im, slip, torque, np.flatnonzero(opening))
            self.waiting.discard(host.name)

    def send(self, ex) -> None:
        sol = ex.solution
        out = _devices_out(sol.device_on)
        self.msg = StepCommand(stamp=gm.stamp(ex.step * ex.h), step=ex.step, stage=ex.stage, integrate=ex.integrate,
                               step_s=ex.h, v_re_pu=gm.f64(sol.v_dev.real), v_im_pu=gm.f64(sol.v_dev.imag),
                               vth_re_pu=gm.f64(sol.vth.real), vth_im_pu=gm.f64(sol.vth.imag),
                               zth_re_pu=gm.f64(sol.zth.real), zth_im_pu=gm.f64(sol.zth.imag),
                               dvth_re_pu_per_s=gm.f64(sol.dvth.real), dvth_im_pu_per_s=gm.f64(sol.dvth.imag),
                               devices_out=out, run_tag=run_key.step_tag(self.key, ex.step, ex.stage, ex.integrate, out))
        self.awaiting = (ex.step, ex.stage)
        self.waiting = {h.name for h in self.hosts if not h.lost}     # _on_sources crosses off each reply
        self.step_pub.publish(self.msg)

    def wait(self, step: int, timeout_s: float, spin) -> list:
        """Spin (spin(timeout_s)) until every host not lost has replied; (Host, cause) of each
        host silent for timeout_s, or whose process has ended, meanwhile. The exchange is sent
        again while unanswered (discovery at step 0, a dropped sample later)."""
        lost = []
        last_send = before = time.monotonic()
        silent_s = 0.0                    # how long the hosts had to answer, while this process could listen
        while self.waiting:
            now = time.monotonic()
            silent_s += min(now - before, LISTEN_GAP_S)   # a pause of this process itself (a VM stall) is not theirs
            before = now
            if silent_s > timeout_s:
                lost += [(h, f"no reply within {timeout_s:g} s: {self.silence_cause(h)}")
                         for h in self.hosts if h.name in self.waiting]
                self.waiting.clear()
                break
            if now - last_send > (RESEND_S if step == 0 else RESEND_LATE_S):
                if supervisor_gone():
                    raise RunFailed("the wind-emulator run that started this process is gone")
                for h in [h for h in self.hosts if h.name in self.waiting]:
                    ended, why = silent_process_cause(h.machine, h.pid)
                    if ended:                           # no need to wait out the timeout
                        lost.append((h, why))
                        self.waiting.discard(h.name)
                self.step_pub.publish(self.msg)         # discovery, or a dropped sample: send it again
                last_send = now
            spin(0.02)
        return lost

    def silence_cause(self, host) -> str:
        """Why a host is silent, as far as this process can tell."""
        why = silent_process_cause(host.machine, host.pid)[1]
        if why:
            return why
        if self.forged.get(host.name):
            return (f"{self.forged[host.name]} of its replies came without this run's tag (a process started with "
                    "another run key, or without one; docs/security.md)")
        if host.name not in self.node.get_node_names():
            return f"its node /{host.name} has left the ROS graph (the process ended, or its machine is unreachable)"
        return f"its node /{host.name} is still on the ROS graph (a stalled or overloaded process, or a lossy network)"
