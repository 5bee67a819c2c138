"""The Rover's navigation in the simulator with the real localisation chain and the project's
planner (tests/support/profiles/navigation_sim.py, `planner:=real`: realistic mocap → state
estimator, mapper and costmaps from an empty map, cpp_nodes/planning's planner with unknown space
allowed, the navigator and the mode mux; no ground truth in the loop; no periodic replanning, so
only a blocked path replans). The world (written to the test's folder): the Rover starts at the
east end wedged in a slot, its front 1 cm from box C and its front half 1 cm from a box on each
side (it cannot turn in place); looking back west it maps the arena except the shadow of box O, in
which box B hides. Goals by the move_base action (tests/support/nav_probe.py, which also records
ground truth):
1. (1, 4), behind the Rover past O and B, any heading: the wedged Rover gets out (depending on
   how the hull slides against the boxes while it tries to turn, by itself or stuck, detected and
   backed up by the back_up recovery; the counts are printed); the first plan runs through B
   (unknown space), and the Rover replans round it once the map shows it;
2. (2, 1.5) with heading -π/2;
3. (2, 2.1), 0.6 m behind the Rover: driven in reverse.
Checks: every goal succeeds and is reached within 0.1 m (ground truth); the cross-track error to
the plan in force stays ≤ 0.15 m (on goal 1 once the Rover is 0.5 m out of the wedge: getting out
is not path following); the final heading within 0.15 rad; the blocked path was replanned and B
never touched; goal 3 is driven backwards; only the mode mux publishes /rover1/motor_cmd; the local
costmap's ~clear answers."""
import json
import math

import numpy as np
import yaml

from tests.support.launch import LaunchProc
from tests.support.nav_eval import cross_track_errors, goal_error, min_clearance, path_crosses_box
from tests.support.procs import REPO, RosMaster, free_port

PROFILE = REPO / "tests" / "support" / "profiles" / "navigation_sim.py"
BOX_C = ((9.36, 4.0), (0.3, 1.0))   # 1 cm before the Rover's front (hull 0.40 x 0.30, centre at 9.0)
SIDES = [((9.08, 4.31), (0.26, 0.3)), ((9.08, 3.69), (0.26, 0.3))]  # 1 cm beside its front half
BOX_O = ((7.5, 4.0), (0.2, 0.8))    # B lies in its shadow seen from the start
BOX_B = ((4.0, 4.0), (0.6, 2.4))    # across the way west: any path round O runs into it
WORLD = {
    "name": "navigation_test", "seed": 3, "arena": {"size": [10.0, 8.0], "wall_height": 1.0},
    "obstacles": [{"type": "box", "center": list(c), "size": [*size, 0.5], "yaw": 0.0}
                  for c, size in [BOX_C, *SIDES, BOX_O, BOX_B]],
    "agents": {"rover1": {"start": [9.0, 4.0, 0.0]}},
}
GOALS = [(1.0, 4.0, None), (2.0, 1.5, -math.pi / 2), (2.0, 2.1, None)]
START = (9.0, 4.0)


def test_navigation_follows_replans_recovers_and_reverses(tmp_path):
    world = tmp_path / "world.yaml"
    world.write_text(yaml.safe_dump(WORLD))
    # no periodic replanning: only the blocked path can make it replan round B
    lp = LaunchProc(tmp_path, str(PROFILE), f"world:={world}", "rate:=2", "uav:=false", "replan_period_s:=0",
                    "planner:=real", f"qtm_port:={free_port()}")
    clients = RosMaster(tmp_path / "clients")
    goals = ";".join(f"{x},{y}" + ("" if yaw is None else f",{yaw}") for x, y, yaw in GOALS)
    try:
        clients.uri = lp.wait_output(r"master up at (\S+) ", 60).group(1)
        lp.wait_output(r"/rover1/rover_navigator ready", 240)
        probe = clients.start_python("probe", REPO / "tests" / "support" / "nav_probe.py", "--goals", goals,
                                     "--out", str(tmp_path / "probe.json"), "--timeout-s", "150")
        assert probe.wait(timeout=600) == 0, clients.procs.log("probe")
        publishers = dict(clients.master().getSystemState()[0])
        nav_log = lp.node_log("/rover1/rover_navigator")
    finally:
        clients.procs.stop_all()
        left = lp.close()
    assert left == [], f"processes left running: {left}"
    assert publishers["/rover1/motor_cmd"] == ["/rover1/mode_mux"]
    rec = json.loads((tmp_path / "probe.json").read_text())
    for i, g in enumerate(rec["goals"]):
        xte = cross_track_errors(rec, i, away_from=START if i == 0 else None, away_m=0.5)
        err, yaw_err = goal_error(rec, i)
        status = [s for s in rec["status"] if s[0] <= g["t1"]][-1]  # its last, before the next goal's
        print(f"goal {g['goal']}: {g['state']} in {g['t1'] - g['t0']:.1f} s sim; "
              f"cross-track max {xte.max():.3f} m, p95 {np.percentile(xte, 95):.3f} m; goal error {err:.3f} m"
              + ("" if yaw_err is None else f", heading error {yaw_err:.3f} rad")
              + f"; replans {status[2]}, recoveries {status[3]}")
        assert g["state"] == "SUCCEEDED", g["text"]
        assert err <= 0.1
        assert len(xte) > 10 and xte.max() <= 0.15
        if yaw_err is not None:
            assert yaw_err <= 0.15
    # B: the first plan (an empty map) ran through it; the Rover replanned round it and never touched it
    plans1 = [p for t, p in rec["plans"] if rec["goals"][0]["t0"] <= t <= rec["goals"][0]["t1"]]
    # the first plan ran where B's inscribed cells (0.15 m round it, one 10 cm cell of the global
    # costmap more) block once B is mapped; the last one keeps out of them
    assert path_crosses_box(plans1[0], *BOX_B, margin_m=0.25)
    assert not path_crosses_box(plans1[-1], *BOX_B, margin_m=0.1)
    assert "path blocked" in nav_log
    assert min_clearance(rec, *BOX_B) > 0.16  # the hull's half-width 0.15 m
    # goal 3 behind the Rover: driven backwards, heading kept (about -pi/2)
    g3 = rec["goals"][2]
    yaws = [yaw for t, _, _, yaw in rec["truth"] if g3["t0"] <= t <= g3["t1"]]
    assert max(abs(math.atan2(math.sin(y + math.pi / 2), math.cos(y + math.pi / 2))) for y in yaws) < 0.5
    assert "reversing" in nav_log
    assert rec["clear_ok"] is True  # the local costmap's ~clear, used by the clear recovery
