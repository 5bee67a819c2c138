"""Every conversion between the ROS side (map ENU, body FLU; REP-103) and the flight controller's
local frame (z down, body FRD) of the offboard node, in one place. No rospy.

The FC's local frame follows from the external position it is fed (docs/flight_controller.md,
"Frames"): with PX4's default EKF2_EV_CTRL (yaw fused) and ODOMETRY in MAV_FRAME_LOCAL_FRD it is
the map-FRD frame of TR §4.2.3 (x = map x, y = -map y, z = -map z), `LocalFrame("frd")`; with
EV yaw off it is NED (`LocalFrame("ned")`) and the mocap is sent in NED. Either way its origin is
the map's, so map → odom is the identity rotation (sar_common.frames.LocalFrame holds the maths).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sar_common.frames import LocalFrame, map_frd_to_enu, quat_conjugate, quat_rotate

NAN = math.nan
# SET_POSITION_TARGET_LOCAL_NED type_mask bits (MAVLink POSITION_TARGET_TYPEMASK)
TM_X, TM_Y, TM_Z, TM_VX, TM_VY, TM_VZ = 1, 2, 4, 8, 16, 32
TM_ACCEL = 64 | 128 | 256
TM_YAW, TM_YAW_RATE = 1024, 2048
MAP_FRD = LocalFrame("frd")


@dataclass(frozen=True)
class MapSetpoint:
    """A setpoint in the map (ENU) frame; NaN marks an axis that is not commanded."""

    position: tuple[float, float, float] = (NAN, NAN, NAN)
    velocity: tuple[float, float, float] = (NAN, NAN, NAN)
    yaw: float = NAN               # [rad] heading of body x from map +x, counter-clockwise
    yaw_rate: float = NAN          # [rad/s] about map +z

    def values(self) -> list[float]:
        return [*self.position, *self.velocity, self.yaw, self.yaw_rate]


@dataclass(frozen=True)
class LocalSetpoint:
    """The same in the FC's local frame, with MAVLink's type_mask."""

    position: tuple[float, float, float]
    velocity: tuple[float, float, float]
    yaw: float
    yaw_rate: float
    type_mask: int


def setpoint_to_local(sp: MapSetpoint, frame: LocalFrame) -> LocalSetpoint:
    """Map ENU setpoint → SET_POSITION_TARGET_LOCAL_NED fields (unused fields 0, masked)."""
    mask = TM_ACCEL
    pos = [0.0, 0.0, 0.0]
    vel = [0.0, 0.0, 0.0]
    p_local = frame.vec_to_local([0.0 if math.isnan(v) else v for v in sp.position])
    v_local = frame.vec_to_local([0.0 if math.isnan(v) else v for v in sp.velocity])
    # an axis of the map maps to exactly one local axis (both frames are axis permutations/flips)
    perm = [int(np.argmax(np.abs(frame.r_local_map[i]))) for i in range(3)]
    for i, bit in enumerate((TM_X, TM_Y, TM_Z)):
        if math.isnan(sp.position[perm[i]]):
            mask |= bit
        else:
            pos[i] = float(p_local[i])
    for i, bit in enumerate((TM_VX, TM_VY, TM_VZ)):
        if math.isnan(sp.velocity[perm[i]]):
            mask |= bit
        else:
            vel[i] = float(v_local[i])
    yaw = 0.0
    if math.isnan(sp.yaw):
        mask |= TM_YAW
    else:
        yaw = frame.yaw_to_local(sp.yaw)
    yaw_rate = 0.0
    if math.isnan(sp.yaw_rate):
        mask |= TM_YAW_RATE
    else:
        yaw_rate = -sp.yaw_rate     # z up → z down: a counter-clockwise turn is a negative local rate
    return LocalSetpoint(tuple(pos), tuple(vel), yaw, yaw_rate, mask)


def mocap_to_local(pos_map_frd: Sequence[float], quat_map_frd: Sequence[float],
                   frame: LocalFrame) -> tuple[np.ndarray, tuple]:
    """sar_msgs/VisualOdometry (map-FRD, body FRD; docs/mocap.md) → position and orientation
    (x, y, z, w) in the FC's local frame."""
    p_map = map_frd_to_enu(pos_map_frd)
    q_map = MAP_FRD.quat_to_map(quat_map_frd)
    return frame.vec_to_local(p_map), frame.quat_to_local(q_map)


def mocap_to_map(pos_map_frd: Sequence[float], quat_map_frd: Sequence[float]) -> tuple[tuple, tuple]:
    """sar_msgs/VisualOdometry → map ENU position and body FLU orientation."""
    return tuple(map_frd_to_enu(pos_map_frd)), MAP_FRD.quat_to_map(quat_map_frd)


@dataclass(frozen=True)
class MapState:
    """The FC's estimate as the ROS side sees it: map ENU, body FLU."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]      # body FLU → map (x, y, z, w)
    velocity_map: tuple[float, float, float]
    velocity_body: tuple[float, float, float]           # body FLU (nav_msgs/Odometry's twist frame)
    rates_body: tuple[float, float, float]              # body FLU [rad/s]


def local_to_map_state(pos_local, vel_local, quat_local_frd, rates_frd, frame: LocalFrame) -> MapState:
    """LOCAL_POSITION_NED (+ ATTITUDE_QUATERNION) in the local frame → map ENU / body FLU."""
    p = frame.vec_to_map(pos_local)
    v = frame.vec_to_map(vel_local)
    q = frame.quat_to_map(quat_local_frd)
    vb = quat_rotate(quat_conjugate(q), v)
    r = (rates_frd[0], -rates_frd[1], -rates_frd[2])
    return MapState(tuple(float(x) for x in p), tuple(float(x) for x in q), tuple(float(x) for x in v),
                    tuple(float(x) for x in vb), tuple(float(x) for x in r))


def rotate_vector(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """v in a frame whose orientation in the map is q → v in the map (twist of a setpoint given
    in another frame)."""
    return tuple(float(x) for x in quat_rotate(q, v))
