"""The Rover's motor controller (TR §5.3.2): two PIDs, forward speed and yaw rate, on the measured
velocities, each with feed-forward from an inverse model of the tracked drive, producing
left/right track commands in [-1, 1]. No rospy.

The inverse model (`DriveModel`) is a pair of measured straight lines with offsets. On the
simulated Rover (docs/navigation.md, measured with sim.engine.Simulator at steady state):
- forward speed v = 0.434 m/s * (c - 0.095) for a common command c = (left + right) / 2 above the
  motors' dead-zone and rolling resistance (0.393 m/s at c = 1);
- yaw rate w = 2.07 rad/s * (d - 0.37) turning in place for a differential command
  d = (right - left) / 2 (the skid-steer friction must be overcome before the hull turns:
  TR §5.3.2's dead-zone). Driving at a speed v the turning resistance falls with the turning
  radius v / w (docs/sim.md), and so does the offset: d = 0.37 * |w| / (|w| + 0.85 |v|) + w / 2.07
  (within 0.01 of the measured d up to 0.2 at 0.15-0.35 m/s, 0.03-0.05 high at d 0.3-0.4), so
  a gentle turn at speed needs a small differential, like a car's steering.
The feed-forward inverts these, adding the offset (dead-zone compensation) only when a non-zero
rate is asked for, so a zero request leaves the friction to hold the Rover. The PIDs add
the correction of what the model gets wrong (load, slip, battery); their integrators are clamped
and frozen while the output saturates in the error's direction (anti-windup). Saturation keeps
the turn: when |c| + |d| would exceed 1 the forward part gives way first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


@dataclass
class PidGains:
    kp: float
    ki: float
    kd: float
    i_limit: float  # |integral term| limit, in output units


class Pid:
    """PID on an error with a clamped, conditionally frozen integrator and the derivative on the
    measurement (no kick on a set-point step)."""

    def __init__(self, gains: PidGains):
        self.g = gains
        self.integral = 0.0  # the integral term itself [output units]
        self._last_meas: float | None = None

    def reset(self) -> None:
        self.integral = 0.0
        self._last_meas = None

    def update(self, error: float, measurement: float, dt: float, saturated_sign: int = 0) -> float:
        """Correction for this step. `saturated_sign` (+1/-1) is the direction in which the total
        output was saturated at the last step: the integrator does not grow further that way."""
        g = self.g
        if dt > 0.0 and g.ki > 0.0:
            step = g.ki * error * dt
            if not (saturated_sign and math.copysign(1.0, step) == saturated_sign):
                self.integral = _clamp(self.integral + step, -g.i_limit, g.i_limit)
        deriv = 0.0
        if g.kd > 0.0 and self._last_meas is not None and dt > 0.0:
            deriv = -(measurement - self._last_meas) / dt
        self._last_meas = measurement
        return g.kp * error + self.integral + g.kd * deriv


@dataclass
class DriveModel:
    """Steady-state inverse model of the tracked drive (module text; figures of the simulator)."""
    speed_gain_mps: float = 0.434      # dv/dc [m/s per unit of common command]
    speed_offset: float = 0.095        # c at which the Rover starts to roll
    yaw_gain_radps: float = 2.07       # dw/dd [rad/s per unit of differential command]
    turn_offset_still: float = 0.37    # d at which the hull starts turning in place
    turn_offset_speed: float = 0.85    # offset = still * |w| / (|w| + this * |v|) [rad/s per m/s]
    min_rate_v_mps: float = 0.01       # below these a request is taken as zero (no offset added)
    min_rate_w_radps: float = 0.02

    def common(self, v: float) -> float:
        """Common command c for a forward speed v [m/s], with the dead-zone offset."""
        if abs(v) < self.min_rate_v_mps:
            return v / self.speed_gain_mps
        return math.copysign(self.speed_offset + abs(v) / self.speed_gain_mps, v)

    def differential(self, w: float, v_meas: float) -> float:
        """Differential command d for a yaw rate w [rad/s] at the measured speed v_meas [m/s]."""
        if abs(w) < self.min_rate_w_radps:
            return w / self.yaw_gain_radps
        offset = self.turn_offset_still * abs(w) / (abs(w) + self.turn_offset_speed * abs(v_meas))
        return math.copysign(offset + abs(w) / self.yaw_gain_radps, w)


def mix(common: float, differential: float) -> tuple[float, float, int, int]:
    """(left, right) from common and differential commands, saturated so that the turn is kept:
    |d| is clipped to 1 first, then |c| to 1 - |d|. Also returns the signs in which c and d were
    saturated (0 if not), for the integrators' anti-windup."""
    d = _clamp(differential, -1.0, 1.0)
    sat_d = 0 if d == differential else (1 if differential > 0 else -1)
    room = 1.0 - abs(d)
    c = _clamp(common, -room, room)
    sat_c = 0 if c == common else (1 if common > 0 else -1)
    return c - d, c + d, sat_c, sat_d


@dataclass
class MotorConfig:
    model: DriveModel
    speed_pid: PidGains
    yaw_pid: PidGains
    max_speed_mps: float = 0.39
    max_yaw_rate_radps: float = 1.3


class MotorController:
    """cmd_vel (v, w) and the measured (v, w) → left/right track commands."""

    def __init__(self, cfg: MotorConfig):
        self.cfg = cfg
        self.speed_pid = Pid(cfg.speed_pid)
        self.yaw_pid = Pid(cfg.yaw_pid)
        self._sat = (0, 0)

    def reset(self) -> None:
        self.speed_pid.reset()
        self.yaw_pid.reset()
        self._sat = (0, 0)

    def update(self, v_ref: float, w_ref: float, v_meas: float, w_meas: float,
               dt: float) -> tuple[float, float]:
        cfg = self.cfg
        v_ref = _clamp(v_ref, -cfg.max_speed_mps, cfg.max_speed_mps)
        w_ref = _clamp(w_ref, -cfg.max_yaw_rate_radps, cfg.max_yaw_rate_radps)
        if v_ref == 0.0 and w_ref == 0.0:
            # Standing still is the friction's job: no integrator may hold the tracks against it.
            self.reset()
            return 0.0, 0.0
        c = cfg.model.common(v_ref) + self.speed_pid.update(v_ref - v_meas, v_meas, dt, self._sat[0])
        d = cfg.model.differential(w_ref, v_meas) + self.yaw_pid.update(w_ref - w_meas, w_meas, dt,
                                                                        self._sat[1])
        if v_ref == 0.0:
            c = 0.0  # turning in place: no forward part (the speed PID would fight the slip)
            self.speed_pid.reset()
        left, right, sat_c, sat_d = mix(c, d)
        self._sat = (sat_c, sat_d)
        return left, right
