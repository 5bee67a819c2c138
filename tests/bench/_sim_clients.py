"""The clients of `./sar bench sim`: what users' programs do to a launched `sim` profile, in one
process joined to its master (run by tests/bench/sim.py, not a benchmark itself).

- ROS: a subscriber on every topic the simulator publishes (images, camera_info, scan, imu,
  wheel_odom, /clock, ground truth, /tf_static, ...), typed (each message deserialised); the Rover
  driven on /rover1/motor_cmd at 20 Hz of sim time (4 s ahead, 2 s turning, round and round).
- Motion capture: the project's Qualisys client (py_nodes.qualisys.client, on the official qtm-rt
  SDK) streaming 6D at 100 Hz from the simulated QTM.
- Offboard: a pymavlink companion on the FC's onboard link, as the UAV's offboard node does. Each
  mocap frame of the UAV drives it (sim time = the frame's timestamp): every second frame goes
  to the FC as ODOMETRY (MOCAP_NED, 50 Hz; the FC's position source is external vision), every
  fifth a SET_POSITION_TARGET_LOCAL_NED (20 Hz); the telemetry the node does not read is switched
  off as the node does (its `streams_off`). It switches to OFFBOARD, arms, climbs to 1.5 m
  and flies a 1 m square, 5 s a side. Positions come from mocap only, never from ground truth.

The measurement window opens at the first /sim/profile after everything streams (every topic
seen, mocap frames arriving, the UAV armed in OFFBOARD and airborne) and closes at the first
/sim/profile at least `--sim-s` sim seconds later. Writes JSON to `--out`: both /sim/profile
snapshots, messages per topic, mocap frames, MAVLink messages and flight state in the window,
and this process's CPU time over it (`clients_cpu_s`).

    python tests/bench/_sim_clients.py --qtm-port P --offboard-port P --out FILE [--sim-s 60]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

os.environ.setdefault("MAVLINK20", "1")

import numpy as np  # noqa: E402
import rosgraph  # noqa: E402
import roslib.message  # noqa: E402
import rospy  # noqa: E402
from pymavlink import mavutil  # noqa: E402
from std_msgs.msg import Float64MultiArray, String  # noqa: E402

from py_nodes.qualisys.client import ClientConfig, QtmStreamClient  # noqa: E402
from py_nodes.uav.link import STREAM_RETRY_S, message_id  # noqa: E402
from sar_common.frames import LocalFrame, matrix_to_quat, quat_to_wxyz  # noqa: E402
from sar_common.params import ParamSchema  # noqa: E402

SIM_NODE = "/sim/simulator"
EVENT_TOPICS = {"/sim/collisions"}   # published only when something happens: not waited for
MOCAP_NED, BODY_FRD = 18, 12
MASK_POSITION = 0b110111111000
PX4_OFFBOARD = 6
HOVER_M, SIDE_M, LEG_S = 1.5, 1.0, 5.0
OFFBOARD_SCHEMA = Path(__file__).resolve().parents[2] / "py_nodes" / "config" / "uav_offboard.yaml"


def offboard_streams_off() -> list[str]:
    """The telemetry the UAV's offboard node switches off on its link (its `streams_off` default)."""
    return list(ParamSchema.from_yaml(OFFBOARD_SCHEMA).resolve({})["streams_off"])


class Offboard:
    """The companion computer: mocap in, MAVLink out (runs in the QTM client's thread)."""

    def __init__(self, port: int, body: str = "uav1"):
        self.body = body
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=1,
                                               source_component=191, dialect="common")
        self.frame = LocalFrame("ned")
        self.frames = self.vision_sent = self.setpoints_sent = 0
        self.fc_messages: dict[str, int] = {}
        self.armed = self.offboard = False
        self.start_ned: np.ndarray | None = None
        self.position_ned: tuple | None = None
        self.t_s = 0.0
        self._armed_at: float | None = None
        self._next_request = 0.0
        self.max_height_m = 0.0
        # as the offboard node (py_nodes/uav/link.py), the streams it does not read switched off
        self.streams_off = {name: (message_id(name), None) for name in offboard_streams_off()}

    def on_frame(self, frame) -> None:
        self.frames += 1
        self._drain()
        sample = next((b for b in frame.bodies if b.name == self.body), None)
        if sample is None or not sample.tracked:
            return
        t = self.t_s = frame.timestamp_us * 1e-6
        r_map = np.array(sample.rotation, dtype=float).reshape(3, 3).T    # QTM sends column-major
        pos_ned = self.frame.vec_to_local(np.array(sample.position_mm) / 1000.0)
        if self.start_ned is None:
            self.start_ned = pos_ned.copy()
        self.max_height_m = max(self.max_height_m, self.start_ned[2] - pos_ned[2])
        if frame.frame_number % 2 == 0:
            q = quat_to_wxyz(matrix_to_quat(self.frame.rot_to_local(r_map)))   # MAVLink order
            nan = float("nan")
            self.conn.mav.odometry_send(frame.timestamp_us, MOCAP_NED, BODY_FRD, *pos_ned, list(q),
                                        nan, nan, nan, nan, nan, nan, [nan] * 21, [nan] * 21)
            self.vision_sent += 1
        if frame.frame_number % 5 == 0:
            x, y, z = self._setpoint(t)
            self.conn.mav.set_position_target_local_ned_send(
                int(t * 1000) & 0xFFFFFFFF, 1, 1, mavutil.mavlink.MAV_FRAME_LOCAL_NED,
                MASK_POSITION | 1024, x, y, z, 0, 0, 0, 0, 0, 0, 0, 0)
            self.setpoints_sent += 1
        if self.setpoints_sent > 20 and not (self.armed and self.offboard) and t >= self._next_request:
            self._next_request = t + 1.0
            if not self.offboard:
                self.conn.mav.command_long_send(1, 1, 176, 0, 1.0, PX4_OFFBOARD, 0, 0, 0, 0, 0)
            if not self.armed:
                self.conn.mav.command_long_send(1, 1, 400, 0, 1.0, 0, 0, 0, 0, 0, 0)

    def _setpoint(self, t: float) -> tuple[float, float, float]:
        n0, e0, d0 = self.start_ned
        if self._armed_at is None:
            return n0, e0, d0 - HOVER_M
        leg = int((t - self._armed_at) / LEG_S) - 1       # first LEG_S: climb and hover
        corners = ((0.0, 0.0), (SIDE_M, 0.0), (SIDE_M, SIDE_M), (0.0, SIDE_M))
        dn, de = corners[leg % 4] if leg >= 0 else (0.0, 0.0)
        return n0 + dn, e0 + de, d0 - HOVER_M

    def _drain(self) -> None:
        while True:
            m = self.conn.recv_match(blocking=False)
            if m is None:
                return
            kind = m.get_type()
            self.fc_messages[kind] = self.fc_messages.get(kind, 0) + 1
            if kind in self.streams_off:
                mid, asked = self.streams_off[kind]
                if asked is None or self.t_s - asked >= STREAM_RETRY_S:
                    self.streams_off[kind] = (mid, self.t_s)
                    self.conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                                    float(mid), -1.0, 0, 0, 0, 0, 0)
            if kind == "HEARTBEAT" and m.autopilot == mavutil.mavlink.MAV_AUTOPILOT_PX4:
                self.armed = bool(m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
                self.offboard = (m.custom_mode >> 16) & 0xFF == PX4_OFFBOARD
                if self.armed and self.offboard and self._armed_at is None:
                    self._armed_at = self.t_s
            elif kind == "LOCAL_POSITION_NED":
                self.position_ned = (round(m.x, 3), round(m.y, 3), round(m.z, 3))

    def state(self) -> dict:
        return {"mocap_frames": self.frames, "vision_sent": self.vision_sent,
                "setpoints_sent": self.setpoints_sent, "fc_messages": dict(self.fc_messages),
                "armed": self.armed, "offboard": self.offboard,
                "height_above_start_max_m": round(float(self.max_height_m), 3),
                "fc_local_position_ned": self.position_ned}


def sim_topics(master: rosgraph.Master) -> dict[str, str]:
    """{topic: type} of every topic the simulator publishes."""
    pubs, _, _ = master.getSystemState()
    types = dict(master.getTopicTypes())
    return {t: types[t] for t, nodes in pubs if SIM_NODE in nodes and t != "/rosout"}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--qtm-port", type=int, required=True)
    ap.add_argument("--offboard-port", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--sim-s", type=float, default=60.0)
    ap.add_argument("--timeout-s", type=float, default=600.0)
    a = ap.parse_args()
    deadline = time.monotonic() + a.timeout_s
    rospy.init_node("bench_sim_clients", disable_signals=True)
    master = rosgraph.Master(rospy.get_name())
    counts: dict[str, int] = {}
    lock = threading.Lock()
    profiles: list[dict] = []
    got_profile = threading.Event()

    def on_msg(_msg, topic):
        with lock:
            counts[topic] = counts.get(topic, 0) + 1

    def on_profile(msg):
        profiles.append(json.loads(msg.data))
        got_profile.set()

    topics = {}
    while time.monotonic() < deadline:
        topics = sim_topics(master)
        if "/sim/profile" in topics and "/uav1/camera/image_raw" in topics:
            break
        time.sleep(0.2)
    topics.pop("/sim/profile", None)
    topics.pop("/sim/rtf", None)
    topics.setdefault("/clock", "rosgraph_msgs/Clock")
    subs = [rospy.Subscriber(t, roslib.message.get_message_class(kind), on_msg, t, queue_size=100)
            for t, kind in sorted(topics.items())]
    rospy.Subscriber("/sim/profile", String, on_profile, queue_size=10)
    motor = rospy.Publisher("/rover1/motor_cmd", Float64MultiArray, queue_size=5)

    offboard = Offboard(a.offboard_port)
    qtm = QtmStreamClient(ClientConfig(port=a.qtm_port, stream_rate_hz=100.0), offboard.on_frame).start()

    def drive():
        rate = rospy.Rate(20.0)   # sim time
        while not rospy.is_shutdown():
            phase = rospy.get_time() % 6.0
            motor.publish(Float64MultiArray(data=[0.8, 0.8] if phase < 4.0 else [-0.9, 0.9]))
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return
    threading.Thread(target=drive, daemon=True).start()

    def streaming() -> bool:
        with lock:
            seen = all(counts.get(t, 0) > 0 for t in topics if t not in EVENT_TOPICS)
        return seen and offboard.armed and offboard.offboard and offboard.max_height_m > 1.0

    result: dict = {"topics": topics}
    try:
        while not streaming():
            if time.monotonic() > deadline:
                with lock:
                    missing = [t for t in topics if not counts.get(t) and t not in EVENT_TOPICS]
                raise TimeoutError(f"clients not streaming: topics without messages {missing}, "
                                   f"offboard {offboard.state()}")
            time.sleep(0.05)
        n0 = len(profiles)
        while len(profiles) <= n0:
            got_profile.wait(1.0)
            got_profile.clear()
        start = profiles[-1]
        with lock:
            counts0 = dict(counts)
        state0 = offboard.state()
        cpu0 = time.process_time()
        while profiles[-1]["sim_s"] < start["sim_s"] + a.sim_s:
            if time.monotonic() > deadline:
                raise TimeoutError("the window did not close in time")
            got_profile.wait(1.0)
            got_profile.clear()
        end = profiles[-1]
        with lock:
            counts1 = dict(counts)
        state1 = offboard.state()
        result.update(start=start, end=end, clients_cpu_s=time.process_time() - cpu0,
                      messages={t: counts1.get(t, 0) - counts0.get(t, 0) for t in topics},
                      offboard_start=state0, offboard_end=state1)
    except TimeoutError as err:
        result["error"] = str(err)
    finally:
        qtm.stop()
        for s in subs:
            s.unregister()
        rospy.signal_shutdown("done")
    Path(a.out).write_text(json.dumps(result))
    return 0 if "error" not in result else 3


if __name__ == "__main__":
    sys.exit(main())
