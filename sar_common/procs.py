"""Stopping a process started with `start_new_session=True` together with everything in its
session's process group, by process id (never by name).

A wrapper process may exit on SIGINT before the children it started have finished: `rosbag record`
is a Python wrapper around the C++ recorder, and on SIGINT the wrapper raises KeyboardInterrupt
and exits while the recorder is still writing the bag's index. A stopper that waits for the
wrapper alone and then sends SIGKILL to the group kills the recorder half-way (the bag is left as
BAG.active). So every stage here waits until no live (non-zombie) process is left in the group.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

STAGES = ((signal.SIGINT, 10.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0))


def group_members(pgid: int) -> list[int]:
    """Live processes of process group `pgid` (zombies excluded), from /proc."""
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        # pid (comm) state ppid pgrp ...; comm may contain spaces and parentheses
        fields = stat[stat.rfind(")") + 2:].split()
        if len(fields) >= 3 and fields[0] != "Z" and int(fields[2]) == pgid:
            pids.append(int(d.name))
    return pids


def _wait_group(p: subprocess.Popen, timeout_s: float, poll_s: float = 0.05) -> bool:
    """Waits until the leader has exited (and is reaped) and no live member is left."""
    deadline = time.monotonic() + timeout_s
    while True:
        p.poll()
        if p.returncode is not None and not group_members(p.pid):
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(poll_s)


def stop_group(p: subprocess.Popen | None, stages=STAGES, on_stage=None) -> bool:
    """Signals the group of `p` stage by stage (signal, grace in s) until the whole group has
    exited; True when it did so before SIGKILL was needed. `on_stage(signal, members)` is told of
    each stage that had to be escalated from."""
    if p is None:
        return True
    clean = True
    for sig, grace in stages:
        if _wait_group(p, 0.0):
            break
        if sig == signal.SIGKILL:
            clean = False
        try:
            os.killpg(p.pid, sig)
        except ProcessLookupError:
            pass
        except PermissionError:
            break
        if _wait_group(p, grace):
            break
        if on_stage is not None:
            on_stage(sig, group_members(p.pid))
    try:
        p.wait(timeout=1.0)
    except subprocess.TimeoutExpired:
        pass
    return clean
