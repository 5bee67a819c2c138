"""The mission state machine (py_nodes/mission/machine.py): every transition of TR Figure 6, every
refused one, the TR §8.1.1 additions (remembered sightings, re-acquisition) and resuming."""
import copy
import math

import pytest

from py_nodes.mission import machine as mm
from py_nodes.mission.machine import MachineConfig, MissionMachine, Sighting

# The path of events (with colour) that brings a fresh machine into each state
PATHS = {
    mm.INIT: [],
    mm.TAKE_OFF: [("takeoff_command", "")],
    mm.SEARCH: [("takeoff_command", ""), ("takeoff_completed", ""), ("search_command", "")],
}
PATHS[mm.DRIVE_ROVER_TO_DP] = PATHS[mm.SEARCH] + [("uav_finds_dp", "blue")]
PATHS[mm.COLLECT_SUPPLIES] = PATHS[mm.SEARCH] + [("rover_finds_dp", "blue")]
PATHS[mm.DELIVER_SUPPLIES] = PATHS[mm.COLLECT_SUPPLIES] + [("supplies_collected", "")]
PATHS[mm.COMPLETE] = PATHS[mm.DELIVER_SUPPLIES] + [("supplies_delivered", "blue")]
PATHS[mm.ABORTED] = PATHS[mm.SEARCH] + [("abort_command", "")]


def machine_in(state: str, persons: int = 1) -> MissionMachine:
    m = MissionMachine(MachineConfig(persons=persons))
    for i, (event, color) in enumerate(PATHS[state]):
        res = m.handle(event, float(i), color)
        assert res.accepted, res.reason
    assert m.state == state
    return m


def commands(res) -> dict:
    return {c.agent: (c.command, c.target_color) for c in res.commands}


# Figure 6 ----------------------------------------------------------------------------------------
def test_takeoff_command_initial_to_takeoff():
    m = machine_in(mm.INIT)
    res = m.handle("takeoff_command", 1.0)
    assert res.accepted and m.state == mm.TAKE_OFF
    assert commands(res) == {"uav1": ("take_off", ""), "rover1": ("idle", "")}  # the Rover stays still


def test_takeoff_completed_then_search_command_to_search():
    m = machine_in(mm.TAKE_OFF)
    refused = m.handle("search_command", 1.0)
    assert not refused.accepted and "take-off" in refused.reason and m.state == mm.TAKE_OFF
    assert m.handle("takeoff_completed", 2.0).accepted and m.state == mm.TAKE_OFF
    res = m.handle("search_command", 3.0)
    assert res.accepted and m.state == mm.SEARCH
    assert commands(res) == {"rover1": ("map_area", ""), "uav1": ("search", "")}


def test_uav_finds_dp_search_to_drive_rover():
    m = machine_in(mm.SEARCH)
    m.observe(Sighting("blue", "uav1", 7.0, 4.0, 5.0))
    res = m.handle("uav_finds_dp", 6.0, "blue", "uav1")
    assert res.accepted and m.state == mm.DRIVE_ROVER_TO_DP and m.current_color == "blue"
    assert commands(res) == {"uav1": ("track", "blue"), "rover1": ("drive_to_dp", "blue")}
    rover = [c for c in res.commands if c.agent == "rover1"][0]
    assert rover.target == (7.0, 4.0, 0.0)
    assert m.persons["blue"].found_by == "uav1" and m.persons["blue"].found_at_s == 6.0


def test_rover_finds_dp_search_to_collect():
    m = machine_in(mm.SEARCH)
    res = m.handle("rover_finds_dp", 6.0, "yellow", "rover1")
    assert res.accepted and m.state == mm.COLLECT_SUPPLIES and m.current_color == "yellow"
    assert commands(res) == {"rover1": ("track", "yellow"), "uav1": ("collect_supplies", "yellow")}
    assert m.persons["yellow"].found_by == "rover1"


def test_rover_arrives_drive_to_collect():
    m = machine_in(mm.DRIVE_ROVER_TO_DP)
    wrong = m.handle("rover_arrives_dp", 9.0, "yellow")
    assert not wrong.accepted and m.state == mm.DRIVE_ROVER_TO_DP
    res = m.handle("rover_arrives_dp", 10.0, "blue")
    assert res.accepted and m.state == mm.COLLECT_SUPPLIES
    assert commands(res) == {"rover1": ("track", "blue"), "uav1": ("collect_supplies", "blue")}


def test_supplies_collected_collect_to_deliver():
    m = machine_in(mm.COLLECT_SUPPLIES)
    res = m.handle("supplies_collected", 20.0)
    assert res.accepted and m.state == mm.DELIVER_SUPPLIES
    assert commands(res) == {"uav1": ("deliver_supplies", "blue")}


def test_supplies_delivered_remaining_to_search():
    m = machine_in(mm.DELIVER_SUPPLIES, persons=2)
    res = m.handle("supplies_delivered", 30.0, "blue")
    assert res.accepted and m.state == mm.SEARCH and m.rescued == ["blue"] and m.current_color == ""
    assert commands(res) == {"rover1": ("map_area", ""), "uav1": ("search", "")}
    assert m.persons["blue"].rescued_at_s == 30.0


def test_supplies_delivered_last_to_complete():
    m = machine_in(mm.DELIVER_SUPPLIES, persons=1)
    m.observe(Sighting("blue", "rover1", 3.0, 2.0, 25.0))
    res = m.handle("supplies_delivered", 30.0, "blue")
    assert res.accepted and m.state == mm.COMPLETE
    assert commands(res)["uav1"] == ("land", "home")    # back where it took off
    assert m.persons["blue"].rescue_estimate == (3.0, 2.0)


def test_rescue_estimate_is_a_camera_s_estimate_now_else_a_bounded_prediction():
    """The Rover saw blue last at 94 s (3.8, 7.0) and its tracker predicts it on: no camera sees it,
    so the rescue's estimate is the prediction while it is at most PREDICT_MAX_S past the last
    measurement, then the prediction shortened to that horizon; a camera that sees the person at
    the moment wins."""
    m = machine_in(mm.DELIVER_SUPPLIES, persons=1)
    m.observe(Sighting("blue", "uav1", 3.6, 6.9, 80.0, visible=False, at_s=82.0))
    m.observe(Sighting("blue", "rover1", 3.8, 7.0, 94.0, visible=True))
    assert (m.best_estimate("blue").x, m.best_estimate("blue").y) == (3.8, 7.0)
    m.observe(Sighting("blue", "rover1", 4.28, 7.0, 94.0, visible=False, at_s=96.0))
    assert (m.best_estimate("blue").x, m.best_estimate("blue").y) == (4.28, 7.0)
    # 4 s out of view at 0.24 m/s: carried 2 s only, 0.48 m from the sighting instead of 0.96 m
    m.observe(Sighting("blue", "rover1", 4.76, 7.0, 94.0, visible=False, at_s=98.0))
    est = m.best_estimate("blue")
    assert math.isclose(est.x, 3.8 + 0.24 * mm.PREDICT_MAX_S) and math.isclose(est.y, 7.0)
    assert not est.visible and est.agent == "rover1"
    m.observe(Sighting("blue", "uav1", 4.3, 7.2, 98.0, visible=True))
    assert m.best_estimate("blue").agent == "uav1"
    m.handle("supplies_delivered", 98.3, "blue")
    assert m.persons["blue"].rescue_estimate == (4.3, 7.2)


def test_rescue_estimate_without_a_prediction_is_the_last_sighting():
    """A tracker whose prediction cannot be anchored on a confirmed estimate, or none at all (a
    restarted machine keeps only the sightings): the last sighting."""
    m = machine_in(mm.DELIVER_SUPPLIES, persons=1)
    m.observe(Sighting("blue", "rover1", 3.8, 7.0, 94.0, visible=True))
    m.observe(Sighting("blue", "rover1", 3.8, 7.0, 94.0, visible=False, lost=True))
    assert (m.best_estimate("blue").x, m.best_estimate("blue").y) == (3.8, 7.0)
    restarted = mm.MissionMachine.from_dict(m.to_dict())
    assert (restarted.best_estimate("blue").x, restarted.best_estimate("blue").y) == (3.8, 7.0)
    m.observe(Sighting("blue", "uav1", 5.0, 7.0, 90.0, visible=False, at_s=96.0))  # never confirmed
    assert (m.best_estimate("blue").x, m.best_estimate("blue").y) == (3.8, 7.0)


def test_rescue_estimate_prefers_the_uav_s_camera_when_it_is_as_fresh():
    """Both cameras see the person: the UAV's downward estimate (0.025 m mean error against the
    Rover's ~0.1 m) unless it is more than ESTIMATE_FRESH_S older than the Rover's."""
    m = machine_in(mm.DELIVER_SUPPLIES, persons=1)
    m.observe(Sighting("blue", "uav1", 4.30, 7.20, 96.0, visible=True))
    m.observe(Sighting("blue", "rover1", 4.45, 7.05, 96.2, visible=True))
    assert m.best_estimate("blue").agent == "uav1"
    m.observe(Sighting("blue", "rover1", 4.50, 7.00, 96.0 + mm.ESTIMATE_FRESH_S + 0.1, visible=True))
    assert m.best_estimate("blue").agent == "rover1"
    m.observe(Sighting("blue", "uav1", 4.31, 7.19, 96.7, visible=False))   # the UAV lost sight
    assert m.best_estimate("blue").agent == "rover1"
    # a frame missed by the UAV: its confirmed estimate a moment ago still wins over the Rover's
    m.observe(Sighting("blue", "uav1", 4.40, 7.10, 98.0, visible=True))
    m.observe(Sighting("blue", "uav1", 4.40, 7.10, 98.0, visible=False))   # the next image missed it
    m.observe(Sighting("blue", "rover1", 4.70, 7.00, 98.2, visible=True))  # just re-acquired
    assert (m.best_estimate("blue").agent, m.best_estimate("blue").x) == ("uav1", 4.40)


def test_whole_mission_two_persons():
    m = machine_in(mm.SEARCH, persons=2)
    t = 10.0
    for event, color in [("uav_finds_dp", "blue"), ("rover_arrives_dp", "blue"), ("supplies_collected", ""),
                         ("supplies_delivered", "blue"), ("rover_finds_dp", "yellow"),
                         ("supplies_collected", ""), ("supplies_delivered", "yellow")]:
        t += 5.0
        assert m.handle(event, t, color).accepted, (event, m.state)
    assert m.state == mm.COMPLETE and m.rescued == ["blue", "yellow"]
    assert [e["state"] for e in m.timeline] == [
        mm.INIT, mm.TAKE_OFF, mm.SEARCH, mm.DRIVE_ROVER_TO_DP, mm.COLLECT_SUPPLIES, mm.DELIVER_SUPPLIES,
        mm.SEARCH, mm.COLLECT_SUPPLIES, mm.DELIVER_SUPPLIES, mm.COMPLETE]


@pytest.mark.parametrize("state", [s for s in mm.STATES if s not in mm.TERMINAL])
def test_abort_from_every_running_state(state):
    m = machine_in(state)
    res = m.handle("abort_command", 50.0)
    assert res.accepted and m.state == mm.ABORTED
    assert commands(res)["uav1"] == ("land", "")


# refused -----------------------------------------------------------------------------------------
REFUSED = [(event, state) for event in mm.EVENTS for state in mm.STATES
           if state not in mm.ALLOWED_FROM[event]]


@pytest.mark.parametrize("event,state", REFUSED)
def test_every_disallowed_transition_is_refused(event, state):
    m = machine_in(state)
    before = copy.deepcopy(m.to_dict())
    res = m.handle(event, 99.0, "blue", "rover1")
    assert not res.accepted
    assert state in res.reason and event in res.reason
    assert res.commands == []
    assert m.to_dict() == before  # nothing changed


def test_refused_within_allowed_state():
    m = machine_in(mm.TAKE_OFF)
    m.handle("takeoff_completed", 1.0)
    assert not m.handle("takeoff_completed", 2.0).accepted  # only once
    s = machine_in(mm.SEARCH)
    assert not s.handle("uav_finds_dp", 3.0, "").accepted  # no colour
    done = machine_in(mm.DELIVER_SUPPLIES, persons=2)
    assert not done.handle("supplies_delivered", 4.0, "yellow").accepted  # not the person served
    done.handle("supplies_delivered", 5.0, "blue")
    res = done.handle("rover_finds_dp", 6.0, "blue")
    assert not res.accepted and "already been rescued" in res.reason and done.state == mm.SEARCH
    assert not done.handle("bogus", 7.0).accepted


# TR §8.1.1 ---------------------------------------------------------------------------------------
def test_sighting_while_busy_is_driven_to_next():
    m = machine_in(mm.COLLECT_SUPPLIES, persons=2)
    m.observe(Sighting("yellow", "uav1", 5.5, 7.0, 21.0))  # the UAV sees yellow on its way
    m.handle("supplies_collected", 22.0)
    res = m.handle("supplies_delivered", 30.0, "blue")
    assert m.state == mm.SEARCH
    rover = [c for c in res.commands if c.agent == "rover1"][0]
    assert (rover.command, rover.target_color, rover.target) == ("drive_to_dp", "yellow", (5.5, 7.0, 0.0))
    assert commands(res)["uav1"] == ("search", "")
    m.sighting_visited("yellow")  # not found there: back to exploring
    assert commands(type(res)(True, "", m.state, m.search_commands(31.0)))["rover1"] == ("map_area", "")
    m.observe(Sighting("yellow", "uav1", 6.0, 7.0, 32.0))  # a newer estimate makes it a target again
    assert m.search_commands(33.0)[0].target_color == "yellow"


def test_sightings_keep_the_newest_and_ignore_lost_over_tracked():
    m = MissionMachine()
    m.observe(Sighting("blue", "rover1", 1.0, 1.0, 10.0))
    m.observe(Sighting("blue", "uav1", 2.0, 2.0, 9.0))  # older measurement
    assert m.sightings["blue"].x == 1.0
    m.observe(Sighting("blue", "uav1", 3.0, 3.0, 11.0, lost=True))
    assert m.sightings["blue"].x == 1.0
    m.observe(Sighting("blue", "uav1", 4.0, 4.0, 12.0))
    assert m.sightings["blue"].agent == "uav1" and m.sightings["blue"].x == 4.0


def test_person_lost_reacquired_carries_on():
    m = machine_in(mm.COLLECT_SUPPLIES)
    m.observe(Sighting("blue", "rover1", 6.0, 5.0, 14.0))
    assert not m.handle("person_lost", 15.0, "blue", "uav1").accepted  # the Rover tracks blue here
    res = m.handle("person_lost", 15.0, "blue", "rover1")
    assert res.accepted and m.state == mm.COLLECT_SUPPLIES
    assert commands(res) == {"rover1": ("drive_to_dp", "blue")}
    assert res.commands[0].target == (6.0, 5.0, 0.0)
    assert m.tick(40.0) is None  # within the timeout
    again = m.person_seen_again("blue", 41.0)
    assert again.accepted and commands(again) == {"rover1": ("track", "blue")}
    assert m.reacquiring_since is None and m.state == mm.COLLECT_SUPPLIES


def test_person_lost_not_reacquired_returns_to_search():
    m = MissionMachine(MachineConfig(persons=2, reacquire_timeout_s=30.0))
    for i, (event, color) in enumerate(PATHS[mm.DELIVER_SUPPLIES]):
        m.handle(event, float(i), color)
    assert m.handle("person_lost", 10.0, "blue", "rover1").accepted
    assert m.tick(39.0) is None
    res = m.tick(41.0)
    assert res.accepted and m.state == mm.SEARCH and m.current_color == ""
    assert m.timeline[-1]["event"] == "reacquire_failed"
    assert "blue" not in m.rescued


def test_reacquire_failed_refused_without_reacquisition():
    m = machine_in(mm.COLLECT_SUPPLIES)
    res = m.handle("reacquire_failed", 5.0)
    assert not res.accepted and m.state == mm.COLLECT_SUPPLIES


# resume ------------------------------------------------------------------------------------------
def test_save_and_resume(tmp_path):
    m = machine_in(mm.DRIVE_ROVER_TO_DP, persons=2)
    m.observe(Sighting("yellow", "uav1", 5.0, 6.0, 3.0))
    path = tmp_path / "run" / "mission_state.json"
    m.save(path)
    r = MissionMachine.load(path, MachineConfig(persons=2))
    assert r.to_dict() == m.to_dict()
    assert r.state == mm.DRIVE_ROVER_TO_DP and r.commands["rover1"].command == "drive_to_dp"
    assert r.handle("rover_arrives_dp", 9.0, "blue").accepted and r.state == mm.COLLECT_SUPPLIES


def test_resume_refuses_a_bad_file(tmp_path):
    path = tmp_path / "s.json"
    path.write_text('{"state": "flying"}')
    with pytest.raises(ValueError, match="flying"):
        MissionMachine.load(path)
