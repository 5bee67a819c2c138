"""A network namespace whose loopback loses a share of its UDP packets (nftables), for tests that
run a whole launch inside it: MAVLink is UDP, ROS and QTM are TCP, so only the flight controller's
link is lossy. Needs root, iproute2 and nft; `lossy_netns` skips the test otherwise."""
import os
import re
import shutil
import subprocess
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
        rules = ("table inet sar_loss {\n chain output {\n  type filter hook output priority 0;\n"
                 f"  meta l4proto udp numgen random mod 100 < {int(loss_percent)} counter drop\n }}\n}}\n")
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


def dropped(ns: str) -> int:
    """Packets the namespace's rule has dropped so far (-1 if unreadable)."""
    out = subprocess.run([*prefix(ns), "nft", "list", "table", "inet", "sar_loss"], capture_output=True,
                         text=True).stdout
    m = re.search(r"counter packets (\d+)", out)
    return int(m.group(1)) if m else -1
