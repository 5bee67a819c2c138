"""Test support only: a stand-in for the UAV's grid planner (sar_msgs/PlanPath on
/uav1/planner/make_plan, A* on /uav1/costmap, tests/support/uav_nav_fakes.py: astar), for when the
C++ planner is not built. Publishes each plan on /uav1/planner/plan as the planner does."""
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from sar_msgs.srv import PlanPath, PlanPathResponse

from py_nodes.uav_nav.grid import Grid
from tests.support.uav_nav_fakes import astar


def main() -> None:
    rospy.init_node("planner")
    state, lock = {}, threading.Lock()

    def on_costmap(msg):
        data = np.asarray(msg.data, np.int8).reshape(msg.info.height, msg.info.width)
        o = msg.info.origin.position
        with lock:
            state["grid"] = Grid(data, msg.info.resolution, (o.x, o.y))

    rospy.Subscriber("/uav1/costmap", OccupancyGrid, on_costmap, queue_size=1)
    pub = rospy.Publisher("/uav1/planner/plan", Path, queue_size=1, latch=True)

    def handle(req):
        t0 = time.perf_counter()
        res = PlanPathResponse()
        with lock:
            g = state.get("grid")
        if g is None:
            res.success, res.message = False, "no costmap yet"
            return res
        pts = astar(g, (req.start.pose.position.x, req.start.pose.position.y),
                    (req.goal.pose.position.x, req.goal.pose.position.y))
        if pts is None:
            res.success, res.message = False, "no path"
            return res
        res.path.header.frame_id, res.path.header.stamp = "map", rospy.Time.now()
        for x, y in pts:
            ps = PoseStamped()
            ps.header = res.path.header
            ps.pose.position.x, ps.pose.position.y, ps.pose.orientation.w = x, y, 1.0
            res.path.poses.append(ps)
        res.success, res.adjusted_goal = True, res.path.poses[-1]
        res.length_m = float(sum(np.hypot(*np.diff(np.asarray(pts), axis=0).T)))
        res.plan_time_ms = (time.perf_counter() - t0) * 1e3
        pub.publish(res.path)
        return res

    rospy.Service("/uav1/planner/make_plan", PlanPath, handle)
    pub.publish(Path())
    rospy.spin()


if __name__ == "__main__":
    main()
