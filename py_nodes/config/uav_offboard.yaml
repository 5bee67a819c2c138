# Parameters of py_nodes/uav_offboard_node.py: the UAV's offboard control over MAVLink (docs/uav.md).
fcu_url: {default: "udp://:14540@127.0.0.1:14580", type: str, doc: "the flight controller's link, MAVROS' fcu_url syntax: udp://[bind_host]:bind_port@remote_host:remote_port (PX4 SITL and the simulated FC: bind 14540, FC at 14580), udpin://host:port, udpout://host:port, tcp://host:port, tcp-l://host:port, serial:///dev/ttyACM0:921600 or /dev/ttyACM0:921600 (a Pixhawk's USB/TELEM port); ?ids=SYSID,COMPID sets our ids"}
system_id: {default: 1, type: int, min: 1, max: 255, doc: "our MAVLink system id (a companion computer shares the autopilot's, as MAVROS' default 1)"}
component_id: {default: 191, type: int, min: 1, max: 255, doc: "our MAVLink component id: 191 = MAV_COMP_ID_ONBOARD_COMPUTER"}
target_system_id: {default: 1, type: int, min: 1, max: 255, doc: "the flight controller's system id (PX4's MAV_SYS_ID, 1)"}
target_component_id: {default: 1, type: int, min: 1, max: 255, doc: "the flight controller's component id (1 = MAV_COMP_ID_AUTOPILOT1)"}
fc_local_frame: {default: frd, type: str, choices: [frd, ned], doc: "the FC's local frame, which follows from the external position it gets (docs/flight_controller.md, Frames): frd = the map-FRD frame of TR 4.2.3 (x = map x, y = -map y, z = -map z), what the mocap gives, with PX4's default EKF2_EV_CTRL (bit 3, EV yaw, set): ODOMETRY is sent with MAV_FRAME_LOCAL_FRD; ned = NED (x = map y = north): for an FC with EV yaw off (compass heading), the mocap is rotated into NED and sent as MAV_FRAME_LOCAL_NED. Setpoints and telemetry are converted accordingly"}
vision_message: {default: odometry, type: str, choices: [odometry, vision_position_estimate], doc: "how the mocap is forwarded: ODOMETRY (frame named in frame_id, PX4 >= 1.13's preferred message) or VISION_POSITION_ESTIMATE (NED by definition: use with fc_local_frame ned, or with EV yaw fused)"}
streams_off: {default: [ATTITUDE, ODOMETRY, ALTITUDE, VFR_HUD, POSITION_TARGET_LOCAL_NED, GLOBAL_POSITION_INT], type: list, doc: "telemetry the node does not read (it reads HEARTBEAT, LOCAL_POSITION_NED, ATTITUDE_QUATERNION, EXTENDED_SYS_STATE, SYS_STATUS, STATUSTEXT, COMMAND_ACK, TIMESYNC), switched off on its link when it first arrives (MAV_CMD_SET_MESSAGE_INTERVAL -1, asked again while it keeps coming), as MAVROS and MAVSDK configure the streams they use: PX4's onboard link streams ATTITUDE at 50-100 Hz and ODOMETRY at 30 Hz, half of what it sends, and each costs both ends a decode. Other MAVLink clients on the FC have links of their own and keep their streams; [] = leave the FC's streams as they are"}
setpoint_rate_hz: {default: 20.0, type: float, min: 10.0, max: 100.0, doc: "SET_POSITION_TARGET_LOCAL_NED stream rate [Hz of ROS time]; PX4 needs > 2 Hz (COM_OF_LOSS_T), TR 6.3 used 10 Hz"}
heartbeat_rate_hz: {default: 1.0, type: float, min: 0.5, max: 10.0, doc: "our HEARTBEAT (MAV_TYPE_ONBOARD_CONTROLLER) rate [Hz], MAVLink's 1 Hz"}
timesync_rate_hz: {default: 5.0, type: float, min: 0.1, max: 50.0, doc: "TIMESYNC request rate [Hz]; the offset is taken from the shortest round trip of the last 20 answers (4 s at 5 Hz)"}
state_rate_hz: {default: 5.0, type: float, min: 0.5, max: 50.0, doc: "/uav1/fc_state and ~stats publication rate [Hz]"}
fc_timeout_s: {default: 3.0, type: float, min: 0.5, max: 30.0, doc: "no FC heartbeat for this long [s]: not connected (MAVLink: 3 missed 1 Hz heartbeats); services refuse"}
position_timeout_s: {default: 0.5, type: float, min: 0.05, max: 5.0, doc: "no LOCAL_POSITION_NED for this long [s]: no position (PX4 sends it only with a valid estimate, 30 Hz onboard)"}
no_fly_map: {default: "", type: str, doc: "map_server YAML of the no-fly zones over the arena (TR 6.7.2; sim/world.py write_no_fly_map writes a world's); its extent is the arena; empty = no zones, then arena_bounds is required"}
arena_bounds: {default: [], type: list, doc: "[x_min, y_min, x_max, y_max] of the arena in the map [m]; empty = the no-fly map's extent"}
arena_margin_m: {default: 0.3, type: float, min: 0.0, max: 5.0, doc: "setpoints closer than this to the arena's edge are refused [m]: the 0.125 m half-width of the airframe + 0.15 m of position overshoot (5.5 % of a 1 m step, docs/flight_controller.md) + margin to the walls"}
min_altitude_m: {default: 0.0, type: float, min: -1.0, max: 10.0, doc: "lowest setpoint height, map z [m] (the floor is 0)"}
max_altitude_m: {default: 3.0, type: float, min: 0.1, max: 100.0, doc: "highest setpoint height, map z [m]: the indoor arena's ceiling clearance (Visionen, TR 6.7.3 flies at 2 m)"}
setpoint_timeout_s: {default: 0.5, type: float, min: 0.05, max: 10.0, doc: "a topic setpoint older than this is stale: the UAV holds the position it has then [s]; stream setpoints at >= 2 Hz as PX4's offboard mode needs"}
twist_lookahead_s: {default: 1.0, type: float, min: 0.0, max: 10.0, doc: "a velocity setpoint is refused if the point it leads to within this time (position + v t) is outside the arena or in a no-fly zone [s]; 1 s at the 2 m/s MPC_XY_VEL_MAX is 2 m, more than the stopping distance at MPC_ACC_HOR_MAX 3 m/s^2 (0.67 m)"}
twist_hold_altitude: {default: true, type: bool, doc: "with a velocity setpoint, hold the height by position (moving with the commanded climb rate) rather than by velocity alone: velocity control does not keep the position (TR 6.4)"}
takeoff_altitude_m: {default: 2.0, type: float, min: 0.3, max: 10.0, doc: "take-off height above the take-off point when the request says 0 [m] (TR 6.9)"}
arrive_tolerance_m: {default: 0.05, type: float, min: 0.01, max: 1.0, doc: "a service's target is reached within this distance [m] (the FC's estimate; half the 0.1 m asked of take-off, for the estimate's error and overshoot)"}
arrive_speed_mps: {default: 0.15, type: float, min: 0.01, max: 2.0, doc: "a service's target is reached only below this speed too [m/s], so that the UAV is not passing through"}
climb_speed_mps: {default: 1.0, type: float, min: 0.1, max: 3.0, doc: "services move the height setpoint at this rate going up [m/s] (below MPC_Z_VEL_MAX_UP 1.5)"}
descent_speed_mps: {default: 0.5, type: float, min: 0.1, max: 1.0, doc: "services move the height setpoint at this rate going down [m/s] (below MPC_Z_VEL_MAX_DN 1.0 and the 0.7 m/s of MPC_LAND_SPEED: a slow approach to the floor or the Rover's deck)"}
fly_speed_mps: {default: 1.0, type: float, min: 0.1, max: 2.0, doc: "the land service flies above the site at this speed [m/s] (MPC_XY_CRUISE 1 m/s)"}
land_height_m: {default: 0.15, type: float, min: 0.05, max: 1.0, doc: "the land service descends to this height of the body centre above the landing surface before the FC's Land mode takes over [m]: 0.1 m of TR 6.9 + the 0.05 m from the body centre to its feet"}
supply_altitude_m: {default: 1.0, type: float, min: 0.3, max: 5.0, doc: "supply signal height (map z) when the request says 0 [m] (TR 6.10: one metre)"}
supply_hover_s: {default: 1.0, type: float, min: 0.0, max: 30.0, doc: "supply signal hover time when the request says 0 [s] (TR 6.10)"}
takeoff_timeout_s: {default: 20.0, type: float, min: 1.0, max: 300.0, doc: "a take-off or supply-signal move not done this long after the move ends is a failure [s]"}
land_timeout_s: {default: 60.0, type: float, min: 5.0, max: 600.0, doc: "each landing phase (fly over, descend, touch-down) gets this long [s]"}
command_retry_s: {default: 0.5, type: float, min: 0.05, max: 5.0, doc: "a command (OFFBOARD, arm, land, disarm) is sent again after this long if the FC's state does not show it [s] (MAVLink's command protocol retries; UDP may lose it)"}
command_retries: {default: 6, type: int, min: 1, max: 50, doc: "a command is sent at most this many times, then the service fails"}
stream_before_offboard_s: {default: 0.3, type: float, min: 0.0, max: 5.0, doc: "setpoints streamed this long before OFFBOARD is requested [s]: PX4 refuses OFFBOARD without a recent setpoint (6 setpoints at 20 Hz)"}
disarm_after_landed_s: {default: 4.0, type: float, min: 0.0, max: 60.0, doc: "if the FC has not disarmed itself this long after touch-down, disarm it [s] (PX4's COM_DISARM_LAND is 2 s)"}
degraded_action: {default: land, type: str, choices: [land, hold], doc: "what the UAV does when the mocap is degraded (rate below mocap_min_rate_hz): land = land where it is (TR 8.3: the FC's fusion degrades and the UAV may crash); hold = hold position, ignore setpoints and refuse take-off until it recovers. Mocap lost always lands"}
mocap_min_rate_hz: {default: 50.0, type: float, min: 1.0, max: 1000.0, doc: "below this rate of plausible mocap samples the mocap is degraded [Hz] (TR 6.5: the Pixhawk needs 50 Hz)"}
mocap_rate_window_s: {default: 0.5, type: float, min: 0.05, max: 10.0, doc: "the rate is counted over this window [s]; 50 samples at 100 Hz: a 20 Hz feed falls below 50 Hz 0.31 s after the drop"}
mocap_degraded_after_s: {default: 0.3, type: float, min: 0.0, max: 10.0, doc: "the rate must stay below the minimum this long to be degraded [s]; with the window, a drop to 20 Hz is degraded ~0.6 s after it happens (required: within 1 s)"}
mocap_lost_after_s: {default: 2.0, type: float, min: 0.1, max: 30.0, doc: "no plausible sample for this long: lost, the UAV lands [s] (TR 6.1.2's 2 s)"}
mocap_recover_s: {default: 1.0, type: float, min: 0.0, max: 60.0, doc: "the rate must be back above the minimum this long to be ok again [s]"}
mocap_max_age_s: {default: 0.2, type: float, min: 0.01, max: 5.0, doc: "a sample whose stamp is older than this on arrival is stale, rejected [s]; the FC fuses external data only within EKF2_EV_GAP_MAX 0.2 s; the mocap chain's latency is 5-15 ms (docs/mocap.md)"}
mocap_max_future_s: {default: 0.05, type: float, min: 0.0, max: 5.0, doc: "a stamp more than this ahead of the ROS clock is rejected [s]: 5 /clock ticks under sim time"}
mocap_max_speed_mps: {default: 4.0, type: float, min: 0.1, max: 50.0, doc: "a sample farther from the previous one than this speed times the time between their stamps (+ mocap_jump_margin_m) is a jump the UAV cannot fly, rejected [m/s]: twice the 2 m/s MPC_XY_VEL_MAX"}
mocap_jump_margin_m: {default: 0.05, type: float, min: 0.0, max: 5.0, doc: "position noise allowed on top of a jump's distance [m] (the realistic mocap's noise is 0.3 mm)"}
mocap_topic: {default: "/uav1/mocap/visual_odometry", type: str, doc: "sar_msgs/VisualOdometry input (qualisys_data_split, map-FRD, docs/mocap.md)"}
mocap_frame: {default: map_frd, type: str, doc: "header.frame_id the mocap must have (the splitter's uav_frame_id)"}
pose_topic: {default: "/uav1/uav_trajectory_setpoint_pose", type: str, doc: "geometry_msgs/PoseStamped position setpoints (TR 6.4), ENU in their header's frame (map, uav1/odom or any frame TF links to the map); a zero quaternion keeps the heading"}
twist_topic: {default: "/uav1/uav_trajectory_setpoint_twist", type: str, doc: "geometry_msgs/TwistStamped velocity setpoints (TR 6.4): linear [m/s] in their header's frame (rotated into the map), angular.z = yaw rate [rad/s]"}
odom_topic: {default: "/uav1/odom", type: str, doc: "nav_msgs/Odometry output: the FC's estimate (LOCAL_POSITION_NED + ATTITUDE_QUATERNION) in odom_frame, twist in base_frame"}
state_topic: {default: "/uav1/fc_state", type: str, doc: "sar_msgs/FlightControllerState output (latched)"}
takeoff_service: {default: "/uav1/offboard/takeoff", type: str, doc: "sar_msgs/TakeOff service"}
land_service: {default: "/uav1/offboard/land", type: str, doc: "sar_msgs/Land service"}
supply_service: {default: "/uav1/offboard/supply_signal", type: str, doc: "sar_msgs/SupplySignal service"}
map_frame: {default: map, type: str, doc: "REP-105 map frame"}
odom_frame: {default: uav1/odom, type: str, doc: "the UAV's odom frame (ENU)"}
base_frame: {default: uav1/base_link, type: str, doc: "the UAV's body frame (FLU)"}
map_to_odom: {default: [0.0, 0.0, 0.0, 0.0], type: list, doc: "static TF map -> odom_frame as [x, y, z, yaw] [m, rad]: the FC's local frame is tied to the map by the mocap it fuses (same origin; docs/uav.md), so the identity"}
