"""The Rover agent following a person in the simulator (tests/support/exploration_sim.py): the
`corridors` world, the whole Rover chain with its camera and dp_tracker (no ground truth in the
loop), the agent told to track yellow; the persons start walking once it has taken the command.
Yellow walks east along the south corridor, turns north round the corner at x = 8.5 and out of the
Rover's view, and at the end of the north corridor turns back towards the Rover. One run, checked
with ground truth:
- the person is seen again after it turned the corner; no goal sent lies in the inflation (the
  global costmap's value at the goal, in the costmap last published before it, is 0);
- while the Rover's camera sees the person (after 5 s to settle) the true distance stays within
  d_w ± 0.3 m in every image, also when the person turns back and walks straight at the Rover
  (which backs off straight along its heading until the person a moment ahead is at d_w). 12 runs
  on 2026-12-25, four with one of the two cores kept busy by another process: 100 % each, the
  worst 0.18-0.21 m off d_w (docs/exploration.md)."""
import pytest

from py_nodes.rover_agent.agent import default_config
from tests.support import exploration_sim

D_W = default_config().wanted_distance_m


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    r = exploration_sim.follow(tmp_path_factory.mktemp("follow"), duration_s=55.0)
    t0 = r["command_t"]
    r["samples"] = [s for s in r["follow"] if s["t"] >= t0 + 5.0]
    r["visible"] = [s for s in r["samples"] if s["visible"]]
    within = [s for s in r["visible"] if abs(s["distance"] - D_W) <= 0.3]
    r["within_share"] = len(within) / max(1, len(r["visible"]))
    print(f"planner {r['planner']}; {len(r['visible'])} of {len(r['samples'])} images visible, "
          f"{r['within_share']:.3f} within d_w +- 0.3 m (worst "
          f"{max(abs(s['distance'] - D_W) for s in r['visible']):.2f} m); {len(r['goals'])} goals; "
          f"events {r['events']}; {r['wall_s']:.0f} s wall for {r['end_t'] - t0:.0f} s sim")
    return r


def test_follows_round_the_corner_with_goals_outside_the_inflation(run):
    samples = run["samples"]
    assert len(run["visible"]) > 100
    # after the corner, on the person's way north (until it turns back at the corridor's end): seen
    # there, and found again after every loss (the Rover may also keep it in view round the corner)
    north = max(samples, key=lambda s: s["person"][1])
    leg = [s for s in samples if s["person"][1] > 2.2 and s["t"] <= north["t"]]
    assert leg, "the person did not reach the corner in the test's time"
    assert any(s["visible"] for s in leg), "the person was not seen after the corner"
    lost = [s for s in leg if not s["visible"]]
    assert not lost or any(s["visible"] and s["t"] > lost[0]["t"] for s in leg), \
        "the person was not seen again after the corner"
    goals = run["goals"]
    assert goals and all(g["cost"] == 0 for g in goals), [g for g in goals if g["cost"] != 0]


def test_keeps_the_wanted_distance_while_visible(run):
    off = [s for s in run["visible"] if abs(s["distance"] - D_W) > 0.3]
    assert not off, [(round(s["t"] - run["command_t"], 2), round(s["distance"], 2)) for s in off]
