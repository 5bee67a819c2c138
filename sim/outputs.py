"""What the simulator core emits, in plain Python (the node turns these into ROS messages)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.camera import CameraModel


@dataclass
class ScanOut:
    topic: str
    stamp_s: float
    frame_id: str
    ranges: np.ndarray  # float32 [m]; +inf no return, -inf too close
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    scan_time_s: float


@dataclass
class ImageOut:
    topic: str  # prefix: publishes <topic>/image_raw and <topic>/camera_info
    stamp_s: float
    frame_id: str
    bgr: np.ndarray  # (h, w, 3) uint8
    model: CameraModel


@dataclass
class OdomOut:
    topic: str
    stamp_s: float
    frame_id: str
    child_frame_id: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]  # x, y, z, w
    linear: tuple[float, float, float]
    angular: tuple[float, float, float]
    pose_var: tuple[float, float, float, float, float, float]  # x y z roll pitch yaw variances
    twist_var: tuple[float, float, float, float, float, float]


@dataclass
class PosesOut:
    """The poses of several bodies at one instant (the ground truth of every body, one message)."""
    topic: str
    stamp_s: float
    frame_id: str
    poses: list  # [(child frame = body name, (x, y, z), (x, y, z, w))]


@dataclass
class ImuOut:
    topic: str
    stamp_s: float
    frame_id: str
    angular_velocity: tuple[float, float, float]  # [rad/s] in frame_id
    linear_acceleration: tuple[float, float, float]  # [m/s^2] specific force (+g up at rest)
    gyro_var: float
    accel_var: float


@dataclass(frozen=True)
class StaticTransform:
    parent: str
    child: str
    xyz: tuple[float, float, float]
    quat: tuple[float, float, float, float]  # x, y, z, w


@dataclass
class CollisionOut:
    """A contact of a body with another: kind "crash" or "landing" (published on /sim/collisions)."""
    stamp_s: float
    kind: str  # "crash" | "landing"
    body: str  # the body that moved into the contact, e.g. "uav1"
    other: str  # what it touched: "floor", "wall_x0", "box3", "rover1", "person_blue", ...
    position: tuple[float, float, float]  # contact point in map [m]
    normal: tuple[float, float, float]  # unit normal on `other`, towards `body`, map
    relative_velocity: tuple[float, float, float]  # body minus other at the contact, map [m/s]
    approach_speed: float  # relative speed along -normal [m/s], >= 0
    topic: str = "/sim/collisions"
