"""Benchmark of the simulator as users launch it: the `sim` profile at rate 0 with its clients.

Two runs, both with the `sim` profile's configuration (default world; Rover camera 320x240 at
15 Hz, LIDAR 400 beams at 10 Hz, IMU 100 Hz, wheel odometry 50 Hz, ground truth 50 Hz, physics
200 Hz; the QTM server at 100 Hz; the UAV with its 320x240 15 Hz downward camera and its flight
controller):

1. full (`rtf`): `sar launch sim rate:=0` (the launcher, its master, sim/sim_node.py) plus one
   client process (tests/bench/_sim_clients.py) doing what users' programs do: a typed subscriber
   on every topic the simulator publishes, the Rover driven on /rover1/motor_cmd, the qtm-rt
   client streaming 6D at 100 Hz, and a pymavlink offboard companion that feeds the mocap pose to
   the FC as ODOMETRY at 50 Hz, streams position setpoints at 20 Hz, arms in OFFBOARD and flies a
   1 m square at 1.5 m. Measured over a window of at least `sim_s` sim seconds that opens once
   everything streams, from two /sim/profile snapshots of the node's own timers.
2. engine (`rtf_engine`): the same configuration stepped in this process by sim.engine.Simulator,
   no ROS and no clients (the Rover driven the same way, the UAV idle on the ground), `sim_s`.

Keys: rtf, rtf_engine (sim s per wall s), rtf_cpu, rtf_cpu_engine (sim s per CPU s of the
simulator's processes, the node and its camera worker: what it would reach with a core to itself;
cpu_s_node, cpu_s_camera_worker apart), clients_cpu_s (the CPU time of
the clients' process in the window), rtf_cpu_total (sim s per CPU s of the simulator's processes
and the clients together: what 1 core would reach for both), sim_s, wall_s, cpu_s,
cpu_s_main_thread (the full run's window; the rest of cpu_s is the process's other threads:
QTM sending, rospy's connections), sim_s_engine, wall_s_engine, peak_rss_mb (the simulator
node), peak_rss_mb_engine (this process), cost_ms_per_sim_s and cost_ms_per_sim_s_engine (wall ms
per sim s per component: physics, camera:<topic> each camera (with the camera worker: posing the
scene and sending the request), camera_worker:<topic> (the worker's CPU time rendering), camera_wait
(waiting for a frame the worker had not finished when due), lidar, imu, odom, ground_truth,
flight_controller (vehicle model, estimator, controllers, the UAV body in the world), mavlink
(the FC's MAVLink links, with the handling of what arrives), qtm (capture, encoding and sending
on the main thread + the CPU time of the frames the server's thread sends: sim/qtm/server.py,
Threads), ros_publish (conversion and publish
of every message and /clock), ros_commands, control (drive models, persons), other (the rest of
the loop)), ms_per_call, calls, topic_rates_hz (messages per sim s each client subscriber
received), offboard (mocap frames, MAVLink traffic, flight state at the window's ends), load_avg
(1-min load before and after), reference_ms (a fixed single-thread workload timed before and
after: a machine-speed reference measured in the same run), cpus.

Wall times of the main thread include waiting for the interpreter lock while another thread of
the process holds it; in the full run that time lands mostly in the components that make system
calls (mavlink, ros_publish).
"""
from __future__ import annotations

import json
import os
import re
import resource
import signal
import sys
import tempfile
import time
from pathlib import Path

from launch_py.profiles_index import load_profile
from launch_py.runner import free_port
from tests.support.launch import LaunchProc
from tests.support.procs import VENV_PYTHON, ProcessSet, wait_for

SIM_S = 60.0
WARM_UP_S = 2.0   # engine run: sim seconds stepped before timing (imports, first frames)


def _profile_args(ports: dict[str, int]) -> list[str]:
    return ["rate:=0", *(f"{k}:={v}" for k, v in ports.items())]


def _free_ports() -> dict[str, int]:
    return {k: free_port() for k in ("qtm_port", "fc_port", "offboard_port", "gcs_local_port", "gcs_port")}


def _reference_ms() -> float:
    """Wall time of a fixed pure-Python + small-numpy workload (best of 3) [ms]."""
    import numpy as np
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        acc, v = 0.0, np.ones(3)
        for i in range(20000):
            acc += (i * 0.5) ** 0.5
            v = v * 0.999 + 0.001
        best = min(best, time.perf_counter() - t0)
    return round(best * 1e3, 2)


def _costs(wall: dict, calls: dict, sim_s: float, total_wall_s: float) -> tuple[dict, dict, dict]:
    """Per-component ms per sim s, ms per call and calls, with the plugins split into their parts."""
    w = dict(wall)
    n = dict(calls)
    if "plugin:uav" in w:
        fc = w.pop("plugin:uav") - w.get("mavlink", 0.0)
        w["flight_controller"] = fc
        n["flight_controller"] = n.pop("plugin:uav")
    if "plugin:qtm" in w:
        w["qtm"] = w.pop("plugin:qtm") + w.get("qtm_send", 0.0)   # qtm_send: the part on its thread
        n["qtm"] = n.pop("plugin:qtm")
    main_thread = sum(v for k, v in wall.items()   # not nested, not on another thread or process
                      if k not in ("qtm_send", "mavlink") and not k.startswith("camera_worker:"))
    w["other"] = max(0.0, total_wall_s - main_thread)
    cost = {k: round(1e3 * v / sim_s, 2) for k, v in sorted(w.items())}
    per_call = {k: round(1e3 * w[k] / n[k], 4) for k in sorted(n) if n[k] and k in w}
    return cost, per_call, dict(sorted(n.items()))


def _diff(a: dict, b: dict) -> dict:
    return {k: b[k] - a.get(k, 0) for k in b}


def run_engine(sim_s: float = SIM_S) -> dict:
    """The `sim` profile's simulator configuration stepped in-process, without ROS or clients."""
    from sim.engine import Simulator, config

    profile = load_profile("sim")
    node = next(n for n in profile.nodes(profile.parse_args(_profile_args(_free_ports())))
                if n.name == "simulator")
    cfg = config(**node.params)
    with Simulator(cfg) as sim:
        def drive():
            phase = sim.time_s % 6.0  # drive 4 s, turn 2 s, around the arena
            sim.set_motor_cmd("rover1", *((0.8, 0.8) if phase < 4.0 else (-0.9, 0.9)))
            sim.step()
        while sim.time_s < WARM_UP_S - 1e-9:
            drive()
        snap0, t_sim0 = sim.timer.snapshot(), sim.time_s
        t0, c0 = time.perf_counter(), time.process_time()
        w0 = sim.camera_worker().cpu_s() if cfg["camera_process"] else 0.0
        while sim.time_s < t_sim0 + sim_s - 1e-9:
            drive()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if cfg["camera_process"]:
            cpu += sim.camera_worker().cpu_s() - w0
        snap1, span = sim.timer.snapshot(), sim.time_s - t_sim0
    cost, per_call, calls = _costs(_diff(snap0["wall_s"], snap1["wall_s"]),
                                   _diff(snap0["calls"], snap1["calls"]), span, wall)
    return {"rtf_engine": round(span / wall, 2), "rtf_cpu_engine": round(span / cpu, 2),
            "sim_s_engine": round(span, 3), "wall_s_engine": round(wall, 3),
            "cost_ms_per_sim_s_engine": cost, "ms_per_call_engine": per_call,
            "peak_rss_mb_engine": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)}


def _peak_rss_mb(pid: int) -> float | None:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(r"VmHWM:\s+(\d+) kB", text)
    return round(int(m.group(1)) / 1024.0, 1) if m else None


def run_full(sim_s: float = SIM_S) -> dict:
    """`sar launch sim rate:=0` with the clients of tests/bench/_sim_clients.py."""
    ports = _free_ports()
    # a SIGTERM (e.g. from `timeout`) unwinds through the finally below, which stops every process
    previous = signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        return _run_full(ports, sim_s)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_full(ports: dict[str, int], sim_s: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="sar-bench-sim-") as tmp:
        tmp = Path(tmp)
        launch = LaunchProc(tmp, "sim", *_profile_args(ports))
        clients = ProcessSet(tmp / "clients")
        try:
            uri = launch.wait_output(r"master up at (\S+)", 60.0).group(1)
            if "ready" not in launch.wait_output(r"/sim/simulator ready|error: .*", 120.0).group(0):
                raise RuntimeError(f"the sim profile did not start:\n{launch.output()[-2000:]}\n"
                                   f"{launch.node_log('/sim/simulator')[-3000:]}")
            sim_pid = launch.node_pids()["/sim/simulator"][-1]
            env = dict(os.environ, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", PYTHONUNBUFFERED="1",
                       ROS_LOG_DIR=str(tmp / "ros"))
            env.pop("ROS_HOSTNAME", None)
            out = tmp / "clients.json"
            proc = clients.start("clients", [VENV_PYTHON, Path(__file__).with_name("_sim_clients.py"),
                                             "--qtm-port", ports["qtm_port"], "--offboard-port",
                                             ports["offboard_port"], "--out", out, "--sim-s", sim_s], env=env)
            wait_for(lambda: proc.poll() is not None or launch.proc.poll() is not None, 900.0,
                     "the bench clients to finish", poll_s=0.5)
            if proc.poll() is None:
                raise RuntimeError(f"the sim profile ended during the run:\n{launch.output()[-2000:]}\n"
                                   f"{launch.node_log('/sim/simulator')[-3000:]}")
            peak = _peak_rss_mb(sim_pid)
            if not out.exists():
                raise RuntimeError(f"bench clients failed:\n{clients.log('clients')[-3000:]}")
            res = json.loads(out.read_text())
            if "error" in res:
                raise RuntimeError(f"bench clients: {res['error']}\n{clients.log('clients')[-3000:]}")
        finally:
            clients.stop_all()
            left = launch.close()
            if left:
                print(f"bench sim: processes left running after the launch: {left}")
    start, end = res["start"], res["end"]
    span, wall = end["sim_s"] - start["sim_s"], end["clock_s"] - start["clock_s"]
    cost, per_call, calls = _costs(_diff(start["wall_s"], end["wall_s"]),
                                   _diff(start["calls"], end["calls"]), span, wall)
    worker_cpu = end.get("camera_worker_cpu_s", 0.0) - start.get("camera_worker_cpu_s", 0.0)
    node_cpu = end["cpu_s"] - start["cpu_s"]
    cpu = node_cpu + worker_cpu
    clients_cpu = res["clients_cpu_s"]
    return {"rtf": round(span / wall, 2), "rtf_cpu": round(span / cpu, 2), "sim_s": round(span, 3),
            "wall_s": round(wall, 3), "cpu_s": round(cpu, 3), "cpu_s_node": round(node_cpu, 3),
            "cpu_s_camera_worker": round(worker_cpu, 3), "clients_cpu_s": round(clients_cpu, 3),
            "rtf_cpu_total": round(span / (cpu + clients_cpu), 2),
            "cpu_s_main_thread": round(end["main_thread_cpu_s"] - start["main_thread_cpu_s"], 3),
            "peak_rss_mb": peak, "cost_ms_per_sim_s": cost, "ms_per_call": per_call, "calls": calls,
            "topic_rates_hz": {t: round(n / span, 2) for t, n in sorted(res["messages"].items())},
            "offboard": {"window_start": res["offboard_start"], "window_end": res["offboard_end"]}}


def run(sim_s: float = SIM_S) -> dict:
    load0, ref0 = os.getloadavg()[0], _reference_ms()
    out = {"what": "the sim profile at rate 0: full = as launched, with subscribers on every topic, "
                   "a qtm-rt 6D client at 100 Hz and a MAVLink offboard client; engine = the same "
                   "configuration without ROS and clients", "world": "visionen"}
    out.update(run_engine(sim_s))
    out.update(run_full(sim_s))
    out["load_avg"] = [round(load0, 2), round(os.getloadavg()[0], 2)]
    out["reference_ms"] = [ref0, _reference_ms()]
    out["cpus"] = os.cpu_count()
    return out


if __name__ == "__main__":
    print(json.dumps(run(), indent=2, sort_keys=True))
