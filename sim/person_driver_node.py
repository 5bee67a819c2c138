"""Drives the world's distressed persons through their cmd_vel topics (as TR §7.4's launch file
did), for a simulator started with `_person_driver:=external`.

Subscribes /sim/ground_truth/<person> (nav_msgs/Odometry), publishes /sim/<person>/cmd_vel
(geometry_msgs/Twist) at rate_hz in sim time. The motion law is sim/person_driver.py, the same
as the simulator's in-process driver.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import rospy  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402

from sar_common.rosparams import read_node_params  # noqa: E402
from sar_common.simclock import init_node  # noqa: E402
from sim.person_driver import PersonDriver  # noqa: E402
from sim.world import WorldError, load_world  # noqa: E402

SCHEMA = Path(__file__).resolve().parent / "config" / "person_driver.yaml"


def yaw_of(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def main() -> int:
    init_node("person_driver")
    params = read_node_params(SCHEMA)
    try:
        world = load_world(params.world)
    except WorldError as err:
        rospy.logfatal(f"bad world: {err}")
        print(f"person_driver: bad world: {err}", file=sys.stderr)
        return 2
    drivers = {p.name: PersonDriver(p) for p in world.persons}
    poses: dict[str, tuple[float, float, float]] = {}
    pubs = {name: rospy.Publisher(f"/sim/{name}/cmd_vel", Twist, queue_size=5) for name in drivers}

    def on_pose(msg: Odometry, name: str) -> None:
        p = msg.pose.pose
        poses[name] = (p.position.x, p.position.y, yaw_of(p.orientation))

    for name in drivers:
        rospy.Subscriber(f"/sim/ground_truth/{name}", Odometry, on_pose, name, queue_size=1)
    rate = rospy.Rate(params.rate_hz)
    while not rospy.is_shutdown():
        for name, driver in drivers.items():
            if name in poses:
                v, w = driver.command(*poses[name])
                cmd = Twist()
                cmd.linear.x, cmd.angular.z = v, w
                pubs[name].publish(cmd)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    return 0


if __name__ == "__main__":
    sys.exit(main())
