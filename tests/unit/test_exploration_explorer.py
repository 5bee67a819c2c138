"""The explorer's state machine (py_nodes/exploration/explorer.py) on the shipped worlds without the
simulator: a synthetic LIDAR on the world's walls and boxes, the costmap's inflation, goals
executed by moving the Rover to them (tests/support/exploration_world.py)."""
import math

import numpy as np
import pytest

from py_nodes.exploration.explorer import FRONTIERS, IDLE, SCANNING, SWEEP, Explorer, default_config
from py_nodes.exploration.grid import Grid
from sim.world import load_world
from tests.support.exploration_world import costmap_of, synthetic_exploration


@pytest.mark.parametrize("world", ["visionen", "corridors", "cluttered", "empty"])
def test_explores_each_world_then_sweeps(world):
    w = load_world(world)
    r = synthetic_exploration(w, Explorer(default_config()), lidar_range_m=4.0)
    ex = r["explorer"]
    goals = [g for g, _ in r["goals"]]
    print(f"{world}: {len(goals)} goals, truth fraction {r['truth_fraction']:.3f}, "
          f"estimate {ex.status.explored_fraction:.3f}, complete after goal {r['completed_at_goal']}")
    # it starts by turning in place where it stands: no fixed first goal
    sx, sy, syaw = w.agents["rover1"].start
    scans = [g for g in goals if g.purpose == "scan"]
    assert goals[0].purpose == "scan" and len(scans) == 3
    for k, g in enumerate(scans, start=1):
        assert (g.x, g.y) == pytest.approx((sx, sy))
        assert math.remainder(g.yaw - syaw - k * 2.0944, 2 * math.pi) == pytest.approx(0.0, abs=1e-6)
    assert ex.complete and ex.status.exploration_complete
    assert r["truth_fraction"] >= 0.95
    assert r["fractions"][0] < 0.95 <= r["fractions"][r["completed_at_goal"] - 1]   # rises to it
    assert ex.status.explored_fraction >= 0.95
    # never a goal into the inflation
    assert all(cost == 0 for _, cost in r["goals"]), [(g, c) for g, c in r["goals"] if c != 0]
    # after completion only sweep goals, and the sweep sees more of the free space
    after = goals[r["completed_at_goal"]:]
    assert after and all(g.purpose == "sweep" for g in after)
    assert ex.status.phase == SWEEP and ex.status.swept_fraction > 0.0


def test_failed_goals_are_blacklisted_and_exploration_goes_on():
    """Every frontier goal east of x = 8 fails: those frontiers are blacklisted, the rest of the
    map is still explored and the explorer completes."""
    def outcome(g):
        return "aborted" if g.purpose == "frontier" and g.x > 8.0 else "succeeded"

    ex = Explorer(default_config())
    r = synthetic_exploration(load_world("cluttered"), ex, outcome=outcome, sweep_goals=1)
    failed = [g for g, _ in r["goals"] if g.purpose == "frontier" and g.x > 8.0]
    assert failed and ex.status.goals_failed >= len(failed)
    assert ex.complete
    # no frontier goal was sent twice to the same place without the map around it changing:
    # at most a few attempts per place
    places = [(round(g.x), round(g.y)) for g in failed]
    assert max(places.count(p) for p in places) <= 3


def corridor(length_cells=60, free_to=30) -> Grid:
    data = np.full((15, length_cells), -1, dtype=np.int16)
    data[0, :] = data[14, :] = 100
    data[1:14, :free_to] = 0
    data[1:14, 0] = 100
    return costmap_of(Grid(data, 0.1, 0.0, 0.0))


def test_scan_then_frontier_then_progress_timeout_blacklists():
    cfg = default_config(progress_timeout_s=10.0, complete_confirm_s=2.0, blacklist_retry_rounds=0)
    ex = Explorer(cfg)
    ex.on_pose((1.0, 0.75, 0.0))
    cm = corridor()
    ex.on_costmap(cm, 0.0)
    assert ex.status.phase == IDLE and ex.step(0.0) is None       # nothing before ~start
    assert ex.start(0.0).endswith(SCANNING)
    for k in range(3):                                             # three 120° turns in place
        cmd = ex.step(1.0 + k)
        assert cmd.kind == "send" and cmd.goal.purpose == "scan"
        ex.goal_done(1.5 + k, "succeeded")
    cmd = ex.step(5.0)
    assert ex.status.phase == FRONTIERS and cmd.goal.purpose == "frontier"
    assert cmd.goal.x > 2.0 and cm.value_at(cmd.goal.x, cmd.goal.y) == 0
    # the Rover does not get closer: after progress_timeout_s the goal is cancelled, blacklisted
    for t in range(6, 16):
        ex.on_costmap(cm, float(t))
        assert ex.step(float(t)) is None
    cmd = ex.step(17.0)
    assert cmd.kind == "cancel" and len(ex.blacklist) == 1
    assert "no progress" in ex.status.detail
    # nothing else to explore: complete after complete_confirm_s and a fresh costmap
    assert ex.step(18.0) is None and not ex.complete
    ex.on_costmap(cm, 20.5)
    ex.step(20.5)
    assert ex.complete and ex.status.phase == SWEEP
    # the map beyond changes: the entry expires, the frontier is back
    ex.on_costmap(corridor(free_to=45), 21.0)
    assert len(ex.blacklist) == 0 and ex.status.frontiers_left >= 1


def test_blacklisted_frontiers_are_retried_before_completion():
    ex = Explorer(default_config(scan_turns=0.0, complete_confirm_s=0.0, blacklist_retry_rounds=1))
    ex.on_pose((1.0, 0.75, 0.0))
    cm = corridor()
    ex.on_costmap(cm, 0.0)
    ex.start(0.0)
    first = ex.step(0.0).goal
    ex.goal_done(1.0, "aborted")
    assert len(ex.blacklist) == 1
    ex.on_costmap(cm, 2.0)
    assert ex.step(2.0) is None                       # no candidate: waits for a fresh costmap
    ex.on_costmap(cm, 3.0)
    assert ex.step(3.0) is None and not ex.complete and len(ex.blacklist) == 0   # one more chance
    ex.on_costmap(cm, 4.0)
    again = ex.step(4.0).goal
    assert (again.x, again.y) == (first.x, first.y)
    ex.goal_done(5.0, "aborted")
    for t in (6.0, 7.0):
        ex.on_costmap(cm, t)
        ex.step(t)
    assert ex.complete                                # no second retry


def test_stop_cancels_and_start_resumes():
    ex = Explorer(default_config(scan_turns=0.0))
    ex.on_pose((1.0, 0.75, 0.0))
    ex.on_costmap(corridor(), 0.0)
    ex.start(0.0)
    cmd = ex.step(0.0)                              # scan_turns 0: no scan goal, straight to frontiers
    assert cmd.kind == "send" and cmd.goal.purpose == "frontier"
    assert ex.stop().kind == "cancel" and ex.status.phase == IDLE
    assert ex.step(1.0) is None
    assert "frontiers" in ex.start(2.0)
    assert ex.step(2.0).goal.purpose == "frontier"


def test_start_after_completion_goes_to_the_sweep():
    ex = Explorer(default_config(complete_confirm_s=0.0, scan_turns=0.0))
    data = np.zeros((30, 40), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    cm = costmap_of(Grid(data, 0.1, 0.0, 0.0))
    ex.on_pose((2.0, 1.5, 0.0))
    ex.on_costmap(cm, 0.0)
    ex.start(0.0)
    ex.step(0.0)
    ex.on_costmap(cm, 1.0)
    ex.step(1.0)
    assert ex.complete and ex.status.explored_fraction == 1.0 and ex.status.frontiers_left == 0
    cmd = ex.step(2.0)
    assert cmd.goal.purpose == "sweep" and cm.value_at(cmd.goal.x, cmd.goal.y) == 0
    ex.stop()
    assert ex.start(3.0).endswith(SWEEP)
