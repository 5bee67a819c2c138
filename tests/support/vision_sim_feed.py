"""Runs the Bullet simulator (default world) in-process and feeds one agent's camera to dp_tracker.

    python vision_sim_feed.py --truth OUT.jsonl --t0 T (--rover X Y YAW | --uav X Y Z YAW)
                              [--duration S] [--still] [--ideal]

Publishes what dp_tracker needs and nothing else: /<agent>/camera/image_raw and camera_info (the
simulator's own rendering and conversion), TF map -> <agent>/base_link from the simulator's true
pose (standing in for the state estimation) and the simulator's static base_link -> camera.
Stamps are t0 + sim time. Each image's ground truth (persons and agent) goes to OUT.jsonl, one
JSON object per line. The camera is the simulator's default (photometric model on: shading,
exposure and white-balance drift, motion blur, noise; --ideal: exact images). The agents move
around the given pose (unless --still), each set every physics step with its true velocity (so
the motion blur follows it): the rover sways its heading by +-0.25 rad (period 6 s) and rolls
0.3 m back and forth along it (period 8 s); the UAV (the simulator's UAV plugin, its flight
controller not stepped) flies a 0.4 m circle round (X, Y) at Z (period 10 s, 0.25 m/s) with its
yaw swaying +-0.2 rad (period 7 s) and a 3 deg bank. The persons move as the world says. Runs
at about real time.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import TransformStamped  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image  # noqa: E402

from sim import ros_convert  # noqa: E402
from sim.engine import Simulator, config  # noqa: E402
from sim.outputs import ImageOut  # noqa: E402


def stamped(parent: str, child: str, stamp, xyz, quat) -> TransformStamped:
    m = TransformStamped()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, parent, child
    t, r = m.transform.translation, m.transform.rotation
    t.x, t.y, t.z = xyz
    r.x, r.y, r.z, r.w = quat
    return m


def in_view(camera, position) -> dict:
    """Where a person is: map (x, y), distance to the camera, and whether its centre is inside
    the image (10 px margin) and in front of the camera."""
    cam_pos, cam_rot = camera.pose()
    p = cam_rot.T @ (np.asarray(position) - cam_pos)
    inside = False
    if p[2] > 0.05:
        u, v = camera.model.project(p)
        inside = 10 <= u < camera.model.width - 10 and 10 <= v < camera.model.height - 10
    return {"xy": [position[0], position[1]], "distance_m": float(np.linalg.norm(p)), "in_view": bool(inside)}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--truth", required=True)
    ap.add_argument("--t0", type=float, required=True)
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--rover", type=float, nargs=3)
    where.add_argument("--uav", type=float, nargs=4)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--still", action="store_true", help="hold the agent at its pose")
    ap.add_argument("--ideal", action="store_true", help="the ideal camera (camera_ideal)")
    args = ap.parse_args(rospy.myargv()[1:])
    rospy.init_node("vision_sim_feed")
    outputs: list = []
    if args.rover:
        agent = "rover1"
        # camera_latency_ms 0: each image is paired with the poses of its own capture (below)
        sim = Simulator(config(world="visionen", motor_timeout_s=0.0, camera_ideal=args.ideal,
                               camera_latency_ms=0.0),
                        sink=outputs.append)
    else:
        agent = "uav1"
        plugin = "sim.uav.plugin:UavPlugin"
        sim = Simulator(config(world="visionen", plugins=[plugin], camera_ideal=args.ideal,
                               camera_latency_ms=0.0,
                               plugin_params={plugin: {"onboard_port": 0, "gcs_local_port": 0}}),
                        sink=outputs.append)
    try:
        if args.rover:
            camera = sim.rovers[agent].camera
            body = sim.rovers[agent].body.body
            (_, _, z), _ = sim.body_pose(agent)
            x, y, yaw = args.rover

            def place(t_s: float) -> None:
                a = 0.0 if args.still else 0.25 * math.sin(2 * math.pi * t_s / 6.0)
                da = 0.0 if args.still else 0.25 * 2 * math.pi / 6.0 * math.cos(2 * math.pi * t_s / 6.0)
                s = 0.0 if args.still else 0.15 * math.sin(2 * math.pi * t_s / 8.0)
                ds = 0.0 if args.still else 0.15 * 2 * math.pi / 8.0 * math.cos(2 * math.pi * t_s / 8.0)
                h = yaw + a
                sim.bullet.resetBasePositionAndOrientation(
                    body, [x + s * math.cos(yaw), y + s * math.sin(yaw), z],
                    [0.0, 0.0, math.sin(h / 2), math.cos(h / 2)])
                sim.bullet.resetBaseVelocity(body, [ds * math.cos(yaw), ds * math.sin(yaw), 0.0],
                                             [0.0, 0.0, da])
        else:
            uav = sim.plugins[0]
            camera = uav.camera
            x, y, z, yaw = args.uav

            def place(t_s: float) -> None:
                w = 0.0 if args.still else 2 * math.pi / 10.0
                r = 0.0 if args.still else 0.4
                a = w * t_s
                h = yaw + (0.0 if args.still else 0.2 * math.sin(2 * math.pi * t_s / 7.0))
                dh = 0.0 if args.still else 0.2 * 2 * math.pi / 7.0 * math.cos(2 * math.pi * t_s / 7.0)
                bank = 0.0 if args.still else math.radians(3.0)  # roll towards the circle's centre
                q = sim.bullet.getQuaternionFromEuler([bank * math.cos(a - h), bank * math.sin(a - h), h])
                body.set_pose((x + r * math.cos(a), y + r * math.sin(a), z), q,
                                  linear=(-r * w * math.sin(a), r * w * math.cos(a), 0.0),
                                  angular=(0.0, 0.0, dh))
            body = getattr(uav.body, "kinematic", uav.body)  # the UAV's Bullet body
            uav.step = lambda t_s, dt_s: place(t_s + dt_s)  # flight controller not stepped
            uav.after_step = lambda t_s: None
        image_pub = rospy.Publisher(f"/{agent}/camera/image_raw", Image, queue_size=2)
        info_pub = rospy.Publisher(f"/{agent}/camera/camera_info", CameraInfo, queue_size=2)
        tf_pub = tf2_ros.TransformBroadcaster()
        static = tf2_ros.StaticTransformBroadcaster()
        static.sendTransform([stamped(s.parent, s.child, rospy.Time(args.t0), s.xyz, s.quat)
                              for s in sim.static_transforms])
        wall0 = time.monotonic()
        with open(args.truth, "w") as truth:
            place(0.0)
            while not rospy.is_shutdown() and sim.time_s < args.duration:
                if args.rover:
                    place(sim.time_s + sim.dt_s)
                sim.step()
                lag = sim.time_s - (time.monotonic() - wall0)
                if lag > 0:
                    time.sleep(lag)
                for out in outputs:
                    if not (isinstance(out, ImageOut) and out.topic == f"/{agent}/camera"):
                        continue
                    stamp = rospy.Time(args.t0 + out.stamp_s)
                    pos, orn = sim.body_pose(agent)
                    tf_pub.sendTransform(stamped("map", f"{agent}/base_link", stamp, pos, orn))
                    img, info = ros_convert.image(out)
                    img.header.stamp = info.header.stamp = stamp
                    persons = {p.person.color: in_view(camera, sim.body_pose(name)[0])
                               for name, p in sim.persons.items()}
                    truth.write(json.dumps({"stamp": stamp.to_sec(), "persons": persons,
                                            agent: [pos[0], pos[1], pos[2]]}) + "\n")
                    truth.flush()
                    info_pub.publish(info)
                    image_pub.publish(img)
                outputs.clear()
    finally:
        sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
