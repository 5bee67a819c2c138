"""The Rover's explorer and agent on the simulator, for tests/integration/test_exploration_sim.py,
tests/integration/test_rover_agent.py and `./sar bench exploration`: the navigation_sim chain
(simulator with realistic mocap, Qualisys bridge and splitter, state estimator, mapper and
costmaps, a planner, the navigator and the mode mux) plus the explorer and the rover agent, and with
`tracker` the Rover's dp_tracker (the camera at `camera_rate_hz`)."""
from launch_py.model import Arg, Profile
from launch_py.profiles._parts import exploration_nodes, tracker_node
from tests.support.profiles import navigation_sim


def build(a):
    nodes = navigation_sim.build(a)
    for node in nodes:
        if node.name == "simulator":
            node.params["person_driver"] = a.person_driver
        if node.name == "rover_navigator" and a.nav_max_speed_mps > 0:
            node.params["max_speed_mps"] = a.nav_max_speed_mps
    extra = []
    if a.tracker:
        tracker = tracker_node("rover1", "rover", machine="rover", after=["state_estimator"])
        # the simulator's images are less noisy than the report's R = I assumes (docs/vision.md)
        tracker.params.update({"ekf_r": [0.0025, 0.0025], "ekf_q": [0.001, 0.001, 0.1, 0.1, 0.1]})
        extra.append(tracker)
    return nodes + extra + exploration_nodes(a, after=["rover_navigator", "global_costmap"])


PROFILE = Profile(
    name="exploration_sim", doc="navigation_sim + explorer + rover agent (+ dp_tracker)", build=build,
    use_sim_time=True,
    args=navigation_sim.PROFILE.args + [
        Arg("tracker", False, "also run the Rover's dp_tracker", type="bool"),
        Arg("person_driver", "internal", "the simulator's person_driver: internal (they move from the "
            "start) or external (they wait for sim/person_driver_node.py)", choices=("internal", "external")),
        Arg("nav_max_speed_mps", 0.0, "the navigator's max_speed_mps; 0 = its default", type="float",
            min=0.0)])
