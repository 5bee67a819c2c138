"""Benchmark of what a Python node costs before it does any work: an idle rospy node under
/use_sim_time (its /clock subscription), and one with a tf2 listener, while /clock and /tf run at
the mission's rates, on a fresh ROS master.

The mission's /clock is the simulator's 100 Hz of sim time, i.e. 100 × RTF a wall second; /tf
there carries the state estimator's and the offboard node's transforms (~77 Hz of sim time). Here
one publisher sends both at `HZ_LIST` wall rates (one TFMessage per /clock); each node's CPU time
is read from /proc over `WINDOW_S`. JSON: per rate, `idle_pct` and `tf_pct` (% of a core),
`tf_listener_pct` (their difference), `coarse_idle_pct` (the idle node with `/clock:=/clock_coarse`,
which runs at a fifth of /clock's rate as the simulator's 20 Hz beside 100 Hz; sar_common/simclock.py),
`timers_pct` and `timers_lean_pct` (a node with three rospy.Timers at 10, 20 and 20 Hz, without and
with sar_common.simclock.lean_sim_time) and `publisher_pct`.

    ./sar bench node_overhead        (or: .venv/bin/python -m tests.bench.node_overhead)
"""
from __future__ import annotations

import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

from sar_common.simclock import COARSE_CLOCK
from tests.support.procs import REPO, RosMaster, stop_process, wait_for

HZ_LIST = (100.0, 130.0, 200.0)   # real time, the mission's RTF ~1.3, twice real time
WINDOW_S = 15.0
NODES = REPO / "tests" / "bench" / "_overhead_nodes.py"


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _measure(master: RosMaster, hz: float) -> dict:
    pub = master.start_python(f"clock_{hz:g}", NODES, "clock", str(hz))
    idle = master.start_python(f"idle_{hz:g}", NODES, "idle")
    tf = master.start_python(f"tf_{hz:g}", NODES, "tf")
    coarse = master.start_python(f"coarse_{hz:g}", NODES, "idle", f"/clock:={COARSE_CLOCK}",
                                 "__name:=overhead_coarse")
    timers = master.start_python(f"timers_{hz:g}", NODES, "timers")
    lean = master.start_python(f"lean_{hz:g}", NODES, "timers", "lean", "__name:=overhead_lean")
    procs = (pub, idle, tf, coarse, timers, lean)
    try:
        time.sleep(5.0)   # joined, subscribed, warm
        for p in procs:
            if p.poll() is not None:
                raise RuntimeError(f"a node of the benchmark ended (exit code {p.returncode}); logs in "
                                   f"{master.procs.log_dir}")
        c0 = {p.pid: _cpu_s(p.pid) for p in procs}
        t0 = time.monotonic()
        time.sleep(WINDOW_S)
        span = time.monotonic() - t0
        pct = {p.pid: round(100.0 * (_cpu_s(p.pid) - c0[p.pid]) / span, 2) for p in procs}
    finally:
        for p in reversed(procs):
            stop_process(p)
    return {"hz": hz, "idle_pct": pct[idle.pid], "tf_pct": pct[tf.pid],
            "tf_listener_pct": round(pct[tf.pid] - pct[idle.pid], 2), "coarse_idle_pct": pct[coarse.pid],
            "timers_pct": pct[timers.pid], "timers_lean_pct": pct[lean.pid], "publisher_pct": pct[pub.pid]}


def run() -> dict:
    with tempfile.TemporaryDirectory(prefix="sar-bench-overhead-") as tmp, RosMaster(Path(tmp)) as master:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=master.env(), check=True,
                       stdout=subprocess.DEVNULL)
        wait_for(lambda: master.master().getParam("/use_sim_time") is True, 10.0, "/use_sim_time")
        rows = [_measure(master, hz) for hz in HZ_LIST]
    return {"what": "CPU of a rospy node that does nothing under /use_sim_time (its /clock subscription), "
                    "and of one with a tf2 listener, /clock and /tf at the given wall rates",
            "window_s": WINDOW_S, "cpus": os.cpu_count(), "load_avg": round(os.getloadavg()[0], 2),
            "rates": rows}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
