"""The UAV's tasks and agent on a point-mass UAV with fake offboard services and a grid A*:
supplies (TR §6.10) with the safety floor (TR §6.7.3), tracking's wait point (TR §6.6.2),
landing (TR §6.9), the agent's events (TR §4.1.1)."""
import math

import pytest

from py_nodes.uav_nav.agent import Agent, Report, landing_site
from py_nodes.uav_nav.grid import Validity
from py_nodes.uav_nav.safety import PersonWays, SafetyConfig, safe_altitude, safe_low_altitude, tracking_goal
from py_nodes.uav_nav.tasks import (
    Executor,
    Nav,
    NavConfig,
    clear_landing_site,
    collect_task,
    deliver_task,
    land_task,
    take_off_task,
    track_task,
)
from tests.support.uav_nav_fakes import PointMassIo, arena_maps, run

ZONE = (0.3, 6.2, 2.0, 7.7)


def setup(**kw):
    nf, forb, cm = arena_maps(zones=[ZONE])
    v = Validity(nf, forb, cm)
    io = PointMassIo(validity=v, costmap=cm, **kw)
    return io, Nav(io, NavConfig())


def circle(cx, cy, r, speed, phase=0.0):
    w = speed / r

    def f(t):
        a = phase + w * t
        return (cx + r * math.cos(a), cy + r * math.sin(a), -r * w * math.sin(a), r * w * math.cos(a))
    return f


def test_safety_floor_and_low_altitude():
    cfg = SafetyConfig(floor_m=0.7, radius_m=0.5)
    assert safe_altitude(0.3, 0.0, 0.0, [(0.4, 0.0)], cfg) == 0.7        # a person within 0.5 m
    assert safe_altitude(0.3, 0.0, 0.0, [(0.6, 0.0)], cfg) == 0.3        # farther: no floor
    assert safe_altitude(2.0, 0.0, 0.0, [(0.0, 0.0)], cfg) == 2.0        # above it anyway
    assert safe_low_altitude(0.5, cfg, 0.1) == pytest.approx(0.8)
    assert safe_low_altitude(1.0, cfg, 0.1) == 1.0


def test_tracking_goal_waits_at_the_nearest_allowed_point_while_the_person_is_in_a_zone():
    io, nav = setup()
    v = io.validity
    inside = (1.2, 7.0)
    goal, waiting = tracking_goal(inside, v, v.nearest_valid)
    assert waiting and v(*goal) and not v.in_zone(*goal)
    # the nearest: no allowed cell centre is closer to the person than the wait point
    d = math.hypot(goal[0] - inside[0], goal[1] - inside[1])
    for dx in [i * 0.05 for i in range(-30, 31)]:
        for dy in [i * 0.05 for i in range(-30, 31)]:
            if math.hypot(dx, dy) < d - 0.08:
                assert not v(inside[0] + dx, inside[1] + dy)
    assert tracking_goal((5.0, 5.0), v, v.nearest_valid) == ((5.0, 5.0), False)


def test_track_follows_a_person_and_waits_outside_the_zone_it_walks_into():
    io, nav = setup(x=4.0, y=5.0, z=2.0)
    # walks west along y = 7 into the zone and stays there
    def person(t):
        x = max(4.0 - 0.25 * t, 1.2)
        return (x, 7.0, -0.25 if x > 1.2 else 0.0, 0.0)
    io.persons[("blue", "uav")] = person
    ex = Executor()
    ex.start("track", track_task(nav, "blue"))
    run(io, ex, 6.0)
    x, y = io.x, io.y
    assert math.hypot(x - person(io.t)[0], y - person(io.t)[1]) < 0.5     # following on the way
    run(io, ex, 30.0)
    assert not any(io.validity.in_zone(px, py) for _, px, py, _ in io.trace)
    goal, waiting = tracking_goal(person(io.t)[:2], io.validity, io.validity.nearest_valid)
    assert waiting and math.hypot(io.x - goal[0], io.y - goal[1]) < 0.15   # waiting at the nearest point


def test_collect_then_deliver_to_a_moving_person_within_the_radius_above_the_floor():
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    person = circle(7.5, 5.5, 1.0, 0.2)
    io.persons[("blue", "rover")] = person
    ex = Executor()
    h = ex.start("collect", collect_task(nav, None))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok, h.message
    sig = [c for c in io.calls if c[1] == "supply_signal"]
    assert sig and sig[0][2]["kind"] == "collect"
    t_sig = sig[0][0]
    at = [r for r in io.trace if r[0] <= t_sig][-1]
    assert math.hypot(at[1] - 1.0, at[2] - 4.0) <= 0.1     # above the supply point
    t0 = io.t
    h = ex.start("deliver", deliver_task(nav, "blue"))
    assert run(io, ex, 90.0, until=lambda: h.done.is_set()) and h.ok, h.message
    assert not [c for c in io.calls if c[1] == "supply_signal" and c[0] >= t0]  # flown here, following
    # the signal: down to 1 m, a second there, back to 2 m, above the walking person all the while
    low = [r for r in io.trace if r[0] >= t0 and r[3] <= 1.0 + nav.c.signal_tolerance_m]
    assert low and low[-1][0] - low[0][0] >= nav.c.deliver_hover_s
    assert min(r[3] for r in low) >= 0.7
    for t, x, y, _ in low:
        px, py = person(t)[:2]
        assert math.hypot(x - px, y - py) <= 0.2
    assert abs(io.z - 2.0) <= nav.c.signal_tolerance_m + 0.02 and io.t - low[-1][0] < 5.0
    px, py = person(io.t)[:2]
    assert math.hypot(io.x - px, io.y - py) <= 0.2       # and above the person at its end
    # the floor: never below 0.7 m within 0.5 m of the person
    for t, x, y, z in io.trace:
        qx, qy = person(t)[:2]
        if math.hypot(x - qx, y - qy) <= 0.5:
            assert z >= 0.7 - 1e-9


def test_deliver_signal_holds_the_last_seen_position_not_a_running_prediction():
    """The person stands still; from 2 s the Rover has lost it and its tracker's prediction runs
    off east at 0.3 m/s; the UAV's own camera sees the person only while it is low (below 1.2 m).
    The signal follows what a camera sees and then holds there: it ends above the person."""
    io, nav = setup(x=7.5, y=5.5, z=2.0)
    io.persons[("blue", "rover")] = lambda t: ((7.5, 5.5, 0.0, 0.0, True) if t < 2.0 else
                                               (7.5 + 0.3 * (t - 2.0), 5.5, 0.3, 0.0, False))
    io.persons[("blue", "uav")] = lambda t: (7.5, 5.5, 0.0, 0.0, True) if io.z <= 1.2 else None
    ex = Executor()
    h = ex.start("deliver", deliver_task(nav, "blue"))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok, h.message
    assert io.t > 5.0 and abs(io.z - 2.0) < 0.1
    assert math.hypot(io.x - 7.5, io.y - 5.5) <= 0.2, (io.x, io.y)


def test_deliver_signal_at_a_fixed_point_is_the_offboard_service_when_configured():
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    nav.c = NavConfig(deliver_signal_follows=False)
    person = circle(7.5, 5.5, 1.0, 0.2)
    io.persons[("blue", "rover")] = person
    ex = Executor()
    h = ex.start("deliver", deliver_task(nav, "blue"))
    assert run(io, ex, 90.0, until=lambda: h.done.is_set()) and h.ok, h.message
    sig = [c for c in io.calls if c[1] == "supply_signal"][-1]
    assert sig[2]["kind"] == "deliver" and sig[2]["low_altitude"] >= 0.7
    at = [r for r in io.trace if r[0] <= sig[0]][-1]
    px, py = person(sig[0])[:2]
    assert math.hypot(at[1] - px, at[2] - py) <= 0.2


def test_deliver_signal_fails_when_its_descent_does_not_end():
    """A flight controller that does not descend (a fake that ignores vz): the phase times out."""
    io, nav = setup(x=7.5, y=5.5, z=2.0)
    io.persons[("blue", "rover")] = lambda t: (7.5, 5.5, 0.0, 0.0)
    ex = Executor()
    h = ex.start("deliver", deliver_task(nav, "blue"))
    real = io.velocity
    io.velocity = lambda vx, vy, vz: real(vx, vy, 0.0)
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and not h.ok
    assert "down not done" in h.message


def test_deliver_signals_only_at_a_person_seen_now_not_at_a_stale_prediction():
    """The Rover lost the person (its estimate a prediction 1.25 m off); the UAV's own camera sees
    the person only from 12 s on: no signal before, then the signal above the true position."""
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    true_xy = (6.0, 5.0)
    io.persons[("blue", "rover")] = lambda t: (true_xy[0] + 1.25, true_xy[1], 0.0, 0.0, False)
    io.persons[("blue", "uav")] = lambda t: (*true_xy, 0.0, 0.0, True) if t >= 12.0 else None
    ex = Executor()
    h = ex.start("deliver", deliver_task(nav, "blue"))
    assert run(io, ex, 90.0, until=lambda: h.done.is_set()) and h.ok, h.message
    low = [r for r in io.trace if r[3] <= 1.5]
    assert low and low[0][0] >= 12.0
    bottom = [r for r in low if r[3] <= 1.0 + nav.c.signal_tolerance_m]
    assert bottom and all(math.hypot(x - true_xy[0], y - true_xy[1]) <= 0.2 for _, x, y, _ in bottom)


def test_land_on_the_floor_and_on_the_rover_and_wait_for_a_person_to_leave():
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    ex = Executor()
    h = ex.start("land", land_task(nav, (3.0, 1.5), on_rover=False))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    t, name, req = [c for c in io.calls if c[1] == "land"][-1]
    at = [r for r in io.trace if r[0] <= t][-1]
    assert math.hypot(at[1] - 3.0, at[2] - 1.5) <= 0.1 and io.z == 0.0
    # on the Rover
    io2, nav2 = setup(x=2.0, y=2.0, z=2.0)
    io2.rover = (6.0, 3.0)
    h = ex.start("land", land_task(nav2, None, on_rover=True))
    assert run(io2, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    t, _, req = [c for c in io2.calls if c[1] == "land"][-1]
    assert math.hypot(req["site"][0] - 6.0, req["site"][1] - 3.0) < 1e-9
    at = [r for r in io2.trace if r[0] <= t][-1]
    assert math.hypot(at[1] - 6.0, at[2] - 3.0) <= 0.1
    # a person standing at the site: no descent until it has gone
    io3, nav3 = setup(x=5.0, y=2.0, z=2.0)
    io3.persons[("blue", "rover")] = lambda t: (3.0 + (0.0 if t < 15 else 2.0), 1.5, 0.0, 0.0)
    h = ex.start("land", land_task(nav3, (3.0, 1.5), on_rover=False))
    assert run(io3, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    assert [c for c in io3.calls if c[1] == "land"][-1][0] >= 15.0


def test_a_floor_landing_next_to_the_rover_moves_clear_of_it():
    """Landing "here" above the person the Rover follows: the site moves 0.8 m from the Rover,
    away from it; a site already clear stays."""
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    io.rover = (5.3, 2.0)
    ex = Executor()
    h = ex.start("land", land_task(nav, None, on_rover=False))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    _, _, req = [c for c in io.calls if c[1] == "land"][-1]
    x, y = req["site"][:2]
    assert math.hypot(x - 5.3, y - 2.0) == pytest.approx(0.8, abs=1e-6) and x < 5.3
    assert clear_landing_site((3.0, 1.5), (5.3, 2.0), 0.8, [], 0.8, io.validity) == (3.0, 1.5)


def test_a_landing_here_keeps_clear_of_the_persons_ways():
    """The mission's end: the UAV above the person just rescued, who walks on along y = 2 (seen
    from x = 2 to 5, heading +x), the Rover behind it. The UAV lands on the nearest site at least
    0.8 m from every seen point, the way ahead and the Rover, and not farther than it must."""
    ways = PersonWays(spacing_m=0.2)
    for i in range(13):
        ways.add("blue", 2.0 + 0.25 * i, 2.0)
    assert len(ways.seen["blue"]) == 13
    ways.add("blue", 5.1, 2.0)                       # closer than the spacing: not kept
    assert len(ways.seen["blue"]) == 13
    pts = ways.points([(5.0, 2.0, 0.3, 0.0)], horizon_s=10.0)
    assert max(x for x, _ in pts) == pytest.approx(8.0)   # 3 m ahead at 0.3 m/s
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    io.rover = (4.0, 2.0)
    io.ways = pts
    ex = Executor()
    h = ex.start("land", land_task(nav, None, on_rover=False))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    _, _, req = [c for c in io.calls if c[1] == "land"][-1]
    x, y = req["site"][:2]
    assert min(math.hypot(x - px, y - py) for px, py in pts) >= 0.8 - 1e-6
    assert math.hypot(x - 4.0, y - 2.0) >= 0.8 - 1e-6
    assert io.validity(x, y) and math.hypot(x - 5.0, y - 2.0) <= 1.0 + 1e-6   # the first ring clear
    assert (io.x, io.y, io.z) == pytest.approx((x, y, 0.0), abs=0.11)
    # nothing clear within the search: the allowed point farthest from the ways
    crowd = [(5.0 + 0.2 * i, 2.0 + 0.2 * j) for i in range(-10, 11) for j in range(-10, 11)]
    q = clear_landing_site((5.0, 2.0), None, 0.8, crowd, 0.8, io.validity, search_m=1.0)
    assert io.validity(*q) and min(math.hypot(q[0] - px, q[1] - py) for px, py in crowd) > 0.05


def test_landing_site_of_a_command():
    assert landing_site("rover1", (0.0, 0.0, 0.0)) == (None, True)
    assert landing_site("", (3.0, 2.0, 0.0)) == ((3.0, 2.0), False)
    assert landing_site("", (0.0, 0.0, 0.0)) == (None, False)
    assert landing_site("", (math.nan, 0.0, 0.0)) == (None, False)
    assert landing_site("home", (0.0, 0.0, 0.0)) == ("home", False)


def test_a_landing_home_returns_to_the_take_off_site_clear_of_the_persons_ways():
    """The mission's end: the UAV took off at (1.5, 1.5), flew to (5, 2) above the person just
    rescued, and lands "home": back at its take-off site, not beside the person; moved clear of
    a person's way that now crosses that site. Without a take-off it lands where it is."""
    io, nav = setup(x=1.5, y=1.5, z=0.0)
    io.rover = (6.0, 3.0)
    ex = Executor()
    h = ex.start("take_off", take_off_task(nav, 2.0))
    assert run(io, ex, 30.0, until=lambda: h.done.is_set()) and h.ok
    assert nav.home == pytest.approx((1.5, 1.5))
    io.x, io.y = 5.0, 2.0                            # flown on to the rescue
    h = ex.start("land", land_task(nav, "home", on_rover=False))
    assert run(io, ex, 90.0, until=lambda: h.done.is_set()) and h.ok, h.message
    _, _, req = [c for c in io.calls if c[1] == "land"][-1]
    assert req["site"][:2] == pytest.approx((1.5, 1.5))
    assert (io.x, io.y, io.z) == pytest.approx((1.5, 1.5, 0.0), abs=0.11)
    # a second take-off, from the air (a task after a climb): home stays
    io.z = 2.0
    io.x, io.y = 4.0, 2.0
    h = ex.start("take_off", take_off_task(nav, 2.0))
    run(io, ex, 30.0, until=lambda: h.done.is_set())
    assert nav.home == pytest.approx((1.5, 1.5))
    # a person's way over the take-off site: the landing keeps its clearance from it
    io.ways = [(1.5 + 0.2 * i, 1.5) for i in range(-5, 6)]
    h = ex.start("land", land_task(nav, "home", on_rover=False))
    assert run(io, ex, 90.0, until=lambda: h.done.is_set()) and h.ok, h.message
    x, y = [c for c in io.calls if c[1] == "land"][-1][2]["site"][:2]
    assert min(math.hypot(x - px, y - py) for px, py in io.ways) >= 0.8 - 1e-6
    assert math.hypot(x - 1.5, y - 1.5) <= 1.5
    # never taken off: "home" is where it is
    io2, nav2 = setup(x=5.0, y=2.0, z=2.0)
    io2.rover = (8.0, 3.0)
    h = ex.start("land", land_task(nav2, "home", on_rover=False))
    assert run(io2, ex, 60.0, until=lambda: h.done.is_set()) and h.ok
    assert [c for c in io2.calls if c[1] == "land"][-1][2]["site"][:2] == pytest.approx((5.0, 2.0))


def test_agent_reports_the_events_of_a_mission():
    io, nav = setup(x=1.0, y=2.5, z=0.0)
    reports: list[Report] = []
    agent = Agent(nav, reports.append, airborne=lambda: io.z > 0.3, log=lambda s: None)

    def until(detail):
        return lambda: any(r.detail == detail for r in reports)

    def go(seconds, cond):
        for _ in range(int(seconds / io.dt)):
            agent.tick()
            io.step()
            if cond():
                return True
        return False

    agent.command("take_off")
    assert go(20.0, until("took_off")) and abs(io.z - 2.0) < 0.05
    agent.command("search")
    assert go(5.0, lambda: True) and reports[-1].state == "search" and reports[-1].busy
    agent.persons_seen({"blue": (True, False)})
    assert reports[-1].detail == "person_found blue"
    agent.persons_seen({"blue": (False, False)})   # out of view, still tracked
    agent.persons_seen({"blue": (True, False)})
    assert sum(r.detail == "person_found blue" for r in reports) == 1   # once until lost
    agent.persons_seen({"blue": (False, True)})
    agent.persons_seen({"blue": (True, False)})
    assert sum(r.detail == "person_found blue" for r in reports) == 2   # found again after lost
    io.persons[("blue", "rover")] = circle(6.0, 3.0, 0.8, 0.2)
    agent.command("collect_supplies")
    assert go(60.0, until("supplies_collected"))
    agent.command("deliver_supplies", "blue")
    assert go(90.0, until("supplies_delivered blue"))
    agent.command("deliver_supplies", "")
    assert reports[-1].detail.startswith("failed deliver_supplies") and not reports[-1].task_succeeded
    agent.command("land", "", (4.0, 2.0, 0.0))
    assert go(60.0, until("landed")) and io.z == 0.0 and not io.armed
    assert reports[-1].state == "land" and reports[-1].task_succeeded and not reports[-1].busy


def test_a_flight_task_fails_when_a_failsafe_lands_the_uav():
    io, nav = setup(x=5.0, y=2.0, z=2.0)
    ex = Executor()
    h = ex.start("collect", collect_task(nav, (1.0, 4.0)))
    run(io, ex, 2.0)
    assert not h.done.is_set()
    io.z = 0.0   # the flight controller descended and landed by itself
    assert run(io, ex, 1.0, until=lambda: h.done.is_set())
    assert not h.ok and "not flying" in h.message
    h = ex.start("track", track_task(nav, "blue"))
    assert run(io, ex, 1.0, until=lambda: h.done.is_set()) and not h.ok


def test_a_flight_command_on_the_ground_takes_off_first():
    io, nav = setup(x=5.0, y=2.0, z=0.0)   # landed, e.g. by the flight controller's failsafe
    reports: list[Report] = []
    agent = Agent(nav, reports.append, airborne=lambda: io.z > 0.3, log=lambda s: None)
    agent.command("collect_supplies", "", (1.0, 4.0, 0.0))
    for _ in range(int(60.0 / io.dt)):
        agent.tick()
        io.step()
        if any(r.detail == "supplies_collected" for r in reports):
            break
    assert [c[1] for c in io.calls][0] == "takeoff"
    assert reports[-1].detail == "supplies_collected" and reports[-1].task_succeeded


def test_the_node_schema_defaults_are_the_logic_defaults():
    from pathlib import Path

    from py_nodes.uav_nav.tasks import nav_config
    from sar_common.params import ParamSchema

    repo = Path(__file__).resolve().parents[2]
    schema = ParamSchema.from_yaml(repo / "py_nodes" / "config" / "uav_agent.yaml")
    assert nav_config(schema.struct({"no_fly_map": "x.yaml"})) == NavConfig()


def test_land_on_a_rover_parked_next_to_a_zone():
    io, nav = setup(x=5.0, y=3.0, z=2.0)
    io.rover = (2.2, 7.0)   # 0.2 m east of the zone: inside its inflation, not in it
    assert not io.validity(*io.rover) and not io.validity.in_zone(*io.rover)
    ex = Executor()
    h = ex.start("land", land_task(nav, None, on_rover=True))
    assert run(io, ex, 60.0, until=lambda: h.done.is_set()) and h.ok, h.message
    t = [c for c in io.calls if c[1] == "land"][-1][0]
    at = [r for r in io.trace if r[0] <= t][-1]
    assert math.hypot(at[1] - 2.2, at[2] - 7.0) <= 0.1
    assert not any(io.validity.in_zone(x, y) for _, x, y, _ in io.trace)
