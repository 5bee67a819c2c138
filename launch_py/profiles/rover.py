"""The Rover's nodes (so far: its state estimator, SLAM, its mapper and costmaps, and its
distressed-person tracker on the forward camera)."""
from launch_py.model import Profile, message
from launch_py.profiles._parts import (
    ESTIMATION_ARGS,
    MAPPING_ARGS,
    NAVIGATION_ARGS,
    estimator_node,
    exploration_nodes,
    mapping_nodes,
    navigation_nodes,
    planner_node,
    slam_node,
    tracker_node,
)


def build(a) -> list:
    estimator = estimator_node(a)
    if a.localization_source == "mocap":
        # A scan placed before the first mocap pose is fused lands at the identity map -> odom,
        # displaced by the start pose, and leaves walls that no later ray clears: the map-frame
        # nodes start once the map EKF has fused mocap (its first /rover1/odometry/map).
        estimator.ready = [*estimator.readiness(), message("/rover1/odometry/map")]
        estimator.ready_timeout_s = 120.0
    return [estimator, slam_node(a, after=["state_estimator"]), *mapping_nodes(a, after=["state_estimator"]),
            tracker_node("rover1", "rover", machine="rover"),
            planner_node("rover1", "rover", after=["global_costmap"]),
            *navigation_nodes(a, after=["state_estimator"]),
            *exploration_nodes(a, after=["rover_navigator", "global_costmap"])]


PROFILE = Profile(name="rover", doc="Rover: state estimator (TF map, odom, base_link) + SLAM + mapper and "
                  "costmaps + dp_tracker + navigator and mode mux + explorer and agent", build=build,
                  args=ESTIMATION_ARGS + MAPPING_ARGS + NAVIGATION_ARGS, use_sim_time=True)
