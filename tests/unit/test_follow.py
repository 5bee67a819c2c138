"""Follow goals (py_nodes/rover_agent/follow.py): TR eq. 17–20, the estimate itself out of view,
reverse when too close, and every goal moved to a free, non-inflated, reachable cell."""
import math

import numpy as np
import pytest

from py_nodes.exploration.grid import Grid, Reachability
from py_nodes.rover_agent.agent import default_config
from py_nodes.rover_agent.follow import GoalThrottle, follow_goal, holding, raw_goal
from tests.support.exploration_world import costmap_of

CFG = default_config(lead_s=0.0).follow()


def open_room(w_m=8.0, h_m=6.0) -> Grid:
    data = np.zeros((int(h_m / 0.1), int(w_m / 0.1)), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return costmap_of(Grid(data, 0.1, 0.0, 0.0))


@pytest.mark.parametrize("rover,person", [((0.0, 0.0), (3.0, 4.0)), ((1.0, 2.0), (1.0, -2.0)),
                                          ((0.5, 0.5), (0.9, 0.8))])
def test_raw_goal_is_d_w_from_the_person_on_the_line(rover, person):
    d_w = 1.0
    g = raw_goal(rover, person, d_w)
    assert math.hypot(person[0] - g[0], person[1] - g[1]) == pytest.approx(d_w)
    # on the line rover → person (collinear)
    cross = (person[0] - rover[0]) * (g[1] - rover[1]) - (person[1] - rover[1]) * (g[0] - rover[0])
    assert cross == pytest.approx(0.0, abs=1e-9)
    # eq. 18 by hand
    dx, dy = person[0] - rover[0], person[1] - rover[1]
    n = math.hypot(dx, dy)
    assert g == pytest.approx((rover[0] + dx * (1 - d_w / n), rover[1] + dy * (1 - d_w / n)))


def test_visible_person_goal_faces_the_person_at_d_w():
    cm = open_room()
    reach = Reachability(cm, (2.0, 3.0), goal_max_cost=0)
    g = follow_goal((2.0, 3.0, 0.0), (5.0, 3.0), (0.0, 0.0), True, CFG, reach)
    assert g.kind == "approach"
    assert (g.x, g.y) == pytest.approx((4.0, 3.0), abs=0.06)    # the cell centre nearest to it
    assert g.yaw == pytest.approx(0.0, abs=0.1)
    assert cm.value_at(g.x, g.y) == 0


def test_lead_predicts_a_moving_person():
    cfg = default_config(lead_s=2.0).follow()
    g = follow_goal((2.0, 3.0, 0.0), (5.0, 3.0), (0.25, 0.0), True, cfg, None)
    assert g.raw == pytest.approx((4.5, 3.0))   # the person 0.5 m on, d_w before it


def test_out_of_view_goal_is_the_estimate_itself():
    g = follow_goal((2.0, 3.0, 0.0), (5.0, 4.0), (0.2, 0.0), False, CFG, None)
    assert g.kind == "chase" and (g.x, g.y) == (5.0, 4.0)
    assert g.yaw == pytest.approx(math.atan2(1.0, 3.0))


def test_too_close_gives_a_short_reverse_goal_behind():
    reach = Reachability(open_room(), (4.0, 3.0), goal_max_cost=0)
    rover = (4.0, 3.0, 0.0)
    g = follow_goal(rover, (4.4, 3.0), (0.0, 0.0), True, CFG, reach)
    assert g.kind == "reverse"
    assert g.x < rover[0] and abs(g.y - 3.0) < 0.06                    # straight behind
    assert math.hypot(g.x - rover[0], g.y - rover[1]) <= CFG.max_reverse_m + 0.08
    assert abs(math.remainder(g.yaw, 2 * math.pi)) < 0.2               # still facing the person


def test_goal_near_a_wall_moves_out_of_the_inflation():
    """A person walking along a wall: the eq. 18 point is 0.2 m from the wall, in the inflation;
    the goal sent is the nearest free cell, outside the inflation and reachable."""
    cm = open_room()
    reach = Reachability(cm, (2.0, 0.6), goal_max_cost=0)
    g = follow_goal((2.0, 0.3, 0.0), (5.0, 0.3), (0.0, 0.0), True, CFG, reach)
    assert cm.value_at(*g.raw) > 0
    assert cm.value_at(g.x, g.y) == 0 and 0.0 < g.moved_m <= CFG.goal_search_radius_m
    assert g.y > 0.55


def test_goal_behind_a_wall_goes_to_the_reachable_side():
    """The estimate lies just beyond a wall (the person went round it): the goal is a reachable
    free cell on the Rover's side... or none if there is none near, never the far side."""
    data = np.zeros((60, 80), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[:, 40] = 100                       # a wall across, no gap: the far side is unreachable
    cm = costmap_of(Grid(data, 0.1, 0.0, 0.0))
    reach = Reachability(cm, (2.0, 3.0), goal_max_cost=0)
    g = follow_goal((2.0, 3.0, 0.0), (4.3, 3.0), (0.0, 0.0), False, default_config(
        goal_search_radius_m=1.5).follow(), reach)
    assert g is not None and g.x < 4.0 and cm.value_at(g.x, g.y) == 0
    assert follow_goal((2.0, 3.0, 0.0), (6.0, 3.0), (0.0, 0.0), False, CFG, reach) is None


def test_throttle():
    t = GoalThrottle(CFG)
    g = follow_goal((2.0, 3.0, 0.0), (5.0, 3.0), (0.0, 0.0), True, CFG, None)
    assert t.due(g, 0.0)
    t.sent(g, 0.0)
    assert not t.due(g, 0.2)                                   # faster than min_period_s
    assert not t.due(g, 1.0)                                   # same goal, before resend_period_s
    moved = follow_goal((2.0, 3.0, 0.0), (5.3, 3.0), (0.0, 0.0), True, CFG, None)
    assert t.due(moved, 1.0)
    assert t.due(g, CFG.resend_period_s + 0.01)


def test_holding_at_the_wanted_distance():
    assert holding((0.0, 0.0, 0.0), (1.05, 0.0), CFG, math.radians(62))
    assert not holding((0.0, 0.0, 0.0), (1.5, 0.0), CFG, math.radians(62))
    assert not holding((0.0, 0.0, math.pi / 2), (1.0, 0.0), CFG, math.radians(62))


def test_reverse_goal_stays_straight_back_next_to_an_obstacle():
    """Straight behind the Rover the full-length point is in a corner's inflation, and the nearest
    free cell to it lies to the side: the goal stays behind the Rover, inside the navigator's
    reversing cone (it turns for a goal to the side); straight back, the farthest free cell on that
    line, as it ends within STRAIGHT_TIE_M as far from the person as any ray to the side."""
    grid = open_room()
    data = grid.data.copy()
    data[:26, 30:32] = 100          # a wall at x = 3.0-3.2 m ending at y = 2.6 m: a corner behind
    cm = costmap_of(Grid(data, grid.resolution, grid.x0, grid.y0))
    reach = Reachability(cm, (4.0, 3.0), goal_max_cost=0)
    g = follow_goal((4.0, 3.0, 0.0), (4.4, 3.0), (0.0, 0.0), True, CFG, reach)
    assert reach.goal_near(3.1, 3.0, CFG.goal_search_radius_m)[1] > 3.1          # the side cell
    assert g.kind == "reverse" and g.x < 4.0 - 0.2, (g.x, g.y)
    assert abs(math.atan2(g.y - 3.0, g.x - 4.0)) > 2.0                          # behind: reversed
    straight = [x / 10 for x in range(39, 0, -1) if reach.goal_near(x / 10, 3.0, 0.0)]
    straight_x = min(x for x in straight if all(reach.goal_near(v / 10, 3.0, 0.0)
                                                for v in range(int(x * 10), 40)))
    assert abs(g.y - 3.0) < 0.06 and g.x <= straight_x + 0.1, (g.x, g.y, straight_x)


def test_a_person_out_of_view_nearer_than_d_w_is_backed_off_from_not_chased():
    reach = Reachability(open_room(), (4.0, 3.0), goal_max_cost=0)
    g = follow_goal((4.0, 3.0, 0.0), (4.3, 3.0), (0.0, 0.0), False, CFG, reach)
    assert g.kind == "reverse" and g.x < 4.0
    g = follow_goal((4.0, 3.0, 0.0), (6.0, 3.0), (0.0, 0.0), False, CFG, reach)
    assert g.kind == "chase"


def test_reverse_goal_with_a_wall_behind_goes_back_to_the_side():
    """The Rover backed off down a corridor to a junction: the wall's inflation is 0.35 m behind
    it, less than half a reverse goal. The goal is the one on a ray up to 60 deg off straight back
    that ends farthest from the person (which a goal straight back, 0.9 m from it, does not)."""
    cm = open_room()
    reach = Reachability(cm, (4.0, 0.9), goal_max_cost=0)
    rover, person = (4.0, 0.9, math.pi / 2), (4.0, 1.5)
    g = follow_goal(rover, person, (0.0, 0.0), True, CFG, reach)
    assert g.kind == "reverse" and cm.value_at(g.x, g.y) == 0
    assert g.y < rover[1] and abs(g.x - 4.0) > 0.3, (g.x, g.y)
    assert math.hypot(g.x - person[0], g.y - person[1]) >= CFG.wanted_distance_m - 0.05
    # behind the Rover within the navigator's reversing cone (bearing beyond 115 deg)
    bearing = math.atan2(g.y - rover[1], g.x - rover[0]) - rover[2]
    assert abs(math.remainder(bearing, 2 * math.pi)) > 2.0


def test_reverse_goals_keep_their_side_while_it_is_nearly_as_good():
    """The wall-behind case with the person 6 cm east of the Rover's line: west ends a little
    farther from it, so a first goal goes west; after a goal east (the estimate jittered the other
    way a moment ago) the next stays east, as the two are within SIDE_TIE_M, rather than turning
    the Rover from one side to the other while the person comes on. A side much worse is left."""
    from py_nodes.rover_agent.follow import SIDE_TIE_M, FollowGoal, _segment_distance
    cm = open_room()
    reach = Reachability(cm, (4.0, 0.9), goal_max_cost=0)
    rover, person = (4.0, 0.9, math.pi / 2), (4.06, 1.5)
    free = follow_goal(rover, person, (0.0, 0.0), True, CFG, reach)
    assert free.kind == "reverse" and free.x < 4.0 - 0.3, (free.x, free.y)
    east = FollowGoal(4.6, 0.6, math.pi / 2, "reverse", (4.6, 0.6), 0.0)
    kept = follow_goal(rover, person, (0.0, 0.0), True, CFG, reach, prev=east)
    assert kept.kind == "reverse" and kept.x > 4.0 + 0.3 and cm.value_at(kept.x, kept.y) == 0
    d_free = min(_segment_distance((free.x, free.y), person, person), CFG.wanted_distance_m)
    d_kept = min(_segment_distance((kept.x, kept.y), person, person), CFG.wanted_distance_m)
    assert d_kept >= d_free - SIDE_TIE_M - 1e-6
    approach = FollowGoal(4.6, 1.2, math.pi / 2, "approach", (4.6, 1.2), 0.0)   # only after a reverse
    assert follow_goal(rover, person, (0.0, 0.0), True, CFG, reach, prev=approach).x < 4.0
    far_east = (4.5, 1.3)          # now east ends far nearer the person than west: it goes west
    assert follow_goal(rover, far_east, (0.0, 0.0), True, CFG, reach, prev=east).x < 4.0


def test_a_person_about_to_pass_beside_the_rover_is_backed_off_from_along_its_way():
    """The corridors case: the person walks south at 0.25 m/s and will pass 0.36 m east of the
    Rover; 2 s ahead it is beside the Rover, so straight away from that point is west, across the
    corridor into its wall. The goal keeps clear of the person's whole way from now to then."""
    cfg = default_config(lead_s=2.0).follow()
    room = open_room(w_m=10.0, h_m=8.0)
    data = room.data.copy()
    data[31:, 69:71] = 100          # the corridor's west wall at x = 6.9-7.1 m, from y = 3.1 m north
    cm = costmap_of(Grid(data, room.resolution, room.x0, room.y0))
    reach = Reachability(cm, (8.18, 5.02), goal_max_cost=0)
    rover, person, v = (8.18, 5.02, math.radians(58)), (8.54, 5.6), (0.0, -0.25)
    g = follow_goal(rover, person, v, True, cfg, reach)
    pred = (person[0], person[1] + v[1] * cfg.lead_s)
    assert g.kind == "reverse" and cm.value_at(g.x, g.y) == 0
    from py_nodes.rover_agent.follow import _segment_distance
    assert _segment_distance((g.x, g.y), person, pred) >= 0.9, (g.x, g.y)
    assert g.y < rover[1] - 0.3                                    # ahead of the person, south
    bearing = math.atan2(g.y - rover[1], g.x - rover[0]) - rover[2]
    assert abs(math.remainder(bearing, 2 * math.pi)) > 2.0          # reversed to


@pytest.mark.parametrize("offset_m", [-0.1, 0.0, 0.1])
def test_a_seen_person_walking_at_the_rover_is_backed_off_from_straight_back_along_its_heading(offset_m):
    """Facing a person who walks at it, the Rover reverses along its own heading, whatever the
    estimate's sideways jitter: the predicted person is a few decimetres ahead, and the line from
    it swings by tens of degrees for a decimetre aside (the Rover steered from side to side at a
    crawl). Straight back it reverses at full speed."""
    cfg = default_config(lead_s=2.0).follow()
    reach = Reachability(open_room(), (4.0, 3.0), goal_max_cost=0)
    rover = (4.0, 3.0, 0.0)
    g = follow_goal(rover, (4.6, 3.0 + offset_m), (-0.25, 0.0), True, cfg, reach)
    assert g.kind == "reverse"
    assert g.x < rover[0] - cfg.max_reverse_m + 0.1 and abs(g.y - 3.0) < 0.06, (g.x, g.y)


def test_backing_off_stops_once_the_person_a_moment_ahead_is_no_nearer_than_d_w():
    """Predicted lead_s (2 s) ahead the person walking at the Rover is too close either way; the
    Rover reverses only while the person reverse_lead_s ahead is nearer than d_w, else it stops
    (it reverses faster than the person walks, and would back off far beyond d_w)."""
    cfg = default_config(lead_s=2.0, reverse_lead_s=0.8).follow()
    reach = Reachability(open_room(), (4.0, 3.0), goal_max_cost=0)
    rover, v = (4.0, 3.0, 0.0), (-0.25, 0.0)
    far = follow_goal(rover, (5.25, 3.0), v, True, cfg, reach)        # 1.05 m in 0.8 s
    assert far.kind == "stop" and (far.x, far.y) == (4.0, 3.0)
    near = follow_goal(rover, (5.1, 3.0), v, True, cfg, reach)        # 0.9 m in 0.8 s
    assert near.kind == "reverse" and near.x < 3.3
    still = follow_goal(rover, (4.6, 3.0), (0.0, 0.0), True, cfg, reach)   # nearer than d_w now
    assert still.kind == "reverse"
