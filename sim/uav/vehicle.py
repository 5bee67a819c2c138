"""The simulated UAV as a flight controller sees it: quadrotor model + sensors + estimator +
commander + controllers, stepped in sim time. No sockets, no ROS: the MAVLink endpoint
(sim.uav.mavlink_endpoint) and the tests drive it through the methods below.

Frames: the model lives in the map frame (ENU, body FLU); everything the flight controller
estimates, receives and reports is in its local frame (z down, body FRD). Which local frame that is
follows from the external data alone, as in PX4 (sim.uav.estimator): the external frame with EV yaw
fusion (EKF2_EV_CTRL bit 3), NED (compass heading) without. The flight controller sees the model
only through its sensors (sim.uav.sensors); it is never told how the map and its frame relate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sar_common.frames import matrix_to_quat, quat_from_euler
from sim.uav.commander import (
    ACCEPTED,
    SEV_CRITICAL,
    SEV_INFO,
    SEV_WARNING,
    TEMPORARILY_REJECTED,
    Commander,
    CommanderParams,
    Nav,
)
from sim.uav.control import (
    AttitudeController,
    ControlParams,
    PositionController,
    Setpoint,
    attitude_from_thrust,
)
from sim.uav.estimator import GRAVITY_MS2, EstimatorParams, LocalPositionEstimator
from sim.uav.mission import Navigator, NavigatorParams
from sim.uav.model import AirframeParams, QuadrotorModel
from sim.uav.sensors import SensorSuite

# MAV_LANDED_STATE
LANDED_ON_GROUND, LANDED_IN_AIR, LANDED_TAKEOFF, LANDED_LANDING = 1, 2, 3, 4


@dataclass
class VehicleConfig:
    position_source: str = "vision"      # vision (external, from the companion) | gps (simulated, on board)
    gps_rate_hz: float = 10.0
    gps_noise_m: float = 0.02
    baro_rate_hz: float = 50.0
    baro_noise_m: float = 0.05
    mag_rate_hz: float = 50.0
    mag_noise_deg: float = 1.0           # compass heading noise (1 sigma) [deg]
    mag_bias_deg: float = 0.0            # constant compass heading error [deg]
    control_rate_hz: float = 200.0       # attitude and rate control, gyro (PX4's IMU_INTEG_RATE)
    position_rate_hz: float = 100.0      # estimator prediction, position control, commander, navigator
    land_detector_rate_hz: float = 50.0  # PX4's land detector runs at 50 Hz
    land_detect_s: float = 0.3           # each stage of the land detector holds this long [s]
    mpc_land_speed: float = 0.7          # [m/s]
    mis_takeoff_alt: float = 2.5         # [m] above the take-off point, for NAV_TAKEOFF
    mpc_vel_manual: float = 2.0          # [m/s] full stick in Position mode
    mpc_man_tilt_max_deg: float = 35.0
    start_position_m: tuple = (0.0, 0.0, 0.0)   # map ENU
    start_yaw_rad: float = 0.0                  # map yaw
    ground_z_m: float = 0.0
    seed: int = 0
    airframe: AirframeParams = field(default_factory=AirframeParams)
    control: ControlParams = field(default_factory=ControlParams)
    commander: CommanderParams = field(default_factory=CommanderParams)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    navigator: NavigatorParams = field(default_factory=NavigatorParams)


@dataclass
class RcSticks:
    """Simulated RC transmitter: roll/pitch/yaw in [-1, 1], throttle in [0, 1] (0.5 = centre)."""
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    throttle: float = 0.5


class SimulatedVehicle:
    def __init__(self, cfg: VehicleConfig | None = None):
        self.cfg = cfg = cfg or VehicleConfig()
        if cfg.position_source not in ("vision", "gps"):
            raise ValueError(f"position_source: {cfg.position_source!r} is not one of ['gps', 'vision']")
        self.model = QuadrotorModel(cfg.airframe, cfg.start_position_m, cfg.start_yaw_rad, cfg.ground_z_m)
        self.estimator = LocalPositionEstimator(cfg.estimator)
        self.commander = Commander(cfg.commander)
        self.navigator = Navigator(cfg.navigator)   # home, missions, Return (sim.uav.mission)
        self.commander.extra_check = self.navigator.check
        self._takeoff_alt: float | None = None
        self.last_setpoint: Setpoint | None = None
        self._reposition = None              # (target, yaw) for the next Hold (DO_REPOSITION)
        a = cfg.airframe
        self.pos_ctrl = PositionController(cfg.control, a.mass_kg, a.max_thrust_n)
        self.att_ctrl = AttitudeController(cfg.control, a.inertia_kgm2)
        self.rng = np.random.default_rng(cfg.seed)
        self.sensors = SensorSuite(self.model, cfg, self.rng)
        self.hover_thrust_n = cfg.airframe.mass_kg * GRAVITY_MS2   # PX4's MPC_THR_HOVER, from the airframe
        self._gyro = np.zeros(3)
        self._next_mag = 0.0
        self.time_s = 0.0
        self.ctrl_dt = 1.0 / cfg.control_rate_hz
        self._outer_every = _divisor(cfg.control_rate_hz, cfg.position_rate_hz, "position_rate_hz")
        self._land_every = _divisor(cfg.control_rate_hz, cfg.land_detector_rate_hz, "land_detector_rate_hz")
        self._att_target: tuple | None = None   # (collective, attitude setpoint as a quaternion,
        #                                          yaw rate ff) or idle
        self._cycles = 0                     # control cycles run; the next is at _cycles * ctrl_dt
        self.offboard_sp = Setpoint(velocity=(0.0, 0.0, 0.0))
        self.sticks = RcSticks()
        self.position_fault: str | None = None   # None | "freeze" | "drop"
        self._frozen_sample: np.ndarray | None = None
        self._next_gps = 0.0
        self._next_baro = 0.0
        self._contact_since: float | None = 0.0
        self._low_since: float | None = 0.0
        self._ground_contact = True
        self._landed = True
        self._collective = 0.0               # last collective thrust command [N]
        self._vsp_down = False               # the last velocity setpoint asked to descend
        self._nav_seen = None
        self.hold_pos = np.zeros(3)
        self.hold_yaw = 0.0                 # set from the heading estimate on the first mode entry
        self._takeoff_z = 0.0
        self._flight_s = 0.0
        self.vision_samples_ignored = 0
        self.crashes = 0                          # impacts reported by crash()
        self._heading_warned = False
        self._frame_said = False
        self.last_rate_sp = np.zeros(3)
        self.last_att_sp = np.eye(3)

    # ------------------------------------------------------------------ state
    @property
    def armed(self) -> bool:
        return self.commander.armed

    @property
    def nav(self) -> Nav:
        return self.commander.nav

    def attitude_local(self) -> np.ndarray:
        """Rotation body FRD → local (the attitude estimate)."""
        return self.estimator.attitude

    def euler_local(self) -> tuple[float, float, float]:
        return self.estimator.euler

    def body_rates_frd(self) -> np.ndarray:
        """The gyro's last sample."""
        return self._gyro

    def pos_ok(self) -> bool:
        return self.estimator.valid(self.time_s)

    def alt_ok(self) -> bool:
        return self.estimator.z_valid

    @property
    def landed(self) -> bool:
        return self._landed

    def landed_state(self) -> int:
        if self._landed:
            return LANDED_ON_GROUND
        if self.nav in (Nav.AUTO_LAND, Nav.DESCEND):
            return LANDED_LANDING
        if self.nav is Nav.AUTO_TAKEOFF:
            return LANDED_TAKEOFF
        return LANDED_IN_AIR

    def motors_running(self) -> bool:
        return self.armed and not self.commander.kill and self.nav is not Nav.TERMINATION

    def battery(self) -> tuple[float, int]:
        """(voltage [V], remaining [%]) of the 3S pack: linear over 12 min of flight (no failsafe)."""
        remaining = max(0.0, 1.0 - self._flight_s / 720.0)
        return 10.8 + 1.8 * remaining, int(round(100 * remaining))

    def take_messages(self) -> list[tuple[int, str]]:
        msgs, self.commander.messages = self.commander.messages, []
        return msgs

    # ------------------------------------------------------------------ inputs
    def arm(self, force: bool = False) -> tuple[int, str]:
        return self.commander.request_arm(self.time_s, self.pos_ok(), self.alt_ok(), force)

    def disarm(self, force: bool = False) -> tuple[int, str]:
        return self.commander.request_disarm(self.time_s, force)

    def set_mode(self, main: int, sub: int = 0) -> tuple[int, str]:
        return self.commander.request_mode(main, sub, self.time_s, self.pos_ok(), self.alt_ok())

    def land(self) -> tuple[int, str]:
        return self.set_mode(*Nav.AUTO_LAND.value[:2])

    def takeoff(self, altitude_m: float | None = None) -> tuple[int, str]:
        """Takeoff mode to altitude_m above the take-off point (None: MIS_TAKEOFF_ALT)."""
        if not self.armed:
            return TEMPORARILY_REJECTED, "Takeoff: vehicle not armed"
        self._takeoff_alt = altitude_m
        return self.set_mode(*Nav.AUTO_TAKEOFF.value[:2])

    def offboard_setpoint(self, sp: Setpoint) -> None:
        """A setpoint from the companion (local frame); also the offboard 'proof of life'."""
        self.offboard_sp = sp
        self.commander.offboard.received(self.time_s)

    def vision_sample(self, pos, yaw: float | None = None, frame: str = "ned", vel_body=None) -> bool:
        """External vision (VISION_POSITION_ESTIMATE, ODOMETRY, ATT_POS_MOCAP): position and heading
        (None = no orientation) in the sender's frame, "ned" or "frd", and (ODOMETRY) the velocity in
        body FRD (None or NaN = none). True if fused."""
        if self.cfg.position_source != "vision":
            self.vision_samples_ignored += 1
            return False
        if frame not in ("ned", "frd"):
            raise ValueError(f"external vision frame {frame!r} is not one of ['frd', 'ned']")
        est = self.estimator
        if (frame == "ned" and yaw is not None and math.isfinite(yaw) and not self._heading_warned
                and est.heading_source == "mag" and est.heading_offset(yaw) > math.radians(30.0)):
            # NED data whose heading disagrees with the compass: the sender's frame is not NED
            self._heading_warned = True
            err = math.degrees(est.heading_offset(yaw))
            self.commander.say(SEV_WARNING, f"EV heading off by {err:.0f} deg: check frame")
        if self.position_fault == "drop":
            return False
        if self.position_fault == "freeze":
            if self._frozen_sample is None:
                self._frozen_sample = (np.asarray(pos, dtype=float).copy(), yaw)
            pos, yaw = self._frozen_sample
            vel_body = None
        fused = est.ev_sample(self.time_s, pos, frame, yaw, vel_body)
        if fused and not self._frame_said:
            self._say_frame(frame, yaw)
        return fused

    def _say_frame(self, frame: str, yaw: float | None) -> None:
        self._frame_said = True
        if self.estimator.heading_source == "ev":
            self.commander.say(SEV_INFO, f"EV yaw fusion: local frame = EV frame ({frame.upper()})")
        else:
            self.commander.say(SEV_INFO, f"EV in {frame.upper()}, heading from compass: local frame NED")

    def set_sticks(self, roll=0.0, pitch=0.0, yaw=0.0, throttle=0.5) -> None:
        self.sticks = RcSticks(float(np.clip(roll, -1, 1)), float(np.clip(pitch, -1, 1)),
                               float(np.clip(yaw, -1, 1)), float(np.clip(throttle, 0, 1)))

    # ------------------------------------------------------------------ fault hooks
    def cut_rc(self, cut: bool = True) -> None:
        """RC link lost (True) or back (False); RC loss → NAV_RCL_ACT after COM_RC_LOSS_T."""
        self.commander.set_rc(not cut, self.time_s)

    def kill_switch(self, engaged: bool = True) -> None:
        """The RC kill switch: motors stop at once (and the vehicle disarms once on the ground)."""
        if engaged != self.commander.kill:
            self.commander.kill = engaged
            self.commander.say(SEV_CRITICAL if engaged else SEV_INFO,
                               "Kill switch engaged" if engaged else "Kill switch released")
        self.model.motors_enabled = self.motors_running()

    def crash(self, what: str) -> None:
        """The airframe hit `what` (the simulator found the contact; a real FC feels it as an
        impact on its IMU): the failure detector terminates the flight, the motors stop at once,
        a critical STATUSTEXT says so, and the vehicle falls; it disarms once it lies still."""
        self.crashes += 1
        self.commander.crash(self.time_s, what)
        self.model.motors_enabled = self.motors_running()

    def position_source_fault(self, mode: str | None) -> None:
        """None: normal; "freeze": samples keep arriving with the last value; "drop": none arrive."""
        if mode not in (None, "freeze", "drop"):
            raise ValueError(f"position fault {mode!r} is not one of None, 'freeze', 'drop'")
        self.position_fault = mode
        self._frozen_sample = None

    # ------------------------------------------------------------------ stepping
    def step(self, dt_s: float) -> None:
        """Advances dt_s of sim time. The controller (`_substep`) runs at control_rate_hz on the
        vehicle's own clock, at every multiple of 1/control_rate_hz whatever dt_s is, as PX4's loops
        run at fixed rates: the gyro, the heading and the attitude and rate control every cycle; the
        estimator's prediction, the commander, the navigator and the position control (the
        attitude setpoint the inner loops follow) at position_rate_hz; the land detector at
        land_detector_rate_hz (PX4: IMU_INTEG_RATE 200 Hz, EKF2_PREDICT_US 10 ms, the land
        detector's 50 Hz). In between, the model integrates with the command of the last cycle."""
        end = self.time_s + dt_s
        while True:
            cycle_s = self._cycles * self.ctrl_dt
            if cycle_s <= self.time_s + 1e-9:
                self._substep(self.ctrl_dt)
                self._cycles += 1
                continue
            until = min(end, cycle_s)
            if until >= end - 1e-9:   # (a cycle due within 1 ns of the end runs at the next call)
                until = end
            if until > self.time_s + 1e-9:
                self.model.step(until - self.time_s)
            self.time_s = until
            if until >= end:
                return

    def _gps_input(self, pos_ned: np.ndarray) -> bool:
        if self.position_fault == "drop":
            return False
        if self.position_fault == "freeze":
            if self._frozen_sample is None:
                self._frozen_sample = (pos_ned.copy(), None)
            pos_ned = self._frozen_sample[0]
        return self.estimator.position_sample(self.time_s, pos_ned)

    def _sensors(self, t: float, h: float, predict: bool = True) -> None:
        cfg, sensors, est = self.cfg, self.sensors, self.estimator
        self._gyro = sensors.gyro_frd()
        est.imu_sample(t, h, self._gyro, sensors.accel_frd(), sensors.ahrs_tilt(), predict)
        if t >= self._next_mag - 1e-9:
            self._next_mag = t + 1.0 / cfg.mag_rate_hz
            est.mag_sample(t, sensors.compass_heading(), 1.0 / cfg.mag_rate_hz)
        if cfg.position_source == "gps" and t >= self._next_gps - 1e-9:
            self._next_gps = t + 1.0 / cfg.gps_rate_hz
            self._gps_input(sensors.gps_ned())
        if t >= self._next_baro - 1e-9:
            self._next_baro = t + 1.0 / cfg.baro_rate_hz
            est.baro_sample(t, sensors.baro_down_m())

    def _land_detector(self, t: float) -> None:
        """PX4's multicopter land detector in two stages, from the estimate and the commands only:
        ground contact = no motion (PX4's defaults: LNDMC_Z_VEL_MAX |vz| < 0.5 m/s, LNDMC_XY_VEL_MAX
        horizontal < 1.5 m/s, LNDMC_ROT_MAX rates < 20 °/s) while the
        thrust is low or a descent is commanded; landed = ground contact and low thrust (PX4's
        LNDMC_LOW_T_THR: below idle + 30 % of the way to hover), each held for land_detect_s. With
        ground contact the position controller drops to idle thrust, as PX4's does."""
        cfg, v = self.cfg, self.estimator.velocity
        motors = self.motors_running()
        idle = cfg.control.mpc_thr_min * cfg.airframe.max_thrust_n
        low = not motors or self._collective <= idle + 0.3 * (self.hover_thrust_n - idle)
        still = (abs(v[2]) < 0.5 and math.hypot(v[0], v[1]) < 1.5
                 and math.hypot(*self._gyro) < math.radians(20.0))
        if not (still and (low or self._vsp_down)):
            self._contact_since = self._low_since = None
            self._ground_contact = self._landed = False
            return
        if self._contact_since is None:
            self._contact_since = t
        if t - self._contact_since >= cfg.land_detect_s:
            self._ground_contact = True
        if self._ground_contact and low:
            if self._low_since is None:
                self._low_since = t
            if t - self._low_since >= cfg.land_detect_s:
                self._landed = True
        else:
            self._low_since = None

    def _substep(self, h: float) -> None:
        """One control cycle at the current time; its command holds for h (see `step`)."""
        t = self.time_s
        n = self._cycles
        outer = n % self._outer_every == 0
        self._sensors(t, h, outer)
        if n % self._land_every == 0:
            self._land_detector(t)
        if outer:
            was_armed = self.armed
            self.commander.update(t, self.pos_ok(), self.alt_ok(), self._landed)
            self.navigator.update(self)
            if self.armed and not was_armed:
                self.pos_ctrl.reset()
            if self.nav is not self._nav_seen:
                self._enter_mode()
        running = self.motors_running()
        self.model.motors_enabled = running
        if running:
            if outer:
                self._vsp_down = False
                self._att_target = self._position_control(h * self._outer_every)
            thrust, torque_frd = self._attitude_control()
            self._collective = thrust
            tx, ty, tz = torque_frd.tolist()
            self.model.set_command(thrust, (tx, -ty, -tz))   # FRD → FLU
            if not self._landed:
                self._flight_s += h
        else:
            self._collective, self._vsp_down, self._att_target = 0.0, False, None
            self.pos_ctrl.reset()
            self.model.set_command(0.0, (0.0, 0.0, 0.0))

    def reposition(self, target, yaw: float | None = None) -> None:
        """Hold at `target` (local NED) instead of where Hold was engaged (DO_REPOSITION)."""
        self._reposition = (np.array(target, dtype=float), yaw)
        if self.nav is Nav.AUTO_LOITER and self._nav_seen is Nav.AUTO_LOITER:
            self._enter_mode()

    def _enter_mode(self) -> None:
        self._nav_seen = self.nav
        self.hold_pos = self.estimator.position.copy()
        self.hold_yaw = self.euler_local()[2]
        if self._reposition is not None and self.nav is Nav.AUTO_LOITER:
            self.hold_pos, yaw = self._reposition
            self.hold_yaw = self.hold_yaw if yaw is None else yaw
        self._reposition = None
        if self.nav is Nav.AUTO_TAKEOFF:
            alt = self.cfg.mis_takeoff_alt if self._takeoff_alt is None else self._takeoff_alt
            self._takeoff_alt = None
            self._takeoff_z = self.hold_pos[2] - alt

    # ------------------------------------------------------------------ control
    def _mode_setpoint(self, h: float) -> tuple[Setpoint, bool]:
        """The setpoint of the current mode and whether horizontal position/velocity is controlled."""
        nav, cfg, s = self.nav, self.cfg, self.sticks
        hold = self.hold_pos
        if nav is Nav.OFFBOARD:
            return self.offboard_sp, True
        if nav in (Nav.AUTO_MISSION, Nav.AUTO_RTL):
            return self.navigator.setpoint(self), True
        if nav is Nav.AUTO_LOITER:
            return Setpoint(position=tuple(hold), yaw=self.hold_yaw), True
        if nav is Nav.AUTO_TAKEOFF:
            if self.estimator.position[2] <= self._takeoff_z + 0.1:
                self.commander.request_mode(4, 3, self.time_s, self.pos_ok(), self.alt_ok())
            return Setpoint(position=(hold[0], hold[1], self._takeoff_z), yaw=self.hold_yaw), True
        if nav is Nav.AUTO_LAND:
            return Setpoint(position=(hold[0], hold[1], math.nan), velocity=(0.0, 0.0, cfg.mpc_land_speed),
                            yaw=self.hold_yaw), True
        if nav is Nav.DESCEND:
            return Setpoint(velocity=(0.0, 0.0, cfg.mpc_land_speed), yaw=self.hold_yaw), False
        # manual modes: sticks
        dz = 0.05
        thr = (s.throttle - 0.5) * 2.0
        self.hold_yaw += s.yaw * math.radians(120.0) * h
        if abs(thr) > dz:
            vz = -thr * (self.cfg.control.mpc_z_vel_max_up if thr > 0 else self.cfg.control.mpc_z_vel_max_dn)
            self.hold_pos[2] = self.estimator.position[2]
            z = math.nan
        else:
            vz, z = 0.0, hold[2]
        if nav is Nav.POSCTL:
            if abs(s.roll) > dz or abs(s.pitch) > dz:
                c, sn = math.cos(self.hold_yaw), math.sin(self.hold_yaw)
                fwd, right = s.pitch * cfg.mpc_vel_manual, s.roll * cfg.mpc_vel_manual
                self.hold_pos[:2] = self.estimator.position[:2]
                vel = (c * fwd - sn * right, sn * fwd + c * right, vz)
                return Setpoint(position=(math.nan, math.nan, z), velocity=vel, yaw=self.hold_yaw), True
            return Setpoint(position=(hold[0], hold[1], z), velocity=(0.0, 0.0, vz), yaw=self.hold_yaw), True
        return Setpoint(position=(math.nan, math.nan, z), velocity=(0.0, 0.0, vz), yaw=self.hold_yaw), False

    def _position_control(self, h: float) -> tuple | None:
        """The outer loop, every 1/position_rate_hz (h): the mode's setpoint through the position
        controller (or the sticks) to (collective [N], attitude setpoint, yaw rate feed-forward)
        for the attitude control; None = motors at idle (on the ground, not asked to climb)."""
        cfg = self.cfg
        max_thrust = cfg.airframe.max_thrust_n
        nav = self.nav
        yaw_rate_ff = 0.0
        if nav in (Nav.MANUAL, Nav.STABILIZED, Nav.ALTCTL):
            s = self.sticks
            tilt = math.radians(cfg.mpc_man_tilt_max_deg)
            self.hold_yaw += s.yaw * math.radians(120.0) * h
            if nav is Nav.ALTCTL:
                sp, _ = self._mode_setpoint(0.0)
                vsp = self.pos_ctrl.velocity_setpoint(sp, self.estimator.position)
                vz_thrust = self.pos_ctrl.update(np.array([*self.estimator.velocity[:2], vsp[2]]),
                                                 self.estimator.velocity, h)
                collective = -vz_thrust[2]
                if self._landed and vsp[2] > -0.3:
                    return None
            else:
                collective = s.throttle * max_thrust
                if self._landed and collective < 1.05 * self.hover_thrust_n:
                    return None
            q_sp = quat_from_euler(s.roll * tilt, -s.pitch * tilt, self.hold_yaw)
            return collective, q_sp, s.yaw * math.radians(120.0)

        sp, xy_controlled = self._mode_setpoint(h)
        self.last_setpoint = sp              # reported in POSITION_TARGET_LOCAL_NED
        pos, vel = self.estimator.position, self.estimator.velocity
        vsp = self.pos_ctrl.velocity_setpoint(sp, pos)
        if not xy_controlled:
            vsp[:2] = vel[:2]
        self._vsp_down = vsp[2] > 0.1
        if (self._landed or self._ground_contact) and vsp[2] > -0.3:
            # on the ground and not asked to climb: motors at idle, no integrator wind-up
            self.pos_ctrl.reset()
            self.hold_yaw = self.euler_local()[2] if not math.isfinite(sp.yaw) else self.hold_yaw
            return None
        thrust = self.pos_ctrl.update(vsp, vel, h)
        if not xy_controlled:
            thrust[:2] = 0.0
            self.pos_ctrl.vel_int[:2] = 0.0
        if math.isfinite(sp.yaw_rate):
            self.hold_yaw += sp.yaw_rate * h
            yaw_rate_ff = sp.yaw_rate
            yaw = self.hold_yaw
        elif math.isfinite(sp.yaw):
            yaw = sp.yaw
            self.hold_yaw = yaw
        else:
            yaw = self.hold_yaw
        r_sp = attitude_from_thrust(thrust, yaw)
        self.last_att_sp = r_sp
        return math.hypot(*thrust), matrix_to_quat(r_sp), yaw_rate_ff   # np.linalg.norm costs ~8 us

    def _attitude_control(self) -> tuple[float, np.ndarray]:
        """The inner loops, every cycle: the attitude setpoint of the outer loop to body rates
        and torque on the current attitude and gyro; (collective [N], torque FRD)."""
        target = self._att_target
        if target is None:
            return self.cfg.control.mpc_thr_min * self.cfg.airframe.max_thrust_n, np.zeros(3)
        collective, q_sp, yaw_rate_ff = target
        rate_sp = self.att_ctrl.rate_setpoint(self.estimator.attitude_quat, q_sp, yaw_rate_ff)
        self.last_rate_sp = rate_sp
        return collective, self.att_ctrl.torque(rate_sp, self.body_rates_frd())


def _divisor(rate_hz: float, sub_hz: float, name: str) -> int:
    """How many control cycles one cycle at sub_hz spans (a whole number of them)."""
    k = rate_hz / sub_hz if sub_hz > 0 else 0.0
    if k < 1.0 - 1e-9 or abs(k - round(k)) > 1e-6:
        raise ValueError(f"{name} {sub_hz:g} must divide control_rate_hz {rate_hz:g}")
    return int(round(k))


__all__ = ["SimulatedVehicle", "VehicleConfig", "Setpoint", "ACCEPTED", "TEMPORARILY_REJECTED", "SEV_WARNING"]
