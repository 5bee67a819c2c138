"""Motion capture end to end with the real simulator (profile `mocap`): the simulated QTM
server, the bridge and the splitter; each agent receives its mocap at ~100 Hz of sim time, the
positions agree with the simulator's ground truth and the stamps with the true capture times."""
import math
import threading
from itertools import pairwise

from tests.support.launch import LaunchProc
from tests.support.procs import RosMaster, capture, free_port


def _attach(uri: str, log_dir) -> RosMaster:
    m = RosMaster(log_dir)
    m.uri = uri
    return m


def _rate(msgs) -> float:
    t = [m.header.stamp.to_sec() for m in msgs]
    return (len(t) - 1) / (t[-1] - t[0])


def test_each_agent_receives_mocap_at_100hz_from_the_simulator(tmp_path):
    lp = LaunchProc(tmp_path, "mocap", "rate:=1.0", f"qtm_port:={free_port()}", f"fc_port:={free_port()}",
                    f"offboard_port:={free_port()}", f"gcs_local_port:={free_port()}",
                    f"gcs_port:={free_port()}")
    try:
        m = lp.wait_output(r"master up at (\S+) ", 60)
        lp.wait_output(r"/base/qualisys_bridge ready", 90)
        master = _attach(m.group(1), tmp_path / "clients")
        got = {}
        threads = [threading.Thread(target=lambda: got.__setitem__("rover", capture(
                       master, "/rover1/mocap/odom", "nav_msgs/Odometry", 300, 30))),
                   threading.Thread(target=lambda: got.__setitem__("frames", capture(
                       master, "/base/qualisys/frame", "sar_msgs/MocapFrame", 300, 30)))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        rover, frames = got["rover"], got["frames"]
        uav = capture(master, "/uav1/mocap/visual_odometry", "sar_msgs/VisualOdometry", 300, 30)
        truth = capture(master, "/sim/ground_truth/rover1", "nav_msgs/Odometry", 5, 20)
        latency = capture(master, "/base/qualisys/latency", "std_msgs/Float64", 100, 20)
        assert len(rover) == 300 and len(uav) == 300
        # 100 Hz of sim time, at least 95 % of frames: consecutive stamps 10 ms apart
        assert _rate(rover) >= 95.0 and _rate(uav) >= 95.0
        # stamps: QTM's capture time mapped onto the ROS clock, never repeated; the simulated QTM's
        # capture timestamps are the true capture times (sim time)
        stamps = [m.header.stamp.to_nsec() for m in rover]
        assert all(b > a for a, b in pairwise(stamps))
        assert len(frames) == 300
        errors_ms = sorted(abs(f.header.stamp.to_nsec() - f.capture_timestamp_us * 1000) / 1e6
                           for f in frames)
        print(f"\nmapped stamp - true capture time: median {errors_ms[150]:.3f} ms, "
              f"p99 {errors_ms[296]:.3f} ms, max {errors_ms[-1]:.3f} ms")
        assert errors_ms[296] < 1.0 and errors_ms[-1] < 3.0
        # the rover stands still at its start: mocap (m, map) equals ground truth
        g = truth[-1].pose.pose.position
        r = rover[-1].pose.pose.position
        assert math.dist((g.x, g.y, g.z), (r.x, r.y, r.z)) < 0.01
        # The splitter reports ROS time at its output - the frame's (mapped capture) stamp. Under sim
        # time it is quantised to the /clock period (10 ms): a frame read on a late clock tick shows
        # up to one period below zero. No frame is a sim second stale.
        lat = sorted(m.data for m in latency)
        assert len(lat) == 100 and all(math.isfinite(v) and -0.0101 <= v < 1.0 for v in lat)
        print(f"mocap latency: median {lat[50] * 1e3:.2f} ms, max {lat[-1] * 1e3:.2f} ms")
        # the UAV's visual odometry is FRD/NED: z down, so a UAV on the ground has z ~ 0 or below
        assert uav[-1].position.z <= 0.05
        lp.interrupt()
        assert lp.wait(60) == 0
    finally:
        assert lp.close() == []
