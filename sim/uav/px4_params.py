"""The flight controller's parameter table: PX4's names, types and defaults (PX4 v1.14 parameter
reference, docs.px4.io "Parameter Reference"), as a ground station or MAVSDK reads them.

Each entry: name → (type, default, binding, doc).
- type: "i" (INT32, sent bytewise in PARAM_VALUE as PX4 does) or "f" (REAL32);
- default: PX4's, except where this vehicle (a 0.9 kg 5-inch quad flown indoors, TR §6) needs
  another value; those say so in the doc with PX4's default;
- binding: "path.attr" on the SimulatedVehicle (live: reading and writing act on the flight
  controller at once), or None: stored and reported like PX4 does, with no effect here (the
  behaviour it would tune is not modelled, or is fixed: the doc says which).
"""
from __future__ import annotations

# the vehicle's parameter structs, by the first part of a binding
# (cfg = VehicleConfig, control = ControlParams, commander = CommanderParams, estimator = EstimatorParams,
#  navigator = NavigatorParams of sim.uav.mission)

TABLE: dict[str, tuple[str, float, str | None, str]] = {
    # -- commander (arming, failsafes)
    "COM_OF_LOSS_T": ("f", 1.0, "commander.com_of_loss_t", "offboard setpoint loss timeout [s]; also the "
                      "age a setpoint may have when Offboard is engaged"),
    "COM_OBL_RC_ACT": ("i", 4, "commander.com_obl_rc_act",
                       "offboard loss action: 0 Position 1 Altitude 2 Manual 3 Return 4 Land 5 Hold "
                       "6 Terminate 7 Disarm (PX4's default 0; 4 here: the landing service, TR §6.3)"),
    "COM_RC_LOSS_T": ("f", 0.5, "commander.com_rc_loss_t", "RC loss timeout [s]"),
    "NAV_RCL_ACT": ("i", 3, "commander.nav_rcl_act",
                    "RC loss action: 0 off 1 Hold 2 Return 3 Land 5 Terminate 6 Disarm "
                    "(PX4's default 2; 3 here: indoors, land in place)"),
    "COM_RCL_EXCEPT": ("i", 0, "commander.com_rcl_except", "RC loss exceptions, bit 2 = Offboard"),
    "COM_RC_IN_MODE": ("i", 0, "commander.com_rc_in_mode", "4 = no RC (no RC checks)"),
    "COM_DISARM_LAND": ("f", 2.0, "commander.com_disarm_land", "auto-disarm after landing [s]; -1 off"),
    "COM_DISARM_PRFLT": ("f", 10.0, "commander.com_disarm_prflt", "auto-disarm before take-off [s]; -1 off"),
    "NAV_DLL_ACT": ("i", 0, None, "data link loss action (not modelled: offboard loss covers the companion)"),
    "COM_DL_LOSS_T": ("i", 10, None, "data link loss timeout [s] (not modelled)"),
    "COM_ARM_WO_GPS": ("i", 1, None, "allow arming without GPS (always, here)"),
    "COM_LOW_BAT_ACT": ("i", 0, None, "battery failsafe action (not modelled)"),
    "COM_POSCTL_NAVL": ("i", 0, None, "position control navigation loss response (Descend, fixed)"),
    "COM_KILL_DISARM": ("f", 5.0, None, "disarm after the kill switch [s] (here: COM_DISARM_LAND)"),
    "COM_FLTMODE1": ("i", -1, None, "RC flight mode 1 (no RC mode switch simulated)"),
    "COM_HOME_EN": ("i", 1, None, "home position enabled (always)"),
    "COM_ARM_EKF_POS": ("f", 0.5, None, "arming: max EKF position innovation test ratio (not modelled)"),
    "CBRK_SUPPLY_CHK": ("i", 0, None, "circuit breaker: power supply check"),
    "CBRK_USB_CHK": ("i", 197848, None, "circuit breaker: USB link check"),
    "CBRK_IO_SAFETY": ("i", 22027, None, "circuit breaker: IO safety switch"),
    "COM_PREARM_MODE": ("i", 0, None, "pre-arm mode: 0 disabled"),
    # -- position control
    "MPC_XY_P": ("f", 0.95, "control.mpc_xy_p", "position P horizontal [1/s]"),
    "MPC_Z_P": ("f", 1.0, "control.mpc_z_p", "position P vertical [1/s]"),
    "MPC_XY_VEL_P_ACC": ("f", 1.8, "control.mpc_xy_vel_p_acc", "velocity P horizontal"),
    "MPC_XY_VEL_I_ACC": ("f", 0.4, "control.mpc_xy_vel_i_acc", "velocity I horizontal"),
    "MPC_XY_VEL_D_ACC": ("f", 0.2, None, "velocity D horizontal (no D term here)"),
    "MPC_Z_VEL_P_ACC": ("f", 4.0, "control.mpc_z_vel_p_acc", "velocity P vertical"),
    "MPC_Z_VEL_I_ACC": ("f", 2.0, "control.mpc_z_vel_i_acc", "velocity I vertical"),
    "MPC_Z_VEL_D_ACC": ("f", 0.0, None, "velocity D vertical (no D term here)"),
    "MPC_XY_VEL_MAX": ("f", 2.0, "control.mpc_xy_vel_max", "max horizontal speed [m/s] (PX4's default 12)"),
    "MPC_XY_CRUISE": ("f", 1.0, "navigator.mpc_xy_cruise",
                      "horizontal speed in Mission and Return [m/s] (PX4's default 5; indoors 1)"),
    "MPC_Z_VEL_MAX_UP": ("f", 1.5, "control.mpc_z_vel_max_up", "max climb rate [m/s] (PX4's default 3)"),
    "MPC_Z_VEL_MAX_DN": ("f", 1.0, "control.mpc_z_vel_max_dn", "max descent rate [m/s] (PX4's default 1.5)"),
    "MPC_ACC_HOR_MAX": ("f", 3.0, "control.mpc_acc_hor_max", "max horizontal acceleration [m/s²] (PX4's 5)"),
    "MPC_ACC_UP_MAX": ("f", 4.0, None, "max upward acceleration [m/s²] (not limited separately)"),
    "MPC_ACC_DOWN_MAX": ("f", 3.0, None, "max downward acceleration [m/s²] (not limited separately)"),
    "MPC_JERK_AUTO": ("f", 4.0, None, "auto-mode jerk limit [m/s³] (no trajectory generator here)"),
    "MPC_TILTMAX_AIR": ("f", 35.0, "control.mpc_tiltmax_air_deg", "max tilt [deg] (PX4's default 45)"),
    "MPC_MAN_TILT_MAX": ("f", 35.0, "cfg.mpc_man_tilt_max_deg", "max tilt in manual modes [deg]"),
    "MPC_VEL_MANUAL": ("f", 2.0, "cfg.mpc_vel_manual",
                       "Position mode full-stick speed [m/s] (PX4's default 10)"),
    "MPC_THR_MIN": ("f", 0.08, "control.mpc_thr_min", "min (idle) thrust, fraction (PX4's default 0.12)"),
    "MPC_THR_MAX": ("f", 1.0, "control.mpc_thr_max", "max thrust, fraction"),
    "MPC_THR_HOVER": ("f", 0.4, None, "hover thrust, fraction (the airframe's: 8.83 N of 22 N)"),
    "MPC_LAND_SPEED": ("f", 0.7, "cfg.mpc_land_speed", "landing descent rate [m/s]"),
    "MPC_LAND_ALT1": ("f", 10.0, None, "altitude where the landing slow-down starts [m] (no slow-down)"),
    "MPC_LAND_ALT2": ("f", 5.0, None, "altitude of landing speed [m] (Land descends at MPC_LAND_SPEED)"),
    "MPC_TKO_SPEED": ("f", 1.5, None, "take-off climb rate [m/s] (take-off climbs at MPC_Z_VEL_MAX_UP)"),
    "MPC_YAWRAUTO_MAX": ("f", 45.0, None, "max yaw rate in auto modes [deg/s] (MC_YAWRATE_MAX applies)"),
    "MPC_POS_MODE": ("i", 4, None, "Position mode stick input (direct velocity here)"),
    # -- attitude and rate control
    "MC_ROLL_P": ("f", 6.5, "control.mc_roll_p", "attitude P roll"),
    "MC_PITCH_P": ("f", 6.5, "control.mc_pitch_p", "attitude P pitch"),
    "MC_YAW_P": ("f", 2.8, "control.mc_yaw_p", "attitude P yaw"),
    "MC_ROLLRATE_MAX": ("f", 220.0, "control.mc_rollrate_max_deg", "max roll and pitch rate [deg/s]"),
    "MC_PITCHRATE_MAX": ("f", 220.0, None, "max pitch rate [deg/s] (MC_ROLLRATE_MAX applies to both)"),
    "MC_YAWRATE_MAX": ("f", 200.0, "control.mc_yawrate_max_deg", "max yaw rate [deg/s]"),
    "MC_ROLLRATE_P": ("f", 0.15, None, "rate P roll (the rate loop here is a 25 /s bandwidth)"),
    "MC_PITCHRATE_P": ("f", 0.15, None, "rate P pitch (idem)"),
    "MC_YAWRATE_P": ("f", 0.2, None, "rate P yaw (the yaw rate loop here is a 12 /s bandwidth)"),
    # -- missions, take-off, Return, navigation
    "MIS_TAKEOFF_ALT": ("f", 2.5, "cfg.mis_takeoff_alt", "NAV_TAKEOFF / Takeoff mode height [m]"),
    "MIS_DIST_1WP": ("f", 900.0, None, "max distance home → first waypoint [m] (not checked)"),
    "MIS_YAWMODE": ("i", 1, None, "mission yaw mode (0 = heading as commanded by the item, here)"),
    "NAV_ACC_RAD": ("f", 0.3, "navigator.nav_acc_rad",
                    "waypoint acceptance radius [m] (PX4's default 10; indoors 0.3)"),
    "NAV_MC_ALT_RAD": ("f", 0.3, "navigator.nav_mc_alt_rad",
                       "waypoint altitude acceptance radius [m] (PX4's default 0.8)"),
    "RTL_RETURN_ALT": ("f", 2.0, "navigator.rtl_return_alt",
                       "Return: climb to at least this height above home [m] (PX4's default 60; indoors 2)"),
    "RTL_DESCEND_ALT": ("f", 1.0, "navigator.rtl_descend_alt",
                        "Return: descend to this height above home before landing [m] (PX4's default 30)"),
    "RTL_LAND_DELAY": ("f", 0.0, "navigator.rtl_land_delay",
                       "Return: hover this long at RTL_DESCEND_ALT before landing [s]; -1 = stay"),
    "RTL_TYPE": ("i", 0, None, "Return type: 0 home (the only one here)"),
    # -- land detector (fixed here: sim.uav.vehicle's land detector uses PX4's defaults)
    "LNDMC_Z_VEL_MAX": ("f", 0.5, None, "land detector: max vertical speed [m/s] (fixed)"),
    "LNDMC_XY_VEL_MAX": ("f", 1.5, None, "land detector: max horizontal speed [m/s] (fixed)"),
    "LNDMC_ROT_MAX": ("f", 20.0, None, "land detector: max rotation rate [deg/s] (fixed)"),
    "LNDMC_LOW_T_THR": ("f", 0.3, None, "land detector: low-thrust threshold (fixed)"),
    # -- estimator
    "EKF2_EV_CTRL": ("i", 15, "estimator.ev_ctrl",
                     "EV aiding: bit 0 hor. position, 1 vert. position, 2 velocity, 3 yaw"),
    "EKF2_HGT_REF": ("i", 3, None, "height reference: 3 vision (the external position's z is fused; "
                     "PX4's default 1 baro)"),
    "EKF2_EV_DELAY": ("f", 0.0, None, "EV delay [ms] (no delay compensation here)"),
    "EKF2_EVP_NOISE": ("f", 0.05, "estimator.pos_noise_m", "EV position noise [m] (PX4's default 0.1)"),
    "EKF2_EVV_NOISE": ("f", 0.1, "estimator.vel_noise_ms", "EV velocity noise [m/s]"),
    "EKF2_EVA_NOISE": ("f", 0.05, None, "EV angle noise [rad] (heading follows EV yaw with a 0.5 s time "
                       "constant)"),
    "EKF2_EV_QMIN": ("i", 0, None, "minimum EV quality (quality not checked)"),
    "EKF2_EV_POS_X": ("f", 0.0, None, "EV sensor position in body [m] (at the centre)"),
    "EKF2_EV_POS_Y": ("f", 0.0, None, "EV sensor position in body [m]"),
    "EKF2_EV_POS_Z": ("f", 0.0, None, "EV sensor position in body [m]"),
    "EKF2_GPS_CTRL": ("i", 7, None, "GPS aiding (position_source selects GPS in this simulator)"),
    "EKF2_BARO_CTRL": ("i", 1, None, "barometer aiding (used while no position is fused)"),
    "EKF2_MAG_TYPE": ("i", 0, None, "magnetometer fusion type (heading fusion)"),
    "EKF2_EV_GAP_MAX": ("f", 0.2, "estimator.max_sample_gap_s",
                        "not PX4: external position fused only if samples < this apart [s]"),
    "EKF2_POS_TOUT": ("f", 1.0, "estimator.pos_timeout_s",
                      "not PX4: horizontal position invalid after no fusion for [s]"),
    # -- system, MAVLink, battery
    "MAV_SYS_ID": ("i", 1, None, "MAVLink system id (set by the configuration's sysid; reboot to change)"),
    "MAV_COMP_ID": ("i", 1, None, "MAVLink component id"),
    "MAV_TYPE": ("i", 2, None, "MAV_TYPE_QUADROTOR"),
    "SYS_AUTOSTART": ("i", 4001, None, "airframe (generic quadrotor x)"),
    "SYS_HITL": ("i", 0, None, "hardware in the loop"),
    "SYS_MC_EST_GROUP": ("i", 2, None, "estimator: EKF2"),
    "SYS_HAS_MAG": ("i", 1, None, "magnetometers"),
    "SYS_HAS_BARO": ("i", 1, None, "barometer"),
    "BAT1_N_CELLS": ("i", 3, None, "cells (3S LiPo)"),
    "BAT1_V_CHARGED": ("f", 4.2, None, "cell voltage full [V] (PX4's default 4.05)"),
    "BAT1_V_EMPTY": ("f", 3.6, None, "cell voltage empty [V]"),
    "BAT1_CAPACITY": ("f", -1.0, None, "capacity [mAh] (unknown)"),
}

# fc.yaml names that are PX4 parameters (kept as top-level schema names)
NAMES = sorted(TABLE)        # PX4 reports its parameters in name order; the index is the position here
