"""Test support only: a stand-in for the Rover's planner service (sar_msgs/PlanPath on
/rover1/planner/make_plan) on /rover1/global_costmap/costmap, by grid A* (tests/support/grid_planner.py);
publishes each plan on /rover1/planner/plan as the planner does."""
import math
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from sar_msgs.srv import PlanPath, PlanPathResponse

from tests.support.grid_planner import plan


def main() -> None:
    rospy.init_node("planner", anonymous=False)
    state = {"grid": None}
    lock = threading.Lock()

    def on_costmap(msg):
        with lock:
            state["grid"] = msg

    rospy.Subscriber("/rover1/global_costmap/costmap", OccupancyGrid, on_costmap, queue_size=1)
    pub = rospy.Publisher("/rover1/planner/plan", Path, queue_size=1, latch=True)

    def handle(req):
        t0 = time.perf_counter()
        with lock:
            g = state["grid"]
        res = PlanPathResponse()
        if g is None:
            res.success, res.message = False, "no global costmap yet"
            return res
        i = g.info
        cells = np.asarray(g.data, dtype=np.int16).reshape(i.height, i.width)
        start = (req.start.pose.position.x, req.start.pose.position.y)
        goal = (req.goal.pose.position.x, req.goal.pose.position.y)
        pts, msg = plan(cells, i.resolution, i.origin.position.x, i.origin.position.y, start, goal)
        if pts is None:
            res.success, res.message = False, msg
            return res
        path = Path()
        path.header.frame_id, path.header.stamp = "map", rospy.Time.now()
        for x, y in pts:
            ps = PoseStamped()
            ps.header = path.header
            ps.pose.position.x, ps.pose.position.y = x, y
            ps.pose.orientation.w = 1.0
            path.poses.append(ps)
        res.success, res.message, res.path = True, msg, path
        res.adjusted_goal = req.goal
        steps = zip(pts, pts[1:], strict=False)
        res.length_m = float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in steps))
        res.plan_time_ms = (time.perf_counter() - t0) * 1e3
        pub.publish(path)
        return res

    rospy.Service("/rover1/planner/make_plan", PlanPath, handle)
    rospy.spin()


if __name__ == "__main__":
    main()
