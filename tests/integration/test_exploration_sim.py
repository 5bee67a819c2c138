"""Exploration in the simulator from an empty map (tests/support/exploration_sim.py): the
`corridors` world (two interior walls, an L-shaped corridor), the whole Rover chain with realistic
mocap (no ground truth in the loop), the agent told map_area. Checks, with ground truth from the
world file (tests/support/exploration_world.py): the first goals turn the Rover in place where it
stands (no fixed first goal); the explorer reports completion (latched event, the agent's
"exploration_complete"); /rover1/map then knows >= 95 % of the world's reachable free space as
free; the sweep follows; no goal lies in the inflation (the global costmap's value at each goal, in
the costmap last published before it, is 0)."""
import math

from sim.world import load_world
from tests.support import exploration_sim


def test_explores_corridors_then_sweeps(tmp_path):
    world = "corridors"
    r = exploration_sim.explore(tmp_path, world, rate=2.0, sweep_goals=2, timeout_s=400.0)
    goals = r["goals"]
    t0 = r["command_t"]
    final = r["fractions"][-1][1]
    at_complete = [f for t, f in r["fractions"] if t <= r["complete_t"]] if r["complete_t"] else []
    print(f"planner {r['planner']}; complete after {r['complete_t'] - t0:.0f} s sim, explored "
          f"{at_complete[-1] if at_complete else float('nan'):.3f} then, {final:.3f} at the end; "
          f"{len(goals)} goals; {r['wall_s']:.0f} s wall; status {r['status'][-1]}")
    assert not r.get("timed_out")
    sx, sy, _ = load_world(world).agents["rover1"].start
    first = goals[0]
    assert math.hypot(first["x"] - sx, first["y"] - sy) < 0.15     # a turn in place, not a fixed goal
    assert r["complete_t"] is not None
    assert any(e[1] == "exploration_complete" for e in r["events"])
    assert final >= 0.95
    sweep = [g for g in goals if g["t"] > r["complete_t"]]
    assert len(sweep) >= 2 and r["status"][-1][1] == "sweep"
    assert all(g["cost"] == 0 for g in goals), [g for g in goals if g["cost"] != 0]
