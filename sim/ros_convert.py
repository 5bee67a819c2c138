"""Conversions between the simulator core's outputs (sim.outputs) and ROS messages, in one place."""
from __future__ import annotations

import genpy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sar_msgs.msg import Collision
from sensor_msgs.msg import CameraInfo, Image, Imu, LaserScan
from tf2_msgs.msg import TFMessage

from sim.outputs import CollisionOut, ImageOut, ImuOut, OdomOut, PosesOut, ScanOut, StaticTransform

_last_stamp: list = [None, None]   # (t_s, genpy.Time): the messages of one step share a stamp


def stamp(t_s: float) -> genpy.Time:
    """The genpy.Time of t_s (the same object for the same t_s: stamps are never mutated)."""
    if _last_stamp[0] != t_s:
        _last_stamp[:] = [t_s, genpy.Time.from_sec(max(0.0, t_s))]
    return _last_stamp[1]


def clock(t_s: float) -> Clock:
    return Clock(clock=stamp(t_s))


def _diag6(var) -> list[float]:
    cov = [0.0] * 36
    for i, v in enumerate(var):
        cov[7 * i] = float(v)
    return cov


def scan(out: ScanOut) -> LaserScan:
    msg = LaserScan()
    msg.header.stamp = stamp(out.stamp_s)
    msg.header.frame_id = out.frame_id
    msg.angle_min = out.angle_min
    msg.angle_increment = out.angle_increment
    msg.angle_max = out.angle_min + out.angle_increment * (len(out.ranges) - 1)
    msg.scan_time = out.scan_time_s
    msg.time_increment = out.scan_time_s / len(out.ranges)
    msg.range_min = out.range_min
    msg.range_max = out.range_max
    msg.ranges = out.ranges.tolist()
    return msg


def image(out: ImageOut, reuse: tuple | None = None, pixels: bool = True) -> tuple[Image, CameraInfo]:
    """Image and CameraInfo; `reuse` = (_, a CameraInfo of the same camera) is refilled instead
    of building a new one. `pixels=False` leaves the Image's data empty (the publisher sends
    out.bgr itself, without a copy: sar_common.ros_publish)."""
    h, w = out.bgr.shape[:2]
    img = Image()
    img.header.stamp = stamp(out.stamp_s)
    img.header.frame_id = out.frame_id
    img.height, img.width = h, w
    img.encoding = "bgr8"
    img.is_bigendian = 0
    img.step = w * 3
    img.data = out.bgr.tobytes() if pixels else b""
    if reuse is not None and reuse[1] is not None and (reuse[1].height, reuse[1].width) == (h, w):
        info = reuse[1]
        info.header = img.header
        return img, info
    info = CameraInfo()
    info.header = img.header
    info.height, info.width = h, w
    info.distortion_model = "plumb_bob"
    info.D = [0.0] * 5
    info.K = out.model.K
    info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    info.P = out.model.P
    return img, info


def odometry(out: OdomOut, msg: Odometry | None = None) -> Odometry:
    """An Odometry of `out`; `msg` (a previous one of the same topic) is refilled if given."""
    msg = msg if msg is not None else Odometry()
    msg.header.stamp = stamp(out.stamp_s)
    msg.header.frame_id = out.frame_id
    msg.child_frame_id = out.child_frame_id
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = out.position
    q.x, q.y, q.z, q.w = out.orientation
    tl, ta = msg.twist.twist.linear, msg.twist.twist.angular
    tl.x, tl.y, tl.z = out.linear
    ta.x, ta.y, ta.z = out.angular
    msg.pose.covariance = _diag6(out.pose_var)
    msg.twist.covariance = _diag6(out.twist_var)
    return msg


def poses(out: PosesOut, msg: TFMessage | None = None) -> TFMessage:
    """A TFMessage of `out` (one TransformStamped per body; not for /tf); `msg`, a previous one of
    the same topic, is refilled if it has as many bodies."""
    if msg is None or len(msg.transforms) != len(out.poses):
        msg = TFMessage(transforms=[TransformStamped() for _ in out.poses])
    st = stamp(out.stamp_s)
    for tf, (child, pos, orn) in zip(msg.transforms, out.poses, strict=True):
        tf.header.stamp = st
        tf.header.frame_id = out.frame_id
        tf.child_frame_id = child
        t, q = tf.transform.translation, tf.transform.rotation
        t.x, t.y, t.z = pos
        q.x, q.y, q.z, q.w = orn
    return msg


def imu(out: ImuOut, msg: Imu | None = None) -> Imu:
    """An Imu of `out`; `msg` (a previous one of the same topic) is refilled if given."""
    msg = msg if msg is not None else Imu()
    msg.header.stamp = stamp(out.stamp_s)
    msg.header.frame_id = out.frame_id
    msg.orientation.w = 1.0
    msg.orientation_covariance = [-1.0] + [0.0] * 8  # no orientation estimate
    a, g = msg.angular_velocity, msg.linear_acceleration
    a.x, a.y, a.z = out.angular_velocity
    g.x, g.y, g.z = out.linear_acceleration
    msg.angular_velocity_covariance = [out.gyro_var, 0, 0, 0, out.gyro_var, 0, 0, 0, out.gyro_var]
    msg.linear_acceleration_covariance = [out.accel_var, 0, 0, 0, out.accel_var, 0, 0, 0, out.accel_var]
    return msg


def collision(out: CollisionOut) -> Collision:
    msg = Collision()
    msg.header.stamp = stamp(out.stamp_s)
    msg.header.frame_id = "map"
    msg.kind, msg.body, msg.other = out.kind, out.body, out.other
    msg.position.x, msg.position.y, msg.position.z = out.position
    msg.normal.x, msg.normal.y, msg.normal.z = out.normal
    rv = msg.relative_velocity
    rv.x, rv.y, rv.z = out.relative_velocity
    msg.approach_speed = float(out.approach_speed)
    return msg


def static_tf(transforms: list[StaticTransform], t_s: float = 0.0) -> TFMessage:
    msg = TFMessage()
    for tf in transforms:
        ts = TransformStamped()
        ts.header.stamp = stamp(t_s)
        ts.header.frame_id = tf.parent
        ts.child_frame_id = tf.child
        tr, rot = ts.transform.translation, ts.transform.rotation
        tr.x, tr.y, tr.z = tf.xyz
        rot.x, rot.y, rot.z, rot.w = tf.quat
        msg.transforms.append(ts)
    return msg
