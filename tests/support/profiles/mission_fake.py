"""`./sar mission --profile tests/support/profiles/mission_fake.py`: the simulator and the mission
state machine with fake agents (tests/support/fake_agents_node.py) in place of the Rover's and the
UAV's nodes, to test `./sar mission` itself (launch, record, progress, report) in little time."""
from launch_py.model import Arg, Node, Profile, topic
from launch_py.profiles._parts import MISSION_ARGS, SIM_ARGS, mission_nodes, sim_nodes


def build(a):
    a.uav = False
    fake = Node("fake_agents", py="tests/support/fake_agents_node.py", ns="/", after=["simulator"],
                params={"finds": [["uav1", "blue", 7.5, 4.5], ["rover1", "yellow", 3.0, 7.0]],
                        "delay_s": a.fake_delay_s},
                ready=[topic("/uav1/agent_state")])
    return sim_nodes(a) + [fake] + mission_nodes(a, after=["simulator"])


PROFILE = Profile(name="mission_fake", doc="simulator + mission + fake agents (tests)", build=build,
                  use_sim_time=True,
                  args=SIM_ARGS + MISSION_ARGS + [Arg("fake_delay_s", 3.0, "sim seconds each fake task takes",
                                                      type="float", min=0.1)])
