"""Test support: calls a planner's make_plan service with the requests of a JSON file and writes
the responses as JSON; publishes a static TF map -> <base_frame> (the robot's pose, for requests
whose start has no frame) first.
    planner_client.py SERVICE REQUESTS.json OUT.json X Y YAW BASE_FRAME"""
from __future__ import annotations

import json
import math
import sys

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from sar_msgs.srv import PlanPath, PlanPathRequest


def pose(p: dict | None, frame: str) -> PoseStamped:
    ps = PoseStamped()
    ps.header.frame_id = frame if p is not None else ""
    if p is not None:
        ps.pose.position.x, ps.pose.position.y = p["x"], p["y"]
        if p.get("yaw") is None:
            ps.pose.orientation.w = 0.0  # zero quaternion: any final heading
        else:
            ps.pose.orientation.z, ps.pose.orientation.w = math.sin(p["yaw"] / 2), math.cos(p["yaw"] / 2)
    return ps


def main() -> None:
    service, req_path, out_path = sys.argv[1:4]
    x, y, yaw = (float(v) for v in sys.argv[4:7])
    base_frame = sys.argv[7]
    rospy.init_node("planner_client", anonymous=True)
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = "map", base_frame
    t.transform.translation.x, t.transform.translation.y = x, y
    t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    broadcaster.sendTransform(t)
    rospy.sleep(1.0)  # the planner's TF listener connects to /tf_static
    rospy.wait_for_service(service, timeout=30)
    call = rospy.ServiceProxy(service, PlanPath)
    out = []
    for r in json.load(open(req_path)):
        req = PlanPathRequest(start=pose(r.get("start"), "map"), goal=pose(r["goal"], "map"),
                              tolerance_m=r.get("tolerance_m", -1.0), planner=r.get("planner", ""),
                              time_budget_s=r.get("time_budget_s", 0.0))
        res = call(req)
        out.append({"success": res.success, "message": res.message, "frame": res.path.header.frame_id,
                    "path": [[p.pose.position.x, p.pose.position.y,
                              2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w)]
                             for p in res.path.poses],
                    "adjusted_goal": [res.adjusted_goal.pose.position.x, res.adjusted_goal.pose.position.y],
                    "length_m": res.length_m, "plan_time_ms": res.plan_time_ms})
    with open(out_path, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
