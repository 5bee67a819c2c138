"""sim_node.py with a master: /clock, sensor topics at their sim-time rates, content, commands."""
import math

import numpy as np
import pytest

from tests.support.procs import REPO, capture, wait_for

NODE = REPO / "sim" / "sim_node.py"
TOPICS = ["/clock", "/clock_coarse", "/rover1/scan", "/rover1/camera/image_raw", "/rover1/camera/camera_info",
          "/rover1/wheel_odom", "/rover1/imu", "/sim/ground_truth/rover1", "/sim/ground_truth/person_blue",
          "/sim/rtf", "/tf_static"]


def stamps(msgs):
    return np.array([m.header.stamp.to_sec() for m in msgs])


def assert_rate(msgs, rate_hz):
    dt = np.diff(stamps(msgs))
    assert np.all(dt > 0)
    assert np.mean(dt) == pytest.approx(1.0 / rate_hz, rel=0.03)  # steps of 5 ms: jitter below one step
    assert np.all(np.abs(dt - 1.0 / rate_hz) <= 0.005 + 1e-6)


def test_sim_node_publishes_clock_and_sensors(ros_master):
    proc = ros_master.start_python("sim", NODE, "_world:=visionen", "_rate:=2.0", "__name:=sim")
    for topic in TOPICS:
        wait_for(lambda t=topic: ros_master.topic_advertised(t) or proc.poll() is not None, 30.0, topic)
    assert proc.poll() is None, ros_master.procs.log("sim")

    clocks = capture(ros_master, "/clock", "rosgraph_msgs/Clock", 20)
    times = [c.clock.to_sec() for c in clocks]
    assert len(times) == 20 and all(b > a for a, b in zip(times, times[1:], strict=False))
    # the coarse clock (sar_common/simclock.py): the same time every 50 ms of it
    coarse = capture(ros_master, "/clock_coarse", "rosgraph_msgs/Clock", 6)
    coarse = np.array([c.clock.to_sec() for c in coarse])
    assert np.all(np.abs(np.diff(coarse) - 0.05) <= 0.005 + 1e-6)

    scans = capture(ros_master, "/rover1/scan", "sensor_msgs/LaserScan", 12)
    assert_rate(scans, 10.0)
    s = scans[-1]
    assert s.header.frame_id == "rover1/laser" and len(s.ranges) == 400
    assert s.angle_min == pytest.approx(-math.pi)
    assert s.range_min == pytest.approx(0.15) and s.range_max == 12.0
    finite = np.isfinite(s.ranges)
    assert finite.mean() > 0.95 and 0.15 < np.min(np.array(s.ranges)[finite]) < 11.0

    infos = capture(ros_master, "/rover1/camera/camera_info", "sensor_msgs/CameraInfo", 10)
    assert_rate(infos, 15.0)
    k = infos[-1].K
    assert infos[-1].width == 320 and infos[-1].height == 240 and infos[-1].header.frame_id == "rover1/camera"
    assert k[0] == pytest.approx(160 / math.tan(math.radians(31.1))) and k[2] == 159.5 and k[5] == 119.5
    images = capture(ros_master, "/rover1/camera/image_raw", "sensor_msgs/Image", 3)
    img = images[-1]
    assert img.encoding == "bgr8" and img.step == 960 and len(img.data) == 320 * 240 * 3

    odom = capture(ros_master, "/rover1/wheel_odom", "nav_msgs/Odometry", 30)
    assert_rate(odom, 50.0)
    assert odom[-1].header.frame_id == "rover1/odom" and odom[-1].child_frame_id == "rover1/base_link"
    imu = capture(ros_master, "/rover1/imu", "sensor_msgs/Imu", 30)
    assert_rate(imu, 100.0)
    assert imu[-1].linear_acceleration.z == pytest.approx(9.81, abs=0.3)

    tf = capture(ros_master, "/tf_static", "tf2_msgs/TFMessage", 1)[0]
    assert {(t.header.frame_id, t.child_frame_id) for t in tf.transforms} == {
        ("rover1/base_link", "rover1/laser"), ("rover1/base_link", "rover1/camera")}
    assert not ros_master.topic_advertised("/tf")  # no odom/map transforms from the simulator
    # one path to the motors: motor_cmd; cmd_vel belongs to the navigation stack and the mode mux
    _, subscribed, _ = ros_master.master().getSystemState()
    subscribers = {topic: nodes for topic, nodes in subscribed}
    assert "/sim" in subscribers.get("/rover1/motor_cmd", [])
    assert "/rover1/cmd_vel" not in subscribers
    rtf = capture(ros_master, "/sim/rtf", "std_msgs/Float64", 1)[0]
    assert rtf.data > 0.5

    # motor commands drive the rover: its ground truth moves forward
    before = capture(ros_master, "/sim/ground_truth/rover1", "nav_msgs/Odometry", 1)[0]
    ros_master.procs.start("motor_pub", ["rostopic", "pub", "-r", "20", "/rover1/motor_cmd",
                                         "std_msgs/Float64MultiArray", "{data: [0.8, 0.8]}"],
                           env=ros_master.env())

    def moving():
        gt = capture(ros_master, "/sim/ground_truth/rover1", "nav_msgs/Odometry", 1, timeout_s=5.0)
        return gt and gt[0].twist.twist.linear.x > 0.2 and gt[0]

    after = wait_for(moving, 30.0, "the rover to drive")
    assert after.pose.pose.position.x > before.pose.pose.position.x
    assert after.header.frame_id == "map" and after.child_frame_id == "rover1"


def test_sim_node_refuses_bad_parameters(ros_master):
    proc = ros_master.start_python("sim_bad", NODE, "_rate:=-1.0", "__name:=sim")
    wait_for(lambda: proc.poll() is not None, 30.0, "sim_node to exit")
    assert proc.returncode == 2
    assert "rate" in ros_master.procs.log("sim_bad")
    proc = ros_master.start_python("sim_bad_world", NODE, "_world:=no_such_world", "__name:=sim2")
    wait_for(lambda: proc.poll() is not None, 30.0, "sim_node to exit")
    assert proc.returncode == 2
    assert "no world file" in ros_master.procs.log("sim_bad_world")


def test_external_person_driver_moves_the_persons(ros_master):
    """person_driver: external -- the persons obey /sim/<person>/cmd_vel from person_driver_node."""
    import rosgraph

    ros_master.master()  # the master is up
    rosgraph.Master("/sar_test", master_uri=ros_master.uri).setParam("/use_sim_time", True)
    sim = ros_master.start_python("sim", NODE, "_world:=visionen", "_rate:=2.0", "_person_driver:=external",
                                  "__name:=sim")
    wait_for(lambda: ros_master.topic_advertised("/sim/ground_truth/person_blue") or sim.poll() is not None,
             30.0, "sim")
    first = capture(ros_master, "/sim/ground_truth/person_blue", "nav_msgs/Odometry", 1)[0]
    assert first.twist.twist.linear.x == pytest.approx(0.0, abs=1e-3)  # nobody drives it yet
    ros_master.start_python("driver", REPO / "sim" / "person_driver_node.py", "_world:=visionen")
    wait_for(lambda: ros_master.topic_advertised("/sim/person_blue/cmd_vel"), 30.0, "person driver")

    def moving():
        gt = capture(ros_master, "/sim/ground_truth/person_blue", "nav_msgs/Odometry", 1, timeout_s=5.0)
        return gt and math.hypot(gt[0].twist.twist.linear.x, gt[0].twist.twist.linear.y) > 0.15 and gt[0]

    wait_for(moving, 40.0, "the blue person to move")
