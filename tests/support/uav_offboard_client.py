"""A ROS client of the UAV offboard node for integration tests, driven by JSON lines on stdin and
answering JSON lines on stdout (tests/support/uav_offboard_rig.py drives it):

    {"cmd": "takeoff", "altitude": 2.0}      → calls /uav1/offboard/takeoff
    {"cmd": "land", "site": [x, y, z]}       → /uav1/offboard/land (site null: here)
    {"cmd": "supply", "low": 1.0, "hover": 1.0}
    {"cmd": "pose", "xyz": [x, y, z], "n": 10, "hz": 20}   → publishes setpoints
    {"cmd": "relay", "mode": "pass" | "stop" | "rate", "hz": 20}   → the mocap relay (below)
    {"cmd": "state"}                          → latest fc_state, ground truth, sim time, history

It also relays /uav1/mocap/visual_odometry to RELAY_TOPIC (the offboard node's mocap_topic in the
failsafe tests) unchanged, not at all, or thinned to a rate, and records every change of the
offboard node's fc_state (mocap health, mode, landed state, armed) with its sim time, and the
simulator's ground truth of the UAV (tests only)."""
import json
import sys
import threading

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sar_msgs.msg import FlightControllerState, VisualOdometry
from sar_msgs.srv import Land, LandRequest, SupplySignal, SupplySignalRequest, TakeOff

RELAY_TOPIC = "/test/uav1/mocap"


class Client:
    def __init__(self):
        self.lock = threading.Lock()
        self.truth = None
        self.truth_log = []          # (t, x, y, z) at ~10 Hz
        self.state = None
        self.history = []            # (t, health, mode, landed_state, armed)
        self.relay_mode, self.relay_hz, self.relay_last = "pass", 0.0, 0.0
        self.relayed = 0
        self.relay_pub = rospy.Publisher(RELAY_TOPIC, VisualOdometry, queue_size=20, tcp_nodelay=True)
        self.pose_pub = rospy.Publisher("/uav1/uav_trajectory_setpoint_pose", PoseStamped, queue_size=5)
        rospy.Subscriber("/sim/ground_truth/uav1", Odometry, self.on_truth, queue_size=10)
        rospy.Subscriber("/uav1/fc_state", FlightControllerState, self.on_state, queue_size=10)
        rospy.Subscriber("/uav1/mocap/visual_odometry", VisualOdometry, self.on_mocap, queue_size=20,
                         tcp_nodelay=True)

    def on_truth(self, m):
        p = m.pose.pose.position
        t = m.header.stamp.to_sec()
        with self.lock:
            self.truth = (p.x, p.y, p.z)
            if not self.truth_log or t - self.truth_log[-1][0] >= 0.1:
                self.truth_log.append((t, p.x, p.y, p.z))

    def on_state(self, m):
        key = (m.mocap_health, m.mode, m.landed_state, m.armed)
        with self.lock:
            self.state = {"connected": m.connected, "armed": m.armed, "mode": m.mode,
                          "landed": m.landed_state, "health": m.mocap_health, "rate": m.mocap_rate_hz,
                          "text": m.last_status_text}
            if not self.history or tuple(self.history[-1][1:]) != key:
                self.history.append((rospy.get_time(), *key))

    def on_mocap(self, m):
        with self.lock:
            mode, hz = self.relay_mode, self.relay_hz
            t = m.header.stamp.to_sec()
            if mode == "stop" or (mode == "rate" and t - self.relay_last < 1.0 / hz - 1e-3):
                return
            self.relay_last = t
            self.relayed += 1
        self.relay_pub.publish(m)

    def answer(self, req: dict) -> dict:
        cmd = req["cmd"]
        if cmd == "takeoff":
            rospy.wait_for_service("/uav1/offboard/takeoff", 30)
            r = rospy.ServiceProxy("/uav1/offboard/takeoff", TakeOff)(req.get("altitude", 0.0))
            return {"ok": r.success, "msg": r.message, **self.snapshot()}
        if cmd == "land":
            lr = LandRequest()
            if req.get("site") is None:
                lr.here = True
            else:
                lr.landing_site.x, lr.landing_site.y, lr.landing_site.z = req["site"]
            r = rospy.ServiceProxy("/uav1/offboard/land", Land)(lr)
            return {"ok": r.success, "msg": r.message, **self.snapshot()}
        if cmd == "supply":
            r = rospy.ServiceProxy("/uav1/offboard/supply_signal", SupplySignal)(
                SupplySignalRequest(kind="collect", low_altitude=req.get("low", 0.0),
                                    hover_s=req.get("hover", 0.0)))
            return {"ok": r.success, "msg": r.message, **self.snapshot()}
        if cmd == "pose":
            rate = rospy.Rate(req.get("hz", 20.0))
            for _ in range(req.get("n", 1)):
                m = PoseStamped()
                m.header.stamp, m.header.frame_id = rospy.Time.now(), req.get("frame", "map")
                m.pose.position.x, m.pose.position.y, m.pose.position.z = req["xyz"]
                m.pose.orientation.w = 1.0
                self.pose_pub.publish(m)
                rate.sleep()
            return self.snapshot()
        if cmd == "relay":
            with self.lock:
                self.relay_mode, self.relay_hz = req["mode"], float(req.get("hz", 0.0))
            return self.snapshot()
        if cmd == "state":
            return self.snapshot(since=req.get("since"))
        return {"error": f"unknown command {cmd}"}

    def snapshot(self, since=None) -> dict:
        with self.lock:
            out = {"t": rospy.get_time(), "truth": self.truth, "state": self.state,
                   "history": list(self.history), "relayed": self.relayed}
            if since is not None:
                out["truth_log"] = [s for s in self.truth_log if s[0] >= since]
            return out


def main():
    rospy.init_node("uav_offboard_test_client", disable_signals=True)
    client = Client()
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            out = client.answer(json.loads(line))
        except Exception as err:  # report, keep serving
            out = {"error": repr(err)}
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
