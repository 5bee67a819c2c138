"""Test support only: plays an RC transmitter and an autonomy against the mode mux and records
what it does: /rover1/motor_cmd, /rover1/mode and the Rover's ground truth (a test's measuring
device). Phases (wall time, RC at 20 Hz):
  manual   3 s: mode_switch manual, throttle 0.7, steering 0; cmd_vel (0, 0.6) is also published
  auto     3 s: mode_switch autonomous, the same sticks; cmd_vel (0, 0.6) (turn in place)
  manual2  1 s: back to manual, throttle 0.5
  lost     2 s: no RC at all (the transmitter switched off)
Writes JSON {"phases": {name: [t_start, t_end]}, "motor": [[t, l, r]], "mode": [[t, mode]],
"truth": [[t_wall, x, y, yaw, t_sim]]} (t in wall seconds, time.monotonic)."""
import json
import sys
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sar_msgs.msg import RcInput
from std_msgs.msg import Float64MultiArray, String

from sar_common.frames import yaw_of_quat


def main() -> None:
    out = sys.argv[1]
    rospy.init_node("rc_probe")
    lock = threading.Lock()
    rec = {"phases": {}, "motor": [], "mode": [], "truth": []}

    def on_motor(m):
        with lock:
            rec["motor"].append([time.monotonic(), m.data[0], m.data[1]])

    def on_mode(m):
        with lock:
            rec["mode"].append([time.monotonic(), m.data])

    def on_truth(m):
        q = m.pose.pose.orientation
        with lock:
            rec["truth"].append([time.monotonic(), m.pose.pose.position.x, m.pose.pose.position.y,
                                 yaw_of_quat((q.x, q.y, q.z, q.w)), m.header.stamp.to_sec()])

    rospy.Subscriber("/rover1/motor_cmd", Float64MultiArray, on_motor, queue_size=100, tcp_nodelay=True)
    rospy.Subscriber("/rover1/mode", String, on_mode, queue_size=10)
    rospy.Subscriber("/sim/ground_truth/rover1", Odometry, on_truth, queue_size=100)
    rc_pub = rospy.Publisher("/rover1/rc_in", RcInput, queue_size=1, tcp_nodelay=True)
    cmd_pub = rospy.Publisher("/rover1/cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
    time.sleep(1.5)  # connections
    phases = [("manual", 3.0, RcInput.MANUAL, 0.7), ("auto", 3.0, RcInput.AUTONOMOUS, 0.7),
              ("manual2", 1.0, RcInput.MANUAL, 0.5), ("lost", 2.0, None, 0.0)]
    for name, dur, switch, throttle in phases:
        t0 = time.monotonic()
        while time.monotonic() - t0 < dur and not rospy.is_shutdown():
            if switch is not None:
                m = RcInput()
                m.header.stamp = rospy.Time.now()
                m.throttle, m.steering, m.mode_switch, m.failsafe = throttle, 0.0, switch, False
                rc_pub.publish(m)
            tw = Twist()
            tw.angular.z = 0.6
            cmd_pub.publish(tw)
            time.sleep(0.05)
        rec["phases"][name] = [t0, time.monotonic()]
    with lock, open(out, "w") as f:
        json.dump(rec, f)


if __name__ == "__main__":
    main()
