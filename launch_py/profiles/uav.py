"""The UAV's nodes: its offboard control (MAVLink to the flight controller), its distressed-person
tracker on the downward camera and its navigation."""
from launch_py.model import Profile
from launch_py.profiles._parts import (
    UAV_NAV_ARGS,
    UAV_OFFBOARD_ARGS,
    offboard_node,
    tracker_node,
    uav_navigation_nodes,
)


def build(a) -> list:
    return [offboard_node(a), tracker_node("uav1", "uav", machine="uav"), *uav_navigation_nodes(a)]


PROFILE = Profile(name="uav", doc="UAV: offboard control (MAVLink) + dp_tracker on the downward camera "
                  "(mode uav) + navigation (costmap, A* planner, uav_agent)", build=build,
                  args=UAV_NAV_ARGS + UAV_OFFBOARD_ARGS, use_sim_time=True)
