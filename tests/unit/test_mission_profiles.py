"""The mission's launch profiles: the simulated mission composed of the other profiles, and the
hardware profiles with device drivers in place of the simulator (checked as the launcher checks a
profile before anything starts: names, dependencies, parameters against the schemas)."""
import pytest

from launch_py.model import ProfileError
from launch_py.profiles._hardware import frames
from launch_py.profiles_index import load_profile


def nodes_of(name, *overrides):
    p = load_profile(name)
    return {n.name: n for n in p.nodes(p.parse_args(list(overrides)))}


def test_mission_profile_has_every_part_once():
    nodes = nodes_of("mission")
    for name in ("simulator", "qualisys_bridge", "state_estimator", "mapper", "mission"):
        assert name in nodes
    fqns = [n.fqn for n in nodes.values()]
    assert len(fqns) == len(set(fqns))
    # each agent's tracker keeps its ROS name; only the profile's key differs
    trackers = sorted(n.fqn for n in nodes.values() if (n.ros_name or n.name) == "dp_tracker")
    assert trackers == ["/rover1/dp_tracker", "/uav1/dp_tracker"]
    assert nodes["mission"].resolved_params()["persons"] == 2
    assert nodes["state_estimator"].after == ["qualisys_bridge"]


def test_the_slow_nodes_run_on_the_coarse_clock_and_only_they():
    """sar_common/simclock.py: the nodes of COARSE_CLOCK_NODES get /clock:=/clock_coarse; control
    loops (navigator, mode mux, UAV agent, offboard) and the Qualisys bridge keep the fine clock."""
    from launch_py.profiles.mission import COARSE_CLOCK_NODES
    nodes = nodes_of("mission")
    coarse = {name for name, n in nodes.items() if n.remap.get("/clock") == "/clock_coarse"}
    assert coarse == set(COARSE_CLOCK_NODES) | {"slam"}   # SLAM mapping only (mocap localisation)
    for name in ("rover_navigator", "mode_mux", "uav_agent", "uav_offboard", "qualisys_bridge"):
        assert "/clock" not in nodes[name].remap, name
    # SLAM owning map -> odom stamps it from a 20 Hz timer: the fine clock
    assert "/clock" not in nodes_of("mission", "localization_source:=slam")["slam"].remap


def test_mission_profile_arguments():
    nodes = nodes_of("mission", "persons:=3", "world:=corridors")
    assert nodes["mission"].resolved_params()["persons"] == 3
    assert nodes["simulator"].resolved_params()["world"] == "corridors"
    with pytest.raises(ProfileError, match="persons"):
        nodes_of("mission", "persons:=0")


@pytest.mark.parametrize("name,devices,machine", [
    ("hw_rover", {"lidar": "/rover1/scan", "rover_camera": "/rover1/camera/image_raw",
                  "arduino": "/rover1/wheel_odom"}, "rover"),
    ("hw_uav", {"uav_camera": "/uav1/camera/image_raw"}, "uav"),
])
def test_hardware_profiles_swap_the_simulator_for_devices(name, devices, machine):
    nodes = nodes_of(name)
    assert "simulator" not in nodes
    assert not load_profile(name).use_sim_time
    for dev, contract in devices.items():
        assert dev in nodes and nodes[dev].cmd, dev
        assert contract in [r.name for r in nodes[dev].ready]
        assert nodes[dev].machine == machine
    assert all(n.machine == machine for n in nodes.values())


def test_hardware_base_profile():
    nodes = nodes_of("hw_base", "qtm_host:=10.0.0.5")
    assert set(nodes) == {"qualisys_bridge", "mission"}
    assert nodes["qualisys_bridge"].resolved_params()["host"] == "10.0.0.5"


def test_device_command_and_frames_are_checked():
    with pytest.raises(ProfileError, match="lidar"):
        nodes_of("hw_rover", "lidar_cmd:=")
    assert frames("a b 1 2 3 0 0 0; c d 0 0 0 1 0 0", "x") == [["a", "b", 1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
                                                              ["c", "d", 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]]
    with pytest.raises(ProfileError, match="parent child"):
        frames("a b 1 2", "rover_frames")
