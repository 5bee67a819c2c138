"""The Base Station: Qualisys bridge and splitter (the mission state machine joins it later)."""
from launch_py.model import Profile
from launch_py.profiles._parts import BASE_ARGS, base_nodes

PROFILE = Profile(name="base", doc="Base Station: Qualisys bridge, routing the bodies to the agents",
                  build=base_nodes, args=BASE_ARGS, use_sim_time=False)
