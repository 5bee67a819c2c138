# Simulated flight controller (sim/uav): links, position source, PX4 parameters.
host: {default: "127.0.0.1", type: str, doc: "address the MAVLink links bind to"}
onboard_port: {default: 14580, type: int, min: 0, max: 65535, doc: "FC listens here for the companion (PX4 SITL onboard link); 0 = any free port"}
companion_host: {default: "127.0.0.1", type: str, doc: "companion computer address (until it has spoken)"}
companion_port: {default: 14540, type: int, min: 1, max: 65535, doc: "FC sends the onboard link here"}
gcs_enabled: {default: true, type: bool, doc: "second link for ground stations"}
gcs_local_port: {default: 18570, type: int, min: 0, max: 65535, doc: "FC listens here for ground stations; 0 = any free port"}
gcs_host: {default: "127.0.0.1", type: str, doc: "ground station address"}
gcs_port: {default: 14550, type: int, min: 1, max: 65535, doc: "FC sends the ground-station link here"}
sysid: {default: 1, type: int, min: 1, max: 255, doc: "MAVLink system id"}
signing_key: {default: "", type: str, doc: "MAVLink 2 signing key: 64 hex digits or a passphrase; empty = signing off"}
rate_attitude_hz: {default: 50.0, type: float, min: 0.0, max: 250.0, doc: "ATTITUDE and ATTITUDE_QUATERNION rate"}
rate_local_position_hz: {default: 30.0, type: float, min: 0.0, max: 250.0, doc: "LOCAL_POSITION_NED rate"}
position_source: {default: vision, type: str, choices: [vision, gps], doc: "vision: external position from the companion; gps: simulated on-board GPS (true position + noise)"}
gps_rate_hz: {default: 10.0, type: float, min: 5.1, max: 50.0, doc: "simulated GPS rate"}
gps_noise_m: {default: 0.02, type: float, min: 0.0, max: 5.0, doc: "simulated GPS noise (std per axis)"}
mag_noise_deg: {default: 1.0, type: float, min: 0.0, max: 30.0, doc: "simulated compass heading noise, 1 sigma per 50 Hz sample [deg]: a calibrated magnetometer away from motor currents is good to about 1 deg (indoor field distortion is not modelled: see mag_bias_deg)"}
mag_bias_deg: {default: 0.0, type: float, min: -180.0, max: 180.0, doc: "constant compass heading error [deg] (residual calibration, declination, indoor steel); only matters without EV yaw fusion"}
seed: {default: 0, type: int, min: 0, doc: "noise and fault seed"}
rc_enabled: {default: true, type: bool, doc: "simulate an RC link (safety pilot); false = COM_RC_IN_MODE 4"}
realtime_rate: {default: 1.0, type: float, min: 0.0, doc: "standalone only: sim seconds per wall second (0 = as fast as possible)"}
step_s: {default: 0.004, type: float, min: 0.001, max: 0.05, doc: "standalone only: step of the real-time driver"}
start_x: {default: 0.0, type: float, doc: "start position, map ENU [m]"}
start_y: {default: 0.0, type: float, doc: "start position, map ENU [m]"}
start_z: {default: 0.0, type: float, doc: "start height = floor height, map ENU [m]"}
start_yaw: {default: 0.0, type: float, doc: "start heading, map frame [rad]"}
COM_OF_LOSS_T: {default: 1.0, type: float, min: 0.0, max: 60.0, doc: "offboard setpoint loss timeout [s]"}
COM_OBL_RC_ACT: {default: 4, type: int, min: 0, max: 7, doc: "offboard loss action: 0 Position 1 Altitude 2 Manual 3 Return (Land without a home) 4 Land 5 Hold 6 Terminate 7 Disarm"}
NAV_RCL_ACT: {default: 3, type: int, min: 0, max: 6, doc: "RC loss action: 0 off 1 Hold 2 Return (Land without a home) 3 Land 5 Terminate 6 Disarm"}
COM_RC_LOSS_T: {default: 0.5, type: float, min: 0.0, max: 35.0, doc: "RC loss timeout [s]"}
COM_DISARM_LAND: {default: 2.0, type: float, min: -1.0, max: 20.0, doc: "auto-disarm after landing [s] (-1 off)"}
COM_DISARM_PRFLT: {default: 10.0, type: float, min: -1.0, max: 60.0, doc: "auto-disarm when armed but not taken off [s] (-1 off)"}
MPC_XY_VEL_MAX: {default: 2.0, type: float, min: 0.1, max: 20.0, doc: "max horizontal speed [m/s]"}
MPC_Z_VEL_MAX_UP: {default: 1.5, type: float, min: 0.5, max: 8.0, doc: "max climb rate [m/s]"}
MPC_Z_VEL_MAX_DN: {default: 1.0, type: float, min: 0.5, max: 4.0, doc: "max descent rate [m/s]"}
MPC_ACC_HOR_MAX: {default: 3.0, type: float, min: 2.0, max: 15.0, doc: "max horizontal acceleration [m/s²]"}
MPC_TILTMAX_AIR: {default: 35.0, type: float, min: 20.0, max: 89.0, doc: "max tilt [deg]"}
MPC_LAND_SPEED: {default: 0.7, type: float, min: 0.2, max: 3.0, doc: "landing descent rate [m/s]"}
MIS_TAKEOFF_ALT: {default: 2.5, type: float, min: 0.5, max: 20.0, doc: "NAV_TAKEOFF height [m]"}
EKF2_EV_GAP_MAX: {default: 0.2, type: float, min: 0.02, max: 1.0, doc: "external position is fused only while samples arrive less than this apart [s]"}
EKF2_EV_CTRL: {default: 15, type: int, min: 0, max: 15, doc: "external vision aiding bits (PX4 EKF2_EV_CTRL, default 15): 0 horizontal position, 1 vertical position, 2 velocity (ODOMETRY's, body FRD), 3 yaw; with bit 3 the local frame is the external frame (NED or FRD as the messages say), without it the heading comes from the compass and FRD data are rotated into NED"}
EKF2_POS_TOUT: {default: 1.0, type: float, min: 0.1, max: 5.0, doc: "horizontal position invalid this long after the last fused sample [s]; stricter than PX4, whose EKF2 dead-reckons up to EKF2_NOAID_TOUT (5 s) and whose commander waits COM_POS_FS_DELAY (1 s) more, but long enough that a short stall of the mocap chain on a loaded companion computer is not a failsafe"}
px4_params: {default: {}, type: dict, doc: "any PX4 parameter of sim/uav/px4_params.py, NAME: number (PX4's names, types and defaults; docs/flight_controller.md, Parameters); a PX4 name may also be given directly as a parameter of this node"}
