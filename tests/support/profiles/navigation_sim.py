"""The Rover's navigation on the simulator for tests/integration/test_navigation_sim.py: the
mapping_mocap chain (simulator with realistic mocap, Qualisys bridge and splitter, state
estimator owning TF map -> rover1/odom -> rover1/base_link, mapper and costmaps), a planner
(`planner:=standin`: tests/support/planner_standin_node.py, grid A*; `planner:=real`: the
project's planner node, when built), the navigator and the mode mux."""
from launch_py.model import Arg, Node, Profile, service
from launch_py.profiles._parts import NAVIGATION_ARGS, navigation_nodes
from tests.support.profiles import mapping_mocap


def build(a):
    nodes = mapping_mocap.build(a)
    if a.planner == "standin":
        planner = Node("planner", py="tests/support/planner_standin_node.py", ns="/rover1", machine="rover",
                       after=["global_costmap"], ready=[service("/rover1/planner/make_plan")])
    else:
        # unknown space as free, as the stand-in: the test's box B lies in the start's scan shadow
        planner = Node("planner", cpp="planner", ns="/rover1", machine="rover",
                       schema="cpp_nodes/planning/config/planner.yaml", after=["global_costmap"],
                       params={"allow_unknown": True, "seed": 1},  # reproducible plans
                       ready=[service("/rover1/planner/make_plan")])
    nav = navigation_nodes(a, after=["planner", "local_costmap"])
    for node in nav:
        if node.name == "rover_navigator":
            node.params["replan_period_s"] = a.replan_period_s
    return nodes + [planner, *nav]


PROFILE = Profile(
    name="navigation_sim", doc="mapping_mocap + planner + navigator + mode mux", build=build,
    use_sim_time=True,
    args=mapping_mocap.PROFILE.args + NAVIGATION_ARGS + [
        Arg("planner", "standin", "standin (test grid A*) or real (cpp_nodes/planning)",
            choices=("standin", "real")),
        Arg("replan_period_s", 5.0, "the navigator's periodic replanning [s]; 0 = only when the path is "
            "blocked", type="float", min=0.0)])
