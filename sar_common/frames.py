"""Frames and rotations of the whole project, in one place: the simulator, the simulated flight
controller and the motion-capture splitter all use these. No rospy.

Conventions
- Quaternions are 4-tuples (x, y, z, w), the component order of tf2 and geometry_msgs; a unit
  quaternion q rotates vectors of the child (body) frame into the parent frame. MAVLink sends
  (w, x, y, z): convert at the link with `quat_from_wxyz` / `quat_to_wxyz`.
- Rotation matrices are 3x3 numpy arrays with the same meaning (child → parent).
- Euler angles are Z-Y-X (yaw, pitch, roll) Tait-Bryan angles, as MAVLink's ATTITUDE and tf's RPY.
- The map is ENU (x east, y north, z up) with FLU bodies (x forward, y left, z up), REP-103.
- Two z-down local frames are tied to the map (`LocalFrame`):
  ``ned``: x = north = map y, y = east = map x, z = down = -map z (mavros' ENU↔NED, REP-147);
  ``frd``: x = map x, y = -map y, z = -map z, the map turned 180° about x (TR §4.2.3: "the y- and
  z-axis change sign"), a local frame not aligned with north, as motion capture gives it.
  Bodies are FRD (x forward, y right, z down) in both.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]

Q_IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)
Q_X180: Quat = (1.0, 0.0, 0.0, 0.0)        # 180° about x: FLU ↔ FRD, map ↔ map-FRD

# vectors map (ENU) → local frame, one proper rotation each
R_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
R_FRD_ENU = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
R_LOCAL_ENU = {"ned": R_NED_ENU, "frd": R_FRD_ENU}
# body FLU → body FRD (its own inverse)
R_FRD_FLU = np.diag([1.0, -1.0, -1.0])


def cross(a: Sequence[float], b: Sequence[float]) -> np.ndarray:
    """3-vector cross product (numpy's np.cross is slow for single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


# ---------------------------------------------------------------------------------- quaternions
def quat_normalize(q: Sequence[float]) -> Quat:
    """Unit quaternion of q; raises ValueError for a zero or non-finite q."""
    # (tolist: a numpy array's elements without a numpy scalar each, ~6 times faster)
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else map(float, q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n < 1e-12 or not math.isfinite(n):
        raise ValueError(f"cannot normalise quaternion {tuple(q)!r}")
    return (x / n, y / n, z / n, w / n)


def quat_multiply(a: Sequence[float], b: Sequence[float]) -> Quat:
    """Hamilton product a ⊗ b (first b, then a: R(a ⊗ b) = R(a) R(b))."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_conjugate(q: Sequence[float]) -> Quat:
    """The inverse rotation of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def quat_rotate(q: Sequence[float], v: Sequence[float]) -> Vec3:
    """The vector v (child frame) expressed in the parent frame: q v q*."""
    x, y, z, w = q
    vx, vy, vz = v
    # t = 2 (q_vec × v); v' = v + w t + q_vec × t
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz, vz + w * tz + x * ty - y * tx)


def quat_positive(q: Sequence[float]) -> Quat:
    """The same rotation with w >= 0."""
    return tuple(q) if q[3] >= 0 else (-q[0], -q[1], -q[2], -q[3])


def quat_from_wxyz(q: Sequence[float]) -> Quat:
    """MAVLink's (w, x, y, z) → (x, y, z, w)."""
    return (q[1], q[2], q[3], q[0])


def quat_to_wxyz(q: Sequence[float]) -> tuple[float, float, float, float]:
    """(x, y, z, w) → MAVLink's (w, x, y, z)."""
    return (q[3], q[0], q[1], q[2])


def quat_from_axis_angle(axis: Sequence[float], angle_rad: float) -> Quat:
    n = math.sqrt(sum(a * a for a in axis))
    if n < 1e-12:
        return Q_IDENTITY
    s = math.sin(angle_rad / 2.0) / n
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle_rad / 2.0))


def quat_from_yaw(yaw_rad: float) -> Quat:
    return (0.0, 0.0, math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0))


# ---------------------------------------------------------------------------------- matrices
def quat_to_matrix(q: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a quaternion (normalised first)."""
    x, y, z, w = quat_normalize(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(r) -> Quat:
    """Unit quaternion, w >= 0, of a rotation matrix (Shepperd's method: the largest of the four
    candidates is the divisor, for accuracy near 180°)."""
    r11, r12, r13 = float(r[0][0]), float(r[0][1]), float(r[0][2])
    r21, r22, r23 = float(r[1][0]), float(r[1][1]), float(r[1][2])
    r31, r32, r33 = float(r[2][0]), float(r[2][1]), float(r[2][2])
    trace = r11 + r22 + r33
    if trace > max(r11, r22, r33):
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((r32 - r23) / s, (r13 - r31) / s, (r21 - r12) / s, 0.25 * s)
    elif r11 >= r22 and r11 >= r33:
        s = 2.0 * math.sqrt(max(1.0 + r11 - r22 - r33, 1e-300))
        q = (0.25 * s, (r12 + r21) / s, (r13 + r31) / s, (r32 - r23) / s)
    elif r22 >= r33:
        s = 2.0 * math.sqrt(max(1.0 + r22 - r11 - r33, 1e-300))
        q = ((r12 + r21) / s, 0.25 * s, (r23 + r32) / s, (r13 - r31) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 + r33 - r11 - r22, 1e-300))
        q = ((r13 + r31) / s, (r23 + r32) / s, 0.25 * s, (r21 - r12) / s)
    return quat_positive(quat_normalize(q))


# ---------------------------------------------------------------------------------- Euler angles
def euler_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_euler(r) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of a rotation matrix, Z-Y-X."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2][0])))
    return math.atan2(r[2][1], r[2][2]), pitch, math.atan2(r[1][0], r[0][0])


def quat_from_euler(roll: float, pitch: float, yaw: float) -> Quat:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def quat_to_euler(q: Sequence[float]) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of a unit quaternion, Z-Y-X (the same as matrix_to_euler of its matrix)."""
    x, y, z, w = q
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    return roll, pitch, math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_of_quat(q: Sequence[float]) -> float:
    """Heading (Z-Y-X yaw) of a quaternion."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap_pi(a: float) -> float:
    """An angle in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


# ---------------------------------------------------------------------------------- ENU/NED, FLU/FRD
def enu_to_ned(v: Sequence[float]) -> Vec3:
    return (v[1], v[0], -v[2])


ned_to_enu = enu_to_ned            # the swap is its own inverse


def flu_to_frd(v: Sequence[float]) -> Vec3:
    return (v[0], -v[1], -v[2])


frd_to_flu = flu_to_frd


def enu_to_map_frd(v: Sequence[float]) -> Vec3:
    """Map ENU → the map-FRD frame of TR §4.2.3 (shared x, y and z change sign)."""
    return (v[0], -v[1], -v[2])


map_frd_to_enu = enu_to_map_frd


class LocalFrame:
    """A z-down local frame tied to the map (``ned`` or ``frd``, see the module doc): conversions of
    vectors, attitudes (body FLU in the map ↔ body FRD in the local frame) and headings."""

    def __init__(self, name: str = "ned"):
        if name not in R_LOCAL_ENU:
            raise ValueError(f"local frame {name!r} is not one of {sorted(R_LOCAL_ENU)}")
        self.name = name
        self.r_local_map = R_LOCAL_ENU[name]
        self.r_map_local = self.r_local_map.T
        self.q_local_map = matrix_to_quat(self.r_local_map)

    def vec_to_local(self, v_map) -> np.ndarray:
        return self.r_local_map @ np.asarray(v_map, dtype=float)

    def vec_to_map(self, v_local) -> np.ndarray:
        return self.r_map_local @ np.asarray(v_local, dtype=float)

    def rot_to_local(self, r_map_flu) -> np.ndarray:
        """Attitude body FLU → map  ⇒  attitude body FRD → local."""
        return self.r_local_map @ r_map_flu @ R_FRD_FLU

    def rot_to_map(self, r_local_frd) -> np.ndarray:
        return self.r_map_local @ r_local_frd @ R_FRD_FLU

    def quat_to_local(self, q_map_flu: Sequence[float]) -> Quat:
        """The same as rot_to_local, on quaternions (w >= 0)."""
        return quat_positive(quat_multiply(quat_multiply(self.q_local_map, q_map_flu), Q_X180))

    def quat_to_map(self, q_local_frd: Sequence[float]) -> Quat:
        return quat_positive(quat_multiply(quat_multiply(quat_conjugate(self.q_local_map), q_local_frd),
                                           Q_X180))

    def yaw_to_local(self, yaw_map: float) -> float:
        """Heading of the body x axis: map yaw (from +x, counter-clockwise) → local yaw."""
        return matrix_to_euler(self.rot_to_local(euler_to_matrix(0.0, 0.0, yaw_map)))[2]

    def yaw_to_map(self, yaw_local: float) -> float:
        return matrix_to_euler(self.rot_to_map(euler_to_matrix(0.0, 0.0, yaw_local)))[2]
