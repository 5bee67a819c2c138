"""Mapping with the real localisation chain on the simulator, for
tests/integration/test_mapping_mocap.py and `./sar bench mapping` (tests only: ground truth is read
here, to drive and to evaluate).

`sar launch` of tests/support/profiles/mapping_mocap.py: the default world (visionen) with the
simulator's QTM server (realistic mocap: noise, latency, dropouts), the Base Station's Qualisys
bridge and splitter, the Rover's state estimator with localization_source mocap (TF map ->
rover1/odom -> rover1/base_link, all its own: no ground truth in the loop), the mapper and both
costmaps. The Rover is driven round the boxes by motor_cmd; the driver (rover_waypoint_driver.py)
steers on ground truth, a test's stand-in for the planner and controller, not part of the system
under test. Then /rover1/map's occupied cells against the world's walls and boxes within one cell
(tests/support/map_eval.py).
"""
from __future__ import annotations

import time
from pathlib import Path

from sim.world import load_world
from tests.support.launch import LaunchProc
from tests.support.map_eval import precision_recall
from tests.support.procs import REPO, RosMaster, capture, free_port, wait_for

SUPPORT = REPO / "tests" / "support"
PROFILE = SUPPORT / "profiles" / "mapping_mocap.py"
# Round the boxes, clear of the persons' paths (as tests/integration/test_mapping.py).
WAYPOINTS = [(3.2, 1.0), (7.3, 0.7), (7.6, 2.6), (9.3, 2.6), (9.3, 6.8), (5.5, 6.0), (3.3, 6.0),
             (1.3, 6.0), (1.2, 2.0)]


def drive_and_map(tmp: Path, rate: float = 1.0, timeout_s: float = 900.0) -> dict:
    """Launches the chain, drives the waypoints, returns the final map's metrics: precision_mocap,
    recall_mocap, occupied_cells, map size, drive_sim_s, drive_wall_s, mapper_peak_rss_bytes (the
    mapper process's peak resident memory) and `map` (the final OccupancyGrid). Raises if the
    launch leaves processes running."""
    tmp = Path(tmp)
    lp = LaunchProc(tmp, str(PROFILE), "world:=visionen", f"rate:={rate}", "uav:=false",
                    f"qtm_port:={free_port()}")
    clients = RosMaster(tmp / "clients")
    try:
        clients.uri = lp.wait_output(r"master up at (\S+) ", 60).group(1)
        lp.wait_output(r"/base/qualisys_bridge ready", 180)
        lp.wait_output(r"/rover1/local_costmap ready", 180)
        t_sim0 = _sim_now(clients)
        done = tmp / "driven"
        wall0 = time.monotonic()
        clients.start_python("driver", SUPPORT / "rover_waypoint_driver.py", "--waypoints",
                             ";".join(f"{x},{y}" for x, y in WAYPOINTS), "--done-file", str(done))
        wait_for(done.exists, timeout_s, "the Rover to drive its waypoints", poll_s=1.0)
        wall = time.monotonic() - wall0
        sim_s = _sim_now(clients) - t_sim0
        final = capture(clients, "/rover1/map", "nav_msgs/OccupancyGrid", count=2, timeout_s=30)[-1]
        precision, recall, n_occ = precision_recall(load_world("visionen"), final)
        mapper_peak_rss = _peak_rss_bytes(lp.node_pids()["/rover1/mapper"][-1])
        lp.interrupt()
        lp.wait(60)
    finally:
        clients.procs.stop_all()
        left = lp.close()
    assert left == [], f"processes left running: {left}"
    return {"precision_mocap": precision, "recall_mocap": recall, "occupied_cells": n_occ,
            "map_width": final.info.width, "map_height": final.info.height,
            "drive_sim_s": sim_s, "drive_wall_s": wall, "mapper_peak_rss_bytes": mapper_peak_rss,
            "map": final}


def _sim_now(master: RosMaster) -> float:
    msg = capture(master, "/clock", "rosgraph_msgs/Clock", count=1, timeout_s=20)[0]
    return msg.clock.to_sec()


def _peak_rss_bytes(pid: int) -> int:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return -1
