"""Rigid-body quadrotor model of the sar UAV, integrated in sim time (pure numpy, ROS-free).

The airframe is the report's Lumenier QAV-R 2 (TR §6.1) carrying a Pixhawk 4, a Raspberry Pi 4b,
a camera and a 3S 11.1 V LiPo. Figures chosen (documented in docs/flight_controller.md):
220 mm motor-to-motor diagonal (arm 0.11 m), 5" propellers, all-up mass 0.90 kg, maximum thrust
4 × 5.5 N (thrust/weight 2.5), motor time constant 30 ms.

State (map frame ENU, body FLU): position p [m], velocity v [m/s], attitude quaternion q
(body → map, x y z w as sar_common.frames), body angular rate w [rad/s]. Inputs: collective thrust
[N] and body torque [N m], both passed through a first-order motor lag and saturated. The ground is
z = ground_z_m (the floor, or whatever surface the simulator says is under the vehicle: a Rover's
deck): resting on it the vehicle cannot sink, and horizontal motion is stopped by friction. Every
touch-down is counted with its downward speed (`touchdowns`, `touchdown_speed_mps`). Obstacles are the
simulator's: it reports a contact with `contact()` and moves a vehicle resting on a moving
support with `move_with()`; the model itself knows no world geometry (so it runs without Bullet).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sar_common.frames import quat_from_yaw, quat_multiply, quat_normalize, quat_to_matrix

GRAVITY_MS2 = 9.80665


@dataclass
class AirframeParams:
    mass_kg: float = 0.90
    arm_length_m: float = 0.11                 # centre to motor (220 mm diagonal)
    inertia_kgm2: tuple = (0.0042, 0.0042, 0.0075)
    max_thrust_n: float = 22.0                 # four motors, 5.5 N each
    max_torque_nm: tuple = (0.45, 0.45, 0.06)  # roll, pitch from arm × thrust difference; yaw from drag
    motor_tau_s: float = 0.03
    linear_drag_ns_m: float = 0.20             # rotor + body drag, per axis
    body_size_m: tuple = (0.25, 0.25, 0.10)    # collision box for the simulator


@dataclass
class QuadState:
    p: np.ndarray = field(default_factory=lambda: np.zeros(3))
    v: np.ndarray = field(default_factory=lambda: np.zeros(3))
    q: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    w: np.ndarray = field(default_factory=lambda: np.zeros(3))


class QuadrotorModel:
    """Six-degree-of-freedom quadrotor. `step(dt_s)` advances the state; inputs are set with
    `set_command(thrust_n, torque_nm)`; `motors_enabled = False` cuts the motors at once."""

    MAX_STEP_S = 0.0025   # the simulator's physics step (400 Hz): one integration step per step

    def __init__(self, params: AirframeParams | None = None, position=(0.0, 0.0, 0.0), yaw_rad: float = 0.0,
                 ground_z_m: float = 0.0):
        self.params = params or AirframeParams()
        self.ground_z_m = float(ground_z_m)
        self.state = QuadState()
        self.state.p = np.array(position, dtype=float)
        self.state.q = np.array(quat_from_yaw(yaw_rad))
        self.inertia = np.array(self.params.inertia_kgm2, dtype=float)
        self._inertia = tuple(float(v) for v in self.params.inertia_kgm2)
        self.max_torque = tuple(float(v) for v in self.params.max_torque_nm)
        self.thrust_n = 0.0                      # actual (after motor lag)
        self.torque_nm = np.zeros(3)
        self._thrust_cmd = 0.0
        self._torque_cmd = (0.0, 0.0, 0.0)
        self.motors_enabled = True
        self.on_ground = self.state.p[2] <= self.ground_z_m + 1e-6
        self.accel_map = np.zeros(3)             # last linear acceleration [m/s²], map frame
        self.time_s = 0.0
        self.touchdowns = 0                      # times the vehicle came down onto the ground
        self.touchdown_speed_mps = 0.0           # downward speed at the last touch-down [m/s]
        self.touchdown_velocity = np.zeros(3)    # velocity just before the last touch-down [m/s], map
        self._in_contact = self.on_ground        # on the ground since the last touch-down

    @property
    def hover_thrust_n(self) -> float:
        return self.params.mass_kg * GRAVITY_MS2

    def set_command(self, thrust_n: float, torque_nm) -> None:
        self._thrust_cmd = min(max(float(thrust_n), 0.0), self.params.max_thrust_n)
        # per axis in scalars (np.clip costs ~10 us per call)
        self._torque_cmd = tuple(min(max(float(t), -m), m)
                                 for t, m in zip(torque_nm, self.max_torque, strict=True))

    def rotation(self) -> np.ndarray:
        """Body FLU → map."""
        return quat_to_matrix(self.state.q)

    def specific_force_body(self) -> np.ndarray:
        """What an accelerometer measures [m/s²], body FLU."""
        g = np.array([0.0, 0.0, -GRAVITY_MS2])
        return self.rotation().T @ (self.accel_map - g)

    def step(self, dt_s: float) -> None:
        if dt_s <= 0.0:
            return
        # equal steps of at most MAX_STEP_S (a 2.5 ms step is one, not 2 + 0.5 ms)
        n = max(1, math.ceil(float(dt_s) / self.MAX_STEP_S - 1e-9))
        h = float(dt_s) / n
        for _ in range(n):
            self._substep(h)
        self.time_s += dt_s

    def _substep(self, h: float) -> None:
        # scalar arithmetic (the same operations as on numpy 3-vectors, without numpy's per-call
        # cost, which is most of the time on 3-vectors); the state stays numpy arrays
        prm, s = self.params, self.state
        a = min(1.0, h / prm.motor_tau_s)
        if self.motors_enabled:
            self.thrust_n += a * (self._thrust_cmd - self.thrust_n)
            tq, tc = self.torque_nm, self._torque_cmd
            tx, ty, tz = (tq[0] + a * (tc[0] - tq[0]), tq[1] + a * (tc[1] - tq[1]),
                          tq[2] + a * (tc[2] - tq[2]))
            self.torque_nm = np.array([tx, ty, tz])
        else:  # a stopped propeller gives no thrust, however the lag says
            self.thrust_n = 0.0
            self.torque_nm = np.zeros(3)
            tx = ty = tz = 0.0

        qx, qy, qz, qw = float(s.q[0]), float(s.q[1]), float(s.q[2]), float(s.q[3])
        n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)   # R = quat_to_matrix(q): thrust is
        x, y, z, w = qx / n, qy / n, qz / n, qw / n              # along its 3rd column
        thrust, m, drag = self.thrust_n, prm.mass_kg, prm.linear_drag_ns_m
        vx, vy, vz = float(s.v[0]), float(s.v[1]), float(s.v[2])
        ax = (2 * (x * z + y * w) * thrust - drag * vx) / m
        ay = (2 * (y * z - x * w) * thrust - drag * vy) / m
        az = ((1 - 2 * (x * x + y * y)) * thrust - drag * vz - m * GRAVITY_MS2) / m

        resting = s.p[2] <= self.ground_z_m + 1e-6 and az <= 0.0 and vz <= 0.0
        if resting:
            # lying on the floor: the ground carries the weight, friction stops it, it sits level
            self._touch_down()
            self.on_ground = True
            s.p[2] = self.ground_z_m
            s.v[:] = 0.0
            s.w[:] = 0.0
            yaw = np.arctan2(2 * (x * y + z * w), 1 - 2 * (y * y + z * z))
            s.q = np.array(quat_from_yaw(yaw))
            self.accel_map = np.zeros(3)
            return

        self.on_ground = False
        vx, vy, vz = vx + ax * h, vy + ay * h, vz + az * h
        s.v = np.array([vx, vy, vz])
        s.p = np.array([s.p[0] + vx * h, s.p[1] + vy * h, s.p[2] + vz * h])
        if s.p[2] < self.ground_z_m:  # touch-down: the floor stops the fall
            self._touch_down()
            s.p[2] = self.ground_z_m
            s.v[2] = 0.0
        elif s.p[2] > self.ground_z_m + 1e-6:
            self._in_contact = False
        self.accel_map = np.array([ax, ay, az])

        # rotational dynamics: I dw/dt = tau - w x (I w)
        wx, wy, wz = float(s.w[0]), float(s.w[1]), float(s.w[2])
        ix, iy, iz = self._inertia
        iwx, iwy, iwz = ix * wx, iy * wy, iz * wz
        wx, wy, wz = (wx + (tx - (wy * iwz - wz * iwy)) / ix * h, wy + (ty - (wz * iwx - wx * iwz)) / iy * h,
                      wz + (tz - (wx * iwy - wy * iwx)) / iz * h)
        s.w = np.array([wx, wy, wz])
        # q += (q ⊗ (w, 0)) h / 2, normalised (quat_multiply and quat_normalize, inlined)
        dx = qw * wx + qy * wz - qz * wy
        dy = qw * wy - qx * wz + qz * wx
        dz = qw * wz + qx * wy - qy * wx
        dw = -qx * wx - qy * wy - qz * wz
        qx, qy, qz, qw = qx + dx * 0.5 * h, qy + dy * 0.5 * h, qz + dz * 0.5 * h, qw + dw * 0.5 * h
        n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        s.q = np.array([qx / n, qy / n, qz / n, qw / n]) if n > 1e-12 and math.isfinite(n) \
            else np.array(quat_normalize((qx, qy, qz, qw)))   # raises, as before

    def _touch_down(self) -> None:
        if not self._in_contact:
            self._in_contact = True
            self.touchdowns += 1
            self.touchdown_velocity = self.state.v.copy()
            self.touchdown_speed_mps = max(0.0, -float(self.state.v[2]))

    # ------------------------------------------------------------------ the world's reactions
    def contact(self, normal, depth_m: float, other_velocity=(0.0, 0.0, 0.0)) -> None:
        """A contact with an obstacle, found by the simulator: the vehicle is moved `depth_m` along
        the unit `normal` (map, pointing from the obstacle to the vehicle) out of it, and loses the
        part of its velocity relative to the obstacle that goes into it (a perfectly inelastic
        impact; the velocity along the surface is kept)."""
        n = np.asarray(normal, dtype=float)
        s = self.state
        if depth_m > 0.0:
            s.p = s.p + n * depth_m
        v_in = float((s.v - np.asarray(other_velocity, dtype=float)) @ n)
        if v_in < 0.0:
            s.v = s.v - v_in * n

    def move_with(self, pivot_before, pivot_after, yaw_delta_rad: float) -> None:
        """Moves the vehicle rigidly with the support it rests on (a Rover's deck), whose reference
        point went from `pivot_before` to `pivot_after` (map) while it turned by `yaw_delta_rad`
        about the vertical; the ground height follows the pivot's height change."""
        s = self.state
        (bx, by, bz), (ax, ay, az) = pivot_before, pivot_after
        c, sn = math.cos(yaw_delta_rad), math.sin(yaw_delta_rad)
        px, py, pz = s.p.tolist()
        rx, ry = px - bx, py - by
        s.p = np.array([ax + c * rx - sn * ry, ay + sn * rx + c * ry, pz + (az - bz)])
        s.q = np.array(quat_normalize(quat_multiply(quat_from_yaw(yaw_delta_rad), s.q)))
        self.ground_z_m += float(az - bz)
