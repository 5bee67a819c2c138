"""The mode mux on the simulator for tests/integration/test_mode_mux.py: the simulator (no UAV, a
slow camera), the state estimator without localisation (its /rover1/odometry/filtered drives the
motor controller) and the mode mux with an RC receiver."""
from launch_py.model import Profile
from launch_py.profiles import estimation
from launch_py.profiles._parts import navigation_nodes


def build(a):
    a.mocap, a.mocap_topic, a.localization_source, a.uav = False, "", "none", False
    nodes = estimation.build(a)
    for node in nodes:
        if node.name == "simulator":
            node.params["camera_rate_hz"] = 0.2
    a.rc_receiver = True
    mux = [n for n in navigation_nodes(a, after=["state_estimator"]) if n.name == "mode_mux"]
    return nodes + mux


PROFILE = Profile(name="mode_mux_sim", doc="simulator + state estimator + mode mux with an RC receiver",
                  build=build, use_sim_time=True, args=[a for a in estimation.PROFILE.args])
