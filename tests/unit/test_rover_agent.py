"""The Rover agent's state machine (py_nodes/rover_agent/agent.py) with fake ports: commands,
events, the explorer's start/stop, follow goals and their cells."""
import math

import numpy as np
import pytest

from py_nodes.exploration.grid import Grid
from py_nodes.rover_agent.agent import (
    DRIVE_TO_DP,
    FAILED,
    IDLE,
    MAP_AREA,
    TRACK,
    Estimate,
    RoverAgent,
    default_config,
)
from tests.support.exploration_world import costmap_of


class FakePorts:
    def __init__(self, explorer_ok=True):
        self.calls = []
        self.goals = []
        self.explorer_ok = explorer_ok

    def explorer_start(self):
        self.calls.append("explorer_start")
        return self.explorer_ok

    def explorer_stop(self):
        self.calls.append("explorer_stop")
        return True

    def send_goal(self, x, y, yaw, purpose):
        self.goals.append((x, y, yaw, purpose))

    def cancel_goal(self):
        self.calls.append("cancel")


def room() -> Grid:
    data = np.zeros((60, 80), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return costmap_of(Grid(data, 0.1, 0.0, 0.0))


def person(color="blue", x=5.0, y=3.0, visible=True, lost=False, t=0.0, agent="rover1", vx=0.0):
    return Estimate(color, agent, x, y, vx, 0.0, visible, lost, t)


@pytest.fixture
def agent():
    ports = FakePorts()
    a = RoverAgent(default_config(lead_s=0.0), ports)
    a.on_pose((2.0, 3.0, 0.0))
    a.on_costmap(room())
    return a, ports


def test_map_area_starts_the_explorer_and_reports_completion(agent):
    a, ports = agent
    assert a.on_command(MAP_AREA, "", None, 0.0) == ""
    assert ports.calls == ["explorer_start"] and a.state == MAP_AREA and a.busy
    a.on_own_estimates([person(visible=True, t=1.0)], 1.0)
    a.on_own_estimates([person(visible=True, t=1.1)], 1.1)
    a.on_exploration_complete()
    assert a.take_events() == ["person_found blue", "exploration_complete"]   # found once, not per image
    assert not a.busy and a.task_succeeded and a.state == MAP_AREA
    # any other command stops the explorer
    a.on_command(IDLE, "", None, 2.0)
    assert ports.calls[-1] == "explorer_stop" and a.state == IDLE and not a.busy


def test_map_area_fails_if_the_explorer_does_not_start():
    ports = FakePorts(explorer_ok=False)
    a = RoverAgent(default_config(), ports)
    a.on_command(MAP_AREA, "", None, 0.0)
    assert a.state == FAILED and not a.busy and not a.task_succeeded


def test_refused_commands(agent):
    a, _ = agent
    assert "unknown command" in a.on_command("dance", "", None, 0.0)
    assert "target_color" in a.on_command(TRACK, "", None, 0.0)
    assert a.state == IDLE


def test_person_found_again_after_lost(agent):
    a, _ = agent
    a.on_command(MAP_AREA, "", None, 0.0)
    a.on_own_estimates([person(t=1.0)], 1.0)
    a.on_own_estimates([person(lost=True, visible=False, t=20.0)], 20.0)
    a.on_own_estimates([person(t=21.0)], 21.0)
    assert a.take_events() == ["person_found blue", "person_found blue"]


def test_track_follows_at_d_w_and_reports_lost(agent):
    a, ports = agent
    a.on_command(TRACK, "blue", None, 0.0)
    assert a.state == TRACK and a.busy
    a.on_own_estimates([person(x=5.0, t=0.1)], 0.1)
    a.step(0.1)
    x, y, yaw, purpose = ports.goals[-1]
    assert purpose == "follow_approach"
    assert math.hypot(5.0 - x, 3.0 - y) == pytest.approx(1.0, abs=0.08) and abs(yaw) < 0.1
    # out of view: the estimate itself
    a.on_own_estimates([person(x=5.5, visible=False, t=1.0)], 1.0)
    a.step(1.0)
    assert ports.goals[-1][3] == "follow_chase"
    assert ports.goals[-1][:2] == pytest.approx((5.55, 3.05), abs=0.06)
    # no live estimate for lost_timeout_s: lost, stop
    a.on_own_estimates([person(lost=True, visible=False, t=2.0)], 2.0)
    a.step(5.0)
    assert "person_lost blue" not in a.take_events()
    a.step(1.0 + a.cfg.lost_timeout_s + 0.5)
    assert a.take_events() == ["person_lost blue"]
    assert not a.busy and not a.task_succeeded and ports.calls[-1] == "cancel"


def test_track_looks_past_the_last_sighting_when_the_camera_contradicts_the_estimate(agent):
    """Last seen at the left edge of the image; then the tracker's prediction sits 1 m straight
    ahead, in clear view, and the camera sees nobody there: after unseen_in_view_s the Rover stops
    chasing the prediction and turns to look past the sighting, by half the field of view, and
    keeps looking until the person is seen again."""
    a, ports = agent
    c = a.cfg
    a.on_command(TRACK, "blue", None, 0.0)
    a.on_own_estimates([person(x=3.0, y=3.42, t=0.1)], 0.1)      # seen at bearing +0.40 rad
    a.step(0.1)
    t = 0.5
    while t < 0.5 + c.unseen_in_view_s - 0.1:
        a.on_own_estimates([person(x=3.0, y=3.0, visible=False, t=t)], t)
        a.step(t)
        t += 0.1
    assert ports.goals[-1][3] == "follow_chase"    # not yet contradicted: the estimate is chased
    while t < 0.6 + c.unseen_in_view_s:
        a.on_own_estimates([person(x=3.0, y=3.0, visible=False, t=t)], t)
        a.step(t)
        t += 0.1
    x, y, yaw, purpose = ports.goals[-1]
    assert purpose == "follow_look" and (x, y) == (2.0, 3.0)
    assert yaw == pytest.approx(math.atan2(0.42, 1.0) + c.camera_hfov_rad / 2, abs=1e-6)
    # the prediction drifts out of the view: still looking, not chasing it
    t += 1.0
    a.on_own_estimates([person(x=4.5, y=1.0, visible=False, t=t)], t)
    a.step(t)
    assert a.detail.endswith("look")
    t += 1.0
    a.on_own_estimates([person(x=5.0, y=3.0, visible=True, t=t)], t)   # seen again: followed
    a.step(t)
    assert ports.goals[-1][3] == "follow_approach"
    # an unseen estimate behind a wall is not contradicted (the camera cannot see it): chased
    data = room().data.copy()
    data[:, 35:37] = 100                                    # a wall at x = 3.5-3.7 m
    a.on_costmap(costmap_of(Grid(data, 0.1, 0.0, 0.0)))
    for _ in range(30):
        t += 0.1
        a.on_own_estimates([person(x=4.5, y=3.0, visible=False, t=t)], t)
        a.step(t)
    assert not a.detail.endswith("look")


def test_track_backs_off_at_once_when_the_person_turns_back():
    """The person, 1.2 m ahead, turns back and walks at the Rover at 0.4 m/s while the tracker's
    velocity still says it walks away (its filter turns late): from the estimate's displacement
    over closing_window_s the approach ends within that window (the goal cancelled: the Rover
    stops creeping on), and reverse goals follow as the person comes on. Walking away, the
    tracker's velocity is kept."""
    ports = FakePorts()
    a = RoverAgent(default_config(), ports)       # lead_s as configured (2 s)
    a.on_pose((2.0, 3.0, 0.0))
    a.on_costmap(room())
    c = a.cfg
    a.on_command(TRACK, "blue", None, 0.0)
    t, x = 0.0, 3.2
    while t < 1.0:                                 # walking away with the Rover: approach goals
        t, x = t + 0.1, x + 0.03
        a.on_own_estimates([person(x=x, t=t, vx=0.3)], t)
        a.step(t)
    assert ports.goals and all(g[3] == "follow_approach" for g in ports.goals)
    assert a._closing_velocity(person(x=x, t=t, vx=0.3), True) == (0.3, 0.0)
    turned = t
    while t < turned + c.closing_window_s + 0.25:  # turned back; the tracker still says +0.2 m/s
        t, x = t + 0.05, x - 0.02
        a.on_own_estimates([person(x=x, t=t, vx=0.2)], t)
        a.step(t)
    vx, vy = a._closing_velocity(person(x=x, t=t, vx=0.2), True)
    assert vx == pytest.approx(-0.4, abs=0.05) and vy == pytest.approx(0.0, abs=1e-9)
    assert ports.calls[-1:] == ["cancel"] or ports.goals[-1][3] == "follow_reverse"
    approaches = sum(g[3] == "follow_approach" for g in ports.goals)
    while t < turned + c.closing_window_s + 0.75:
        t, x = t + 0.05, x - 0.02
        a.on_own_estimates([person(x=x, t=t, vx=0.2)], t)
        a.step(t)
    assert ports.goals[-1][3] == "follow_reverse" and ports.goals[-1][0] < 2.0
    assert sum(g[3] == "follow_approach" for g in ports.goals) == approaches


def test_track_stops_backing_off_when_the_person_a_moment_ahead_is_at_d_w():
    """A person walking at a Rover that stands: approach goals while it is far, then, once lead_s
    ahead it is too close but reverse_lead_s ahead it is not, the goal is cancelled (the Rover
    stops), and reverse goals follow only when it will be nearer than d_w within reverse_lead_s."""
    ports = FakePorts()
    events = []
    ports.send_goal = lambda x, y, yaw, purpose: events.append(purpose)
    ports.cancel_goal = lambda: events.append("cancel")
    a = RoverAgent(default_config(), ports)
    a.on_pose((2.0, 3.0, 0.0))
    a.on_costmap(room())
    c = a.cfg
    a.on_command(TRACK, "blue", None, 0.0)
    t, x = 0.0, 4.0
    while x > 2.0 + c.wanted_distance_m - 0.15:
        t, x = t + 0.1, x - 0.025
        a.on_own_estimates([person(x=x, t=t, vx=-0.25)], t)
        a.step(t)
    kinds = [k for i, k in enumerate(events) if i == 0 or k != events[i - 1]]
    assert kinds == ["follow_approach", "cancel", "follow_reverse"], events


def test_track_never_sends_a_goal_into_inflation(agent):
    a, ports = agent
    cm = room()
    a.on_command(TRACK, "blue", None, 0.0)
    rng = np.random.default_rng(3)
    t = 0.0
    for _ in range(200):
        t += 0.6
        px, py = rng.uniform(0.05, 7.95), rng.uniform(0.05, 5.95)
        a.on_pose((rng.uniform(0.7, 7.3), rng.uniform(0.7, 5.3), rng.uniform(-3, 3)))
        a.on_own_estimates([person(x=px, y=py, visible=bool(rng.integers(2)), t=t)], t)
        a.step(t)
    assert len(ports.goals) > 100
    assert all(cm.value_at(x, y) == 0 for x, y, _, _ in ports.goals)


def test_track_falls_back_on_another_agents_estimate(agent):
    a, ports = agent
    a.on_command(TRACK, "yellow", None, 0.0)
    a.on_other_estimates([person("yellow", x=6.0, y=4.0, agent="uav1", t=0.5)], 0.5)
    a.step(0.5)
    assert ports.goals[-1][3] == "follow_chase"
    assert ports.goals[-1][:2] == pytest.approx((6.05, 4.05), abs=0.06)


def test_drive_to_dp_until_seen_then_arrived_and_track(agent):
    a, ports = agent
    a.on_command(DRIVE_TO_DP, "blue", (6.0, 3.0), 0.0)
    assert a.state == DRIVE_TO_DP and a.busy
    a.step(0.1)
    x, y, _, purpose = ports.goals[-1]
    assert purpose == "drive_to_dp" and math.hypot(6.0 - x, 3.0 - y) == pytest.approx(1.0, abs=0.08)
    # the UAV's newer estimate moves the target
    a.on_other_estimates([person(x=6.0, y=4.5, agent="uav1", t=1.0)], 1.0)
    a.step(1.0)
    assert ports.goals[-1][1] > 3.3
    # the own camera sees it: arrived, then tracking
    a.on_own_estimates([person(x=6.0, y=4.5, t=1.5)], 1.5)
    a.step(1.5)
    assert a.take_events() == ["person_found blue", "arrived blue"]
    assert a.state == TRACK and a.busy and a.task_succeeded
    a.step(2.1)
    assert ports.goals[-1][3].startswith("follow_")


def test_drive_to_dp_looks_round_at_the_target_then_times_out():
    ports = FakePorts()
    a = RoverAgent(default_config(drive_timeout_s=30.0), ports)
    a.on_costmap(room())
    a.on_pose((5.0, 3.0, 0.0))
    a.on_command(DRIVE_TO_DP, "blue", (5.5, 3.0), 0.0)
    a.step(0.5)
    assert ports.goals[-1][3] == "look_around" and ports.goals[-1][2] == pytest.approx(2.0944)
    a.on_nav_done("succeeded")
    a.step(1.0)
    a.on_nav_done("succeeded")
    a.step(1.5)
    a.on_nav_done("succeeded")
    a.step(2.0)
    assert [g[3] for g in ports.goals] == ["look_around"] * 3
    a.step(31.0)
    assert a.state == FAILED and not a.busy and not a.task_succeeded
    assert "not seen" in a.take_events()[-1]


def driving_to(data: np.ndarray, pose, target) -> tuple[RoverAgent, FakePorts]:
    """An agent on the costmap of `data` (10 cm cells) at `pose`, told drive_to_dp blue at `target`
    and stepped once."""
    ports = FakePorts()
    a = RoverAgent(default_config(lead_s=0.0), ports)
    a.on_costmap(costmap_of(Grid(data, 0.1, 0.0, 0.0)))
    a.on_pose(pose)
    a.on_command(DRIVE_TO_DP, "blue", target, 0.0)
    a.step(0.5)
    return a, ports


def test_drive_to_dp_across_a_wall_goes_round_it_and_looks_only_in_sight():
    """A target on the far side of a wall, close in a straight line: not "near" (the camera cannot
    see through the wall); the goal is the target's own side of the wall, reached round its end."""
    data = np.zeros((60, 80), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[:45, 40] = 100                     # a wall at x = 4.0 m from y = 0 to 4.5 m
    a, ports = driving_to(data, (3.5, 2.0, 0.0), (4.6, 2.0))
    x, y, _, purpose = ports.goals[-1]
    assert purpose == "drive_to_dp" and x > 4.0, ports.goals   # beyond the wall, not a look-round here
    assert math.hypot(x - 4.6, y - 2.0) < 0.5
    # round the end of the wall, in sight of the target: near, so it looks round
    a.on_nav_done("succeeded")
    a.on_pose((4.6, 2.9, -math.pi / 2))
    a.step(1.5)
    assert ports.goals[-1][3] == "look_around"


def test_line_of_sight_on_the_grid():
    data = np.zeros((20, 20), dtype=np.int16)
    data[:, 10] = 100
    g = Grid(data, 0.1, 0.0, 0.0)
    assert not g.line_of_sight((0.5, 1.0), (1.5, 1.0))
    assert g.line_of_sight((0.5, 1.0), (0.5, 1.9))
    assert g.line_of_sight((0.5, 1.0), (5.0, 1.0)) is False      # beyond the grid's end, the wall still
    assert g.line_of_sight((-1.0, 1.0), (0.5, 1.0))               # outside the grid does not block


def test_drive_to_dp_into_unmapped_space_heads_for_the_nearest_reachable_place():
    """The UAV saw the person where the Rover has not mapped: no goal cell near the target, so the
    goal is the reachable cell nearest to it (the map grows from there), not no goal at all."""
    data = np.full((60, 80), -1, dtype=np.int16)
    data[:, :40] = 0                        # only the west half mapped
    data[0, :40] = data[-1, :40] = data[:, 0] = 100
    _, ports = driving_to(data, (1.0, 3.0, 0.0), (7.0, 3.0))
    x, y, _, purpose = ports.goals[-1]
    assert purpose == "drive_to_dp" and 3.0 < x < 4.0 and abs(y - 3.0) < 0.2, ports.goals
