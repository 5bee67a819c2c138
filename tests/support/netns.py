"""A network namespace whose loopback loses a share of its UDP packets (nftables), for tests that
run a whole launch inside it: MAVLink is UDP, ROS and QTM are TCP, so only the flight controller's
link is lossy. The packets are dropped on receipt (nftables' input hook), so the sender does not
learn of it, as on a real link (dropped on output, its sendto would fail with EPERM). Needs root,
iproute2 and nft; `lossy_netns` skips the test otherwise."""
import ctypes
import os
import re
import shutil
import subprocess
import threading
import uuid
from contextlib import contextmanager

import pytest


def _ip(*args) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True)


@contextmanager
def lossy_netns(loss_percent: int = 5, skip: bool = True):
    """Yields the namespace's name and deletes it afterwards. Where one cannot be made, skips the
    test (`skip`) or yields None with the reason in `why_not[0]`."""
    why_not[0] = ""
    ns = f"sar_loss_{uuid.uuid4().hex[:6]}"

    def unavailable(reason):
        if skip:
            pytest.skip(reason)
        why_not[0] = reason

    if os.geteuid() != 0 or not shutil.which("ip") or not shutil.which("nft"):
        unavailable("network namespaces and nftables need root, iproute2 and nft")
        yield None
        return
    try:
        if _ip("netns", "add", ns).returncode or _ip("-n", ns, "link", "set", "lo", "up").returncode:
            unavailable("cannot create a network namespace here")
            yield None
            return
        share = "" if loss_percent >= 100 else f"numgen random mod 100 < {int(loss_percent)} "
        rules = ("table inet sar_loss {\n chain input {\n  type filter hook input priority 0;\n"
                 f"  meta l4proto udp {share}counter drop\n }}\n}}\n")
        out = subprocess.run(["ip", "netns", "exec", ns, "nft", "-f", "-"], input=rules, capture_output=True,
                             text=True)
        if out.returncode:
            unavailable(f"nftables not usable: {out.stderr.strip()}")
            yield None
            return
        yield ns
    finally:
        _ip("netns", "del", ns)


why_not = [""]   # why the last lossy_netns(skip=False) yielded None


def prefix(ns: str) -> list[str]:
    """The argv prefix that runs a command inside the namespace."""
    return ["ip", "netns", "exec", ns]


def env(base: dict | None = None) -> dict:
    """A process environment for ROS inside the namespace: its loopback only."""
    e = dict(os.environ if base is None else base, ROS_IP="127.0.0.1")
    e.pop("ROS_HOSTNAME", None)
    return e


def sockets_in(ns: str, make):
    """`make()` called on a thread that has entered the namespace, and its result: sockets opened
    there live in the namespace (setns(2) moves only the calling thread; the test process stays)."""
    out: list = []

    def run():
        fd = os.open(f"/run/netns/{ns}", os.O_RDONLY)
        try:
            if _libc.setns(fd, _CLONE_NEWNET) != 0:
                e = ctypes.get_errno()
                out.append(OSError(e, f"setns into {ns}: {os.strerror(e)}"))
                return
        finally:
            os.close(fd)
        try:
            out.append(make())
        except Exception as err:   # handed to the caller's thread
            out.append(err)
    t = threading.Thread(target=run)
    t.start()
    t.join()
    if isinstance(out[0], Exception):
        raise out[0]
    return out[0]


def exempt(ns: str, ports) -> None:
    """No loss for UDP sent from these local ports (a relay's own hop, so that a relay between two
    peers leaves the link at the namespace's loss rather than doubling it)."""
    ports = ", ".join(str(int(p)) for p in ports)
    out = subprocess.run([*prefix(ns), "nft", "insert", "rule", "inet", "sar_loss", "input", "udp", "sport",
                          f"{{ {ports} }}", "accept"], capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"nft: {out.stderr.strip()}")


_CLONE_NEWNET = 0x40000000
_libc = ctypes.CDLL(None, use_errno=True)


def dropped(ns: str) -> int:
    """Packets the namespace's rule has dropped so far (-1 if unreadable)."""
    out = subprocess.run([*prefix(ns), "nft", "list", "table", "inet", "sar_loss"], capture_output=True,
                         text=True).stdout
    m = re.search(r"counter packets (\d+)", out)
    return int(m.group(1)) if m else -1
