"""The whole mission on the simulator: sim + base (mocap) + the rover profile + the uav profile +
the mission state machine. Composed of the other profiles' build functions, so a node added to
the rover or uav profile is part of the mission too. Node names that two parts share (each agent
has a dp_tracker and a planner) get the agent's namespace as a suffix as the profile's key in the
part that comes second (dependencies inside that part follow it); the ROS node name stays."""
from dataclasses import replace

from launch_py.model import Profile
from launch_py.profiles import rover as rover_profile
from launch_py.profiles import uav as uav_profile
from launch_py.profiles._parts import (
    BASE_ARGS,
    MISSION_ARGS,
    MOCAP_NODE,
    SIM_ARGS,
    base_nodes,
    exploration_nodes,
    mission_nodes,
    sim_nodes,
)
from sar_common.simclock import CLOCK_REMAP

# nodes on the simulator's coarse clock (sar_common/simclock.py): timers of a few Hz, outputs stamped
# with their inputs' stamps or coarser than 50 ms (the Rover agent times a person's movement by the
# estimates' stamps; the C++ mapper, costmaps and planners run timers of 1-5 Hz or on request, the
# trackers on their images' stamps); the others need the fine /clock (control loops at 15-20 Hz,
# PIDs timed by arrival, the Qualisys bridge's clock mapping, latency statistics, rosbag's message
# times). Every /clock costs a subscriber ~0.1 ms of CPU (a wake-up; docs/mission.md, Figures)
COARSE_CLOCK_NODES = ("state_estimator", "explorer", "rover_agent", "uav_costmap", "mission",
                      "mapper", "global_costmap", "local_costmap", "planner", "planner_uav1",
                      "dp_tracker", "dp_tracker_uav1")


def merge(groups: list[list]) -> list:
    """Concatenates node groups, renaming a group's nodes whose names an earlier group has."""
    out, names = [], set()
    for group in groups:
        renames = {n.name: f"{n.name}_{n.ns.strip('/').replace('/', '_')}" for n in group if n.name in names}
        for n in group:
            if n.name in renames:
                n = replace(n, name=renames[n.name], ros_name=n.ros_name or n.name)
            n = replace(n, after=[renames.get(d, d) for d in n.after])
            names.add(n.name)
            out.append(n)
    return out


def build(a) -> list:
    a.qtm_host = "127.0.0.1"
    sim = sim_nodes(a)
    base = base_nodes(a, after=["simulator"])
    agents = []
    for group in (rover_profile.PROFILE.build(a), uav_profile.PROFILE.build(a)):
        for n in group:  # the agents' parts run once the simulator is up
            if n.name == "state_estimator" and a.localization_source == "mocap":
                n.after = [MOCAP_NODE]  # mocap flows before the map EKF starts
            elif not n.after:
                n.after = ["simulator"]
        agents.append(group)
    rover_names = {n.name for n in agents[0]}
    if "rover_agent" not in rover_names:  # the Rover's explorer and agent, unless its profile has them
        agents[0] += exploration_nodes(a, after=["rover_navigator"] if "rover_navigator" in rover_names
                                       else ["simulator"])
    nodes = merge([sim + base, *agents]) + mission_nodes(a, after=["simulator"])
    for n in nodes:
        # SLAM's 20 Hz map -> odom timer needs the fine clock when it owns that transform
        if n.name in COARSE_CLOCK_NODES or (n.name == "slam" and a.localization_source != "slam"):
            n.remap = {**n.remap, **CLOCK_REMAP}
    return nodes


def _args() -> list:
    seen, out = set(), []
    for arg in SIM_ARGS + BASE_ARGS + rover_profile.PROFILE.args + uav_profile.PROFILE.args + MISSION_ARGS:
        if arg.name not in seen:
            seen.add(arg.name)
            out.append(arg)
    return out


PROFILE = Profile(name="mission", build=build,
                  doc="the whole mission: sim + base + rover + uav + the mission state machine",
                  args=_args(), use_sim_time=True)
