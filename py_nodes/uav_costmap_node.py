"""uav_costmap: the UAV's costmap (TR §6.7, §6.7.2) from the operator's no-fly-zone map and the arena's
walls, inflated, published latched on /uav1/costmap for the UAV's planner. The C++ costmap node
spans the map it is given, and the no-fly map ends at the arena's edge, where the walls begin;
this node pads it with the walls and inflates (py_nodes/uav_nav/grid.py)."""
from pathlib import Path

import rospy
from nav_msgs.msg import OccupancyGrid

from py_nodes.uav_nav.grid import build_costmap, load_no_fly
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = Path(__file__).resolve().parent / "config" / "uav_costmap.yaml"


def to_msg(grid, frame_id: str) -> OccupancyGrid:
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = rospy.Time.now(), frame_id
    h, w = grid.shape
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution, msg.info.width, msg.info.height = grid.resolution, w, h
    msg.info.origin.position.x, msg.info.origin.position.y = grid.origin
    msg.info.origin.orientation.w = 1.0
    msg.data = grid.data.astype("int8").ravel().tolist()
    return msg


def main() -> None:
    init_node("uav_costmap")
    p = read_node_params(SCHEMA)
    no_fly, forbidden = load_no_fly(p.no_fly_map)
    grid = build_costmap(no_fly, forbidden, p.wall_padding_m, p.inscribed_radius_m, p.inflation_radius_m,
                         p.cost_scaling_factor)
    pub = rospy.Publisher(p.topic, OccupancyGrid, queue_size=1, latch=True)
    pub.publish(to_msg(grid, p.frame_id))
    h, w = grid.shape
    rospy.loginfo(f"uav_costmap: {w} x {h} cells at {grid.resolution} m from {p.no_fly_map} "
                  f"({forbidden.sum()} no-fly cells) on {p.topic}")
    if p.publish_period_s > 0:
        rospy.Timer(rospy.Duration(p.publish_period_s), lambda _e: pub.publish(to_msg(grid, p.frame_id)))
    rospy.spin()


if __name__ == "__main__":
    main()
