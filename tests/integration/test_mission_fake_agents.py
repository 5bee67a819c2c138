"""The mission node (/base/mission) against fake agents (tests/support/fake_agents_node.py), driven
through `./sar cmd`: a whole two-person mission, refused commands, the Rover losing a person, and
a restart of the state machine in the middle of the mission."""
import json
import subprocess

from tests.support.procs import REPO, VENV_PYTHON, wait_for
from tests.support.procs import capture as capture_topic

MISSION = REPO / "py_nodes" / "mission_node.py"
FAKE = REPO / "tests" / "support" / "fake_agents_node.py"


def sar_cmd(master, command):
    p = subprocess.run([str(VENV_PYTHON), "-m", "launch_py.cli", "cmd", command], env=master.env(),
                       cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=30)
    return p.returncode, p.stdout.decode()


def start_mission(master, state_file, **params):
    m = master.master()
    for k, v in {"persons": 2, "state_file": str(state_file), **params}.items():
        m.setParam(f"/base/mission/{k}", v)
    return master.start_python("mission", MISSION, "__name:=mission", "__ns:=/base")


def start_fake(master, **params):
    for k, v in params.items():
        master.master().setParam(f"/fake_agents/{k}", v)
    return master.start_python("fake_agents", FAKE, "__name:=fake_agents")


def saved(state_file):
    try:
        return json.loads(state_file.read_text())
    except (OSError, ValueError):
        return {}


def state_is(state_file, state):
    return saved(state_file).get("state") == state


def take_off_and_search(master):
    assert sar_cmd(master, "takeoff")[0] == 0
    wait_for(lambda: sar_cmd(master, "search")[0] == 0, 20.0, "search accepted after the take-off")


def test_whole_mission_with_fake_agents(ros_master, tmp_path):
    state_file = tmp_path / "mission_state.json"
    start_mission(ros_master, state_file)
    start_fake(ros_master, finds=[["uav1", "blue", 7.5, 4.5], ["rover1", "yellow", 3.0, 7.0]])
    wait_for(lambda: ros_master.service_up("/base/mission/command"), 30.0, "the mission's service")
    rc, out = sar_cmd(ros_master, "search")
    assert rc == 1 and "refused" in out and "init" in out  # no search before take-off
    take_off_and_search(ros_master)
    rc, out = sar_cmd(ros_master, "takeoff")
    assert rc == 1 and "takeoff_command is not allowed" in out
    wait_for(lambda: state_is(state_file, "complete"), 60.0, "mission complete")
    s = saved(state_file)
    assert [e["state"] for e in s["timeline"]] == [
        "init", "take_off", "search", "drive_rover_to_dp", "collect_supplies", "deliver_supplies",
        "search", "collect_supplies", "deliver_supplies", "complete"]
    assert s["rescued"] == ["blue", "yellow"]
    assert s["persons"]["blue"]["found_by"] == "uav1" and s["persons"]["yellow"]["found_by"] == "rover1"
    assert s["persons"]["blue"]["rescue_estimate"] == [7.5, 4.5]
    # the outputs: /mission/state (latched) and the last rescued person
    state = capture_topic(ros_master, "/mission/state", "sar_msgs/MissionState", 1, 10.0)[0]
    assert state.state == "complete" and state.persons_rescued == 2 and state.persons_found == 2
    assert sorted(a.name for a in state.agents) == ["rover1", "uav1"]
    assert {p.color for p in state.sightings} == {"blue", "yellow"}
    rescued = capture_topic(ros_master, "/mission/rescued", "sar_msgs/DistressedPerson", 1, 10.0)[0]
    assert rescued.color == "yellow" and abs(rescued.position.x - 3.0) < 1e-9
    rc, out = sar_cmd(ros_master, "status")
    assert rc == 0 and "state complete" in out and "rescued 2" in out
    assert sar_cmd(ros_master, "abort")[0] == 1  # nothing to abort after complete


def test_lost_person_and_restart_resumes(ros_master, tmp_path):
    state_file = tmp_path / "mission_state.json"
    mission = start_mission(ros_master, state_file)
    # the Rover finds blue itself, loses it once while the UAV collects, finds it again
    start_fake(ros_master, finds=[["rover1", "blue", 2.0, 2.0], ["uav1", "yellow", 6.0, 7.0]], lose="blue",
               delay_s=1.5)
    wait_for(lambda: ros_master.service_up("/base/mission/command"), 30.0, "the mission's service")
    take_off_and_search(ros_master)
    wait_for(lambda: any(e["event"] == "person_reacquired" for e in saved(state_file).get("events", [])),
             30.0, "the lost person seen again")
    # restart the state machine in the middle of the mission: it goes on where it was
    wait_for(lambda: saved(state_file).get("rescued") == ["blue"], 30.0, "blue rescued")
    before = saved(state_file)["state"]
    ros_master.procs.procs.remove(("mission", mission))
    from tests.support.procs import stop_process
    stop_process(mission)
    assert before in ("search", "drive_rover_to_dp", "collect_supplies", "deliver_supplies")
    start_mission(ros_master, state_file)
    wait_for(lambda: state_is(state_file, "complete"), 60.0, "mission complete after the restart")
    s = saved(state_file)
    assert s["rescued"] == ["blue", "yellow"]
    assert "resumed in state" in ros_master.procs.log("mission")
    states = [e["state"] for e in s["timeline"]]
    assert states[:6] == ["init", "take_off", "search", "collect_supplies", "deliver_supplies", "search"]
    assert states[-1] == "complete" and states.count("take_off") == 1  # not started over


def test_cmd_without_a_mission(ros_master):
    rc, out = sar_cmd(ros_master, "status")
    assert rc == 3 and "no mission runs" in out
