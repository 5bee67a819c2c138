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
def lossy_netns(loss_percent: int = 5):
    """Yields the namespace's name; deletes it afterwards."""
    if os.geteuid() != 0 or not shutil.which("ip") or not shutil.which("nft"):
        pytest.skip("network namespaces and nftables need root, iproute2 and nft")
    ns = f"sar_loss_{uuid.uuid4().hex[:6]}"
    try:
        if _ip("netns", "add", ns).returncode or _ip("-n", ns, "link", "set", "lo", "up").returncode:
            pytest.skip("cannot create a network namespace here")
        rules = ("table inet sar_loss {\n chain output {\n  type filter hook output priority 0;\n"
                 f"  meta l4proto udp numgen random mod 100 < {int(loss_percent)} counter drop\n }}\n}}\n")
        out = subprocess.run(["ip", "netns", "exec", ns, "nft", "-f", "-"], input=rules, capture_output=True,
                             text=True)
        if out.returncode:
            pytest.skip(f"nftables not usable: {out.stderr.strip()}")
        yield ns
    finally:
        _ip("netns", "del", ns)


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
