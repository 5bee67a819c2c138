"""The UAV's mission parts in the simulator, for tests/integration/test_uav_mission_parts.py and
`./sar bench uav` (tests only: ground truth is read here, to evaluate).

`sar launch` of tests/support/profiles/uav_mission_parts.py (simulator with the UAV's flight
controller behind MAVLink and realistic mocap through the Qualisys bridge and splitter, the
offboard node, the uav profile's costmap, planner and uav_agent, a stand-in for the Rover's
tracker), then tests/support/uav_mission_driver.py runs the steps and records ground truth. The
figures: search coverage of the arena outside the no-fly zones by the camera footprint (from
the true pose and attitude), no-fly entries, delivery distance, the safety floor, landing error.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from py_nodes.uav_nav.search import CoverageGrid
from sim.world import load_world
from tests.support import netns as ns
from tests.support.launch import LaunchProc
from tests.support.procs import REPO, RosMaster, free_port, stop_process
from tests.support.uav_pilot import free_udp_port

SUPPORT = REPO / "tests" / "support"
PROFILE = SUPPORT / "profiles" / "uav_mission_parts.py"
PLANNER_BIN = REPO / "catkin_ws" / "devel" / "lib" / "sar" / "planner"
HFOV, VFOV = math.radians(62.2), math.radians(48.8)   # the simulated UAV camera (docs/sim.md)


def run_mission(tmp: Path, steps: str, world: str = "visionen", rate: float = 0.0,
                wall_timeout_s: float = 600.0, planner_standin: bool | None = None,
                tap: bool = False, light: bool = False, netns: str | None = None) -> dict:
    """Launches, runs the driver's steps, returns its JSON plus `wall_s`, `launch_wall_s`,
    `planner` ("cpp" or "standin") and, with `tap`, the setpoint-to-MAVLink relay's figures
    (tests/support/mavlink_tap.py). `light`: no UAV tracker, the UAV camera at 1 Hz and the Rover's
    LIDAR at 1 Hz (nothing checked here uses them). `netns`: everything, the driver too, runs in
    that network namespace (tests/support/netns.py). Raises if the launch leaves processes running."""
    tmp = Path(tmp)
    standin = (not PLANNER_BIN.exists()) if planner_standin is None else planner_standin
    fc_port, companion_port = free_udp_port(), free_udp_port()
    extra = [f"fcu_url:=udp://:{companion_port}@127.0.0.1:{fc_port}"]
    if tap:   # FC -> companion_port (the relay) -> offboard node on ob_port; offboard -> relay_in -> FC
        relay_in, ob_port = free_udp_port(), free_udp_port()
        extra = [f"fcu_url:=udp://:{ob_port}@127.0.0.1:{relay_in}"]
    lp = LaunchProc(tmp, str(PROFILE), f"world:={world}", f"rate:={rate}", f"qtm_port:={free_port()}",
                    f"fc_port:={fc_port}", f"offboard_port:={companion_port}",
                    f"gcs_local_port:={free_udp_port()}", f"gcs_port:={free_udp_port()}",
                    f"planner_standin:={str(standin).lower()}", *extra,
                    *(["tracker:=false", "uav_camera_rate_hz:=1.0", "lidar_rate_hz:=1.0"] if light else []),
                    prefix=ns.prefix(netns) if netns else None, env=ns.env() if netns else None)
    pre = ns.prefix(netns) if netns else None
    clients = RosMaster(tmp / "clients")
    out_json, tap_json = tmp / "driver.json", tmp / "tap.json"
    tap_proc = None
    try:
        wall0 = time.monotonic()
        clients.uri = lp.wait_output(r"master up at (\S+) ", 60).group(1)
        if tap:
            tap_proc = clients.start_python("tap", SUPPORT / "mavlink_tap.py", str(tap_json),
                                            "--fc-port", fc_port, "--listen-fc", companion_port,
                                            "--listen-offboard", relay_in, "--offboard-port", ob_port,
                                            prefix=pre)
        lp.wait_output(r"/uav1/uav_agent ready", 240)
        lp.wait_output(r"/uav1/uav_offboard ready", 240)
        launch_wall = time.monotonic() - wall0
        wall1 = time.monotonic()
        proc = clients.start_python("driver", SUPPORT / "uav_mission_driver.py", str(out_json),
                                    "--steps", steps, "--wall-timeout", str(wall_timeout_s), prefix=pre)
        proc.wait(timeout=wall_timeout_s + 60)
        wall = time.monotonic() - wall1
        print(clients.procs.log("driver")[-3000:])
        if tap_proc is not None:
            stop_process(tap_proc, sigint_s=10.0)
        lp.interrupt()
        lp.wait(60)
    finally:
        clients.procs.stop_all()
        left = lp.close()
    assert left == [], f"processes left running: {left}"
    if not out_json.exists():
        raise RuntimeError(f"the driver wrote nothing: {clients.procs.log('driver')[-2000:]}")
    r = json.loads(out_json.read_text())
    r.update(wall_s=wall, launch_wall_s=launch_wall, planner="standin" if standin else "cpp",
             agent_log=_tail(lp, "/uav1/uav_agent"), offboard_log=_tail(lp, "/uav1/uav_offboard"),
             tap=json.loads(tap_json.read_text()) if tap and tap_json.exists() else None)
    return r


def _tail(lp: LaunchProc, fqn: str, n: int = 4000) -> str:
    try:
        return lp.node_log(fqn)[-n:]
    except FileNotFoundError:
        return ""


def step(r: dict, name: str, k: int = 0) -> dict:
    return [s for s in r["steps"] if s["name"] == name][k]


def samples(r: dict, t0: float, t1: float) -> np.ndarray:
    u = np.asarray(r["uav"], float)
    return u[(u[:, 0] >= t0) & (u[:, 0] <= t1)]


def inside_polygon(x: float, y: float, poly) -> bool:
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def zone_entries(r: dict, world: str, t0: float = -math.inf, t1: float = math.inf) -> int:
    """Ground-truth samples whose centre lies in a no-fly polygon of the world."""
    zones = [z.polygon for z in load_world(world).no_fly_zones]
    return sum(1 for s in samples(r, t0, t1) if any(inside_polygon(s[1], s[2], z) for z in zones))


def coverage_curve(r: dict, world: str, t0: float, t1: float, resolution_m: float = 0.1):
    """[(t - t0, fraction)] of the arena outside the world's no-fly polygons seen by the camera
    footprint of the true pose (every ground-truth sample from t0 to t1, above 1 m)."""
    w = load_world(world)
    zones = [z.polygon for z in w.no_fly_zones]
    cov = CoverageGrid((0.0, 0.0, *w.arena.size), resolution_m,
                       lambda x, y: not any(inside_polygon(x, y, z) for z in zones))
    curve = []
    for s in samples(r, t0, t1):
        if s[3] > 1.0:
            cov.add_view(s[1], s[2], s[3] - 0.05, s[6], HFOV, VFOV, s[4], s[5])   # camera 5 cm below
        curve.append((s[0] - t0, cov.fraction))
    return curve


def _track(r: dict, key: str, color: str | None = None) -> np.ndarray:
    """A recorded track as an array [t, x, y], cached in the result."""
    cache = r.setdefault("_arrays", {})
    name = f"{key}:{color}"
    if name not in cache:
        cache[name] = np.asarray(r[key][color] if color else r[key], float)[:, :3]
    return cache[name]


def person_at(r: dict, color: str, t: float) -> tuple[float, float]:
    """The person's true position at t (linear between ground-truth samples)."""
    p = _track(r, "persons", color)
    return float(np.interp(t, p[:, 0], p[:, 1])), float(np.interp(t, p[:, 0], p[:, 2]))


def uav_at(r: dict, t: float) -> np.ndarray:
    u = np.asarray(r["uav"], float)
    i = min(max(int(np.searchsorted(u[:, 0], t)), 0), len(u) - 1)
    return u[i]


def floor_violations(r: dict, t0: float, t1: float, floor_m: float = 0.7, radius_m: float = 0.5) -> list:
    """Samples below the floor within the radius of a person (every colour)."""
    bad = []
    u = samples(r, t0, t1)
    for color in r["persons"]:
        p = _track(r, "persons", color)
        px, py = np.interp(u[:, 0], p[:, 0], p[:, 1]), np.interp(u[:, 0], p[:, 0], p[:, 2])
        near = (np.hypot(u[:, 1] - px, u[:, 2] - py) <= radius_m) & (u[:, 3] < floor_m)
        bad += [(float(s[0]), color, float(s[3])) for s in u[near]]
    return bad


def signal_bottom_error(r: dict, color: str, below_m: float, k: int = 0) -> tuple[float, float]:
    """(worst horizontal distance UAV - person, time spent) while the UAV was below `below_m` in
    the k-th deliver step: the signal's bottom."""
    st = step(r, "deliver", k)
    low = [u for u in samples(r, st["t_signal"], st["t1"]) if u[3] <= below_m]
    if not low:
        return math.inf, 0.0
    worst = max(math.hypot(u[1] - p[0], u[2] - p[1]) for u in low for p in [person_at(r, color, u[0])])
    return worst, low[-1][0] - low[0][0]


def delivery_error(r: dict, color: str, k: int = 0) -> float:
    """Horizontal distance UAV - person (ground truth) when the deliver signal began."""
    st = step(r, "deliver", k)
    u = uav_at(r, st["t_signal"])
    px, py = person_at(r, color, u[0])
    return math.hypot(u[1] - px, u[2] - py)


def rover_at(r: dict, t: float) -> tuple[float, float]:
    p = _track(r, "rover")
    return float(np.interp(t, p[:, 0], p[:, 1])), float(np.interp(t, p[:, 0], p[:, 2]))
