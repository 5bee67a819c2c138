"""The UAV's mission parts on the simulator, for tests/support/uav_mission.py: the simulator (with
its UAV, flight controller and QTM server), the Base Station's Qualisys bridge and splitter, the
uav profile (offboard node at `fcu_url`, dp_tracker, costmap, planner, uav_agent), and a stand-in for
the Rover's tracker (tests/support/rover_dp_standin_node.py: /rover1/dp_state from ground truth,
with noise) since the Rover is not driven here. With `planner_standin` the grid planner is the
test stand-in (tests/support/uav_planner_standin_node.py), for a tree whose C++ planner is not
built. `camera_rate_hz` and `lidar_rate_hz` lower the Rover's sensors (unused here);
`uav_camera_rate_hz` and `tracker:=false` spare the UAV's camera and tracker where a test does not
use them."""
from launch_py.model import Arg, Node, Profile, message, topic
from launch_py.profiles import uav
from launch_py.profiles._parts import BASE_ARGS, MOCAP_NODE, SIM_ARGS, UAV_PLUGIN, base_nodes, sim_nodes


def build(a):
    a.qtm_host = "127.0.0.1"
    nodes = sim_nodes(a) + base_nodes(a, after=["simulator"])
    for n in nodes:
        if n.name == "simulator":
            n.params["camera_rate_hz"] = a.camera_rate_hz
            n.params["lidar_rate_hz"] = a.lidar_rate_hz
            n.params["plugin_params"][UAV_PLUGIN]["camera_rate_hz"] = a.uav_camera_rate_hz
        if n.name == MOCAP_NODE:
            n.ready = [message("/uav1/mocap/visual_odometry")]
    for n in uav.PROFILE.build(a):
        if n.name == "dp_tracker" and not a.tracker:
            continue
        if n.name == "uav_offboard":
            n.after = [MOCAP_NODE]
        if not n.after:
            n.after = ["simulator"]
        if n.name == "planner" and a.planner_standin:
            n = Node("planner", py="tests/support/uav_planner_standin_node.py", ns="/uav1", machine="uav",
                     after=n.after, ready=[topic("/uav1/planner/plan")])
        nodes.append(n)
    nodes.append(Node("rover_dp_standin", py="tests/support/rover_dp_standin_node.py", ns="/rover1",
                      after=["simulator"], params={"noise_m": a.dp_noise_m},
                      ready=[topic("/rover1/dp_state")]))
    for n in nodes:   # a machine shared with other work starts Python nodes slowly
        n.ready_timeout_s = max(n.ready_timeout_s, 180.0)
    return nodes


PROFILE = Profile(
    name="uav_mission_parts", doc="sim + mocap + uav offboard + uav profile + Rover tracker stand-in",
    build=build, use_sim_time=True,
    args=SIM_ARGS + BASE_ARGS[:1] + [a for a in uav.PROFILE.args if a.name != "world"] + [
        Arg("camera_rate_hz", 0.2, "the simulator's Rover camera rate [Hz]", type="float", min=0.1),
        Arg("lidar_rate_hz", 10.0, "the Rover LIDAR rate [Hz] (unused here)", type="float", min=0.1),
        Arg("uav_camera_rate_hz", 15.0, "the UAV camera's rate [Hz]", type="float", min=0.1),
        Arg("tracker", True, "run the UAV's dp_tracker (person_found events)", type="bool"),
        Arg("planner_standin", False, "the test's grid planner instead of the C++ one", type="bool"),
        Arg("dp_noise_m", 0.03, "std of the Rover tracker stand-in's position noise [m]", type="float",
            min=0.0)])
