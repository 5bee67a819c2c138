"""State estimator of the simulated flight controller (the role of PX4's EKF2). It is fed sensor
samples only (sim.uav.sensors, and the external vision data the companion sends): it has no handle
on the simulated vehicle's true state.

Heading and the local frame, as EKF2 does it (PX4 "Using Vision or Motion Capture Systems";
EKF2_EV_CTRL bits 0 horizontal position, 1 vertical position, 2 velocity, 3 yaw):
- Roll and pitch come from the AHRS (gyro + accelerometer, sim.uav.sensors); the heading is
  propagated with the gyro and corrected by one heading source.
- EV yaw fusion on (bit 3) and the external data carry an orientation: the heading source is the
  external yaw. At the first such sample the heading is reset to it, so the local frame *is* the
  external frame (NED or FRD alike), and external positions are fused as they come.
- Otherwise the heading source is the compass (true north + noise): the local frame is NED. External
  data in NED (VISION_POSITION_ESTIMATE, ODOMETRY with MAV_FRAME_LOCAL_NED) are fused as they come;
  data in FRD (ODOMETRY with MAV_FRAME_LOCAL_FRD) are first rotated into NED by the heading offset
  between the estimate and the external orientation (low-pass filtered), as EKF2's R_ev_to_ekf.
  FRD data without an orientation cannot be placed and are rejected.

Position: per axis of the local frame, a two-state Kalman filter [position, velocity] predicted with
the accelerometer (rotated by the attitude estimate) and corrected by
- external position samples (VISION_POSITION_ESTIMATE / ODOMETRY, or the simulated GPS): fused
  only while consecutive samples arrive less than `max_sample_gap_s` (0.2 s) apart, as EKF2 drops
  a source that is too slow (TR §6.5: "if the frequency is too low, the filter will not fuse the
  data");
- the barometer, for height only, while no external height is being fused.
The horizontal position is valid while the last fused sample is younger than `pos_timeout_s`;
the vertical position stays valid on the barometer.
- external velocity (bit 2; ODOMETRY's vx, vy, vz, in body FRD as its child_frame_id
  MAV_FRAME_BODY_FRD says), rotated into the local frame by the attitude estimate, when finite.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sar_common.frames import euler_to_matrix, quat_from_euler, quat_positive, wrap_pi

GRAVITY_MS2 = 9.80665
EV_CTRL_HPOS, EV_CTRL_VPOS, EV_CTRL_VEL, EV_CTRL_YAW = 1, 2, 4, 8


@dataclass
class EstimatorParams:
    max_sample_gap_s: float = 0.2
    pos_timeout_s: float = 1.0
    pos_noise_m: float = 0.05       # measurement std of an external position sample
    vel_noise_ms: float = 0.1       # measurement std of an external velocity sample (EKF2_EVV_NOISE)
    baro_noise_m: float = 0.10
    accel_noise_ms2: float = 0.35   # process noise (accelerometer) std
    ev_ctrl: int = 15               # EKF2_EV_CTRL bitmask (PX4's default: all on)
    mag_tau_s: float = 2.0          # time constant of the compass heading correction [s]
    ev_yaw_tau_s: float = 0.5       # time constant of the external-yaw heading correction [s]
    ev_rot_tau_s: float = 1.0       # low-pass of the FRD → NED heading offset [s]
    yaw_timeout_s: float = 0.5      # external yaw older than this: back to the compass [s]


class _Axis:
    def __init__(self):
        self.x = np.zeros(2)
        self.P = np.diag([100.0, 100.0])

    def predict(self, acc: float, dt: float, q_acc: float) -> None:
        # x = F x + b acc, P = F P F' + b b' q with F = [[1, dt], [0, 1]], b = [dt²/2, dt], in
        # scalars (numpy's per-call cost on 2x2 matrices is most of the time)
        b0, b1 = 0.5 * dt * dt, dt
        x0, x1 = self.x
        self.x = np.array([x0 + dt * x1 + b0 * acc, x1 + b1 * acc])
        (p00, p01), (p10, p11) = self.P
        a00, a01 = p00 + dt * p10, p01 + dt * p11
        self.P = np.array([[a00 + a01 * dt + b0 * b0 * q_acc, a01 + b0 * b1 * q_acc],
                           [p10 + p11 * dt + b1 * b0 * q_acc, p11 + b1 * b1 * q_acc]])

    def correct(self, z: float, r: float) -> None:
        self._correct(0, z, r)

    def correct_velocity(self, z: float, r: float) -> None:
        self._correct(1, z, r)

    def _correct(self, i: int, z: float, r: float) -> None:
        """Kalman update with a measurement of state i (0 position, 1 velocity), variance r; in
        scalars, as predict."""
        (p00, p01), (p10, p11) = self.P
        x0, x1 = self.x
        if i == 0:
            s, k0, k1, innov, h0, h1 = p00 + r, p00, p10, z - x0, p00, p01
        else:
            s, k0, k1, innov, h0, h1 = p11 + r, p01, p11, z - x1, p10, p11
        k0, k1 = k0 / s, k1 / s
        self.x = np.array([x0 + k0 * innov, x1 + k1 * innov])
        self.P = np.array([[p00 - k0 * h0, p01 - k0 * h1], [p10 - k1 * h0, p11 - k1 * h1]])

    def reset(self, z: float, r: float) -> None:
        self.x = np.array([z, 0.0])
        self.P = np.diag([r, 0.25])


class LocalPositionEstimator:
    def __init__(self, params: EstimatorParams | None = None):
        self.p = params or EstimatorParams()
        self.axes = [_Axis(), _Axis(), _Axis()]
        self.last_sample_s: float | None = None
        self.last_fused_s: float | None = None
        self.last_z_fused_s: float | None = None
        self.samples_fused = 0
        self.samples_rejected = 0
        self.z_valid = False
        self._xy_was_valid = False
        self._z_from_source = False
        self.time_s = 0.0
        # attitude: roll, pitch from the AHRS; yaw propagated and corrected here
        self.roll = self.pitch = self.yaw = 0.0
        self.yaw_aligned = False
        self.heading_source = "none"       # none | mag (compass) | ev (external yaw) | gyro (ev lost)
        self.last_ev_yaw_s: float | None = None
        self.ev_yaw_resets = 0
        self.ev_rotation_rad: float | None = None  # FRD data → NED, while the compass leads
        self._last_rot_s = 0.0
        self._r = np.eye(3)
        self._acc_dt = 0.0                     # IMU integrated since the last prediction: time [s]
        self._dv = (0.0, 0.0, 0.0)             # ... and velocity change, gravity removed [m/s]

    # -- validity
    def xy_valid(self, t_s: float | None = None) -> bool:
        t = self.time_s if t_s is None else t_s
        return self.last_fused_s is not None and t - self.last_fused_s < self.p.pos_timeout_s

    def valid(self, t_s: float | None = None) -> bool:
        return self.xy_valid(t_s) and self.z_valid

    @property
    def position(self) -> np.ndarray:
        return np.array([a.x[0] for a in self.axes])

    @property
    def velocity(self) -> np.ndarray:
        return np.array([a.x[1] for a in self.axes])

    @property
    def attitude(self) -> np.ndarray:
        """Rotation body FRD → local frame (the attitude estimate)."""
        return self._r

    @property
    def attitude_quat(self) -> tuple[float, float, float, float]:
        """The attitude as a unit quaternion (x, y, z, w), w >= 0 (the same rotation as `attitude`)."""
        return quat_positive(quat_from_euler(self.roll, self.pitch, self.yaw))

    @property
    def euler(self) -> tuple[float, float, float]:
        return self.roll, self.pitch, self.yaw

    def ev_yaw_fusion(self) -> bool:
        return bool(self.p.ev_ctrl & EV_CTRL_YAW)

    # -- inputs: inertial sensors
    def imu_sample(self, t_s: float, dt_s: float, gyro_frd, accel_frd, tilt: tuple[float, float],
                   predict: bool = True) -> None:
        """IMU sample at sim time t_s covering dt_s: gyro [rad/s] and specific force [m/s²] in body
        FRD, and the AHRS tilt (roll, pitch) [rad]. Propagates the heading at once; the position and
        velocity with `predict`, over every sample since the last prediction (their velocity changes
        summed: EKF2 predicts at 100 Hz on the IMU's delta velocities, EKF2_PREDICT_US 10 ms)."""
        self.time_s = t_s
        self.roll, self.pitch = float(tilt[0]), float(tilt[1])
        cr, sr = math.cos(self.roll), math.sin(self.roll)
        cp = max(math.cos(self.pitch), 1e-3)
        self.yaw = wrap_pi(self.yaw + (gyro_frd[1] * sr + gyro_frd[2] * cr) / cp * dt_s)
        if self.heading_source == "ev" and t_s - self.last_ev_yaw_s > self.p.yaw_timeout_s:
            # external yaw lost: the heading coasts on the gyro, the local frame stays the external
            # one (the compass would pull it to north)
            self.heading_source = "gyro"
        self._r = r = euler_to_matrix(self.roll, self.pitch, self.yaw)
        # the specific force into the local frame, gravity removed, summed (scalars: numpy's
        # per-call cost on 3-vectors is most of the time at 200 Hz)
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r.tolist()
        fx, fy, fz = float(accel_frd[0]), float(accel_frd[1]), float(accel_frd[2])
        dvx, dvy, dvz = self._dv
        self._dv = (dvx + (r00 * fx + r01 * fy + r02 * fz) * dt_s,
                    dvy + (r10 * fx + r11 * fy + r12 * fz) * dt_s,
                    dvz + (r20 * fx + r21 * fy + r22 * fz + GRAVITY_MS2) * dt_s)
        self._acc_dt += dt_s
        if not predict:
            return
        dt, self._acc_dt = self._acc_dt, 0.0
        dv, self._dv = self._dv, (0.0, 0.0, 0.0)
        q = self.p.accel_noise_ms2 ** 2
        for a, dvi in zip(self.axes, dv, strict=True):
            a.predict(dvi / dt, dt, q)
        xy = self.xy_valid(t_s)
        if self._xy_was_valid and not xy:
            self._z_from_source = False
        self._xy_was_valid = xy

    def mag_sample(self, t_s: float, heading_rad: float, dt_s: float) -> None:
        """Compass heading w.r.t. north [rad], a sample every dt_s. Ignored once the local frame
        follows the external yaw (EKF2 fuses one heading source)."""
        if self.heading_source in ("ev", "gyro") or not math.isfinite(heading_rad):
            return
        if not self.yaw_aligned:
            self.yaw, self.yaw_aligned, self.heading_source = heading_rad, True, "mag"
            return
        k = min(1.0, dt_s / self.p.mag_tau_s)
        self.yaw = wrap_pi(self.yaw + k * wrap_pi(heading_rad - self.yaw))

    # -- inputs: external vision
    def ev_sample(self, t_s: float, pos, frame: str, yaw_ev: float | None, vel_body=None) -> bool:
        """External vision at sim time t_s: position and heading (None = no orientation) in the
        external frame `frame` ("ned" or "frd"), optionally the velocity in body FRD. True if the
        position was fused."""
        pos = np.asarray(pos, dtype=float)
        has_yaw = yaw_ev is not None and math.isfinite(yaw_ev)
        if has_yaw and self.ev_yaw_fusion():
            if self.heading_source in ("none", "mag"):
                self.ev_yaw_resets += 1
                self.yaw = float(yaw_ev)        # the local frame becomes the external frame
                self.yaw_aligned, self.heading_source = True, "ev"
            else:
                self.heading_source = "ev"      # (back after a gap: the same frame, no reset)
                k = min(1.0, (t_s - self.last_ev_yaw_s) / self.p.ev_yaw_tau_s)
                self.yaw = wrap_pi(self.yaw + k * wrap_pi(yaw_ev - self.yaw))
            self.last_ev_yaw_s = t_s
            self._r = euler_to_matrix(self.roll, self.pitch, self.yaw)
        elif frame == "frd" and self.heading_source in ("none", "mag"):
            # heading from the compass: turn the FRD data into NED by the heading offset
            if not has_yaw:
                self.samples_rejected += 1
                return False
            offset = wrap_pi(self.yaw - yaw_ev)
            if self.ev_rotation_rad is None or t_s - self._last_rot_s > self.p.pos_timeout_s:
                self.ev_rotation_rad = offset
            else:
                k = min(1.0, (t_s - self._last_rot_s) / self.p.ev_rot_tau_s)
                step = k * wrap_pi(offset - self.ev_rotation_rad)
                self.ev_rotation_rad = wrap_pi(self.ev_rotation_rad + step)
            self._last_rot_s = t_s
            c, s = math.cos(self.ev_rotation_rad), math.sin(self.ev_rotation_rad)
            pos = np.array([c * pos[0] - s * pos[1], s * pos[0] + c * pos[1], pos[2]])
        fused = self.position_sample(t_s, pos)
        if fused and vel_body is not None and self.p.ev_ctrl & EV_CTRL_VEL:
            v = np.asarray(vel_body, dtype=float)
            if v.shape == (3,) and np.all(np.isfinite(v)):
                v_local = self._r @ v
                r = self.p.vel_noise_ms ** 2
                for i in range(3):
                    self.axes[i].correct_velocity(float(v_local[i]), r)
        return fused

    def heading_offset(self, yaw_ev: float) -> float:
        """How far an external heading is from this estimate [rad]."""
        return abs(wrap_pi(yaw_ev - self.yaw))

    def position_sample(self, t_s: float, pos_local) -> bool:
        """A position sample in the local frame arrived at sim time t_s; True if fused."""
        pos = np.asarray(pos_local, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            self.samples_rejected += 1
            return False
        prev = self.last_sample_s
        self.last_sample_s = t_s
        if prev is None or t_s - prev >= self.p.max_sample_gap_s:
            self.samples_rejected += 1
            return False
        r = self.p.pos_noise_m ** 2
        fuse_xy = bool(self.p.ev_ctrl & EV_CTRL_HPOS)
        fuse_z = bool(self.p.ev_ctrl & EV_CTRL_VPOS)
        if not (fuse_xy or fuse_z):
            self.samples_rejected += 1
            return False
        if fuse_xy:
            if not self.xy_valid(t_s):
                for i in range(2):
                    self.axes[i].reset(pos[i], r)
            else:
                for i in range(2):
                    self.axes[i].correct(pos[i], r)
            self.last_fused_s = t_s
            self._xy_was_valid = True
        if fuse_z:
            if not self._z_from_source and not self.z_valid:
                self.axes[2].reset(pos[2], r)
            else:
                self.axes[2].correct(pos[2], r)
            self._z_from_source = True
            self.z_valid = True
            self.last_z_fused_s = t_s
        self.samples_fused += 1
        return True

    def baro_sample(self, t_s: float, z_local: float) -> None:
        """Barometric height (local z, down positive); used while no external height is fused."""
        if self.last_z_fused_s is not None and t_s - self.last_z_fused_s < self.p.pos_timeout_s:
            return
        r = self.p.baro_noise_m ** 2
        if not self.z_valid:
            self.axes[2].reset(z_local, r)
            self.z_valid = True
        else:
            self.axes[2].correct(z_local, r)
