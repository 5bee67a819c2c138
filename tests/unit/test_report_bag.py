"""launch_py/report.py reads a mission's ground truth from either form a bag may hold: every body in
one TFMessage on /sim/ground_truth (what `./sar mission` records), or one nav_msgs/Odometry topic
per body (bags recorded before that)."""
import genpy
import rosbag
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from tf2_msgs.msg import TFMessage

from launch_py.report import read_bag


def _tf(child, t, x, y):
    tf = TransformStamped()
    tf.header.stamp, tf.header.frame_id, tf.child_frame_id = genpy.Time.from_sec(t), "map", child
    tf.transform.translation.x, tf.transform.translation.y = x, y
    tf.transform.rotation.w = 1.0
    return tf


def test_ground_truth_in_one_message_and_per_body(tmp_path):
    path = tmp_path / "m.bag"
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(3):
            t = 1.0 + 0.02 * k
            every = TFMessage([_tf("rover1", t, 1.0 + k, 2.0), _tf("person_blue", t, 5.0, k)])
            bag.write("/sim/ground_truth", every, genpy.Time.from_sec(t))
            odo = Odometry()
            odo.header.stamp = genpy.Time.from_sec(t)
            odo.pose.pose.position.x, odo.pose.pose.position.y = 7.0, 0.5 * k
            bag.write("/sim/ground_truth/uav1", odo, genpy.Time.from_sec(t))
    truth = read_bag(path)["truth"]
    assert sorted(truth) == ["person_blue", "rover1", "uav1"]
    assert [p[:3] for p in truth["rover1"]] == [(1.0, 1.0, 2.0), (1.02, 2.0, 2.0), (1.04, 3.0, 2.0)]
    assert [p[2] for p in truth["person_blue"]] == [0.0, 1.0, 2.0]
    assert [p[2] for p in truth["uav1"]] == [0.0, 0.5, 1.0]
