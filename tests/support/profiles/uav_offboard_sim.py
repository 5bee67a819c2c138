"""The UAV's offboard control against the simulated UAV, through the real mocap chain: the
simulator (with its QTM server and the UAV's flight controller behind MAVLink), the Qualisys
bridge and splitter (realistic mocap: the simulated QTM's defaults), and uav_offboard with the
world's no-fly map. For tests/integration/test_uav_offboard.py and test_uav_failsafes.py;
`camera_rate_hz` lowers the simulator's camera load (no camera is used here)."""
from launch_py.model import Arg, Profile, message
from launch_py.profiles._parts import (
    MOCAP_NODE,
    SIM_ARGS,
    UAV_NAV_ARGS,
    UAV_OFFBOARD_ARGS,
    UAV_PLUGIN,
    base_nodes,
    offboard_node,
    sim_nodes,
)


def build(a):
    a.qtm_host = "127.0.0.1"
    nodes = sim_nodes(a) + base_nodes(a, after=["simulator"])
    for node in nodes:
        if node.name == "simulator":
            node.params["camera_rate_hz"] = a.camera_rate_hz
            node.params["plugin_params"][UAV_PLUGIN]["camera_rate_hz"] = a.camera_rate_hz
        if node.name == MOCAP_NODE:
            node.ready = [message("/uav1/mocap/visual_odometry")]
    return nodes + [offboard_node(a, after=[MOCAP_NODE])]


PROFILE = Profile(
    name="uav_offboard_sim", doc="simulator + mocap chain + uav_offboard", build=build, use_sim_time=True,
    args=SIM_ARGS + [x for x in UAV_NAV_ARGS if x.name == "no_fly_map"] + UAV_OFFBOARD_ARGS + [
        Arg("camera_rate_hz", 0.2, "the simulator's camera frame rates [Hz]", type="float", min=0.1)])
