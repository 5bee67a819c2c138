"""The motion-capture chain with a ROS master: simulated QTM (standalone, scripted motion) ->
qualisys_bridge (qtm-rt SDK) -> qualisys_data_split -> /rover1/mocap/odom, /uav1/mocap/visual_odometry.
Rates are counted from message stamps; latency is printed, never asserted."""
import math
import os
import signal
import statistics
import threading
from itertools import pairwise

from tests.support.procs import REPO, capture, free_port, stop_process, wait_for

STANDALONE = REPO / "sim" / "qtm" / "standalone.py"
BRIDGE = REPO / "py_nodes" / "qualisys_bridge_node.py"
SPLIT = REPO / "py_nodes" / "qualisys_data_split_node.py"


def start_qtm(master, name, port, *extra):
    proc = master.start_python(name, STANDALONE, "--port", port, *extra)
    wait_for(lambda: "listening on" in master.procs.log(name) or proc.poll() is not None, 20.0,
             "the simulated QTM to listen")
    assert proc.poll() is None, master.procs.log(name)
    return proc


def start_bridge(master, port, *extra):
    return master.start_python("bridge", BRIDGE, "__ns:=/base", f"_port:={port}", "_reconnect_delay_s:=0.2",
                               *extra)


def capture_all(master, specs):
    """Captures several topics at once: {key: (topic, type, count)} -> {key: [msgs]}."""
    out, threads = {}, []
    for key, (topic, mtype, count) in specs.items():
        def run(key=key, topic=topic, mtype=mtype, count=count):
            out[key] = capture(master, topic, mtype, count, 40.0)
        threads.append(threading.Thread(target=run))
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return out


def share_of_100hz(msgs):
    stamps = [m.header.stamp.to_sec() for m in msgs]
    span = stamps[-1] - stamps[0]
    return len(stamps) / (span * 100.0 + 1.0)


def test_chain_delivers_100hz_to_each_agent(ros_master):
    port = free_port()
    start_qtm(ros_master, "qtm", port, "--bodies", "rover1", "uav1", "box")
    start_bridge(ros_master, port)
    ros_master.start_python("split", SPLIT, "__ns:=/base")
    for topic in ("/rover1/mocap/odom", "/uav1/mocap/visual_odometry", "/base/qualisys/frame"):
        wait_for(lambda topic=topic: ros_master.topic_advertised(topic), 30.0, topic)
    got = capture_all(ros_master, {
        "rover": ("/rover1/mocap/odom", "nav_msgs/Odometry", 400),
        "uav": ("/uav1/mocap/visual_odometry", "sar_msgs/VisualOdometry", 400),
        "frames": ("/base/qualisys/frame", "sar_msgs/MocapFrame", 400),
        "latency": ("/base/qualisys/latency", "std_msgs/Float64", 400),
    })
    assert all(len(v) == 400 for v in got.values()), {k: len(v) for k, v in got.items()}

    rover_share, uav_share = share_of_100hz(got["rover"]), share_of_100hz(got["uav"])
    numbers = [f.frame_number for f in got["frames"]]
    frame_share = len(numbers) / (numbers[-1] - numbers[0] + 1)
    lat = sorted(m.data for m in got["latency"])
    print(f"\nshare of 100 Hz: rover {rover_share:.3f}, uav {uav_share:.3f}, bridge frames {frame_share:.3f}")
    print(f"latency (splitter output - mapped stamp): mean {statistics.fmean(lat) * 1e3:.2f} ms, "
          f"p95 {lat[int(0.95 * len(lat)) - 1] * 1e3:.2f} ms, max {lat[-1] * 1e3:.2f} ms")
    assert rover_share >= 0.95 and uav_share >= 0.95 and frame_share >= 0.95
    assert all(math.isfinite(v) for v in lat)
    # stamps: QTM's capture time mapped onto the ROS clock, strictly increasing. The standalone QTM
    # runs on epoch wall time = ROS time here, so stamp - capture is the shortest delay from capture
    # to the bridge: the server's 4 ms latency (sim/qtm/profile.py) plus loopback and scheduling.
    stamps = [m.header.stamp.to_nsec() for m in got["rover"]]
    assert all(b > a for a, b in pairwise(stamps))
    lead = sorted((f.header.stamp.to_nsec() - f.capture_timestamp_us * 1000) / 1e6 for f in got["frames"])
    print(f"mapped stamp - QTM capture time: min {lead[0]:.3f} ms, median {lead[200]:.3f} ms, "
          f"max {lead[-1]:.3f} ms")
    assert 3.9 <= lead[0] and lead[-1] < 10.0

    odom = got["rover"][-1]
    assert odom.header.frame_id == "map" and odom.child_frame_id == "rover1/base_link"
    p = odom.pose.pose.position
    # the simulated QTM is a realistic one by default (0.3 mm position noise per axis, sim/qtm/config/
    # qtm.yaml): 3 mm is 10 sigma; the exact figures are the scripted motion's
    assert math.hypot(p.x, p.y) == pytest_approx(1.5, 3e-3) and p.z == pytest_approx(0.1, 3e-3)
    vo = got["uav"][-1]
    assert vo.header.frame_id == "map_frd" and vo.position.z == pytest_approx(-1.5, 3e-3)
    assert [b.name for b in got["frames"][-1].bodies] == ["rover1", "uav1", "box"]
    split_log = ros_master.procs.log("split")
    assert split_log.count("ignoring motion-capture body 'box'") == 1


def pytest_approx(value, tol):
    import pytest
    return pytest.approx(value, abs=tol)


def test_bridge_reconnects_when_qtm_restarts(ros_master):
    port = free_port()
    qtm = start_qtm(ros_master, "qtm", port)
    bridge = start_bridge(ros_master, port)
    wait_for(lambda: "connected to QTM" in ros_master.procs.log("bridge"), 30.0, "the bridge connecting")
    assert len(capture(ros_master, "/base/qualisys/frame", "sar_msgs/MocapFrame", 20, 20.0)) == 20
    stop_process(qtm)
    wait_for(lambda: "lost QTM" in ros_master.procs.log("bridge"), 20.0, "the bridge noticing the loss")
    start_qtm(ros_master, "qtm2", port)
    wait_for(lambda: "reconnected to QTM" in ros_master.procs.log("bridge"), 30.0, "the reconnection")
    frames = capture(ros_master, "/base/qualisys/frame", "sar_msgs/MocapFrame", 20, 20.0)
    assert len(frames) == 20
    # the new QTM's frames are stamped as before (its 4 ms latency + loopback after the capture),
    # whether the clock mapping started over (QTM away > sync_reset_jump_s) or not
    lead_ms = [(f.header.stamp.to_nsec() - f.capture_timestamp_us * 1000) / 1e6 for f in frames]
    assert all(3.9 <= v < 10.0 for v in lead_ms), lead_ms
    # SIGINT stops the bridge cleanly (its asyncio thread included).
    os.killpg(bridge.pid, signal.SIGINT)
    bridge.wait(timeout=20)
    assert bridge.returncode is not None


def test_outage_signal_and_bad_parameters(ros_master):
    port = free_port()
    qtm = start_qtm(ros_master, "qtm", port)
    start_bridge(ros_master, port, "_stall_timeout_s:=0.5", "_stamp:=capture")
    wait_for(lambda: "connected to QTM" in ros_master.procs.log("bridge"), 30.0, "the bridge connecting")
    os.kill(qtm.pid, signal.SIGUSR1)  # outage on: the bridge sees a stalled stream
    wait_for(lambda: "no frame for" in ros_master.procs.log("bridge"), 20.0, "stall detection")
    os.kill(qtm.pid, signal.SIGUSR1)  # outage off
    wait_for(lambda: "reconnected to QTM" in ros_master.procs.log("bridge"), 30.0, "the reconnection")
    frames = capture(ros_master, "/base/qualisys/frame", "sar_msgs/MocapFrame", 10, 20.0)
    assert len(frames) == 10
    # stamp: capture -> header.stamp is QTM's capture time
    assert all(f.header.stamp.to_nsec() == f.capture_timestamp_us * 1000 for f in frames)
    bad = ros_master.start_python("bad_bridge", BRIDGE, "__name:=bad_bridge", "_port:=0")
    assert bad.wait(timeout=30) == 2
    assert "port" in ros_master.procs.log("bad_bridge")
    bad = ros_master.start_python("bad_sync", BRIDGE, "__name:=bad_sync", "_stream_rate_hz:=10.0",
                                  "_sync_reset_jump_s:=0.1")
    assert bad.wait(timeout=30) == 2
    assert "sync_reset_jump_s" in ros_master.procs.log("bad_sync")
    bad = ros_master.start_python("bad_split", SPLIT, "__name:=bad_split", "_mapping:={rover1: boat}")
    assert bad.wait(timeout=30) == 2
    # the same work in the bridge (`split`): its parameters checked against the splitter's schema
    bad = ros_master.start_python("bad_split_in_bridge", BRIDGE, "__name:=bad_split_in_bridge",
                                  "_split:=true", "_split_params:={mapping: {rover1: boat}}")
    assert bad.wait(timeout=30) == 2
    bad = ros_master.start_python("unknown_split_param", BRIDGE, "__name:=unknown_split_param",
                                  "_split:=true", "_split_params:={mappings: {rover1: rover}}")
    assert bad.wait(timeout=30) == 2
    assert "split_params: unknown parameter(s) ['mappings']" in ros_master.procs.log("unknown_split_param")
