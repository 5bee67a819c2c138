"""Test support: a clock that stops while a scan waits for its pose. Publishes /clock from 100 s in
10 ms steps to 101 s with TF map -> laser at each, a scan at 100.5 s (its pose known), then the
clock at 101.5 s and a scan at 101.5 s (its pose never comes), and no more clock; writes the
done-file and stays up until stopped.

    stopped_clock_feed.py --scan-topic /rover1/scan --done-file F
"""
import argparse
import math
import time
from pathlib import Path

import rospy
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage


def scan_at(t: float) -> LaserScan:
    s = LaserScan()
    s.header.stamp = rospy.Time.from_sec(t)
    s.header.frame_id = "laser"
    s.angle_min, s.angle_max = -math.pi, math.pi - 2 * math.pi / 360
    s.angle_increment = 2 * math.pi / 360
    s.range_min, s.range_max = 0.1, 12.0
    s.ranges = [2.0] * 360  # a round room
    return s


def pose_at(t: float) -> TFMessage:
    m = TransformStamped()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id, m.child_frame_id = "map", "laser"
    m.transform.translation.x, m.transform.translation.y = 3.0, 3.0
    m.transform.rotation.w = 1.0
    return TFMessage([m])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scan-topic", required=True)
    ap.add_argument("--done-file", type=Path, required=True)
    args = ap.parse_args(rospy.myargv()[1:])
    rospy.init_node("stopped_clock_feed")
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    tf = rospy.Publisher("/tf", TFMessage, queue_size=200)
    scans = rospy.Publisher(args.scan_topic, LaserScan, queue_size=10)
    while min(p.get_num_connections() for p in (clock, tf, scans)) == 0:
        time.sleep(0.05)
    time.sleep(0.5)
    for i in range(101):
        t = 100.0 + 0.01 * i
        clock.publish(Clock(rospy.Time.from_sec(t)))
        tf.publish(pose_at(t))
        time.sleep(0.01)
    scans.publish(scan_at(100.5))
    time.sleep(0.5)
    clock.publish(Clock(rospy.Time.from_sec(101.5)))
    time.sleep(0.1)
    scans.publish(scan_at(101.5))
    time.sleep(0.2)
    args.done_file.write_text("done\n")
    while not rospy.is_shutdown():
        time.sleep(0.1)


if __name__ == "__main__":
    main()
