"""CPU time of a process tree, sampled from /proc while it runs (psutil).

A process's CPU time is readable only while it lives, so a thread samples every process under the
root every `period_s` and keeps each one's latest figure; at most one period of a process's last
moments is missed. Processes are labelled by their ROS node name (`__name:=`) where they have one,
else by the script or program they run.
"""
from __future__ import annotations

import math
import os
import threading
import time
from collections import defaultdict

import psutil


def label(cmdline: list[str], name: str) -> str:
    for arg in cmdline:
        if arg.startswith("__name:="):
            return arg.split(":=", 1)[1]
    if cmdline and "python" in os.path.basename(cmdline[0]):
        args = cmdline[1:]
        for i, arg in enumerate(args):
            if arg == "-m" and i + 1 < len(args):
                return args[i + 1]
            if arg == "-c":
                return "python -c"
            if not arg.startswith("-"):
                return os.path.basename(arg)
    return os.path.basename(cmdline[0]) if cmdline else name


class TreeCpu:
    """`with TreeCpu(pid) as cpu: ...`, then `cpu.window(t_a, t_b)`: CPU s per label between two
    moments (time.monotonic) of the run, from the samples taken nearest inside them."""

    def __init__(self, root_pid: int, period_s: float = 0.5):
        self.root_pid, self.period_s = root_pid, period_s
        self._labels: dict[tuple[int, float], str] = {}   # (pid, create time) -> label
        self._history: list[tuple[float, dict[tuple[int, float], float]]] = []   # (t, key -> CPU s so far)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self) -> TreeCpu:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def _loop(self) -> None:
        while True:
            self.sample()
            if self._stop.wait(self.period_s):
                return

    def sample(self) -> None:
        t = time.monotonic()
        try:
            root = psutil.Process(self.root_pid)
            procs = [root] + root.children(recursive=True)
        except psutil.Error:
            return
        row = {}
        for p in procs:
            try:
                with p.oneshot():
                    key = (p.pid, p.create_time())
                    times = p.cpu_times()
                    if key not in self._labels:
                        self._labels[key] = label(p.cmdline(), p.name())
            except psutil.Error:
                continue
            row[key] = times.user + times.system
        self._history.append((t, row))

    def _at(self, t: float) -> dict[tuple[int, float], float]:
        """Each process's CPU time at the last sample taken at or before `t` in which it was seen."""
        out: dict[tuple[int, float], float] = {}
        for ts, row in self._history:
            if ts > t:
                break
            out.update(row)
        return out

    def window(self, t_a: float = 0.0, t_b: float = math.inf) -> dict[str, float]:
        a, b = self._at(t_a), self._at(t_b)
        out: dict[str, float] = defaultdict(float)
        for key, cpu in b.items():
            out[self._labels[key]] += cpu - a.get(key, 0.0)
        return dict(out)
