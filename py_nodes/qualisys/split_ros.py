"""The ROS side of qualisys_data_split (TR §4.2.1-4.2.3): publishes the routed bodies of a frame —
a rover's nav_msgs/Odometry in the map frame, a UAV's sar_msgs/VisualOdometry in FRD — and the
latency of each frame (ROS time at output - the frame's stamp). Used by the splitter node on
/base/qualisys/frame, and by the Qualisys bridge itself with `split: true` (no hop between them)."""
from __future__ import annotations

import math
import statistics
from types import SimpleNamespace

import rospy
from nav_msgs.msg import Odometry
from sar_msgs.msg import VisualOdometry
from std_msgs.msg import Float64

from py_nodes.qualisys.splitter import RoverPose, Splitter, parse_mapping
from sar_common.params import ParamSchema
from sar_common.ros_publish import StreamPublisher

SCHEMA = __file__.rsplit("/", 2)[0] + "/config/qualisys_data_split.yaml"
NAN = float("nan")


def split_params(values: dict, where: str = "split_params: ") -> SimpleNamespace:
    """The splitter's parameters from a dict, its schema's defaults for what is missing; a bad or
    unknown one raises ParamError (a ValueError) naming it."""
    return SimpleNamespace(**ParamSchema.from_yaml(SCHEMA).resolve(dict(values), where))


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


class SplitOutput:
    """Routes each frame's bodies (objects with name, tracked, position_mm, orientation) to the
    agents' topics. Raises ValueError on bad parameters."""

    def __init__(self, p: SimpleNamespace):
        self.p = p
        self.splitter = Splitter(parse_mapping(p.mapping), p.negate_quaternion_vector)
        self.pubs = {}
        for body, kind in self.splitter.mapping.items():
            if kind == "rover":
                self.pubs[body] = StreamPublisher(p.rover_topic.format(body=body), Odometry)
            else:
                self.pubs[body] = StreamPublisher(p.uav_topic.format(body=body), VisualOdometry)
        self.latency_pub = StreamPublisher(p.latency_topic, Float64) if p.latency_topic else None
        self.pos_var, self.rot_var = p.position_stddev_m ** 2, p.orientation_stddev_rad ** 2
        self.window: list[float] = []
        self.last_log = rospy.Time.now()

    def describe(self) -> str:
        return ", ".join(f"{b} ({k})" for b, k in self.splitter.mapping.items())

    def publish(self, bodies, stamp, frame_number: int) -> None:
        p = self.p
        try:
            outputs, unknown = self.splitter.split(bodies)
        except ValueError as err:  # a degenerate quaternion from the source
            rospy.logwarn_throttle(5.0, f"frame {frame_number} dropped: {err}")
            return
        for name in unknown:
            rospy.logwarn(f"ignoring motion-capture body '{name}': not in the mapping")
        for out in outputs:
            if isinstance(out, RoverPose):
                msg = rover_odometry(out, stamp, p.map_frame, p.rover_child_frame.format(body=out.body),
                                     self.pos_var, self.rot_var)
            else:
                msg = uav_visual_odometry(out, stamp, p.uav_frame_id)
            self.pubs[out.body].publish(msg)
        if outputs:
            self._latency(stamp)

    def _latency(self, stamp) -> None:
        # the frame's stamp is its capture time on the ROS clock (the bridge's `stamp: mapped`)
        now = rospy.Time.now()
        latency = (now - stamp).to_sec()
        if self.latency_pub is not None:
            self.latency_pub.publish(Float64(latency))
        self.window.append(latency)
        if self.p.latency_log_period_s > 0 and (now - self.last_log).to_sec() >= self.p.latency_log_period_s:
            ordered = sorted(self.window)
            p95 = ordered[min(len(ordered) - 1, math.ceil(0.95 * len(ordered)) - 1)]
            rospy.loginfo(f"mocap latency over {len(ordered)} frames: mean "
                          f"{statistics.fmean(ordered) * 1e3:.2f} ms, p95 {p95 * 1e3:.2f} ms, "
                          f"max {ordered[-1] * 1e3:.2f} ms")
            self.window.clear()
            self.last_log = now
