"""A subscriber that stops reading never stalls the simulator (sar_common.ros_publish.FastPublisher):
with one subscriber process SIGSTOPped, the node keeps its real-time factor; continued, the
subscriber receives whole, valid messages again (the byte stream was never cut mid-message)."""
import os
import signal
import time

from tests.support.json_state import read
from tests.support.procs import REPO, capture, wait_for

NODE = REPO / "sim" / "sim_node.py"

SUBSCRIBER = r'''
import sys
import rospy
from sensor_msgs.msg import Image, Imu
from nav_msgs.msg import Odometry
from tests.support.json_state import write_every
out = sys.argv[1]
state = {"images": 0, "bad_images": 0, "image_stamp": 0.0, "imu": 0, "imu_stamp": 0.0, "imu_back": 0,
         "gt": 0}
def on_image(m):
    state["images"] += 1
    if len(m.data) != m.height * m.step or m.width != 320 or m.encoding != "bgr8" \
            or m.header.frame_id != "rover1/camera":
        state["bad_images"] += 1
    state["image_stamp"] = m.header.stamp.to_sec()
def on_imu(m):
    t = m.header.stamp.to_sec()
    state["imu_back"] += t <= state["imu_stamp"]
    state["imu"] += 1
    state["imu_stamp"] = t
def on_gt(m):
    state["gt"] += 1
rospy.init_node("slow_subscriber")
rospy.Subscriber("/rover1/camera/image_raw", Image, on_image, queue_size=1)
rospy.Subscriber("/rover1/imu", Imu, on_imu, queue_size=1000)
rospy.Subscriber("/sim/ground_truth/rover1", Odometry, on_gt, queue_size=1000)
write_every(out, lambda: state, lambda: not rospy.is_shutdown(), period_s=0.2)
'''


def sim_time(ros_master) -> tuple[float, float]:
    """(sim time of a /clock message, wall time it was received)."""
    msgs = capture(ros_master, "/clock", "rosgraph_msgs/Clock", 1)
    assert msgs, "no /clock for 20 s: the simulator stalled"
    return msgs[0].clock.to_sec(), time.monotonic()


def test_a_stopped_subscriber_never_stalls_the_simulator(ros_master, tmp_path):
    sim = ros_master.start_python("sim", NODE, "_world:=visionen", "_rate:=0", "__name:=sim")
    script = tmp_path / "slow_subscriber.py"
    script.write_text(SUBSCRIBER)
    state_file = tmp_path / "state.json"
    sub = ros_master.start_python("slow_subscriber", script, str(state_file))

    def state():
        return read(state_file)

    wait_for(lambda: (s := state()) is not None and s["images"] > 5 and s["imu"] > 50
             or sim.poll() is not None, 60.0, "the subscriber receiving")
    assert sim.poll() is None, ros_master.procs.log("sim")

    t0, w0 = sim_time(ros_master)
    t1, w1 = sim_time(ros_master)
    rtf_before = (t1 - t0) / (w1 - w0)
    assert rtf_before > 0.5
    os.kill(sub.pid, signal.SIGSTOP)
    try:
        # images at rate 0 fill a stopped reader's socket buffers within a second or so
        time.sleep(4.0)
        t2, w2 = sim_time(ros_master)
        time.sleep(2.0)
        t3, w3 = sim_time(ros_master)
        rtf_stopped = (t3 - t1) / (w3 - w1)
        rtf_late = (t3 - t2) / (w3 - w2)      # long after the buffers filled
        stopped_state = state()
    finally:
        os.kill(sub.pid, signal.SIGCONT)
    assert rtf_stopped > 0.4 * rtf_before, (rtf_before, rtf_stopped)
    assert rtf_late > 0.4 * rtf_before, (rtf_before, rtf_late)

    # continued: whole messages again, newer than the stop, none malformed, IMU stamps in order
    wait_for(lambda: (s := state())["image_stamp"] > t3 and s["imu_stamp"] > t3, 30.0,
             "new messages after SIGCONT")
    s = state()
    assert s["images"] > stopped_state["images"] and s["gt"] > stopped_state["gt"]
    assert s["bad_images"] == 0 and s["imu_back"] == 0, s
    assert sim.poll() is None and sub.poll() is None
    sub.kill()
    sub.wait(10.0)
