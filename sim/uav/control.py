"""PX4-like multicopter controllers, in the flight controller's local frame (NED, body FRD).

The cascade follows PX4's mc_pos_control / mc_att_control / mc_rate_control:
position P → velocity PI (+ feed-forward) → acceleration → thrust vector with tilt and
horizontal-acceleration limits → attitude setpoint → attitude P (quaternion error) → body-rate P
→ torque. Gains and limits carry PX4's parameter names (MPC_*, MC_*) and are documented in
docs/flight_controller.md, with the measured step responses.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sar_common.frames import quat_conjugate, quat_multiply
from sim.uav.model import GRAVITY_MS2

NAN3 = (math.nan, math.nan, math.nan)


@dataclass
class ControlParams:
    mpc_xy_p: float = 0.95          # position P, horizontal [1/s]
    mpc_z_p: float = 1.0            # position P, vertical [1/s]
    mpc_xy_vel_p_acc: float = 1.8   # velocity P [m/s² per m/s]
    mpc_xy_vel_i_acc: float = 0.4   # velocity I [m/s² per m]
    mpc_z_vel_p_acc: float = 4.0
    mpc_z_vel_i_acc: float = 2.0
    mpc_xy_vel_max: float = 2.0     # [m/s]
    mpc_z_vel_max_up: float = 1.5   # [m/s]
    mpc_z_vel_max_dn: float = 1.0   # [m/s]
    mpc_acc_hor_max: float = 3.0    # [m/s²]
    mpc_tiltmax_air_deg: float = 35.0
    mpc_thr_min: float = 0.08       # fraction of max thrust
    mpc_thr_max: float = 1.0
    mc_roll_p: float = 6.5          # attitude P [1/s]
    mc_pitch_p: float = 6.5
    mc_yaw_p: float = 2.8
    mc_rollrate_max_deg: float = 220.0
    mc_yawrate_max_deg: float = 200.0
    mc_rate_k: float = 25.0         # rate loop bandwidth [1/s] (angular acceleration per rad/s error)
    mc_yawrate_k: float = 12.0


@dataclass
class Setpoint:
    """Per-axis local-frame setpoint; NaN = not controlled on that axis (as MAVLink's type_mask)."""
    position: tuple = NAN3
    velocity: tuple = NAN3
    yaw: float = math.nan           # [rad] NED
    yaw_rate: float = math.nan      # [rad/s]


class PositionController:
    """Position/velocity loops → thrust vector (NED, [N]) and attitude setpoint."""

    def __init__(self, params: ControlParams, mass_kg: float, max_thrust_n: float):
        self.p = params
        self.mass = mass_kg
        self.max_thrust = max_thrust_n
        self.vel_int = np.zeros(3)
        self.last_vel_sp = np.zeros(3)
        self.last_acc_sp = np.zeros(3)

    def reset(self) -> None:
        self.vel_int[:] = 0.0

    def velocity_setpoint(self, sp: Setpoint, pos: np.ndarray, z_only_valid: bool = False) -> np.ndarray:
        prm = self.p
        # per axis: feed-forward (0 if NaN) + P on the position error (if a position is given);
        # scalars, as numpy's per-call cost on 3 values is most of the time at the control rate
        out = []
        for psp, vff, gain, p in zip(sp.position, sp.velocity, (prm.mpc_xy_p, prm.mpc_xy_p, prm.mpc_z_p),
                                     pos, strict=True):
            v = 0.0 if math.isnan(vff) else float(vff)
            if not math.isnan(psp):
                v = v + gain * (float(psp) - p)
            out.append(v)
        vsp = np.array(out)
        # limits: horizontal norm, then vertical up/down
        h = math.hypot(vsp[0], vsp[1])
        if h > prm.mpc_xy_vel_max:
            vsp[:2] *= prm.mpc_xy_vel_max / h
        vsp[2] = min(max(vsp[2], -prm.mpc_z_vel_max_up), prm.mpc_z_vel_max_dn)
        return vsp

    def update(self, vel_sp: np.ndarray, vel: np.ndarray, dt_s: float) -> np.ndarray:
        """Returns the thrust vector [N] in NED (points up, i.e. negative z, when hovering)."""
        prm = self.p
        err = vel_sp - vel
        kp = np.array([prm.mpc_xy_vel_p_acc, prm.mpc_xy_vel_p_acc, prm.mpc_z_vel_p_acc])
        ki = np.array([prm.mpc_xy_vel_i_acc, prm.mpc_xy_vel_i_acc, prm.mpc_z_vel_i_acc])
        acc = kp * err + self.vel_int
        ah = math.hypot(acc[0], acc[1])
        acc_limited = ah > prm.mpc_acc_hor_max
        if acc_limited:
            acc[:2] *= prm.mpc_acc_hor_max / ah
        thrust = self.mass * (acc - np.array([0.0, 0.0, GRAVITY_MS2]))
        thrust, saturated = self._limit(thrust)
        if acc_limited and not saturated:   # horizontal limit hit: freeze the horizontal integrator only
            ki = np.array([0.0, 0.0, ki[2]])
        if not saturated:
            self.vel_int = np.minimum(np.maximum(self.vel_int + ki * err * dt_s, -4.0), 4.0)  # np.clip: slow
        self.last_vel_sp = vel_sp
        self.last_acc_sp = acc
        return thrust

    def _limit(self, thrust: np.ndarray) -> tuple[np.ndarray, bool]:
        prm = self.p
        saturated = False
        up = max(-thrust[2], prm.mpc_thr_min * self.max_thrust)
        up = min(up, prm.mpc_thr_max * self.max_thrust)
        if up != -thrust[2]:
            saturated = True
        horiz = thrust[:2].copy()
        max_h = up * math.tan(math.radians(prm.mpc_tiltmax_air_deg))
        # vertical thrust has priority; horizontal gets what the tilt limit and max thrust leave
        left = math.sqrt(max(0.0, (prm.mpc_thr_max * self.max_thrust) ** 2 - up * up))
        max_h = min(max_h, left)
        n = math.hypot(horiz[0], horiz[1])
        if n > max_h:
            horiz *= max_h / n
            saturated = True
        return np.array([horiz[0], horiz[1], -up]), saturated


def attitude_from_thrust(thrust_ned: np.ndarray, yaw: float) -> np.ndarray:
    """Rotation body FRD → NED whose -z axis is along the thrust and whose heading is `yaw`."""
    # in scalars: numpy's per-call cost on 3-vectors is most of the time at the control rate
    tx, ty, tz = float(thrust_ned[0]), float(thrust_ned[1]), float(thrust_ned[2])
    n = math.sqrt(tx * tx + ty * ty + tz * tz)
    zx, zy, zz = (-tx / n, -ty / n, -tz / n) if n > 1e-6 else (0.0, 0.0, 1.0)
    cy, sy = math.cos(yaw), math.sin(yaw)
    yx, yy, yz = -zz * sy, zz * cy, zx * sy - zy * cy        # z_b × (cos yaw, sin yaw, 0)
    ny = math.sqrt(yx * yx + yy * yy + yz * yz)
    if ny < 1e-6:
        yx, yy, yz, ny = -sy, cy, 0.0, 1.0
    yx, yy, yz = yx / ny, yy / ny, yz / ny
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx   # y_b × z_b
    return np.array([[xx, yx, zx], [xy, yy, zy], [xz, yz, zz]])


class AttitudeController:
    """Quaternion-error attitude P and body-rate P, output torque [N m] in body FRD."""

    def __init__(self, params: ControlParams, inertia_kgm2):
        self.p = params
        self.inertia = np.array(inertia_kgm2, dtype=float)

    def rate_setpoint(self, q, q_sp, yaw_rate_ff: float = 0.0) -> np.ndarray:
        """Body rates [rad/s, FRD] that turn the attitude q (body FRD → local, a unit quaternion
        x, y, z, w of either sign) towards q_sp."""
        prm = self.p
        x, y, z, w = quat_multiply(quat_conjugate(q), q_sp)
        if w < 0:
            x, y, z = -x, -y, -z
        rmax = math.radians(prm.mc_rollrate_max_deg)
        ymax = math.radians(prm.mc_yawrate_max_deg)
        # rate = P * 2 (x, y, z) + feed-forward, limited (scalars: cheaper than numpy on 3 values)
        rx = min(max(prm.mc_roll_p * (2.0 * x), -rmax), rmax)
        ry = min(max(prm.mc_pitch_p * (2.0 * y), -rmax), rmax)
        rz = min(max(prm.mc_yaw_p * (2.0 * z) + yaw_rate_ff, -ymax), ymax)
        return np.array([rx, ry, rz])

    def torque(self, rate_sp: np.ndarray, rate: np.ndarray) -> np.ndarray:
        k = np.array([self.p.mc_rate_k, self.p.mc_rate_k, self.p.mc_yawrate_k])
        return self.inertia * k * (rate_sp - rate)
