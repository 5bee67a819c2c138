"""The real Base Station (machine base): the Qualisys bridge to the arena's QTM host, the splitter
and the mission state machine; starts the master the Rover and the UAV join:
    ROS_IP=<base ip> ./sar launch hw_base qtm_host:=<QTM host> --machine base --master-port 11311
then, on the same host: ./sar cmd takeoff, ./sar cmd search."""
from launch_py.model import Profile
from launch_py.profiles._parts import BASE_ARGS, MISSION_ARGS, MOCAP_NODE, base_nodes, mission_nodes


def build(a) -> list:
    return base_nodes(a) + mission_nodes(a, after=[MOCAP_NODE])


PROFILE = Profile(name="hw_base", doc="the real Base Station: Qualisys bridge (routing the bodies) + mission",
                  build=build, args=BASE_ARGS + MISSION_ARGS, use_sim_time=False)
