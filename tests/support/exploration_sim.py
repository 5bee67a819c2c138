"""The explorer and the Rover agent in the simulator, for tests/integration/test_exploration_sim.py,
tests/integration/test_rover_agent.py and `./sar bench exploration` (tests only: ground truth and
the world file are read here, to evaluate).

`sar launch` of tests/support/profiles/exploration_sim.py (the simulator with realistic mocap, the
Base Station's bridge and splitter, the state estimator, mapper and costmaps, the planner — the real
one when it is built, else the test's grid A* stand-in — the navigator and the mode mux, the
explorer and the agent), then tests/support/exploration_probe.py commands the agent and records.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

from tests.support.launch import LaunchProc
from tests.support.procs import DEVEL_LIB, REPO, RosMaster, free_port, wait_for

SUPPORT = REPO / "tests" / "support"
PROFILE = SUPPORT / "profiles" / "exploration_sim.py"


def planner_choice() -> str:
    """real if the project's planner node is built, else the test's stand-in; the environment's
    SAR_TEST_PLANNER (real, standin) overrides it."""
    forced = os.environ.get("SAR_TEST_PLANNER", "")
    if forced in ("real", "standin"):
        return forced
    return "real" if (DEVEL_LIB / "planner").exists() else "standin"


def _run(tmp: Path, world: str, overrides: list[str], probe_args: list[str], timeout_s: float,
         before_probe=None) -> dict:
    tmp = Path(tmp)
    planner = planner_choice()
    lp = LaunchProc(tmp, str(PROFILE), f"world:={world}", "uav:=false", f"qtm_port:={free_port()}",
                    f"planner:={planner}", *overrides)
    clients = RosMaster(tmp / "clients")
    out = tmp / "probe.json"
    try:
        clients.uri = lp.wait_output(r"master up at (\S+) ", 60).group(1)
        lp.wait_output(r"/rover1/rover_agent ready", 300)
        wall0 = time.monotonic()
        ready = tmp / "commanded"
        probe = clients.start_python("probe", SUPPORT / "exploration_probe.py", "--world", world,
                                     "--out", str(out), "--ready-file", str(ready), *probe_args)
        if before_probe is not None:
            wait_for(ready.exists, 120, "the agent to take the command", poll_s=0.2)
            before_probe(clients)
        code = probe.wait(timeout=timeout_s)
        assert code == 0, clients.procs.log("probe")
        wall = time.monotonic() - wall0
        logs = {n: lp.node_log(f"/rover1/{n}") for n in ("explorer", "rover_agent", "rover_navigator")}
        lp.interrupt()
        lp.wait(60)
    finally:
        clients.procs.stop_all()
        left = lp.close()
    assert left == [], f"processes left running: {left}"
    rec = json.loads(out.read_text())
    rec.update({"wall_s": wall, "planner": planner, "logs": logs})
    return rec


def explore(tmp: Path, world: str, rate: float = 1.0, sweep_goals: int = 2, timeout_s: float = 900.0) -> dict:
    """map_area on `world` from an empty map until the explorer completes and has sent
    `sweep_goals` sweep goals; the probe's record (fractions against sim time, goals with their
    costs, events, status) plus wall_s."""
    return _run(tmp, world, [f"rate:={rate}"],
                ["--mode", "explore", "--sweep-goals", str(sweep_goals), "--timeout-s", str(timeout_s)],
                timeout_s * 3 + 120)


def follow(tmp: Path, world: str = "corridors", color: str = "yellow", duration_s: float = 50.0,
           rate: float = 1.0, nav_max_speed_mps: float = 0.35, camera_rate_hz: float = 10.0) -> dict:
    """track `color` with the persons held until the agent has taken the command, then driven by
    sim/person_driver_node.py (the world's motions from their start); the probe's record of
    visibility and true distance for `duration_s` of sim time."""
    def start_persons(clients: RosMaster) -> None:
        clients.start_python("person_driver", REPO / "sim" / "person_driver_node.py", f"_world:={world}")

    return _run(tmp, world, [f"rate:={rate}", "tracker:=true", f"camera_rate_hz:={camera_rate_hz}",
                             "person_driver:=external", f"nav_max_speed_mps:={nav_max_speed_mps}"],
                ["--mode", "follow", "--color", color, "--duration-s", str(duration_s)],
                duration_s * 6 + 180, before_probe=start_persons)
