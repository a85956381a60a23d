"""The ROS 2 domain of a live run or a replay: one run per domain and namespace on this host, so
that two runs never hear each other (a second run on a domain would answer the first one's steps
and its recorder would store both runs' messages). Runs in different namespaces (`run
--namespace`) share a domain safely: every name of theirs is under their namespace.

A process claims a domain by holding an exclusive `flock` on `<LOCK_DIR>/domain-<N>.lock` (or
`domain-<N>@<namespace>.lock`) for its lifetime; the kernel drops the lock when the process ends, however it ends, so a killed run never
leaves a domain taken. The file names the holder (PID and what it runs) for the error message.
Only processes started through this module are seen: a ROS program of someone else's on the
same domain is not (discovery limited to this host keeps other machines out: docs/security.md).
"""
from dataclasses import dataclass
import fcntl
import os
import pathlib

#: where the lock files are (shared by every user of the host; override for tests)
LOCK_DIR = pathlib.Path(os.environ.get("WIND_EMULATOR_LOCK_DIR", "/tmp/wind-emulator-domains"))
#: domain ids a run chooses from: those safe on Linux with the default DDS port mapping (ROS 2
#: docs, "The ROS_DOMAIN_ID": 0-101; higher ones may collide with the ephemeral ports)
DOMAINS = range(0, 102)
#: domain ids that may be asked for (232 is the largest the DDS port mapping allows)
VALID = range(0, 233)
#: discovery ranges `run` offers -> the value of ROS_AUTOMATIC_DISCOVERY_RANGE it sets
DISCOVERY_RANGES = {"localhost": "LOCALHOST", "subnet": "SUBNET"}


class DomainInUse(Exception):
    """The requested domain is held by another run on this host (or every domain is)."""


@dataclass
class DomainClaim:
    """A domain held by this process until `release()` or its end."""
    domain_id: int
    _file: object

    def release(self):
        if not self._file.closed:
            self._file.close()          # closing the descriptor drops the flock


def _lock_path(domain_id: int, namespace: str) -> pathlib.Path:
    tail = f"@{namespace.strip('/').replace('/', '.')}" if namespace.strip("/") else ""
    return LOCK_DIR / f"domain-{domain_id}{tail}.lock"


def _try_lock(domain_id: int, what: str, namespace: str = ""):
    """The open, locked file of `domain_id` (in `namespace`), or None when another process holds it."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    try:
        LOCK_DIR.chmod(0o1777)          # every user may create lock files, none may delete another's
    except PermissionError:
        pass                            # made by another user, who set its mode already
    path = _lock_path(domain_id, namespace)
    try:
        f = open(path, "a+")
    except PermissionError:             # another user's file: a read-only descriptor locks as well
        f = open(path, "r")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.close()
        return None
    if f.writable():
        f.truncate(0)
        f.write(f"{os.getpid()} {what}\n")
        f.flush()
    return f


def holder(domain_id: int, namespace: str = "") -> str:
    """'PID what' of the process holding `domain_id` (in `namespace`), as it wrote it ('' if unknown)."""
    try:
        return _lock_path(domain_id, namespace).read_text().strip()
    except OSError:
        return ""


def claim(what: str, domain_id: int | None = None, namespace: str = "") -> DomainClaim:
    """Hold `domain_id`, or the lowest free domain of DOMAINS when None, for runs in `namespace`
    ('' = the root namespace); `what` names the holder (e.g. 'wind-emulator run
    example1_infinite_bus'). Raises DomainInUse naming who has it."""
    where = f" in namespace /{namespace.strip('/')}" if namespace.strip("/") else ""
    if domain_id is not None:
        f = _try_lock(domain_id, what, namespace)
        if f is None:
            raise DomainInUse(f"ROS domain {domain_id}{where} is in use by another run on this host "
                              f"(PID and command: {holder(domain_id, namespace) or 'unknown'})")
        return DomainClaim(domain_id, f)
    for n in DOMAINS:
        f = _try_lock(n, what, namespace)
        if f is not None:
            return DomainClaim(n, f)
    raise DomainInUse(f"every ROS domain {DOMAINS.start}-{DOMAINS.stop - 1}{where} is in use by a run on this host")


def requested_domain(option: int | None, environ=os.environ) -> int | None:
    """The domain asked for: the option, else ROS_DOMAIN_ID if set, else None (choose a free one).
    A ROS_DOMAIN_ID that is not an integer in VALID raises ValueError naming it."""
    if option is not None:
        if option not in VALID:
            raise ValueError(f"ROS domain {option} is outside [{VALID.start}, {VALID.stop - 1}]")
        return option
    text = environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return None
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"ROS_DOMAIN_ID={text!r} is not an integer in [{VALID.start}, {VALID.stop - 1}]") from None
    if value not in VALID:
        raise ValueError(f"ROS_DOMAIN_ID={value} is outside [{VALID.start}, {VALID.stop - 1}]")
    return value
