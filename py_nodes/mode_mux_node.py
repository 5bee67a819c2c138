"""mode_mux (TR §5.6, the original master_com): the only writer of /rover1/motor_cmd. Autonomous:
/rover1/cmd_vel through the motor controller (two PIDs on /rover1/odometry/filtered, TR §5.3.2);
manual: /rover1/rc_in sticks; the RC mode switch chooses; RC loss and cmd_vel timeouts stop the
Rover (py_nodes/navigation/modes.py, motor.py; docs/navigation.md)."""
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sar_msgs.msg import RcInput
from std_msgs.msg import Float64MultiArray, String

from py_nodes.navigation.modes import SCHEMA, RcSample, build_mux
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import StreamSubscriber
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node


class ModeMuxNode:
    def __init__(self, p):
        self.p = p
        self.mux = build_mux(p)
        self.lock = threading.Lock()
        self.motor_pub = StreamPublisher(p.motor_topic, Float64MultiArray)   # sar_common/ros_publish.py
        self.mode_pub = rospy.Publisher(p.mode_topic, String, queue_size=1, latch=True)
        self._mode_sent = None
        self._reason_logged = None
        self._last_step_wall = 0.0
        self._publish_mode()
        rospy.Subscriber(p.cmd_vel_topic, Twist, self.on_cmd_vel, queue_size=1, tcp_nodelay=True)
        StreamSubscriber(p.odom_topic, Odometry, self.on_odom, queue_size=1)
        if p.rc_receiver:
            rospy.Subscriber(p.rc_topic, RcInput, self.on_rc, queue_size=1, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(1.0 / p.watchdog_rate_hz), self.on_watchdog)
        rospy.loginfo(f"mode_mux: {'RC receiver on ' + p.rc_topic if p.rc_receiver else 'no RC receiver'}; "
                      f"mode {self.mux.mode}; writing {p.motor_topic}")

    def on_cmd_vel(self, msg: Twist) -> None:
        with self.lock:
            self.mux.on_cmd_vel(rospy.get_time(), msg.linear.x, msg.angular.z)

    def on_odom(self, msg: Odometry) -> None:
        with self.lock:
            self.mux.on_odometry(rospy.get_time(), msg.twist.twist.linear.x, msg.twist.twist.angular.z)
        self.step()

    def on_rc(self, msg: RcInput) -> None:
        with self.lock:
            self.mux.on_rc(RcSample(time.monotonic(), msg.throttle, msg.steering, msg.mode_switch,
                                    msg.failsafe))
        self.step()  # a mode switch takes effect now, not at the next control step

    def on_watchdog(self, _event) -> None:
        if time.monotonic() - self._last_step_wall > 0.5 / self.p.watchdog_rate_hz:
            self.step()

    def step(self) -> None:
        with self.lock:
            out = self.mux.step(rospy.get_time(), time.monotonic())
            self._last_step_wall = time.monotonic()
        self.motor_pub.publish(Float64MultiArray(data=[out.left, out.right]))
        self._publish_mode()
        if out.reason != self._reason_logged:
            if out.reason:  # the autonomy going quiet is routine (a goal ended); RC and odometry faults not
                log = rospy.loginfo if out.reason.startswith(("no cmd_vel", "cmd_vel")) else rospy.logwarn
                log(f"mode_mux: Rover stopped: {out.reason}")
            elif self._reason_logged:
                rospy.loginfo("mode_mux: driving again")
            self._reason_logged = out.reason

    def _publish_mode(self) -> None:
        mode = self.mux.mode
        if mode != self._mode_sent:
            self.mode_pub.publish(String(data=mode))
            if self._mode_sent is not None:
                rospy.loginfo(f"mode_mux: mode {mode}")
            self._mode_sent = mode


def main() -> None:
    init_node("mode_mux")
    ModeMuxNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
