# Parameters of py_nodes/mode_mux_node.py: the Rover's mode mux and motor controller, the only writer of /rover1/motor_cmd (docs/navigation.md).
rc_receiver: {default: false, type: bool, doc: "an RC receiver is fitted: its mode switch chooses manual or autonomous and the loss of its link stops the Rover; false = always autonomous, RC input ignored (the simulated unattended mission has no transmitter); true on the real Rover and for ./sar teleop"}
cmd_vel_topic: {default: "/rover1/cmd_vel", type: str, doc: "geometry_msgs/Twist from the navigator in base_link (linear.x m/s, angular.z rad/s)"}
rc_topic: {default: "/rover1/rc_in", type: str, doc: "sar_msgs/RcInput of the RC receiver (or ./sar teleop)"}
odom_topic: {default: "/rover1/odometry/filtered", type: str, doc: "nav_msgs/Odometry of the state estimator; its twist (base_link) is the measured forward speed and yaw rate the PIDs act on, and each message is a control step"}
motor_topic: {default: "/rover1/motor_cmd", type: str, doc: "output std_msgs/Float64MultiArray [left, right] in [-1, 1], as the Arduino (or the simulator) takes it"}
mode_topic: {default: "/rover1/mode", type: str, doc: "output std_msgs/String manual | autonomous, latched, on every change"}
rc_timeout_s: {default: 0.5, type: float, min: 0.05, max: 5.0, doc: "RC link lost after this long without an RcInput [s of wall time]: receivers send at 20-50 Hz, so 0.5 s is 10 missed frames (the simulator's motors stop after the same 0.5 s without a command)"}
cmd_timeout_s: {default: 0.5, type: float, min: 0.05, max: 5.0, doc: "in autonomous mode the Rover stops when the last cmd_vel is older than this [s of ROS time]; the navigator publishes at 10-20 Hz"}
odom_timeout_s: {default: 0.3, type: float, min: 0.02, max: 5.0, doc: "the motor controller needs a measured velocity younger than this [s of ROS time] (odometry/filtered comes at 50 Hz); otherwise the Rover stops"}
watchdog_rate_hz: {default: 10.0, type: float, min: 1.0, max: 100.0, doc: "rate [Hz of ROS time] of the timer that still publishes (stops) when no odometry drives the control steps"}
stick_deadband: {default: 0.05, type: float, min: 0.0, max: 0.5, doc: "manual mode: stick deflections below this are zero (a centred stick stops the Rover)"}
manual_max_command: {default: 1.0, type: float, min: 0.1, max: 1.0, doc: "manual mode: track command at full stick"}
max_speed_mps: {default: 0.39, type: float, min: 0.01, max: 2.0, doc: "cmd_vel forward speeds are clipped to this [m/s]: the simulated Rover's top speed is 0.393 m/s (docs/sim.md)"}
max_yaw_rate_radps: {default: 1.3, type: float, min: 0.05, max: 10.0, doc: "cmd_vel yaw rates are clipped to this [rad/s]: 1.31 rad/s turning in place at full command (docs/sim.md)"}
speed_gain_mps: {default: 0.434, type: float, min: 0.01, doc: "feed-forward: forward speed per unit of common command (left + right) / 2 above the offset [m/s]; measured on the simulated Rover at steady state: 0.132 m/s at 0.4, 0.263 at 0.7, 0.393 at 1.0"}
speed_offset: {default: 0.095, type: float, min: 0.0, max: 0.9, doc: "feed-forward: common command at which the Rover starts rolling (the motors' 0.08 dead-zone plus rolling resistance; measured, same fit)"}
yaw_gain_radps: {default: 2.07, type: float, min: 0.01, doc: "feed-forward: yaw rate per unit of differential command (right - left) / 2 above the offset [rad/s]; measured turning in place: 0.065 rad/s at 0.40, 0.272 at 0.50, 0.686 at 0.70, 1.307 at 1.0"}
turn_offset_still: {default: 0.37, type: float, min: 0.0, max: 0.9, doc: "feed-forward dead-zone compensation: differential command at which the hull starts turning in place (the skid-steer friction, TR 5.3.2; docs/sim.md: above about 0.37)"}
turn_offset_speed: {default: 0.85, type: float, min: 0.0, doc: "how the turning offset fades while driving [rad/s per m/s]: the offset is turn_offset_still * |w| / (|w| + turn_offset_speed * |v|), since the turning resistance falls with the turning radius |v| / |w| (docs/sim.md, rover_turn_radius_coeff); fitted on the simulated Rover at 0.15-0.35 m/s, d 0.03-0.4: within 0.01 of the measured d up to 0.2, 0.03-0.05 high at 0.3-0.4; 0 = the full offset at every speed"}
speed_kp: {default: 1.0, type: float, min: 0.0, doc: "speed PID proportional gain [command per m/s of error]"}
speed_ki: {default: 3.0, type: float, min: 0.0, doc: "speed PID integral gain [command per m of accumulated error]"}
speed_kd: {default: 0.0, type: float, min: 0.0, doc: "speed PID derivative gain on the measurement [command per m/s^2]"}
speed_i_limit: {default: 0.3, type: float, min: 0.0, max: 1.0, doc: "speed PID: limit of the integral term [command]"}
yaw_kp: {default: 0.25, type: float, min: 0.0, doc: "yaw-rate PID proportional gain [command per rad/s of error]"}
yaw_ki: {default: 1.0, type: float, min: 0.0, doc: "yaw-rate PID integral gain [command per rad of accumulated error]"}
yaw_kd: {default: 0.0, type: float, min: 0.0, doc: "yaw-rate PID derivative gain on the measurement [command per rad/s^2]"}
yaw_i_limit: {default: 0.3, type: float, min: 0.0, max: 1.0, doc: "yaw-rate PID: limit of the integral term [command]"}
