"""Private network namespaces for LCM over UDP multicast.

The project's rule: LCM over UDP multicast (``udpm://``) runs only inside a private network
namespace, so tests and runs never send packets onto, or receive them from, the host's network
or another test. A namespace here has only a loopback device, brought up with multicast on and
a route for 224.0.0.0/4, which is all LCM needs::

    with netns.private_namespace() as ns:
        sub = ns.popen([sys.executable, "subscriber.py"])
        ns.run([sys.executable, "publisher.py"], check=True)

Creating one needs root or CAP_NET_ADMIN and iproute2 (``ip``); :func:`available` checks both.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import secrets
import shutil
import signal
import subprocess
import time
from pathlib import Path
from typing import Iterator, List, Optional, Sequence

#: The LCM URL to use inside a namespace; ttl=0 keeps packets on the loopback device anyway.
UDPM_URL = "udpm://239.255.76.67:7667?ttl=0"

#: The receive buffer a subscriber that must not drop asks for (the kernel caps it at
#: net.core.rmem_max); liblcm's default loses datagrams of a busy ttbot-rt on a loaded machine.
RECV_BUF_SIZE = 4 * 1024 * 1024


def with_receive_buffer(url: str) -> str:
    """`url`, with recv_buf_size=RECV_BUF_SIZE added when it is udpm and names no buffer size."""
    if not url.startswith("udpm://") or "recv_buf_size=" in url:
        return url
    return f"{url}{'&' if '?' in url else '?'}recv_buf_size={RECV_BUF_SIZE}"

_CAP_NET_ADMIN = 12  # bit of CapEff in /proc/self/status (linux/capability.h)


class NetnsError(RuntimeError):
    """An `ip netns` command failed; the message holds the command and its stderr."""


def unavailable_reason() -> Optional[str]:
    """None when namespaces can be made here, else why not (for skip messages)."""
    if shutil.which("ip") is None:
        return "iproute2 `ip` is not installed"
    if os.geteuid() != 0 and not _has_cap_net_admin():
        return "creating a network namespace needs root or CAP_NET_ADMIN"
    return None


def available() -> bool:
    """True when this process can create network namespaces (root/CAP_NET_ADMIN and `ip`)."""
    return unavailable_reason() is None


def _has_cap_net_admin() -> bool:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("CapEff:"):
                    return bool(int(line.split()[1], 16) >> _CAP_NET_ADMIN & 1)
    except OSError:
        pass
    return False


def unique_name(prefix: str = "ttbot") -> str:
    """A fresh namespace name: prefix, pid and random bits, so parallel runs never collide."""
    return f"{prefix}-{os.getpid()}-{secrets.token_hex(3)}"


def _ip(*args: str) -> str:
    cmd = ["ip", *args]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise NetnsError(f"`{' '.join(cmd)}` failed ({res.returncode}): {res.stderr.strip()}")
    return res.stdout


def exists(name: str) -> bool:
    """Whether a namespace of that name is listed by `ip netns list`."""
    return any(line.split()[0] == name for line in _ip("netns", "list").splitlines() if line.strip())


class Namespace:
    """A created network namespace; runs commands inside it with `ip netns exec`."""

    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return f"Namespace({self.name!r})"

    def command(self, cmd: Sequence[str]) -> List[str]:
        """`cmd` prefixed so that it runs inside this namespace."""
        return ["ip", "netns", "exec", self.name, *cmd]

    def run(self, cmd: Sequence[str], **kwargs) -> subprocess.CompletedProcess:
        """subprocess.run inside the namespace (same keyword arguments)."""
        return subprocess.run(self.command(cmd), **kwargs)

    def popen(self, cmd: Sequence[str], **kwargs) -> subprocess.Popen:
        """subprocess.Popen inside the namespace (same keyword arguments)."""
        return subprocess.Popen(self.command(cmd), **kwargs)

    def popen_ready(self, cmd: Sequence[str], ready_file, timeout_s: float, what: str,
                    poll_s: float = 0.05, **kwargs) -> subprocess.Popen:
        """popen, then wait until the process has written `ready_file` (it is set up and listening:
        a learner beside ttbot-rt). Raises RuntimeError naming `what` if it exits first or takes
        longer than `timeout_s`."""
        import time
        from pathlib import Path

        ready_file = Path(ready_file)
        proc = self.popen(cmd, **kwargs)
        deadline = time.monotonic() + timeout_s
        while not ready_file.is_file():
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"{what} did not start (exit {proc.poll()})")
            time.sleep(poll_s)
        return proc

    def pids(self) -> List[int]:
        """Processes still running inside the namespace."""
        return [int(p) for p in _ip("netns", "pids", self.name).split()]


_CLONE_NEWNET = 0x40000000  # linux/sched.h


def enter(name: str) -> None:
    """Moves this (single-threaded so far) process into network namespace `name`, as
    `ip netns exec` would, so that the LCM sockets opened afterwards live in it."""
    if not exists(name):
        raise ValueError(f"no network namespace {name!r} (see `ip netns list`)")
    path = f"/run/netns/{name}"
    fd = os.open(path, os.O_RDONLY)
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.setns(fd, _CLONE_NEWNET) != 0:
            err = ctypes.get_errno()
            raise NetnsError(f"setns into network namespace {name}: {os.strerror(err)} (needs root)")
    finally:
        os.close(fd)
    # Multicast must never go out on the host's network: make sure, before any socket is opened.
    if os.stat("/proc/thread-self/ns/net").st_ino != os.stat(path).st_ino:
        raise NetnsError(f"setns into network namespace {name} did not take effect")


def create(name: Optional[str] = None) -> Namespace:
    """Creates a namespace with loopback up, multicast on and a multicast route on lo."""
    name = name or unique_name()
    _ip("netns", "add", name)
    try:
        _ip("-n", name, "link", "set", "lo", "up")
        _ip("-n", name, "link", "set", "lo", "multicast", "on")
        _ip("-n", name, "route", "add", "224.0.0.0/4", "dev", "lo")
    except NetnsError:
        delete(name)
        raise
    return Namespace(name)


def delete(name: str, grace_s: float = 2.0) -> None:
    """Ends what still runs inside the namespace, then deletes it.

    Every process in a private namespace was started through it by us, so ending them is
    ours to do; without it a leftover process would keep the namespace's sockets alive.
    """
    ns = Namespace(name)
    with contextlib.suppress(NetnsError):
        _signal_all(ns, signal.SIGTERM)
        deadline = time.monotonic() + grace_s
        while ns.pids() and time.monotonic() < deadline:
            time.sleep(0.05)
        _signal_all(ns, signal.SIGKILL)
    _ip("netns", "delete", name)


def _signal_all(ns: Namespace, sig: int) -> None:
    for pid in ns.pids():
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, sig)


@contextlib.contextmanager
def private_namespace(prefix: str = "ttbot", record: Optional[Path] = None) -> Iterator[Namespace]:
    """A fresh namespace for the duration of the block; always deleted afterwards.

    `record`, for a job that may be SIGKILLed (then no cleanup runs): a file that names the
    namespace while it lives, written before the namespace is made and removed after it is deleted.
    A namespace an earlier, killed start recorded there is deleted first (:func:`delete_recorded`)."""
    reason = unavailable_reason()
    if reason is not None:
        raise NetnsError(f"cannot create a network namespace: {reason}")
    name = unique_name(prefix)
    if record is not None:
        from ttbot import atomic_io

        delete_recorded(record)
        atomic_io.write_text(record, name + "\n")
    ns = create(name)
    try:
        yield ns
    finally:
        delete(ns.name)
    if record is not None:
        record.unlink()


def delete_recorded(record: Path) -> None:
    """Deletes the namespace named in `record` by a start that was killed (its processes died with
    it, but a namespace lives on until deleted), and the record."""
    if not record.is_file():
        return
    name = record.read_text().strip()
    if exists(name) and not Namespace(name).pids():
        delete(name)
    record.unlink()


def run_in_private_namespace(cmd: Sequence[str], prefix: str = "ttbot") -> int:
    """Runs `cmd` in a fresh namespace (deleted afterwards) and returns its exit code."""
    if not cmd:
        raise ValueError("no command given to run inside the namespace")
    with private_namespace(prefix) as ns:
        try:
            return ns.run(cmd).returncode
        except KeyboardInterrupt:
            return 130
