"""A planar extended Kalman filter for a skid-steer ground robot. No rospy.

State s = [x, y, yaw, v, w, b_g]: position [m] and heading [rad] of base_link in the filter's
world frame (odom or map), forward speed v [m/s] and yaw rate w [rad/s] in base_link, and the
constant bias b_g [rad/s] of the gyro's z axis (the simulated and real MEMS gyros have one; the
motion capture's heading and the standstill odometry make it observable).

Motion model (unicycle, constant velocity, the model of robot_localization's 2D mode):
    x' = x + v cos(yaw) dt,  y' = y + v sin(yaw) dt,  yaw' = yaw + w dt,  v' = v,  w' = w,  b' = b
driven by white noise: accelerations (var per second), the gyro bias' random walk, and slip that
grows with the distance driven (var per metre, as wheel odometry's error grows, Borenstein &
Feng 1996) and with the angle turned (var per radian).

Every measurement this Rover has is linear in the state, so the update is a plain Kalman update
on rows of the state: wheel odometry twist z = [v, w], gyro z = w + b_g, pose z = [x, y, yaw].
Only the prediction is linearised. Innovations of angles are wrapped to [-pi, pi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sar_common.frames import wrap_pi

X, Y, YAW, V, W, BG = range(6)
N = 6
NAMES = ("x", "y", "yaw", "v", "w", "gyro_bias")


@dataclass(frozen=True)
class ProcessNoise:
    """Process noise densities of the motion model; values and reasons in the node's schema
    (py_nodes/config/state_estimator.yaml)."""
    accel_var: float             # forward acceleration [(m/s^2)^2 s]: var(v) grows by this * dt
    ang_accel_var: float         # angular acceleration [(rad/s^2)^2 s]
    gyro_bias_var: float         # bias random walk [(rad/s)^2 / s]
    slip_var_per_m: float        # position variance per metre driven [m^2/m], along and across
    slip_yaw_var_per_rad: float  # heading variance per radian turned [rad^2/rad]
    pose_var: float              # position variance per second, always [m^2/s] (keeps P > 0)
    yaw_var: float               # heading variance per second, always [rad^2/s]


@dataclass
class UpdateResult:
    accepted: bool
    mahalanobis2: float


def _mirror_upper(p: list) -> None:
    """Copies the upper triangle of a row-major NxN covariance onto the lower: exactly symmetric."""
    for i in range(1, N):
        for j in range(i):
            p[N * i + j] = p[N * j + i]


class PlanarEkf:
    """The filter: `predict(t)` to a time, `update...(...)` with a linear measurement.

    The state `s` is a list of six floats and the covariance a row-major list of 36 (`P` gives it
    as a 6x6 array): at this size numpy's cost is its per-call overhead (~1 us a call, ~20 calls a
    prediction), and the filters run ~500 predictions and ~500 updates a second of sensor time.
    The prediction and the updates are written out on the scalars, using the sparsity of the
    Jacobian and of the measurement rows (tests/unit/test_estimation_fusion.py holds them to the
    textbook matrix form)."""

    __slots__ = ("noise", "t", "s", "_p")

    def __init__(self, noise: ProcessNoise, t: float, state=None, cov=None):
        self.noise = noise
        self.t = float(t)
        self.s = [0.0] * N if state is None else [float(v) for v in state]
        self._p = ([float(i == j) for i in range(N) for j in range(N)] if cov is None
                   else [float(v) for v in np.asarray(cov, dtype=float).reshape(N * N)])

    @property
    def P(self) -> np.ndarray:
        return np.array(self._p).reshape(N, N)

    def copy(self) -> PlanarEkf:
        e = PlanarEkf.__new__(PlanarEkf)
        e.noise, e.t, e.s, e._p = self.noise, self.t, self.s[:], self._p[:]
        return e

    def restore(self, other: PlanarEkf) -> None:
        self.t, self.s, self._p = other.t, other.s[:], other._p[:]

    # ------------------------------------------------------------------------------ prediction
    def predict(self, t: float) -> None:
        """Moves the filter forward to time t [s]; a t in the past leaves it unchanged (the
        caller replays history for delayed measurements, see fusion.BufferedFilter)."""
        dt = t - self.t
        if dt <= 0.0:
            return
        s, q, p = self.s, self.noise, self._p
        yaw, v, w = s[YAW], s[V], s[W]
        c, sn = math.cos(yaw), math.sin(yaw)
        s[X] += v * c * dt
        s[Y] += v * sn * dt
        s[YAW] = wrap_pi(yaw + w * dt)
        # F = I + the Jacobian's five entries: (x, yaw) a, (x, v) b, (y, yaw) e, (y, v) d, (yaw, w) dt
        a, b, e, d = -v * sn * dt, c * dt, v * c * dt, sn * dt
        # F P: rows x, y, yaw take multiples of rows yaw, v and w
        r2, r3, r4 = p[12:18], p[18:24], p[24:30]
        rows = ([p[j] + a * r2[j] + b * r3[j] for j in range(N)],
                [p[N + j] + e * r2[j] + d * r3[j] for j in range(N)],
                [r2[j] + dt * r4[j] for j in range(N)],
                r3, r4, p[30:36])
        # (F P) F^T: the same on the columns
        out = []
        for r in rows:
            c2, c3 = r[YAW], r[V]
            out += (r[X] + a * c2 + b * c3, r[Y] + e * c2 + d * c3, c2 + dt * r[W], c3, r[W], r[BG])
        dist, turn = abs(v) * dt, abs(w) * dt
        pos_var = q.slip_var_per_m * dist + q.pose_var * dt
        out[0] += pos_var
        out[7] += pos_var
        out[14] += q.slip_yaw_var_per_rad * turn + q.yaw_var * dt
        out[21] += q.accel_var * dt
        out[28] += q.ang_accel_var * dt
        out[35] += q.gyro_bias_var * dt
        _mirror_upper(out)
        self._p = out
        self.t = t

    # ------------------------------------------------------------------------------ updates
    def update_pose(self, z, R, gate_chi2: float = 0.0) -> UpdateResult:
        """Kalman update with a pose z = [x, y, yaw] (rows x, y, yaw of the state) and its 3x3
        covariance R (nested sequences), the yaw innovation wrapped, in Joseph form (it stays
        symmetric positive definite with near-exact measurements: mocap). With gate_chi2 > 0 a
        pose whose squared Mahalanobis distance of the innovation exceeds it is rejected and
        changes nothing."""
        s, p = self.s, self._p
        iv = (z[0] - s[X], z[1] - s[Y], wrap_pi(z[2] - s[YAW]))
        # S = P[:3, :3] + R and its inverse (adjugate over the determinant)
        s00, s01, s02 = p[0] + R[0][0], p[1] + R[0][1], p[2] + R[0][2]
        s10, s11, s12 = p[6] + R[1][0], p[7] + R[1][1], p[8] + R[1][2]
        s20, s21, s22 = p[12] + R[2][0], p[13] + R[2][1], p[14] + R[2][2]
        c00, c01, c02 = s11 * s22 - s12 * s21, s12 * s20 - s10 * s22, s10 * s21 - s11 * s20
        det = s00 * c00 + s01 * c01 + s02 * c02
        if not (det != 0.0 and math.isfinite(det)):
            return UpdateResult(False, math.inf)
        k = 1.0 / det
        si = ((c00 * k, (s02 * s21 - s01 * s22) * k, (s01 * s12 - s02 * s11) * k),
              (c01 * k, (s00 * s22 - s02 * s20) * k, (s02 * s10 - s00 * s12) * k),
              (c02 * k, (s01 * s20 - s00 * s21) * k, (s00 * s11 - s01 * s10) * k))
        u = [si[i][0] * iv[0] + si[i][1] * iv[1] + si[i][2] * iv[2] for i in range(3)]   # S^-1 innov
        d2 = iv[0] * u[0] + iv[1] * u[1] + iv[2] * u[2]
        if not math.isfinite(d2) or (gate_chi2 > 0.0 and d2 > gate_chi2):
            return UpdateResult(False, d2)
        # K = P H^T S^-1: P's first three columns times S^-1
        K = []
        for i in range(N):
            a0, a1, a2 = p[6 * i], p[6 * i + 1], p[6 * i + 2]
            K.append((a0 * si[0][0] + a1 * si[1][0] + a2 * si[2][0],
                      a0 * si[0][1] + a1 * si[1][1] + a2 * si[2][1],
                      a0 * si[0][2] + a1 * si[1][2] + a2 * si[2][2]))
        for i in range(N):
            ki = K[i]
            s[i] += ki[0] * iv[0] + ki[1] * iv[1] + ki[2] * iv[2]
        s[YAW] = wrap_pi(s[YAW])
        # Joseph form A P A^T + K R K^T with A = I - K H: A P = P - K P[:3, :]
        top = (p[0:6], p[6:12], p[12:18])
        AP = [[p[6 * i + j] - (K[i][0] * top[0][j] + K[i][1] * top[1][j] + K[i][2] * top[2][j])
               for j in range(N)] for i in range(N)]
        KR = [(ki[0] * R[0][0] + ki[1] * R[1][0] + ki[2] * R[2][0],
               ki[0] * R[0][1] + ki[1] * R[1][1] + ki[2] * R[2][1],
               ki[0] * R[0][2] + ki[1] * R[1][2] + ki[2] * R[2][2]) for ki in K]
        out = [0.0] * (N * N)
        for i in range(N):
            r, kr = AP[i], KR[i]
            # (A P A^T)_ij = (A P)_ij - sum_m (A P)_im K_jm ;  (K R K^T)_ij = sum_m (K R)_im K_jm
            for j in range(i, N):
                kj = K[j]
                out[N * i + j] = (r[j] - (r[0] * kj[0] + r[1] * kj[1] + r[2] * kj[2])
                                  + (kr[0] * kj[0] + kr[1] * kj[1] + kr[2] * kj[2]))
        _mirror_upper(out)
        self._p = out
        return UpdateResult(True, d2)

    def update_scalar(self, z: float, h, r: float) -> None:
        """Kalman update with one scalar measurement z = h·s + noise(r) and no gate, h given by
        its non-zero entries ((index, coefficient), ...): the cheap path for the 100 Hz gyro and
        the odometry twist (a diagonal R is a sequence of scalar updates). The covariance is
        updated as P - (P h)(P h)^T / S: symmetric when P is."""
        s, p = self.s, self._p
        if len(h) == 1:
            ((k, c),) = h
            pht = p[k::N] if c == 1.0 else [c * a for a in p[k::N]]
        else:
            pht = [0.0] * N
            for k, c in h:
                pht = [acc + c * a for acc, a in zip(pht, p[k::N], strict=True)]
        S = sum(c * pht[k] for k, c in h) + r
        if not S > 0.0:
            return
        g = (z - sum(c * s[k] for k, c in h)) / S
        for i in range(N):
            s[i] += pht[i] * g
        s[YAW] = wrap_pi(s[YAW])
        inv = 1.0 / S
        out = []
        for i in range(N):
            pi = pht[i]
            out += [a - (pi * b) * inv for a, b in zip(p[N * i:N * i + N], pht, strict=True)]
        self._p = out

    def set_pose(self, x: float, y: float, yaw: float, cov3) -> None:
        """Resets the pose to a measurement (initialisation, or after the filter was lost):
        pose covariance from the measurement, no correlation with the other states."""
        self.s[X], self.s[Y], self.s[YAW] = float(x), float(y), wrap_pi(yaw)
        p = self._p
        for i in range(3):
            for j in range(N):
                p[N * i + j] = p[N * j + i] = float(cov3[i][j]) if j < 3 else 0.0

    # ------------------------------------------------------------------------------ queries
    def pose(self) -> tuple[float, float, float]:
        return self.s[X], self.s[Y], self.s[YAW]


# measurement rows of the state as (index, coefficient) pairs, for update_scalar
h_speed, h_yaw_rate, h_gyro = ((V, 1.0),), ((W, 1.0),), ((W, 1.0), (BG, 1.0))

