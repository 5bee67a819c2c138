"""The planner node on a master: the corridors world rasterised as its map (tests/support/
world_raster.py) with a walled-in pocket added, served by map_loader, inflated by the global
costmap node, planned on by `planner` in /rover1 through ~make_plan: a plan from the robot's TF
pose (empty start frame), a goal on a wall moved out of it, a goal in unknown space beyond the
tolerance and one in the pocket refused with their reasons, the A* algorithm by request, a timeout,
and every path point keeping the inscribed radius from the lethal cells' centres of the published
costmap; the latest plan on ~plan."""
from __future__ import annotations

import json
import math
import subprocess

import numpy as np

from sim.world import load_world
from tests.support.procs import REPO, VENV_PYTHON, capture, wait_for
from tests.support.world_raster import write_map_server

INSCRIBED = 0.15  # cpp_nodes/planning/config/planner.yaml and the costmap's
POCKET = (2.0, 6.5)  # centre of a 1.2 m square walled in on the map (free inside)
ROBOT = (1.0, 1.5, 0.0)  # the corridors world's Rover start, as TF map -> rover1/base_link


def add_pocket(grid, origin, res):
    cx, cy = POCKET
    for s in np.arange(-0.6, 0.6 + 1e-9, res / 2):
        for x, y in ((cx + s, cy - 0.6), (cx + s, cy + 0.6), (cx - 0.6, cy + s), (cx + 0.6, cy + s)):
            grid[int((y - origin[1]) // res), int((x - origin[0]) // res)] = 100


def lethal_centres(costmap) -> np.ndarray:
    info = costmap.info
    grid = np.array(costmap.data, np.int8).reshape(info.height, info.width)
    ys, xs = np.nonzero(grid == 100)
    return np.stack([info.origin.position.x + (xs + 0.5) * info.resolution,
                     info.origin.position.y + (ys + 0.5) * info.resolution], axis=1)


def clearance(lethal: np.ndarray, path: list) -> float:
    """Least distance from the path, sampled every 1 cm, to a lethal cell's centre."""
    pts = []
    for (x0, y0, _), (x1, y1, _) in zip(path, path[1:], strict=False):
        n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / 0.01))
        s = np.linspace(0, 1, n + 1)[:, None]
        pts.append(np.hstack([x0 + s * (x1 - x0), y0 + s * (y1 - y0)]))
    pts = np.vstack(pts)
    d = np.sqrt(((pts[:, None, :] - lethal[None, :, :]) ** 2).sum(axis=2))
    return float(d.min())


def value_at(costmap, x: float, y: float) -> int:
    info = costmap.info
    i = int((x - info.origin.position.x) // info.resolution)
    j = int((y - info.origin.position.y) // info.resolution)
    return costmap.data[j * info.width + i]


def test_planner_node_on_the_corridors_map(ros_master, tmp_path):
    world = load_world("corridors")
    yml = write_map_server(world, tmp_path / "map", edit=add_pocket)
    ros_master.start_cpp("map_loader", "map_loader", "__ns:=/rover1", f"_map_yaml:={yml}")
    ros_master.start_cpp("global_costmap", "costmap", "__ns:=/rover1", "__name:=global_costmap",
                         "_kind:=global", "_resolution_m:=0.1", "_mark_scan:=false")
    planner = ros_master.start_cpp("planner", "planner", "__ns:=/rover1", "__name:=planner", "_seed:=3")
    wait_for(lambda: ros_master.service_up("/rover1/planner/make_plan") or planner.poll() is not None, 30,
             "/rover1/planner/make_plan")
    assert planner.poll() is None, ros_master.procs.log("planner")
    costmap = capture(ros_master, "/rover1/global_costmap/costmap", "nav_msgs/OccupancyGrid", timeout_s=30)[0]
    lethal = lethal_centres(costmap)
    requests = [
        {"goal": {"x": 8.5, "y": 6.5, "yaw": 1.57}},                      # 0 from TF, round the walls
        {"start": {"x": 1.0, "y": 1.5}, "goal": {"x": 4.0, "y": 3.05}},   # 1 on the interior wall
        {"start": {"x": 1.0, "y": 1.5}, "goal": {"x": -0.4, "y": 4.0}},   # 2 unknown, beyond 0.5 m
        {"start": {"x": 1.0, "y": 1.5}, "goal": {"x": POCKET[0], "y": POCKET[1]}},  # 3 walled in
        {"start": {"x": 1.0, "y": 1.5}, "goal": {"x": 8.5, "y": 6.5}, "planner": "astar"},  # 4
        {"start": {"x": 1.0, "y": 1.5}, "goal": {"x": 8.5, "y": 6.5}, "time_budget_s": 1e-6},  # 5
    ]
    req_file, out_file = tmp_path / "requests.json", tmp_path / "responses.json"
    req_file.write_text(json.dumps(requests))
    subprocess.run([str(VENV_PYTHON), str(REPO / "tests" / "support" / "planner_client.py"),
                    "/rover1/planner/make_plan", str(req_file), str(out_file), *map(str, ROBOT),
                    "rover1/base_link"], env=ros_master.env(), check=True, timeout=60)
    res = json.loads(out_file.read_text())

    planned = res[0]
    assert planned["success"], planned["message"]
    assert planned["frame"] == "map"
    assert planned["path"][0][:2] == [ROBOT[0], ROBOT[1]]  # the start from TF
    assert math.dist(planned["path"][-1][:2], (8.5, 6.5)) < 1e-6
    assert abs(planned["path"][-1][2] - 1.57) < 1e-3  # the goal's heading
    assert clearance(lethal, planned["path"]) >= INSCRIBED - 1e-6
    assert planned["length_m"] > math.dist(ROBOT[:2], (8.5, 6.5))  # round the interior walls

    moved = res[1]
    assert moved["success"], moved["message"]
    assert "goal moved" in moved["message"]
    assert math.dist(moved["adjusted_goal"], (4.0, 3.05)) <= 0.5 + 1e-6
    assert 0 <= value_at(costmap, *moved["adjusted_goal"]) < 99
    assert math.dist(moved["path"][-1][:2], moved["adjusted_goal"]) < 1e-6
    assert clearance(lethal, moved["path"]) >= INSCRIBED - 1e-6

    assert not res[2]["success"] and res[2]["message"].startswith("goal in obstacle"), res[2]["message"]
    assert "unknown" in res[2]["message"]
    assert res[2]["path"] == []
    assert not res[3]["success"] and res[3]["message"].startswith("goal unreachable"), res[3]["message"]

    astar = res[4]
    assert astar["success"], astar["message"]
    assert clearance(lethal, astar["path"]) >= INSCRIBED - 1e-6
    assert not res[5]["success"] and res[5]["message"].startswith("timeout"), res[5]["message"]

    # ~plan holds the latest successful plan (the A* one).
    latest = capture(ros_master, "/rover1/planner/plan", "nav_msgs/Path", timeout_s=20)[0]
    assert len(latest.poses) == len(astar["path"])
    assert math.isclose(latest.poses[-1].pose.position.x, astar["path"][-1][0])
