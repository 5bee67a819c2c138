"""Agent reports → state-machine events (py_nodes/mission/coordinator.py)."""
from py_nodes.mission import machine as mm
from py_nodes.mission.coordinator import AgentReport, Coordinator, parse_detail
from py_nodes.mission.machine import MachineConfig, Sighting


def report(name, state, busy=False, ok=False, detail=""):
    return AgentReport(name, state, "autonomous", busy, ok, detail)


def searching(persons=2) -> Coordinator:
    c = Coordinator(config=MachineConfig(persons=persons))
    c.on_report(report("uav1", "idle"), 0.0)
    assert c.command("takeoff", 1.0).accepted
    assert not c.command("search", 1.5).accepted  # not airborne yet
    c.on_report(report("uav1", "take_off", busy=True), 2.0)
    c.on_report(report("uav1", "take_off", busy=False, ok=True), 5.0)  # the take-off's end
    assert c.m.airborne
    assert c.command("search", 6.0).accepted and c.m.state == mm.SEARCH
    return c


def test_parse_detail():
    assert parse_detail("person_found blue") == ("person_found", "blue")
    assert parse_detail("  supplies_collected ") == ("supplies_collected", "")
    assert parse_detail("") == ("", "")


def test_whole_mission_from_reports():
    c = searching()
    out = c.on_report(report("uav1", "search", busy=True, detail="person_found blue"), 10.0)
    assert c.m.state == mm.DRIVE_ROVER_TO_DP
    assert {x.agent: x.command for x in out.commands} == {"uav1": "track", "rover1": "drive_to_dp"}
    # the same detail again in the next periodic report is not a second event
    again = c.on_report(report("uav1", "track", busy=True, detail="person_found blue"), 10.5)
    assert again.results == []
    # the Rover sees the person the UAV tracks: it has arrived
    c.on_report(report("rover1", "drive_to_dp", busy=True, detail="person_found blue"), 20.0)
    assert c.m.state == mm.COLLECT_SUPPLIES
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="supplies_collected"), 30.0)
    assert c.m.state == mm.DELIVER_SUPPLIES
    c.on_report(report("uav1", "deliver_supplies", busy=True, detail="supplies_delivered blue"), 40.0)
    assert c.m.state == mm.SEARCH and c.m.rescued == ["blue"]
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found yellow"), 50.0)
    assert c.m.state == mm.COLLECT_SUPPLIES and c.m.current_color == "yellow"
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="supplies_collected"), 60.0)
    c.on_report(report("uav1", "deliver_supplies", busy=True, detail="supplies_delivered yellow"), 70.0)
    assert c.m.state == mm.COMPLETE
    assert c.m.persons["blue"].found_by == "uav1" and c.m.persons["yellow"].found_by == "rover1"


def test_person_seen_by_a_busy_agent_counts_as_found_only():
    c = searching()
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found blue"), 10.0)
    assert c.m.state == mm.COLLECT_SUPPLIES
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="person_found yellow"), 12.0)
    assert c.m.state == mm.COLLECT_SUPPLIES and c.m.current_color == "blue"
    assert c.m.persons["yellow"].found_by == "uav1" and c.m.persons_found == 2


def test_lost_then_failed_drive_returns_to_search():
    c = searching()
    c.m.observe(Sighting("blue", "rover1", 4.0, 4.0, 9.0))
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found blue"), 10.0)
    out = c.on_report(report("rover1", "track", busy=True, detail="person_lost blue"), 20.0)
    assert [x.command for x in out.commands] == ["drive_to_dp"] and c.m.reacquiring_since == 20.0
    c.on_report(report("rover1", "drive_to_dp", busy=True, detail="driving"), 21.0)
    c.on_report(report("rover1", "drive_to_dp", busy=False, ok=False, detail="no path"), 30.0)
    assert c.m.state == mm.SEARCH and c.m.current_color == ""


def test_lost_then_found_again_carries_on():
    c = searching()
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found blue"), 10.0)
    c.on_report(report("rover1", "track", busy=True, detail="person_lost blue"), 20.0)
    out = c.on_report(report("rover1", "drive_to_dp", busy=True, detail="person_found blue"), 25.0)
    assert c.m.state == mm.COLLECT_SUPPLIES and c.m.reacquiring_since is None
    assert [(x.agent, x.command) for x in out.commands] == [("rover1", "track")]


def test_failed_drive_to_a_remembered_sighting_resumes_exploring():
    c = searching()
    c.m.observe(Sighting("yellow", "uav1", 5.0, 7.0, 8.0))
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found blue"), 10.0)
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="supplies_collected"), 20.0)
    out = c.on_report(report("uav1", "deliver_supplies", busy=True, detail="supplies_delivered blue"), 30.0)
    assert [(x.agent, x.command, x.target_color) for x in out.commands][0] == ("rover1", "drive_to_dp",
                                                                              "yellow")
    c.on_report(report("rover1", "drive_to_dp", busy=True, detail="driving"), 31.0)
    out = c.on_report(report("rover1", "drive_to_dp", busy=False, ok=False, detail="not found"), 40.0)
    assert c.m.state == mm.SEARCH
    assert [(x.agent, x.command) for x in out.commands][0] == ("rover1", "map_area")


def test_rover_failed_drive_reported_as_failed_state():
    c = searching()
    c.m.observe(Sighting("blue", "uav1", 7.0, 4.0, 9.0))
    c.on_report(report("uav1", "search", busy=True, detail="person_found blue"), 10.0)
    c.on_report(report("rover1", "drive_to_dp", busy=True, detail="driving to blue"), 11.0)
    # the Rover agent reports a drive that timed out as state failed
    out = c.on_report(report("rover1", "failed", busy=False, ok=False, detail="blue not seen within 120 s"),
                      130.0)
    assert c.m.state == mm.DRIVE_ROVER_TO_DP
    assert [(x.agent, x.command, x.target) for x in out.commands] == [("rover1", "drive_to_dp",
                                                                       (7.0, 4.0, 0.0))]


def test_sighting_in_view_is_a_finding():
    c = searching()
    out = c.on_sighting(Sighting("yellow", "rover1", 3.0, 7.0, 10.0, visible=True), 10.0)
    assert c.m.state == mm.COLLECT_SUPPLIES and c.m.current_color == "yellow"
    assert {x.agent: x.command for x in out.commands} == {"rover1": "track", "uav1": "collect_supplies"}
    # a person the UAV sees while it serves yellow is only remembered
    c.on_sighting(Sighting("blue", "uav1", 7.0, 4.0, 11.0, visible=True), 11.0)
    assert c.m.state == mm.COLLECT_SUPPLIES and c.m.persons["blue"].found_by == "uav1"
    # not in view (a prediction) is no finding
    d = searching()
    d.on_sighting(Sighting("blue", "uav1", 7.0, 4.0, 10.0, visible=False), 10.0)
    assert d.m.state == mm.SEARCH and "blue" in d.m.sightings


def test_uav_rover_sighting_in_drive_is_arrival():
    c = searching()
    c.on_sighting(Sighting("blue", "uav1", 7.0, 4.0, 10.0, visible=True), 10.0)
    assert c.m.state == mm.DRIVE_ROVER_TO_DP
    c.on_sighting(Sighting("blue", "rover1", 7.1, 4.0, 20.0, visible=True), 20.0)
    assert c.m.state == mm.COLLECT_SUPPLIES


def test_uav_failed_task_and_finished_search_are_sent_again():
    c = searching()
    c.on_report(report("uav1", "search", busy=True, detail="searching"), 7.0)
    out = c.on_report(report("uav1", "search", busy=False, ok=True, detail="search_complete"), 60.0)
    assert [(x.agent, x.command) for x in out.commands] == [("uav1", "search")]
    c.on_report(report("rover1", "map_area", busy=True, detail="person_found blue"), 70.0)
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="to the supplies"), 71.0)
    out = c.on_report(report("uav1", "failed", busy=False, ok=False, detail="failed collect_supplies: x"),
                      80.0)
    assert out.commands == []                     # not at once: after a back-off
    assert c.tick(80.5).commands == []
    assert [(x.agent, x.command) for x in c.tick(81.0).commands] == [("uav1", "collect_supplies")]
    assert c.tick(81.5).commands == []           # once
    # failing again: twice the wait
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="to the supplies"), 81.2)
    c.on_report(report("uav1", "failed", busy=False, ok=False, detail="failed collect_supplies: y"), 82.0)
    assert c.tick(83.5).commands == []
    assert [x.command for x in c.tick(84.0).commands] == ["collect_supplies"]
    # a re-try that is due after the state changed is dropped
    c.on_report(report("uav1", "collect_supplies", busy=True, detail="to the supplies"), 84.2)
    c.on_report(report("uav1", "failed", busy=False, ok=False, detail="failed collect_supplies: z"), 85.0)
    assert c.command("abort", 85.5).accepted
    assert [x for x in c.tick(120.0).commands if x.command == "collect_supplies"] == []
