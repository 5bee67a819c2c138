"""Test support: publishes "NAME k" on /chatter (std_msgs/String) and map -> NAME on /tf at 20 Hz
of wall time, k counting from 0."""
from __future__ import annotations

import sys

import rospy
from geometry_msgs.msg import TransformStamped
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage


def main() -> None:
    name = sys.argv[1]
    rospy.init_node(f"source_{name}")
    chatter = rospy.Publisher("/chatter", String, queue_size=10)
    tf = rospy.Publisher("/tf", TFMessage, queue_size=10)
    rate, k = rospy.Rate(20.0), 0
    while not rospy.is_shutdown():
        chatter.publish(String(f"{name} {k}"))
        t = TransformStamped()
        t.header.stamp, t.header.frame_id, t.child_frame_id = rospy.Time.now(), "map", name
        t.transform.rotation.w = 1.0
        tf.publish(TFMessage([t]))
        k += 1
        rate.sleep()


if __name__ == "__main__":
    main()
