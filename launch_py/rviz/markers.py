"""Publishes /mission/markers (visualization_msgs/MarkerArray) for rviz: the persons the mission has
seen (from /mission/state's sightings, with their colour), the agents (their reported poses) and,
given a world file, its no-fly zones. A display aid of `./sar snapshot`, run beside rviz:

    .venv/bin/python launch_py/rviz/markers.py [--world WORLD]
"""
import argparse

import rospy
from geometry_msgs.msg import Point
from sar_msgs.msg import MissionState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

COLORS = {"blue": (0.1, 0.3, 1.0), "yellow": (1.0, 0.9, 0.0), "rover1": (0.1, 0.8, 0.2),
          "uav1": (0.8, 0.2, 0.9)}


def marker(ns, i, kind, rgb, alpha=1.0) -> Marker:
    m = Marker()
    m.header.frame_id = "map"
    m.ns, m.id, m.type, m.action = ns, i, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = ColorRGBA(*rgb, alpha)
    return m


def zones_markers(world) -> list:
    out = []
    for k, z in enumerate(world.no_fly_zones if world is not None else []):
        m = marker("no_fly", k, Marker.LINE_STRIP, (1.0, 0.1, 0.1))
        m.scale.x = 0.05
        m.points = [Point(x, y, 0.02) for x, y in list(z.polygon) + [z.polygon[0]]]
        out.append(m)
        t = marker("no_fly_label", k, Marker.TEXT_VIEW_FACING, (1.0, 0.3, 0.3))
        cx = sum(p[0] for p in z.polygon) / len(z.polygon)
        cy = sum(p[1] for p in z.polygon) / len(z.polygon)
        t.pose.position.x, t.pose.position.y, t.scale.z, t.text = cx, cy, 0.3, "no-fly"
        out.append(t)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", default="")
    args, _ = ap.parse_known_args(rospy.myargv()[1:])
    world = None
    if args.world:
        from sim.world import load_world
        world = load_world(args.world)
    rospy.init_node("mission_markers", anonymous=True)
    pub = rospy.Publisher("/mission/markers", MarkerArray, queue_size=2, latch=True)
    static = zones_markers(world)
    pub.publish(MarkerArray(static))

    def on_state(msg: MissionState) -> None:
        ms = list(static)
        for i, s in enumerate(msg.sightings):
            rgb = COLORS.get(s.color, (1.0, 1.0, 1.0))
            m = marker("persons", i, Marker.CYLINDER, rgb)
            m.pose.position.x, m.pose.position.y, m.pose.position.z = s.position.x, s.position.y, 0.15
            m.scale.x = m.scale.y = 0.35
            m.scale.z = 0.3
            ms.append(m)
            t = marker("person_labels", i, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0))
            rescued = " (rescued)" if s.color in msg.rescued_colors else ""
            t.pose.position.x, t.pose.position.y, t.pose.position.z = s.position.x, s.position.y + 0.4, 0.5
            t.scale.z, t.text = 0.25, f"{s.color}{rescued}"
            ms.append(t)
        for i, a in enumerate(msg.agents):
            q = a.pose.orientation
            if q.x == q.y == q.z == q.w == 0.0:  # no pose reported
                continue
            m = marker("agents", i, Marker.ARROW, COLORS.get(a.name, (1.0, 1.0, 1.0)))
            m.pose = a.pose
            m.scale.x, m.scale.y, m.scale.z = 0.5, 0.12, 0.12
            ms.append(m)
            t = marker("agent_labels", i, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0))
            t.pose.position.x, t.pose.position.y = a.pose.position.x, a.pose.position.y - 0.4
            t.pose.position.z = 0.5
            t.scale.z, t.text = 0.22, f"{a.name}: {a.state}"
            ms.append(t)
        title = marker("title", 0, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0))
        title.pose.position.x, title.pose.position.y, title.scale.z = 5.0, -0.6, 0.35
        title.text = f"mission: {msg.state}  rescued {msg.persons_rescued}"
        ms.append(title)
        pub.publish(MarkerArray(ms))

    rospy.Subscriber("/mission/state", MissionState, on_state, queue_size=2)
    rospy.spin()


if __name__ == "__main__":
    main()
