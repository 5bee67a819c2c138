"""The tracked Rover: body model (URDF), track drive with motors, slip and skid-steer friction,
and wheel odometry from track encoders. No rospy.

Drive model (TR §5.3.2; parameters in sim/config/sim.yaml, `rover_*`). Each track has its own
speed state s (track surface speed relative to the hull, what its encoder measures):
- motor + gearbox: a DC gear-motor's linear speed/force curve, ``F_motor = F_stall * (e - s / v0)``
  with e the command after the dead-zone (|u| <= deadzone gives e = 0 and the gearbox holds the
  track: s = 0), and the track's reflected inertia ``M = tau * F_stall / v0`` (no-load time
  constant tau);
- ground contact: isotropic Coulomb friction (coefficient mu) over a uniformly loaded contact
  strip of length L under each track. At a point x along the strip the shoe slides with
  (sigma, omega * x) (longitudinal slip speed sigma = s - ground speed of the contact line,
  lateral speed from the yaw rate omega), and the friction opposes that sliding direction.
  Integrated in closed form with z = sigma / sqrt((omega L/2)^2 + v_eps^2):
  longitudinal force ``mu N phi(z)``, phi(z) = z asinh(1/z) (0 at no slip, -> mu N when the
  track spins), and yaw resistance ``mu N (L/2) psi(z)``, psi(z) = (sqrt(1 + z^2) -
  z^2 asinh(1/z)) / 2 (mu N L/4 at no slip, less when the track slips: a spinning track has no
  grip sideways either). v_eps (`rover_slip_speed_mps`) regularises sticking.
  This is the skid-steer model with isotropic friction of Wong & Chiang (2001, "A general theory
  for skid steering of tracked vehicles on firm ground", Proc. IMechE D 215) in its simplest
  form. Pushing a wall, the force saturates at mu N per track and the tracks spin up to where
  the motor's force equals it; turning, the tracks slip by an amount proportional to the yaw
  rate, so the turning centres lie outside the tracks: the effective gauge B_eff > gauge. For
  turning in place the balance of track pull and resistance, ``phi(z) * gauge = L psi(z) +
  (c_rr / mu) * gauge`` (`turn_in_place_slip`), depends on neither load nor speed: with L 0.40 m,
  gauge 0.25 m, c_rr / mu = 0.03 / 0.8 it gives z = 0.426 and B_eff = gauge + z L = 0.420 m =
  1.68 x gauge (`effective_gauge`; experimental skid-steer kinematics, e.g. Mandow et al. 2007,
  find 1.5-2x). The hull starts rotating once the tracks pull ``mu N phi(z)`` = 8.0 N each,
  which the motors reach above |u| = 0.37: the dead-zone-like turning friction of TR §5.3.2,
  with a near-linear speed/command relation above it.
- driving, the yaw resistance falls with the turning radius R = |v| / |omega|: the Coulomb bound
  above times 1 / (1 + k R / gauge), ``T = T_max |omega| / (|omega| + k |v| / gauge)``, after
  Nikitin's empirical lateral-resistance coefficient of tracked vehicles, mu_t = mu_max /
  (0.925 + 0.15 R / B) (Wong, Theory of Ground Vehicles, 7.2; k = `rover_turn_radius_coeff`,
  0.925 taken as 1 so that R = 0 is the Coulomb model). Standing it changes nothing; at speed a
  small differential steers on a wide arc, as real tracks do (their elements' sideways shear
  builds up over a short contact time), where pure Coulomb friction would need the turn-in-place
  differential for any radius.
- rolling resistance ``c_rr N`` per track against the motion of its contact line; sideways
  sliding of the hull is resisted by Coulomb friction (mu m g), whose use reduces the yaw
  resistance (the turning centre moves along the tracks).
The track/hull coupling is stiff (slip speeds of mm/s), so each physics step solves it
linearised-implicitly: the two track forces at the end of the step and the yaw friction (the law
above at the end-of-step yaw rate, a quadratic's root; standing: whatever holds the yaw rate at
zero, within its bound, else sliding at its bound) from one 2 x 2 linear system, using the
hull's mass and inertia; a track whose slip that would carry past zero (a saturated force near
sticking) is solved again along the chord F/sigma. The hull has no friction with the floor in
Bullet; the resulting force and torque are applied at the centre of mass, so Bullet's contacts
handle walls and boxes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81


@dataclass(frozen=True)
class RoverParams:
    length_m: float = 0.40  # hull along x = length of the tracks' contact strips
    width_m: float = 0.30  # hull along y (track centre to centre: track_gauge_m)
    height_m: float = 0.12
    mass_kg: float = 3.0
    track_gauge_m: float = 0.25
    laser_xyz: tuple[float, float, float] = (0.05, 0.0, 0.10)  # from base_link (hull centre)
    camera_xyz: tuple[float, float, float] = (0.19, 0.0, 0.05)
    camera_pitch_rad: float = math.radians(10.0)  # down from horizontal

    @property
    def base_height_m(self) -> float:
        """Height of base_link (the hull's centre) above the floor."""
        return self.height_m / 2


@dataclass(frozen=True)
class DriveParams:
    """Motor and ground parameters of the track drive (sim/config/sim.yaml documents each)."""
    mu: float
    rolling_resistance: float
    stall_force_n: float
    no_load_speed_mps: float
    motor_tau_s: float
    deadzone: float
    slip_speed_mps: float
    turn_radius_coeff: float = 0.0

    @classmethod
    def from_config(cls, cfg) -> DriveParams:
        return cls(cfg["rover_mu"], cfg["rover_rolling_resistance"], cfg["rover_stall_force_n"],
                   cfg["rover_no_load_speed_mps"], cfg["rover_motor_tau_s"], cfg["rover_deadzone"],
                   cfg["rover_slip_speed_mps"], cfg["rover_turn_radius_coeff"])


def apply_deadzone(u: float, deadzone: float) -> float:
    """A motor command after the dead-zone, rescaled so that +-1 stays +-1."""
    u = max(-1.0, min(1.0, float(u)))
    if abs(u) <= deadzone:
        return 0.0
    return math.copysign((abs(u) - deadzone) / (1.0 - deadzone), u)


def _clamp(x: float, limit: float) -> float:
    return max(-limit, min(limit, x))


def slip_functions(z: float) -> tuple[float, float, float, float]:
    """(phi(z), phi'(z), phi(z) / z, psi(z)) of the contact-strip friction model (module text);
    phi is odd, psi even. |z| is floored at 1e-6 (phi' and phi / z grow like log(1/|z|))."""
    a = max(abs(z), 1e-6)
    ash = math.asinh(1.0 / a)
    root = math.sqrt(1.0 + a * a)
    slope = ash - 1.0 / root if a < 100.0 else 1.0 / (3.0 * a ** 3)  # series where they cancel
    return math.copysign(a * ash, z), slope, ash, 0.5 * (root - a * a * ash)


def turn_in_place_slip(length_m: float, gauge_m: float, rolling_over_mu: float = 0.0) -> float:
    """The z at which the tracks' pull balances the yaw resistance when turning in place:
    phi(z) * gauge = length * psi(z) + (c_rr / mu) * gauge (bisection; independent of load and
    speed)."""
    lo, hi = 1e-6, 10.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        phi, _, _, psi = slip_functions(mid)
        if phi * gauge_m < length_m * psi + rolling_over_mu * gauge_m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def effective_gauge(length_m: float, gauge_m: float, rolling_over_mu: float = 0.0) -> float:
    """Effective gauge of turning in place the model predicts, gauge + z * length (each track
    slips by z * omega * L/2), for rolling resistance / friction coefficient `rolling_over_mu`."""
    return gauge_m + turn_in_place_slip(length_m, gauge_m, rolling_over_mu) * length_m


def tracks_from_twist(v: float, w: float, gauge_m: float, top_speed_mps: float) -> tuple[float, float]:
    """Feed-forward track commands for a body twist with the geometric gauge (no dead-zone or
    slip compensation), clipped to [-1, 1]."""
    half = gauge_m / 2
    return (max(-1.0, min(1.0, (v - w * half) / top_speed_mps)),
            max(-1.0, min(1.0, (v + w * half) / top_speed_mps)))


class TrackDrive:
    """Track speed states and the ground forces on the hull (see the module text)."""

    def __init__(self, body: RoverParams, params: DriveParams):
        self.p = params
        b = body
        self.mass = b.mass_kg
        self.inertia_z = b.mass_kg * (b.length_m ** 2 + b.width_m ** 2) / 12.0
        self.half_gauge = b.track_gauge_m / 2
        self.half_length = b.length_m / 2
        self.normal_n = b.mass_kg * GRAVITY / 2  # per track
        self.damping = params.stall_force_n / params.no_load_speed_mps  # motor force per track speed
        self.track_mass = params.motor_tau_s * self.damping  # reflected inertia of motor + track
        self.speeds = [0.0, 0.0]  # left, right track surface speeds [m/s] (the encoders' truth)

    def step(self, u_left: float, u_right: float, v_fwd: float, v_lat: float, yaw_rate: float,
             dt_s: float) -> tuple[float, float, float]:
        """Advances the track speeds by dt_s and returns (forward force [N], lateral force [N],
        yaw torque [N m]) on the hull for the step (the track forces as at its end), in the hull
        frame, given the hull's velocity in its own frame at the start of the step."""
        p, h = self.p, max(dt_s, 1e-5)
        m, hg = self.mass, self.half_gauge
        mu_n = p.mu * self.normal_n
        eps = p.slip_speed_mps
        lateral_scale = math.sqrt((yaw_rate * self.half_length) ** 2 + eps * eps)
        rr = p.rolling_resistance * self.normal_n
        f0, k, chord, slip = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
        alpha, motor = [0.0, 0.0], [0.0, 0.0]
        x_force = y_moment = turn_limit = 0.0
        for i, (u, side) in enumerate(((u_left, -1.0), (u_right, 1.0))):
            e = apply_deadzone(u, p.deadzone)
            if e == 0.0:
                self.speeds[i] = 0.0  # the gearbox holds the track
            else:
                alpha[i] = h / (self.track_mass + h * self.damping)
                motor[i] = p.stall_force_n * e - self.damping * self.speeds[i]
            ground = v_fwd + side * yaw_rate * hg
            slip[i] = self.speeds[i] - ground
            phi, slope, secant, psi = slip_functions(slip[i] / lateral_scale)
            f0[i] = mu_n * phi
            k[i] = mu_n * slope / lateral_scale
            chord[i] = mu_n * secant / lateral_scale
            turn_limit += mu_n * self.half_length * psi
            r = -rr * _clamp(ground / eps, 1.0)
            x_force += r
            y_moment += side * r * hg
        # sideways sliding: Coulomb, the force that stops it within ~2 steps, within mu m g; what
        # it uses of the friction is not available to resist the yaw
        lat_limit = p.mu * m * GRAVITY
        f_lat = _clamp(-0.5 * m * v_lat / h, lat_limit)
        turn_limit *= max(0.0, 1.0 - (f_lat / lat_limit) ** 2)
        # end-of-step track forces F (linearised), hull and tracks by backward Euler:
        # F_i = f0_i + k_i (ds_i - dg_i), ds_i = alpha_i (motor_i - F_i),
        # dg_i = h [sum_j F_j (1/m + side_i side_j hg^2/I) + x/m + side_i hg/I (y + T)]
        radius_rate = p.turn_radius_coeff * abs(v_fwd) / (2.0 * hg)
        f_l, f_r, torque = self._solve(k, f0, alpha, motor, x_force, y_moment, yaw_rate, turn_limit,
                                       radius_rate, h)
        # a track whose slip the tangent would carry past zero (saturated force near sticking)
        # is solved again along the chord F = (F / sigma) * sigma, which stops at zero
        redo = False
        for i, f in ((0, f_l), (1, f_r)):
            if slip[i] * (slip[i] + (f - f0[i]) / k[i]) < 0.0:
                k[i], f0[i], redo = chord[i], chord[i] * slip[i], True
        if redo:
            f_l, f_r, torque = self._solve(k, f0, alpha, motor, x_force, y_moment, yaw_rate,
                                           turn_limit, radius_rate, h)
        self.speeds[0] += alpha[0] * (motor[0] - f_l)
        self.speeds[1] += alpha[1] * (motor[1] - f_r)
        return f_l + f_r + x_force, f_lat, (f_r - f_l) * hg + y_moment + torque

    def _solve(self, k, f0, alpha, motor, x_force, y_moment, yaw_rate, turn_limit, radius_rate, h):
        """The linear system of `step`: (F_left, F_right, yaw friction T). T opposes the end-of-step
        yaw rate w with T = -turn_limit * w / (|w| + radius_rate) (module text: the turning
        resistance falls with the turning radius |v| / |w|); radius_rate 0 (standing) makes it the
        Coulomb bound: whatever holds w at zero, within +-turn_limit."""
        m, inertia, hg = self.mass, self.inertia_z, self.half_gauge
        a_same = h * (1.0 / m + hg * hg / inertia)
        a_cross = h * (1.0 / m - hg * hg / inertia)
        g = h * hg / inertia
        a00 = 1.0 + k[0] * (alpha[0] + a_same)
        a01 = k[0] * a_cross
        a10 = k[1] * a_cross
        a11 = 1.0 + k[1] * (alpha[1] + a_same)
        common = h * x_force / m
        r0 = (f0[0] + k[0] * (alpha[0] * motor[0] - common + g * y_moment),
              f0[1] + k[1] * (alpha[1] * motor[1] - common - g * y_moment))
        r1 = (k[0] * g, -k[1] * g)  # d rhs / d T
        det = a00 * a11 - a01 * a10
        fa = ((a11 * r0[0] - a01 * r0[1]) / det, (a00 * r0[1] - a10 * r0[0]) / det)
        fb = ((a11 * r1[0] - a01 * r1[1]) / det, (a00 * r1[1] - a10 * r1[0]) / det)
        w_a = yaw_rate + h / inertia * ((fa[1] - fa[0]) * hg + y_moment)
        w_b = h / inertia * ((fb[1] - fb[0]) * hg + 1.0)
        torque = -math.copysign(_resistance(abs(w_a), w_b, turn_limit, radius_rate), w_a)
        return fa[0] + fb[0] * torque, fa[1] + fb[1] * torque, torque


def _resistance(w_free: float, w_per_torque: float, limit: float, rate: float) -> float:
    """|T| of the yaw friction for a free end-of-step yaw rate w_free (what it would be without T)
    and w = w_free - w_per_torque |T|: the root of |T| (w + rate) = limit * w with 0 <= w <= w_free,
    w_per_torque |T|^2 - (w_free + rate + limit w_per_torque) |T| + limit w_free = 0, in its
    cancellation-free form. rate 0 gives min(w_free / w_per_torque, limit): sticking or sliding."""
    if w_per_torque <= 0.0:
        return limit
    b = w_free + rate + limit * w_per_torque
    disc = max(0.0, b * b - 4.0 * w_per_torque * limit * w_free)
    return 2.0 * limit * w_free / (b + math.sqrt(disc)) if b > 0.0 else 0.0


def rover_urdf(name: str, p: RoverParams, rgba=(0.25, 0.25, 0.28, 1.0)) -> str:
    """The Rover as URDF: hull `base_link` with fixed child links `laser` and `camera` (the
    camera link is the optical frame: z forward, x right, y down)."""
    lx, ly, lz = p.laser_xyz
    cx, cy, cz = p.camera_xyz
    c = " ".join(f"{v:g}" for v in rgba)
    # optical frame in base_link: rotate base (x fwd, y left, z up) to (z fwd, x right, y down),
    # then pitch down about the optical x axis; expressed as URDF rpy (fixed axes X, Y, Z)
    rpy = optical_rpy(p.camera_pitch_rad)
    small = ('<inertial><mass value="0.01"/>'
             '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>')
    i = p.mass_kg / 12.0
    ixx, iyy = i * (p.width_m ** 2 + p.height_m ** 2), i * (p.length_m ** 2 + p.height_m ** 2)
    izz = i * (p.length_m ** 2 + p.width_m ** 2)
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <material name="hull"><color rgba="{c}"/></material>
  <link name="base_link">
    <inertial><mass value="{p.mass_kg:g}"/>
      <inertia ixx="{ixx:g}" iyy="{iyy:g}" izz="{izz:g}" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="{p.length_m:g} {p.width_m:g} {p.height_m:g}"/></geometry>
      <material name="hull"/></visual>
    <collision><geometry><box size="{p.length_m:g} {p.width_m:g} {p.height_m:g}"/></geometry></collision>
  </link>
  <link name="laser">{small}</link>
  <link name="camera">{small}</link>
  <joint name="laser_joint" type="fixed"><parent link="base_link"/><child link="laser"/>
    <origin xyz="{lx:g} {ly:g} {lz:g}" rpy="0 0 0"/></joint>
  <joint name="camera_joint" type="fixed"><parent link="base_link"/><child link="camera"/>
    <origin xyz="{cx:g} {cy:g} {cz:g}" rpy="{rpy[0]:.9f} {rpy[1]:.9f} {rpy[2]:.9f}"/></joint>
</robot>
"""


def optical_rotation(pitch_down_rad: float) -> np.ndarray:
    """Rotation matrix (columns = optical x, y, z axes in the body frame) of a forward camera
    pitched down by `pitch_down_rad`."""
    c, s = math.cos(pitch_down_rad), math.sin(pitch_down_rad)
    z = np.array([c, 0.0, -s])  # forward and down
    x = np.array([0.0, -1.0, 0.0])  # right
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def optical_rpy(pitch_down_rad: float) -> tuple[float, float, float]:
    r = optical_rotation(pitch_down_rad)
    pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    return roll, pitch, yaw


@dataclass(frozen=True)
class OdomDrift:
    """Wheel odometry errors: per-track scale errors and track-gauge error drawn once from the
    seed (standard deviations), plus white noise on each measured track speed."""
    scale_std: float = 0.01  # relative, per track
    gauge_std: float = 0.02  # relative error of the gauge the odometry assumes
    speed_noise_mps: float = 0.005  # per sample


class WheelOdometry:
    """Integrates the track encoders in rover1/odom (origin = the pose at start).

    Measured track speed = the track's surface speed (TrackDrive.speeds, not the ground speed)
    * (1 + scale_error) + white noise; the odometry assumes the nominal gauge * (1 + gauge_error).
    Slip therefore shows as drift: a spinning track counts distance the hull does not cover, and
    turning in place counts rotation with the nominal gauge where the hull turns with the
    effective one. `distance_m` and `turned_rad` accumulate |distance| and |rotation| as
    measured, for the covariance."""

    def __init__(self, gauge_m: float, drift: OdomDrift, rng: np.random.Generator):
        self.gauge = gauge_m
        self.drift = drift
        self.rng = rng
        self.scale_l = 1.0 + rng.normal(0.0, drift.scale_std)
        self.scale_r = 1.0 + rng.normal(0.0, drift.scale_std)
        self.assumed_gauge = gauge_m * (1.0 + rng.normal(0.0, drift.gauge_std))
        self.x = self.y = self.yaw = 0.0
        self.v = self.w = 0.0
        self.distance_m = self.turned_rad = 0.0

    def update(self, track_left: float, track_right: float, dt_s: float) -> None:
        noise = self.drift.speed_noise_mps
        vl = track_left * self.scale_l
        vr = track_right * self.scale_r
        if noise > 0:  # an encoder of a track that stands still counts nothing
            if track_left != 0.0:
                vl += self.rng.normal(0.0, noise)
            if track_right != 0.0:
                vr += self.rng.normal(0.0, noise)
        self.v = (vl + vr) / 2
        self.w = (vr - vl) / self.assumed_gauge
        mid = self.yaw + self.w * dt_s / 2
        self.x += self.v * math.cos(mid) * dt_s
        self.y += self.v * math.sin(mid) * dt_s
        self.yaw = math.atan2(math.sin(self.yaw + self.w * dt_s), math.cos(self.yaw + self.w * dt_s))
        self.distance_m += abs(self.v) * dt_s
        self.turned_rad += abs(self.w) * dt_s


class OdomCovariance:
    """Covariance of the odometry pose (x, y, yaw), grown with what the odometry measured:
    per sample, var(distance) += dist_var_per_m * |dd|, var(yaw) += yaw_var_per_m * |dd| +
    yaw_var_per_rad * |dyaw|, propagated through the pose integration (a heading error turns into
    a cross-track error over the distance that follows)."""

    def __init__(self, dist_var_per_m: float, yaw_var_per_m: float, yaw_var_per_rad: float):
        self.q_d, self.q_yd, self.q_yr = dist_var_per_m, yaw_var_per_m, yaw_var_per_rad
        self.xx = self.xy = self.xt = self.yy = self.yt = self.tt = 0.0  # P, symmetric
        self._last = (0.0, 0.0)

    def update(self, odom: WheelOdometry) -> None:
        """P = F P F^T + Q for the distance dd and rotation dyaw measured since the last call, with
        F = [[1, 0, -sin(yaw) dd], [0, 1, cos(yaw) dd], [0, 0, 1]] and Q = q_d dd u u^T (u the
        heading) + (q_yd dd + q_yr dyaw) on yaw; written out in scalars (a 3 x 3 numpy product
        costs ~10x more at this size)."""
        dd = odom.distance_m - self._last[0]
        dyaw = odom.turned_rad - self._last[1]
        self._last = (odom.distance_m, odom.turned_rad)
        c, s = math.cos(odom.yaw), math.sin(odom.yaw)
        a, b = -s * dd, c * dd
        xt, yt, tt = self.xt, self.yt, self.tt
        q = self.q_d * dd
        self.xx += 2 * a * xt + a * a * tt + q * c * c
        self.xy += a * yt + b * xt + a * b * tt + q * c * s
        self.yy += 2 * b * yt + b * b * tt + q * s * s
        self.xt = xt + a * tt
        self.yt = yt + b * tt
        self.tt = tt + self.q_yd * dd + self.q_yr * dyaw

    @property
    def matrix(self) -> np.ndarray:
        """P as a 3 x 3 array (x, y, yaw)."""
        return np.array([[self.xx, self.xy, self.xt], [self.xy, self.yy, self.yt],
                         [self.xt, self.yt, self.tt]])

    def pose_var(self) -> tuple[float, float, float]:
        """(var x, var y, var yaw), floored at small positive values."""
        return max(1e-6, self.xx), max(1e-6, self.yy), max(1e-6, self.tt)


class RoverBody:
    """The Rover in Bullet: loads its URDF, applies the track drive every step and reads back its
    state. Links `laser` and `camera` are found by name."""

    def __init__(self, client, name: str, start: tuple[float, float, float], params: RoverParams,
                 drive: DriveParams, urdf_dir: str):
        import os

        self.client = client
        self.name = name
        self.p = params
        self.drive = TrackDrive(params, drive)
        path = os.path.join(urdf_dir, f"{name}.urdf")
        with open(path, "w") as f:
            f.write(rover_urdf(name, params))
        x, y, yaw = start
        self.body = client.loadURDF(path, [x, y, params.base_height_m + 1e-3],
                                    client.getQuaternionFromEuler([0, 0, yaw]))
        client.add_body(name, self.body)
        for link in [-1] + list(range(client.getNumJoints(self.body))):
            client.changeDynamics(self.body, link, lateralFriction=0.0, spinningFriction=0.0,
                                  rollingFriction=0.0, linearDamping=0.0, angularDamping=0.0)
        self.laser_link = client.link_index(self.body, "laser")
        self.camera_link = client.link_index(self.body, "camera")
        self.cmd = (0.0, 0.0)  # left, right in [-1, 1]
        self.cmd_time_s = 0.0

    def mount(self, link_name: str) -> tuple[tuple, tuple]:
        """(xyz, quat_xyzw) of the link `link_name`'s frame in base_link."""
        c = self.client
        st = c.getLinkState(self.body, c.link_index(self.body, link_name), computeForwardKinematics=True)
        pos, orn = self.pose()
        inv_pos, inv_orn = c.invertTransform(pos, orn)
        xyz, quat = c.multiplyTransforms(inv_pos, inv_orn, st[4], st[5])
        return tuple(round(v, 9) for v in xyz), tuple(quat)

    def pose(self):
        return self.client.getBasePositionAndOrientation(self.body)

    def body_velocity(self) -> tuple[float, float, float]:
        """(forward, lateral [m/s], yaw rate [rad/s]) of the hull in its own frame."""
        _, orn = self.pose()
        c, s = _yaw_cos_sin(orn)
        lin, ang = self.client.getBaseVelocity(self.body)
        return c * lin[0] + s * lin[1], -s * lin[0] + c * lin[1], ang[2]

    def apply(self, dt_s: float) -> None:
        """Steps the track drive and applies its force and torque for the coming physics step
        (two reads and two writes of Bullet state)."""
        pos, orn = self.pose()
        lin, ang = self.client.getBaseVelocity(self.body)
        c, s = _yaw_cos_sin(orn)
        v_fwd, v_lat = c * lin[0] + s * lin[1], -s * lin[0] + c * lin[1]
        f_fwd, f_lat, torque = self.drive.step(self.cmd[0], self.cmd[1], v_fwd, v_lat, ang[2], dt_s)
        force = [c * f_fwd - s * f_lat, s * f_fwd + c * f_lat, 0.0]
        self.client.applyExternalForce(self.body, -1, force, pos, self.client.WORLD_FRAME)
        self.client.applyExternalTorque(self.body, -1, [0.0, 0.0, torque], self.client.WORLD_FRAME)


def _yaw_cos_sin(q) -> tuple[float, float]:
    """cos and sin of the yaw of quaternion q (x, y, z, w) (the heading of the body x axis
    projected on the floor)."""
    x, y, z, w = q
    cx, sx = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)
    n = math.hypot(cx, sx) or 1.0
    return cx / n, sx / n
