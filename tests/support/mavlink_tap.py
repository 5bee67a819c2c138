"""Benchmark support: a UDP relay between the offboard node and the flight controller that times
each velocity setpoint from its ROS message to the MAVLink packet carrying it.

    mavlink_tap.py OUT_JSON --fc-port F --listen-fc P1 --listen-offboard P2 --offboard-port P3

The FC sends to P1 (its companion port) and the offboard node sends to P2 (its fcu_url's remote
port); both directions are forwarded unchanged. The relay also subscribes to
/uav1/uav_trajectory_setpoint_twist: a message (vx, vy) [map ENU] is matched with the first
SET_POSITION_TARGET_LOCAL_NED from the offboard node after it whose velocity is (vx, -vy, ·) as
float32 (the map-FRD frame: y negated; docs/flight_controller.md); the latency is the wall time
between the message's arrival here and that packet's. On SIGINT writes JSON: latencies_ms, the
counts of setpoints and of matched messages.
"""
import argparse
import json
import select
import signal
import socket
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import TwistStamped
from pymavlink.dialects.v20 import common as mavlink


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--fc-port", type=int, required=True)
    ap.add_argument("--listen-fc", type=int, required=True)
    ap.add_argument("--listen-offboard", type=int, required=True)
    ap.add_argument("--offboard-port", type=int, required=True)
    args = ap.parse_args()
    rospy.init_node("mavlink_tap", disable_signals=True)
    lock = threading.Lock()
    pending: list[tuple[float, np.float32, np.float32]] = []   # (wall, vx, -vy) not yet seen
    latencies, counts = [], {"setpoints": 0, "twists": 0}

    def on_twist(m: TwistStamped) -> None:
        with lock:
            counts["twists"] += 1
            pending.append((time.time(), np.float32(m.twist.linear.x), np.float32(-m.twist.linear.y)))
            del pending[:-50]

    rospy.Subscriber("/uav1/uav_trajectory_setpoint_twist", TwistStamped, on_twist, queue_size=50,
                     tcp_nodelay=True)
    s_fc = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s_fc.bind(("127.0.0.1", args.listen_fc))
    s_ob = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s_ob.bind(("127.0.0.1", args.listen_offboard))
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    while not stop.is_set():
        ready, _, _ = select.select([s_fc, s_ob], [], [], 0.2)
        for s in ready:
            data, _addr = s.recvfrom(65536)
            if s is s_fc:
                s_ob.sendto(data, ("127.0.0.1", args.offboard_port))
                continue
            t = time.time()
            s_fc.sendto(data, ("127.0.0.1", args.fc_port))
            try:
                msgs = parser.parse_buffer(data) or []
            except mavlink.MAVError:
                msgs = []
            for m in msgs:
                if m.get_type() != "SET_POSITION_TARGET_LOCAL_NED":
                    continue
                counts["setpoints"] += 1
                vx, vy = np.float32(m.vx), np.float32(m.vy)
                with lock:
                    for k, (tp, px, py) in enumerate(pending):
                        if abs(px - vx) < 1e-5 and abs(py - vy) < 1e-5 and (px != 0 or py != 0):
                            latencies.append((t - tp) * 1e3)
                            del pending[:k + 1]
                            break
    with open(args.out, "w") as f:
        json.dump({"latencies_ms": latencies, **counts}, f)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
