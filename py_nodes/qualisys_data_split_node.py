"""qualisys_data_split (TR §4.2.1-4.2.3): routes the bodies of each sar_msgs/MocapFrame by name to
their agents: a rover gets nav_msgs/Odometry in the map frame, a UAV sar_msgs/VisualOdometry in
FRD. Publishes the latency of each frame: ROS time at output - the frame's stamp. The work is
py_nodes/qualisys/split_ros.py's, which the Qualisys bridge can also do itself (`split: true`)."""
import rospy
from sar_msgs.msg import MocapFrame

from py_nodes.qualisys.split_ros import SCHEMA, SplitOutput
from py_nodes.qualisys.splitter import RawBody
from sar_common.ros_subscribe import StreamSubscriber
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node


def main() -> None:
    init_node("qualisys_data_split")
    p = read_node_params(SCHEMA)
    try:
        out = SplitOutput(p)
    except ValueError as err:
        rospy.logfatal(f"bad parameters: {err}")
        raise SystemExit(2) from err

    def on_frame(frame: MocapFrame) -> None:
        bodies = [RawBody(b.name, b.tracked, (b.position_mm.x, b.position_mm.y, b.position_mm.z),
                          (b.orientation.x, b.orientation.y, b.orientation.z, b.orientation.w))
                  for b in frame.bodies]
        out.publish(bodies, frame.header.stamp, frame.frame_number)

    # 0.1 s of 100 Hz frames: rospy keeps the newest this many of what one read of the socket
    # brings, so a backlog (the process starved of CPU) is dropped instead of sent on a second late
    StreamSubscriber(p.frame_topic, MocapFrame, on_frame, queue_size=10)
    rospy.loginfo(f"qualisys_data_split: {p.frame_topic} -> {out.describe()}")
    rospy.spin()


if __name__ == "__main__":
    main()
