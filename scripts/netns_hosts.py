"""Hosts on one machine for trying and testing a run spread over several computers: Linux network
namespaces joined through a router namespace, each host with its own address and hostname, so
that DDS between them goes over a network (UDP) as between real machines (docs/deploy.md).

    sudo python scripts/netns_hosts.py up --hosts 2 [--delay-ms 1 --loss 0.01]
    sudo ip netns exec we-h1 ...        # a shell on host 1 (10.231.1.2), host 2 is 10.231.2.2
    sudo python scripts/netns_hosts.py down

Layout: host i is namespace `<prefix>-h<i>` with address 10.231.<i>.2/24 on its interface `eth0`,
whose peer `h<i>` in namespace `<prefix>-r` (the router, 10.231.<i>.1) forwards between the hosts.
Multicast does not cross the router: runs use unicast discovery (`run --peers`). Each host gets
the IP reassembly settings docs/deploy.md asks for (FRAGMENT_SYSCTLS; `--kernel-defaults` not).

Delay and loss: this machine's kernel has no netem qdisc (CONFIG_NET_SCH_NETEM is not set), so the
router can send every forwarded packet through a TUN device to a user-space link (`link` below)
that holds it for the delay and drops it with the loss probability, in both directions. Where
netem exists, `tc qdisc add dev h<i> root netem delay 1ms loss 1%` in the router does the same.
Only addresses inside these namespaces are used. Needs root.
"""
import argparse
import fcntl
import heapq
import os
import pathlib
import random
import select
import signal
import struct
import subprocess
import sys
import time

SUBNET = "10.231"
#: the kernel's IP reassembly settings a host of a spread run needs (docs/deploy.md): large UDP
#: samples arrive as IP fragments, and with the defaults (30 s, 4 MiB) the fragments of datagrams
#: that lost one fill the reassembly memory within seconds on a lossy link, after which every
#: large sample is dropped
FRAGMENT_SYSCTLS = ("net.ipv4.ipfrag_time=3", "net.ipv4.ipfrag_high_thresh=134217728")
TUN = "wetun"
IMPAIR_TABLE = "100"


def sh(*cmd, check=True):
    return subprocess.run([str(c) for c in cmd], check=check, capture_output=True, text=True)


def address(i: int) -> str:
    """Host i's address (1-based)."""
    return f"{SUBNET}.{i}.2"


class Testbed:
    """n hosts in namespaces `<prefix>-h1 .. -hn` behind the router `<prefix>-r`."""

    def __init__(self, n_hosts: int, prefix: str = "we", tune_fragments: bool = True):
        self.n, self.prefix, self.tune_fragments = n_hosts, prefix, tune_fragments
        self.router = f"{prefix}-r"
        self.link = None

    def host(self, i: int) -> str:
        return f"{self.prefix}-h{i}"

    def up(self):
        self.down()
        sh("ip", "netns", "add", self.router)
        r = ("ip", "-n", self.router)
        sh(*r, "link", "set", "lo", "up")
        sh("ip", "netns", "exec", self.router, "sysctl", "-qw", "net.ipv4.ip_forward=1")
        for i in range(1, self.n + 1):
            ns = self.host(i)
            sh("ip", "netns", "add", ns)
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "link", "add", f"{self.prefix}h{i}", "type", "veth", "peer", "name", f"{self.prefix}h{i}r")
            sh("ip", "link", "set", f"{self.prefix}h{i}", "netns", ns)
            sh("ip", "link", "set", f"{self.prefix}h{i}r", "netns", self.router)
            sh("ip", "-n", ns, "link", "set", f"{self.prefix}h{i}", "name", "eth0")
            sh(*r, "link", "set", f"{self.prefix}h{i}r", "name", f"h{i}")
            sh("ip", "-n", ns, "addr", "add", f"{address(i)}/24", "dev", "eth0")
            sh(*r, "addr", "add", f"{SUBNET}.{i}.1/24", "dev", f"h{i}")
            sh("ip", "-n", ns, "link", "set", "eth0", "up")
            sh(*r, "link", "set", f"h{i}", "up")
            sh("ip", "-n", ns, "route", "add", "default", "via", f"{SUBNET}.{i}.1")
            if self.tune_fragments:            # as docs/deploy.md asks of every host (per namespace)
                sh("ip", "netns", "exec", ns, "sysctl", "-qw", *FRAGMENT_SYSCTLS)
        return self

    def down(self):
        self.unimpair()
        for ns in [self.router] + [self.host(i) for i in range(1, self.n + 1)]:
            sh("ip", "netns", "del", ns, check=False)

    def command(self, i: int, argv, env=None) -> list:
        """argv run on host i: in its namespace, with a hostname of its own (a UTS namespace), as on
        another machine; env: variables set for it."""
        assigns = [f"{k}={v}" for k, v in (env or {}).items()]
        return ["ip", "netns", "exec", self.host(i), "unshare", "--uts", "sh", "-c",
                f'hostname {self.host(i)} && exec env "$@"', "sh", *assigns, *[str(a) for a in argv]]

    def impair(self, delay_ms: float, loss: float, log=None):
        """Send everything the router forwards through the user-space link (delay, loss)."""
        self.unimpair()
        r = ("ip", "-n", self.router)
        sh(*r, "tuntap", "add", "dev", TUN, "mode", "tun")
        sh(*r, "link", "set", TUN, "up")
        for key in ("all", "default", TUN):
            sh("ip", "netns", "exec", self.router, "sysctl", "-qw", f"net.ipv4.conf.{key}.rp_filter=0")
        for i in range(1, self.n + 1):
            sh(*r, "rule", "add", "iif", f"h{i}", "lookup", IMPAIR_TABLE)
        sh(*r, "route", "add", "default", "dev", TUN, "table", IMPAIR_TABLE)
        self.link = subprocess.Popen(["ip", "netns", "exec", self.router, sys.executable, __file__, "link",
                                      "--delay-ms", str(delay_ms), "--loss", str(loss)],
                                     stdout=log or subprocess.DEVNULL, stderr=subprocess.STDOUT)
        time.sleep(0.3)
        if self.link.poll() is not None:
            raise RuntimeError(f"the user-space link ended with status {self.link.returncode}")

    def unimpair(self):
        if self.link is not None and self.link.poll() is None:
            self.link.send_signal(signal.SIGINT)
            self.link.wait(timeout=5)
        self.link = None
        if pathlib.Path(f"/run/netns/{self.router}").exists():
            for i in range(1, self.n + 1):
                sh("ip", "-n", self.router, "rule", "del", "iif", f"h{i}", "lookup", IMPAIR_TABLE, check=False)
            sh("ip", "-n", self.router, "link", "del", TUN, check=False)

    def __enter__(self):
        return self.up()

    def __exit__(self, *exc):
        self.down()


def link(delay_ms: float, loss: float):
    """The user-space link: read each packet the router sends to the TUN device, write it back
    (the kernel then forwards it to its host) after delay_ms, or drop it with probability loss."""
    tun = os.open("/dev/net/tun", os.O_RDWR)
    IFF_TUN, IFF_NO_PI, TUNSETIFF = 0x0001, 0x1000, 0x400454CA
    fcntl.ioctl(tun, TUNSETIFF, struct.pack("16sH", TUN.encode(), IFF_TUN | IFF_NO_PI))
    delay, queue, seq = delay_ms * 1e-3, [], 0
    passed = dropped = 0
    rng = random.Random(1)
    signal.signal(signal.SIGINT, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt))
    try:
        while True:
            now = time.monotonic()
            while queue and queue[0][0] <= now:
                os.write(tun, heapq.heappop(queue)[2])
            timeout = max(queue[0][0] - now, 0.0) if queue else 0.5
            ready, _, _ = select.select([tun], [], [], timeout)
            if ready:
                packet = os.read(tun, 65536)
                if rng.random() < loss:
                    dropped += 1
                    continue
                passed += 1
                heapq.heappush(queue, (time.monotonic() + delay, seq, packet))
                seq += 1
    except KeyboardInterrupt:
        print(f"link: {passed} packets passed with {delay_ms:g} ms delay, {dropped} dropped "
              f"({dropped / max(passed + dropped, 1):.2%})", flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="what", required=True)
    up = sub.add_parser("up", help="make the hosts (and the user-space link with --delay-ms/--loss)")
    up.add_argument("--hosts", type=int, default=2)
    up.add_argument("--delay-ms", type=float, default=0.0)
    up.add_argument("--loss", type=float, default=0.0, help="probability in [0, 1) that a packet is dropped")
    up.add_argument("--kernel-defaults", action="store_true", help="leave the hosts' IP reassembly settings as they are")
    down = sub.add_parser("down", help="remove them")
    down.add_argument("--hosts", type=int, default=8)
    ln = sub.add_parser("link", help="(internal) the user-space link, in the router namespace")
    ln.add_argument("--delay-ms", type=float, default=0.0)
    ln.add_argument("--loss", type=float, default=0.0)
    a = p.parse_args()
    if a.what == "link":
        return link(a.delay_ms, a.loss)
    bed = Testbed(a.hosts, tune_fragments=not getattr(a, "kernel_defaults", False))
    if a.what == "down":
        return bed.down()
    bed.up()
    print("hosts: " + ", ".join(f"{bed.host(i)} {address(i)}" for i in range(1, a.hosts + 1)))
    if a.delay_ms or a.loss:
        bed.impair(a.delay_ms, a.loss)
        print(f"user-space link (PID {bed.link.pid}): {a.delay_ms:g} ms, loss {a.loss:g}; Ctrl-C to stop it")
        try:
            bed.link.wait()
        except KeyboardInterrupt:
            bed.unimpair()


if __name__ == "__main__":
    main()
