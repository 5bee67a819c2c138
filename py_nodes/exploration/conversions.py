"""Message conversions of the explorer and the Rover agent, in one place (no rospy: messages only)."""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped

from py_nodes.exploration.grid import Grid
from sar_common.frames import quat_from_yaw, yaw_of_quat


def grid_of(msg) -> Grid:
    """nav_msgs/OccupancyGrid → Grid (the map's origin orientation is taken as identity)."""
    i = msg.info
    return Grid.from_flat(np.asarray(msg.data, dtype=np.int8), i.width, i.height, i.resolution,
                          i.origin.position.x, i.origin.position.y)


def pose_stamped(frame: str, stamp, x: float, y: float, yaw: float | None) -> PoseStamped:
    """A goal pose; yaw None = the zero quaternion (the navigator's "any final heading")."""
    p = PoseStamped()
    p.header.frame_id, p.header.stamp = frame, stamp
    p.pose.position.x, p.pose.position.y = x, y
    q = p.pose.orientation
    if yaw is not None:
        q.x, q.y, q.z, q.w = quat_from_yaw(yaw)
    return p


def planar_of_transform(t, optical: bool = False) -> tuple[float, float, float]:
    """(x, y, yaw) of a geometry_msgs/TransformStamped; for an optical frame (z forward) the
    heading is that of its z axis, R · (0, 0, 1)."""
    tr, q = t.transform.translation, t.transform.rotation
    if optical:
        x, y, z, w = q.x, q.y, q.z, q.w
        zx, zy = 2 * (x * z + w * y), 2 * (y * z - w * x)
        return tr.x, tr.y, math.atan2(zy, zx)
    return tr.x, tr.y, yaw_of_quat((q.x, q.y, q.z, q.w))
