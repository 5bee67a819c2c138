"""The UAV's navigation in the simulator (tests/support/uav_mission.py): the default world at twice real time
with the flight controller behind MAVLink, realistic mocap (QTM server → Qualisys bridge →
splitter → offboard node), the offboard node, the costmap, the grid planner and uav_agent; the
Rover's tracker is a stand-in from ground truth (the Rover is not driven; no UAV tracker, camera
and LIDAR slowed: nothing here uses them, the unit tests cover person_found). One flight, commanded
as the Base Station does (AgentCommand, the supply actions, /uav1/land): take off, search, track
the moving blue person, collect, deliver to it, land on the floor, take off, land on the Rover's
deck. Where the machine allows (root, iproute2, nft, namespaces), the whole flight runs in a
network namespace whose loopback drops 5 % of the UDP packets, so all of it has a lossy MAVLink
link (tests/support/netns.py); elsewhere it flies without loss and the loss test says why it
skips. Every figure from the simulator's ground truth (50 Hz), never from the UAV's own estimate."""
import math

import numpy as np
import pytest

from sim.world import load_world
from tests.support import netns
from tests.support import uav_mission as um

WORLD = "visionen"
TRACK_S = 30.0
STEPS = f"take_off;search;track blue {TRACK_S:g};collect;deliver blue;land_site 3.0,1.5;take_off;land_rover"
# twice real time, as the mission runs; not rate 0: as fast as it goes on a loaded 2-core machine
# the mocap chain once stalled > 0.5 s and the FC's position-loss failsafe landed the UAV (docs/uav.md)
RATE = 2.0


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    with netns.lossy_netns(5, skip=False) as ns:
        r = um.run_mission(tmp_path_factory.mktemp("uav_mission"), STEPS, world=WORLD, rate=RATE,
                           wall_timeout_s=1800.0, light=True, netns=ns)
        r["udp_dropped"] = netns.dropped(ns) if ns else None
        r["no_loss_because"] = netns.why_not[0]
    sim_s = r["steps"][-1]["t1"] - r["steps"][0]["t0"] if r["steps"] else 0.0
    print(f"planner {r['planner']}; {sim_s:.0f} s sim in {r['wall_s']:.0f} s wall "
          f"(+ {r['launch_wall_s']:.0f} s launch)")
    for s in r["steps"]:
        print(f"  {s['name']} {s['arg']}: ok={s['ok']} {s['message']} ({s['t1'] - s['t0']:.1f} s sim)")
    print(f"UDP packets dropped by the namespace's 5 % rule: {r['udp_dropped']}")
    if not r.get("ready"):
        print(r["agent_log"], r["offboard_log"])
    return r


def test_take_off_reaches_the_flight_altitude(flight):
    st = um.step(flight, "take_off")
    assert st["ok"], st["message"]
    z = um.samples(flight, st["t1"], st["t1"] + 1.0)[:, 3]
    assert np.all(np.abs(z - 2.0) <= 0.1), z


def test_search_covers_95_percent_outside_the_zones_and_never_enters_one(flight):
    st = um.step(flight, "search")
    assert st["ok"], st["message"]
    curve = um.coverage_curve(flight, WORLD, st["t0"], st["t1"])
    print(f"coverage {curve[-1][1]:.3f} after {curve[-1][0]:.0f} s of search")
    assert curve[-1][1] >= 0.95
    n = len(flight["uav"])
    assert n > 50 * (flight["steps"][-1]["t1"] - flight["steps"][0]["t0"]) * 0.9   # every 50 Hz sample
    assert um.zone_entries(flight, WORLD) == 0
    # the search was flown at the flight altitude
    z = um.samples(flight, st["t0"] + 3.0, st["t1"])[:, 3]
    assert np.percentile(np.abs(z - 2.0), 95) < 0.15


def test_tracking_keeps_above_the_moving_person(flight):
    st = um.step(flight, "track")
    assert st["ok"], st["message"]
    t0 = st["t0"] + 10.0   # the approach from where the search ended
    d = []
    for s in um.samples(flight, t0, st["t1"])[::10]:
        p = um.person_at(flight, "blue", s[0])
        d.append(math.hypot(s[1] - p[0], s[2] - p[1]))
    a, b = um.person_at(flight, "blue", t0), um.person_at(flight, "blue", st["t1"])
    moved = math.hypot(b[0] - a[0], b[1] - a[1])
    print(f"tracking: the person moved {moved:.2f} m; UAV–person horizontal distance median "
          f"{np.median(d):.3f} m, p90 {np.percentile(d, 90):.3f} m, max {max(d):.3f} m")
    assert moved > 1.0
    assert np.median(d) <= 0.3 and np.percentile(d, 90) <= 0.6


def test_the_whole_flight_had_a_link_losing_5_percent_of_its_udp_packets(flight):
    if flight["udp_dropped"] is None:
        pytest.skip(f"flown without loss: {flight['no_loss_because']}")
    assert flight["udp_dropped"] > 1000, flight["udp_dropped"]


def test_collect_and_deliver_reach_the_moving_person_above_the_safety_floor(flight):
    col = um.step(flight, "collect")
    assert col["ok"], col["message"]
    sp = load_world(WORLD).supply_point
    u = um.uav_at(flight, col["t_signal"])
    assert math.hypot(u[1] - sp[0], u[2] - sp[1]) <= 0.2
    dl = um.step(flight, "deliver")
    assert dl["ok"], dl["message"]
    err = um.delivery_error(flight, "blue")
    a = um.person_at(flight, "blue", dl["t_signal"] - 0.5)
    b = um.person_at(flight, "blue", dl["t_signal"] + 0.5)
    speed = math.hypot(b[0] - a[0], b[1] - a[1])
    print(f"delivery: {err:.3f} m from the person, who moved at {speed:.2f} m/s")
    assert speed > 0.1   # the person was moving
    assert err <= 0.2
    # the signal follows the person: above it through the bottom (the hover), not left behind
    bottom, spent = um.signal_bottom_error(flight, "blue", 1.1)
    print(f"signal bottom: {spent:.1f} s below 1.1 m, at most {bottom:.3f} m from the person")
    assert spent >= 1.0 and bottom <= 0.25
    # the signal went down (to about 1 m) and the floor held throughout the flight
    low = um.samples(flight, dl["t_signal"], dl["t1"])[:, 3].min()
    assert 0.7 <= low <= 1.2
    assert um.floor_violations(flight, flight["steps"][0]["t0"], flight["steps"][-1]["t1"]) == []


def test_landing_ends_disarmed_on_the_floor_site_and_on_the_rover_deck(flight):
    floor = um.step(flight, "land_site")
    assert floor["ok"] and floor["disarmed"], floor["message"]
    u = um.uav_at(flight, floor["t1"])
    assert math.hypot(u[1] - 3.0, u[2] - 1.5) <= 0.2 and u[3] < 0.1
    deck = um.step(flight, "land_rover")
    assert deck["ok"] and deck["disarmed"], deck["message"]
    u = um.uav_at(flight, deck["t1"])
    rx, ry = um.rover_at(flight, deck["t1"])
    assert math.hypot(u[1] - rx, u[2] - ry) <= 0.2 and 0.12 < u[3] < 0.25   # on the 0.12 m deck
    kinds = [(k, other) for _, k, other in flight["collisions"]]
    assert ("landing", "floor") in kinds and ("landing", "rover1") in kinds
    assert not [c for c in kinds if c[0] == "crash"], kinds
