"""The sensors of the simulated UAV: the one place where the flight controller's inputs are taken
from the physics (the quadrotor model). Everything the estimator and the controllers know comes
out of here, as a real sensor would give it; the flight controller holds no other handle on the
true state.

- IMU: gyro (body rates, FRD) and accelerometer (specific force, FRD), ideal.
- AHRS tilt: roll and pitch of body FRD w.r.t. a z-down frame, i.e. what PX4's attitude filter gets
  from gyro + accelerometer; modelled as exact (the accelerometer fixes tilt, not heading). Roll and
  pitch are the same in every z-down frame that differs from NED by a heading only (NED, and the
  motion capture's FRD frame), so they carry no frame information.
- Compass: magnetic heading = heading w.r.t. true north (the map's +y) + Gaussian noise + a constant
  bias (a residual calibration error), seeded.
- Barometer: height above the map's floor plane (z = 0), as down [m], + Gaussian noise.
- GPS: NED position w.r.t. the map origin + Gaussian noise.
"""
from __future__ import annotations

import math

import numpy as np

from sar_common.frames import LocalFrame, quat_conjugate, quat_normalize, quat_rotate, quat_to_euler, wrap_pi
from sim.uav.model import GRAVITY_MS2

_NED = LocalFrame("ned")


class SensorSuite:
    def __init__(self, model, cfg, rng: np.random.Generator):
        self._model = model
        self._cfg = cfg
        self._rng = rng
        self._mag_bias = math.radians(cfg.mag_bias_deg)

    # (in scalars: numpy's per-call cost on 3-vectors is most of the time at 200 Hz)
    def gyro_frd(self) -> np.ndarray:
        w = self._model.state.w
        return np.array([float(w[0]), -float(w[1]), -float(w[2])])   # R_FRD_FLU @ w

    def accel_frd(self) -> tuple[float, float, float]:
        """Specific force R^T (a - g) in body FRD, R = the attitude body FLU → map."""
        a = self._model.accel_map
        q = quat_normalize(self._model.state.q)
        bx, by, bz = quat_rotate(quat_conjugate(q), (float(a[0]), float(a[1]), float(a[2]) + GRAVITY_MS2))
        return bx, -by, -bz

    def _euler_ned(self) -> tuple[float, float, float]:
        return quat_to_euler(_NED.quat_to_local(self._model.state.q))

    def ahrs_tilt(self) -> tuple[float, float]:
        """Roll and pitch of body FRD in a z-down frame: with R (body FLU → map ENU), the bottom row
        of R_ned = R_NED_ENU R R_FLU_FRD is (-R20, R21, R22), whatever the heading."""
        x, y, z, w = quat_normalize(self._model.state.q)
        r20, r21, r22 = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
        return math.atan2(r21, r22), math.asin(max(-1.0, min(1.0, r20)))

    def compass_heading(self) -> float:
        sigma = math.radians(self._cfg.mag_noise_deg)
        noise = self._rng.normal(0.0, sigma) if sigma > 0 else 0.0
        return wrap_pi(self._euler_ned()[2] + self._mag_bias + noise)

    def baro_down_m(self) -> float:
        return -float(self._model.state.p[2]) + self._rng.normal(0.0, self._cfg.baro_noise_m)

    def gps_ned(self) -> np.ndarray:
        return _NED.vec_to_local(self._model.state.p) + self._rng.normal(0.0, self._cfg.gps_noise_m, 3)
