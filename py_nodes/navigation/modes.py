"""The Rover's mode mux (TR §5.6, the original `master_com`): chooses manual (RC sticks → track
commands) or autonomous (cmd_vel → the motor controller) from the RC mode switch, and stops the
Rover when the RC link or the autonomy's commands go quiet. No rospy; the node feeds it messages
with their arrival times and asks for the track commands.

Rules:
- Without an RC receiver (`rc_receiver` false: the simulated unattended mission) the mode is
  always autonomous and RC input is ignored.
- With one, the transmitter's mode switch chooses; no RC message for `rc_timeout_s` (wall time:
  the radio link is a physical-world device, also when the simulator runs faster), or the
  receiver's failsafe flag, stops the Rover (both tracks 0) whatever the mode, until the link is
  back. The mode then reported is the last one the switch gave (manual before any).
- Autonomous: a cmd_vel older than `cmd_timeout_s` stops the Rover; otherwise the motor
  controller's output. Manual: throttle ± steering, scaled so that neither track exceeds 1.
- A change of mode resets the motor controller (no integrator carried over).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

from py_nodes.navigation.motor import DriveModel, MotorConfig, MotorController, PidGains

MANUAL = "manual"
AUTONOMOUS = "autonomous"


@dataclass
class MuxConfig:
    rc_receiver: bool
    rc_timeout_s: float
    cmd_timeout_s: float
    odom_timeout_s: float
    stick_deadband: float
    manual_max_command: float


@dataclass
class RcSample:
    t: float
    throttle: float
    steering: float
    mode_switch: str
    failsafe: bool


@dataclass
class MuxOutput:
    mode: str
    left: float
    right: float
    reason: str  # why the Rover is stopped ("" when driving or asked to stand still)


def manual_tracks(throttle: float, steering: float, deadband: float, max_cmd: float) -> tuple[float, float]:
    """RC sticks → (left, right): throttle − steering, throttle + steering (positive steering
    turns left), the sticks' centre band `deadband` taken as zero, scaled to at most `max_cmd`."""
    t = 0.0 if abs(throttle) < deadband else max(-1.0, min(1.0, throttle))
    s = 0.0 if abs(steering) < deadband else max(-1.0, min(1.0, steering))
    left, right = t - s, t + s
    peak = max(1.0, abs(left), abs(right))
    return max_cmd * left / peak, max_cmd * right / peak


class ModeMux:
    def __init__(self, cfg: MuxConfig, motor: MotorController):
        self.cfg = cfg
        self.motor = motor
        self.rc: RcSample | None = None
        self.cmd: tuple[float, float, float] | None = None    # (t, v, w)
        self.meas: tuple[float, float, float] | None = None   # (t, v, w)
        self._switch = MANUAL if cfg.rc_receiver else AUTONOMOUS
        self._last_t: float | None = None
        self.mode_changes = 0

    # inputs --------------------------------------------------------------------------------------
    def on_rc(self, sample: RcSample) -> None:
        if not self.cfg.rc_receiver:
            return
        self.rc = sample
        if not sample.failsafe and sample.mode_switch in (MANUAL, AUTONOMOUS):
            self._set_mode(sample.mode_switch)

    def on_cmd_vel(self, t: float, v: float, w: float) -> None:
        self.cmd = (t, v, w)

    def on_odometry(self, t: float, v: float, w: float) -> None:
        self.meas = (t, v, w)

    # state ---------------------------------------------------------------------------------------
    @property
    def mode(self) -> str:
        return self._switch

    def _set_mode(self, mode: str) -> None:
        if mode != self._switch:
            self._switch = mode
            self.mode_changes += 1
            self.motor.reset()

    def rc_fault(self, now_wall: float) -> str:
        """Why the RC link is not usable now ("" if it is, or if there is no receiver)."""
        if not self.cfg.rc_receiver:
            return ""
        if self.rc is None:
            return "no RC input yet"
        if self.rc.failsafe:
            return "RC failsafe"
        if now_wall - self.rc.t > self.cfg.rc_timeout_s:
            return f"RC lost (no input for {now_wall - self.rc.t:.2f} s)"
        return ""

    def step(self, now: float, now_wall: float) -> MuxOutput:
        """Track commands at ROS time `now` [s] (cmd_vel and odometry ages) and wall time
        `now_wall` [s] (the RC link's age; RcSample.t is on the same clock)."""
        dt = 0.0 if self._last_t is None else max(0.0, now - self._last_t)
        self._last_t = now
        fault = self.rc_fault(now_wall)
        if fault:
            self.motor.reset()
            return MuxOutput(self._switch, 0.0, 0.0, fault)
        if self._switch == MANUAL:
            left, right = manual_tracks(self.rc.throttle, self.rc.steering, self.cfg.stick_deadband,
                                        self.cfg.manual_max_command)
            return MuxOutput(MANUAL, left, right, "")
        if self.cmd is None or now - self.cmd[0] > self.cfg.cmd_timeout_s:
            self.motor.reset()
            return MuxOutput(AUTONOMOUS, 0.0, 0.0, "no cmd_vel" if self.cmd is None else "cmd_vel timeout")
        _, v_ref, w_ref = self.cmd
        if self.meas is None or now - self.meas[0] > self.cfg.odom_timeout_s:
            self.motor.reset()
            return MuxOutput(AUTONOMOUS, 0.0, 0.0, "no measured velocity (odometry/filtered)")
        _, v, w = self.meas
        left, right = self.motor.update(v_ref, w_ref, v, w, dt)
        return MuxOutput(AUTONOMOUS, left, right, "")


SCHEMA = Path(__file__).resolve().parents[1] / "config" / "mode_mux.yaml"


def build_mux(p) -> ModeMux:
    """The mux and its motor controller from the node's parameters (a namespace or dict of
    py_nodes/config/mode_mux.yaml's names)."""
    p = SimpleNamespace(**p) if isinstance(p, dict) else p
    model = DriveModel(speed_gain_mps=p.speed_gain_mps, speed_offset=p.speed_offset,
                       yaw_gain_radps=p.yaw_gain_radps, turn_offset_still=p.turn_offset_still,
                       turn_offset_speed=p.turn_offset_speed)
    motor = MotorController(MotorConfig(
        model=model, speed_pid=PidGains(p.speed_kp, p.speed_ki, p.speed_kd, p.speed_i_limit),
        yaw_pid=PidGains(p.yaw_kp, p.yaw_ki, p.yaw_kd, p.yaw_i_limit),
        max_speed_mps=p.max_speed_mps, max_yaw_rate_radps=p.max_yaw_rate_radps))
    return ModeMux(MuxConfig(rc_receiver=p.rc_receiver, rc_timeout_s=p.rc_timeout_s,
                             cmd_timeout_s=p.cmd_timeout_s, odom_timeout_s=p.odom_timeout_s,
                             stick_deadband=p.stick_deadband, manual_max_command=p.manual_max_command), motor)
