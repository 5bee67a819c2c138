"""The Rover mapping with motion capture as its localisation: the `estimation` profile (simulator
with its QTM server, the Qualisys bridge and splitter, the state estimator owning TF map ->
rover1/odom -> rover1/base_link) plus the mapper and both costmaps. For
tests/support/mapping_mocap.py; `camera_rate_hz` lowers the simulator's camera load (no camera is
used here).

The mapper starts once the Rover's motion capture flows (a first message on /rover1/mocap/odom):
until the map EKF has its first mocap pose, map -> rover1/odom is the identity (the map anchored
at the odom origin), and scans inserted then would be mapped displaced by the start pose for good."""
from launch_py.model import Arg, Profile, message
from launch_py.profiles import estimation
from launch_py.profiles._parts import MAPPING_ARGS, MOCAP_NODE, mapping_nodes


def build(a):
    nodes = estimation.build(a)
    for node in nodes:
        if node.name == "simulator":
            node.params["camera_rate_hz"] = a.camera_rate_hz
        if node.name == MOCAP_NODE:
            node.ready = [message("/rover1/mocap/odom")]
    return nodes + mapping_nodes(a, after=["state_estimator", MOCAP_NODE])


PROFILE = Profile(
    name="mapping_mocap", doc="estimation (mocap) + mapper + costmaps", build=build, use_sim_time=True,
    args=estimation.PROFILE.args + MAPPING_ARGS + [
        Arg("camera_rate_hz", 0.2, "the simulator's camera frame rate [Hz]", type="float", min=0.1)])
