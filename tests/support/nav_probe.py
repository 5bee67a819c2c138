"""Test support only: sends goals to the Rover's move_base action one after the other and records,
for evaluation, the simulator's ground truth of the Rover, the planner's plans and the navigation
status; writes JSON. Ground truth is read here (a test's measuring device), never by the autonomy.

    nav_probe.py --goals "x,y[,yaw];..." --out FILE [--timeout-s 120] [--world-box "x,y,sx,sy"]

JSON: {"goals": [{"goal": [x, y, yaw|null], "state": "SUCCEEDED"|..., "text": ..., "t0", "t1",
"final": [x, y, yaw] (ground truth at the result)}], "truth": [[t, x, y, yaw], ...],
"plans": [[t, [[x, y], ...]], ...], "status": [[t, state, replans, {recovery: count}], ...],
"clear_ok": true or the error of calling /rover1/local_costmap/clear at the end}
"""
import argparse
import json
import math
import threading

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry, Path
from sar_msgs.msg import NavigationStatus
from std_srvs.srv import Empty

from sar_common.frames import quat_from_yaw, yaw_of_quat

STATES = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--goals", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--timeout-s", type=float, default=120.0, help="per goal [s of sim time]")
    args = ap.parse_args(rospy.myargv()[1:])
    goals = []
    for item in filter(None, (g.strip() for g in args.goals.split(";"))):
        v = [float(t) for t in item.split(",")]
        goals.append((v[0], v[1], v[2] if len(v) > 2 else None))
    rospy.init_node("nav_probe")
    lock = threading.Lock()
    rec = {"goals": [], "truth": [], "plans": [], "status": []}

    def on_truth(m):
        q = m.pose.pose.orientation
        with lock:
            rec["truth"].append([m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y,
                                 yaw_of_quat((q.x, q.y, q.z, q.w))])

    def on_plan(m):
        with lock:
            rec["plans"].append([rospy.get_time(), [[p.pose.position.x, p.pose.position.y] for p in m.poses]])

    def on_status(m):
        with lock:
            rec["status"].append([m.header.stamp.to_sec(), m.state, m.replans,
                                  dict(zip(m.recovery_names, m.recovery_counts, strict=True)), m.detail])

    rospy.Subscriber("/sim/ground_truth/rover1", Odometry, on_truth, queue_size=200)
    rospy.Subscriber("/rover1/planner/plan", Path, on_plan, queue_size=10)
    rospy.Subscriber("/rover1/navigation/status", NavigationStatus, on_status, queue_size=50)
    client = actionlib.SimpleActionClient("/rover1/move_base", MoveBaseAction)
    if not client.wait_for_server(rospy.Duration(60.0)):
        raise SystemExit("no move_base action server")
    for x, y, yaw in goals:
        g = MoveBaseGoal()
        g.target_pose = PoseStamped()
        g.target_pose.header.frame_id = "map"
        g.target_pose.header.stamp = rospy.Time.now()
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = x, y
        q = g.target_pose.pose.orientation
        if yaw is None:
            q.x = q.y = q.z = q.w = 0.0
        else:
            q.x, q.y, q.z, q.w = quat_from_yaw(yaw)
        t0 = rospy.get_time()
        client.send_goal(g)
        finished = client.wait_for_result(rospy.Duration(args.timeout_s))
        if not finished:
            client.cancel_goal()
            client.wait_for_result(rospy.Duration(5.0))
        t1 = rospy.get_time()
        rospy.sleep(0.3)
        with lock:
            last = rec["truth"][-1][1:] if rec["truth"] else [math.nan] * 3
        rec["goals"].append({"goal": [x, y, yaw], "state": STATES.get(client.get_state(), "?") if finished
                             else "TIMEOUT", "text": client.get_goal_status_text(), "t0": t0, "t1": t1,
                             "final": last})
    try:  # the local costmap's clearing, as the clear_local_costmap recovery calls it
        rospy.wait_for_service("/rover1/local_costmap/clear", 5.0)
        rospy.ServiceProxy("/rover1/local_costmap/clear", Empty)()
        rec["clear_ok"] = True
    except (rospy.ROSException, rospy.ServiceException) as err:
        rec["clear_ok"] = str(err)
    with lock, open(args.out, "w") as f:
        json.dump(rec, f)


if __name__ == "__main__":
    main()
