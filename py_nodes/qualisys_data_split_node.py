"""qualisys_data_split (TR §4.2.1-4.2.3): routes the bodies of each sar_msgs/MocapFrame by name to
their agents: a rover gets nav_msgs/Odometry in the map frame, a UAV sar_msgs/VisualOdometry in
FRD. Publishes the latency of each frame: ROS time at output - the frame's stamp."""
import math
import statistics

import rospy
from nav_msgs.msg import Odometry
from sar_msgs.msg import MocapFrame, VisualOdometry
from std_msgs.msg import Float64

from py_nodes.qualisys.splitter import RawBody, RoverPose, Splitter, parse_mapping
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import StreamSubscriber
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = __file__.rsplit("/", 1)[0] + "/config/qualisys_data_split.yaml"
NAN = float("nan")


def rover_odometry(pose: RoverPose, stamp, frame_id: str, child: str, pos_var: float,
                   rot_var: float) -> Odometry:
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.child_frame_id = child
    pp, o = msg.pose.pose.position, msg.pose.pose.orientation
    pp.x, pp.y, pp.z = pose.position_m
    o.x, o.y, o.z, o.w = pose.orientation
    cov = [0.0] * 36
    for i in range(3):
        cov[i * 7] = pos_var
        cov[(i + 3) * 7] = rot_var
    msg.pose.covariance = cov
    twist_cov = [0.0] * 36
    for i in range(6):
        twist_cov[i * 7] = 1e6  # motion capture measures no velocity
    msg.twist.covariance = twist_cov
    return msg


def uav_visual_odometry(pose, stamp, frame_id: str) -> VisualOdometry:
    msg = VisualOdometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.position.x, msg.position.y, msg.position.z = pose.position_m
    o = msg.orientation
    o.x, o.y, o.z, o.w = pose.orientation
    msg.velocity.x = msg.velocity.y = msg.velocity.z = NAN
    msg.angular_velocity.x = msg.angular_velocity.y = msg.angular_velocity.z = NAN
    msg.pose_covariance = [NAN] + [0.0] * 20
    return msg


def main() -> None:
    init_node("qualisys_data_split")
    p = read_node_params(SCHEMA)
    try:
        splitter = Splitter(parse_mapping(p.mapping), p.negate_quaternion_vector)
    except ValueError as err:
        rospy.logfatal(f"bad parameters: {err}")
        raise SystemExit(2) from err
    pubs = {}
    for body, kind in splitter.mapping.items():
        if kind == "rover":
            pubs[body] = StreamPublisher(p.rover_topic.format(body=body), Odometry)
        else:
            pubs[body] = StreamPublisher(p.uav_topic.format(body=body), VisualOdometry)
    latency_pub = StreamPublisher(p.latency_topic, Float64) if p.latency_topic else None
    pos_var, rot_var = p.position_stddev_m ** 2, p.orientation_stddev_rad ** 2
    window: list[float] = []
    last_log = [rospy.Time.now()]

    def on_frame(frame: MocapFrame) -> None:
        bodies = [RawBody(b.name, b.tracked, (b.position_mm.x, b.position_mm.y, b.position_mm.z),
                          (b.orientation.x, b.orientation.y, b.orientation.z, b.orientation.w))
                  for b in frame.bodies]
        try:
            outputs, unknown = splitter.split(bodies)
        except ValueError as err:  # a degenerate quaternion from the source
            rospy.logwarn_throttle(5.0, f"frame {frame.frame_number} dropped: {err}")
            return
        for name in unknown:
            rospy.logwarn(f"ignoring motion-capture body '{name}': not in the mapping")
        stamp = frame.header.stamp
        for out in outputs:
            if isinstance(out, RoverPose):
                msg = rover_odometry(out, stamp, p.map_frame, p.rover_child_frame.format(body=out.body),
                                     pos_var, rot_var)
            else:
                msg = uav_visual_odometry(out, stamp, p.uav_frame_id)
            pubs[out.body].publish(msg)
        if not outputs:
            return
        # the frame's stamp is its capture time on the ROS clock (the bridge's `stamp: mapped`)
        now = rospy.Time.now()
        latency = (now - stamp).to_sec()
        if latency_pub is not None:
            latency_pub.publish(Float64(latency))
        window.append(latency)
        if p.latency_log_period_s > 0 and (now - last_log[0]).to_sec() >= p.latency_log_period_s:
            ordered = sorted(window)
            p95 = ordered[min(len(ordered) - 1, math.ceil(0.95 * len(ordered)) - 1)]
            rospy.loginfo(f"mocap latency over {len(ordered)} frames: mean "
                          f"{statistics.fmean(ordered) * 1e3:.2f} ms, p95 {p95 * 1e3:.2f} ms, "
                          f"max {ordered[-1] * 1e3:.2f} ms")
            window.clear()
            last_log[0] = now

    # 0.1 s of 100 Hz frames: rospy keeps the newest this many of what one read of the socket
    # brings, so a backlog (the process starved of CPU) is dropped instead of sent on a second late
    StreamSubscriber(p.frame_topic, MocapFrame, on_frame, queue_size=10)
    rospy.loginfo(f"qualisys_data_split: {p.frame_topic} -> "
                  + ", ".join(f"{b} ({k})" for b, k in splitter.mapping.items()))
    rospy.spin()


if __name__ == "__main__":
    main()
