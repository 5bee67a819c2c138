"""state_estimator (TR §5.2.2, robot_localization's dual EKF): wheel odometry twist + IMU yaw rate →
/rover1/odometry/filtered and TF odom → base_link (continuous); with `localization_source: mocap`
also motion capture → /rover1/odometry/map and TF map → odom. One node runs both filters so that
both see each measurement once and map ← odom is computed from the two at one stamp
(py_nodes/estimation holds the logic; docs/estimation.md)."""
import math
import threading

import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from tf2_msgs.msg import TFMessage

from py_nodes.estimation.fusion import SCHEMA, Estimator, EstimatorConfig, Output, StampOrder
from sar_common.frames import quat_from_yaw, yaw_of_quat
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import StreamSubscriber
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node


def transform(parent: str, child: str, stamp, pose) -> TransformStamped:
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
    r = t.transform.rotation
    r.x, r.y, r.z, r.w = quat_from_yaw(pose[2])
    return t


def odometry(frame: str, child: str, stamp, pose, cov, twist=None) -> Odometry:
    """nav_msgs/Odometry of a planar pose with the (x, y, yaw) block of the covariance; the
    unestimated z, roll, pitch get a large variance."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame, child
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y = pose[0], pose[1]
    q.x, q.y, q.z, q.w = quat_from_yaw(pose[2])
    c = [0.0] * 36
    idx = (0, 1, 5)  # x, y, yaw in the 6x6 (x y z roll pitch yaw)
    for i in range(3):
        for j in range(3):
            c[idx[i] * 6 + idx[j]] = float(cov[i, j])
    c[14] = c[21] = c[28] = 1e6
    msg.pose.covariance = c
    tc = [0.0] * 36
    tc[0], tc[35] = float(cov[3, 3]), float(cov[4, 4])
    tc[7] = tc[14] = tc[21] = tc[28] = 1e6
    msg.twist.covariance = tc
    if twist is not None:
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = twist
    return msg


class StateEstimatorNode:
    def __init__(self, p):
        self.p = p
        self.est = Estimator(EstimatorConfig.from_params(vars(p)))
        self.lock = threading.Lock()  # rospy runs each subscription in its own thread
        self.order = StampOrder(p.reorder_window_s)
        self.tf_pub = StreamPublisher("/tf", TFMessage)   # high-rate streams: sar_common/ros_publish.py
        self.filtered_pub = StreamPublisher(p.filtered_topic, Odometry)
        mocap = p.localization_source == "mocap"
        self.map_pub = (StreamPublisher(p.map_topic, Odometry)
                        if mocap and p.map_topic else None)
        self._last_stats = rospy.Time.now()
        self._last_stamp = -math.inf   # of the last output: tf2 warns of (and drops) a repeated stamp
        self._restarts = 0
        # ~0.1 s of each stream (50 Hz odometry, 100 Hz IMU and mocap): rospy keeps the newest this
        # many of what one read of the socket brings, so a backlog (a process starved of CPU) is
        # dropped at once instead of being fused a second late, and replayed
        StreamSubscriber(p.odom_topic, Odometry, self.on_odom, queue_size=5)
        StreamSubscriber(p.imu_topic, Imu, self.on_imu, queue_size=10)
        if mocap:
            StreamSubscriber(p.mocap_topic, Odometry, self.on_mocap, queue_size=10)
        rospy.loginfo(f"state_estimator: {p.odom_topic} + {p.imu_topic}"
                      + (f" + {p.mocap_topic}" if mocap else "")
                      + f"; map -> odom owned by {p.localization_source}")

    def on_odom(self, msg: Odometry) -> None:
        c = msg.twist.covariance
        stamp = msg.header.stamp.to_sec()
        v, w = msg.twist.twist.linear.x, msg.twist.twist.angular.z
        self.fuse("odom", stamp, (self.est.add_twist, (stamp, v, w, c[0], c[35])))

    def on_imu(self, msg: Imu) -> None:
        var = msg.angular_velocity_covariance[8]
        if not var > 0.0:  # 0 = unknown, -1 = not provided
            var = self.p.gyro_default_std ** 2
        stamp = msg.header.stamp.to_sec()
        self.fuse("imu", stamp, (self.est.add_gyro, (stamp, msg.angular_velocity.z, var)))

    def on_mocap(self, msg: Odometry) -> None:
        pp, q, c = msg.pose.pose.position, msg.pose.pose.orientation, msg.pose.covariance
        if not (math.isfinite(pp.x) and math.isfinite(pp.y) and math.isfinite(q.w)):
            return  # a body the cameras do not see
        cov3 = [[c[0], c[1], c[5]], [c[6], c[7], c[11]], [c[30], c[31], c[35]]]
        stamp = msg.header.stamp.to_sec()
        yaw = yaw_of_quat((q.x, q.y, q.z, q.w))
        self.fuse("mocap", stamp, (self.est.add_mocap, (stamp, pp.x, pp.y, yaw, cov3)))

    def fuse(self, stream: str, stamp: float, call) -> None:
        """Queues one measurement, fuses what StampOrder releases in stamp order and publishes
        the newest output if one is due."""
        resets = 0
        with self.lock:
            self.order.push(stream, stamp, call)
            for add, args in self.order.pop_ready():
                resets += add(*args) == "reset"
            out = self.est.output() if self.est.output_due() else None
        if resets:
            rospy.logwarn("state_estimator: motion capture disagreed with the map EKF for "
                          f"{self.p.gate_reset_s} s: reset to the measured pose")
        if out is not None:
            self.publish(out)

    def publish(self, out: Output) -> None:
        p = self.p
        with self.lock:   # two callbacks' outputs can carry one stamp (both filters' latest);
            # one far older is a clock that went back (the filters start over), published
            if self._last_stamp - 1.0 < out.stamp <= self._last_stamp:
                return
            self._last_stamp = out.stamp
        stamp = rospy.Time.from_sec(out.stamp)
        tfs = [transform(p.odom_frame, p.base_frame, stamp, out.odom_pose)]
        if out.map_odom is not None:
            tfs.append(transform(p.map_frame, p.odom_frame, stamp, out.map_odom))
        self.tf_pub.publish(TFMessage(tfs))
        self.filtered_pub.publish(odometry(p.odom_frame, p.base_frame, stamp, out.odom_pose, out.odom_cov,
                                           out.twist))
        if self.map_pub is not None and out.map_pose is not None:
            self.map_pub.publish(odometry(p.map_frame, p.base_frame, stamp, out.map_pose, out.map_cov,
                                          out.twist))
        now = rospy.Time.now()
        if p.stats_period_s > 0 and (now - self._last_stats).to_sec() >= p.stats_period_s:
            self._last_stats = now
            with self.lock:
                stats, bias = self.est.stats(), self.est.gyro_bias()
            rospy.loginfo(f"state_estimator: {stats}; gyro bias {bias:+.5f} rad/s")
        if self.est.restarts != self._restarts:
            self._restarts = self.est.restarts
            rospy.logwarn("state_estimator: the clock went back: both filters started over")


def main() -> None:
    init_node("state_estimator")
    StateEstimatorNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
