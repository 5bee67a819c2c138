# Parameters of py_nodes/rover_navigator_node.py: the Rover's path following (regulated pure pursuit), replanning and recoveries (docs/navigation.md).
map_frame: {default: "map", type: str, doc: "frame of the goals, the plans and the costmaps"}
base_frame: {default: "rover1/base_link", type: str, doc: "the Rover's body frame; its pose is TF map_frame -> base_frame"}
action_ns: {default: "/rover1/move_base", type: str, doc: "actionlib namespace of the move_base_msgs/MoveBaseAction server"}
simple_goal_topic: {default: "/rover1/move_base_simple/goal", type: str, doc: "geometry_msgs/PoseStamped goals (rviz's 2D Nav Goal); one preempts the current goal"}
planner_service: {default: "/rover1/planner/make_plan", type: str, doc: "sar_msgs/PlanPath service of the planner"}
planner_name: {default: "", type: str, doc: "the PlanPath request's planner: OMPL, ASTAR or empty for the planner's default"}
planner_timeout_s: {default: 2.0, type: float, min: 0.1, max: 30.0, doc: "how long a planner call may take [s of wall time] before it counts as failed"}
clear_service: {default: "/rover1/local_costmap/clear", type: str, doc: "std_srvs/Empty of the local costmap, called by the clear_local_costmap recovery (skipped if not offered); empty = none"}
odom_topic: {default: "/rover1/odometry/filtered", type: str, doc: "nav_msgs/Odometry of the state estimator: its twist's linear.x (base_link) is the measured speed that scales the look-ahead"}
global_costmap_topic: {default: "/rover1/global_costmap/costmap", type: str, doc: "nav_msgs/OccupancyGrid on which the remaining path is checked for blocking"}
local_costmap_topic: {default: "/rover1/local_costmap/costmap", type: str, doc: "nav_msgs/OccupancyGrid (rolling window): obstacle-proximity speed regulation, blocking by the latest scan, the back-up check"}
cmd_vel_topic: {default: "/rover1/cmd_vel", type: str, doc: "output geometry_msgs/Twist in base_link to the mode mux"}
status_topic: {default: "/rover1/navigation/status", type: str, doc: "output sar_msgs/NavigationStatus, at status_rate_hz and on every change of state"}
control_rate_hz: {default: 15.0, type: float, min: 2.0, max: 50.0, doc: "path-following rate [Hz of ROS time]: 10-20 Hz as Nav2's controller server; the LIDAR and the local costmap update at 10 and 5 Hz"}
status_rate_hz: {default: 2.0, type: float, min: 0.1, max: 50.0, doc: "rate of the status messages while a goal is active [Hz of ROS time]"}
max_pose_age_s: {default: 0.3, type: float, min: 0.0, max: 10.0, doc: "a TF pose older than this [s of ROS time] stops the Rover for that step (the state estimator publishes at 50 Hz; a stalled localisation must not leave the last command running); 0 = no check"}
tf_timeout_s: {default: 0.2, type: float, min: 0.0, max: 5.0, doc: "how long to wait for the Rover's pose in TF each step [s]; no pose = the Rover stops for that step"}
max_speed_mps: {default: 0.22, type: float, min: 0.02, max: 0.39, doc: "cruise speed [m/s]; the simulated Rover tops out at 0.393 m/s, but turning while driving needs a differential command on top of the forward part (docs/navigation.md: a 0.3 rad/s turn at 0.22 m/s needs d = 0.37 on top of c = 0.6), which leaves 0.22 m/s"}
min_speed_mps: {default: 0.04, type: float, min: 0.0, max: 0.3, doc: "lowest forward speed while driving [m/s] (the regulations never go below it); the Rover rolls from about 0.01 m/s"}
max_yaw_rate_radps: {default: 1.0, type: float, min: 0.1, max: 1.3, doc: "yaw-rate limit while driving [rad/s] (the speed drops to keep the curvature)"}
lookahead_time_s: {default: 1.5, type: float, min: 0.0, max: 10.0, doc: "look-ahead distance per measured speed [s]: L = clamp(t |v|, min, max) (Nav2 RPP's lookahead_time)"}
min_lookahead_m: {default: 0.25, type: float, min: 0.05, max: 2.0, doc: "shortest look-ahead [m]: about the Rover's length (0.40 m hull); shorter chases the dead-zone of the yaw rate"}
max_lookahead_m: {default: 0.6, type: float, min: 0.05, max: 5.0, doc: "longest look-ahead [m]; longer cuts corners (cross-track error) on the planner's paths"}
rotate_to_heading_angle_rad: {default: 0.6, type: float, min: 0.05, max: 3.2, doc: "turn in place when the carrot's bearing exceeds this [rad] (Nav2 RPP's rotate_to_heading_min_angle 0.785); a tracked Rover turns in place cheaply"}
rotate_gain: {default: 1.5, type: float, min: 0.0, doc: "turning in place: yaw rate per radian of heading error [1/s]"}
rotate_max_radps: {default: 0.8, type: float, min: 0.05, max: 1.3, doc: "turning in place: highest yaw rate [rad/s]"}
rotate_min_radps: {default: 0.15, type: float, min: 0.0, max: 1.3, doc: "turning in place: lowest yaw rate [rad/s]; below ~0.06 rad/s the Rover's skid friction makes the rate uneven (docs/sim.md)"}
regulated_min_radius_m: {default: 0.6, type: float, min: 0.0, doc: "curvature regulation: below this turning radius [m] the speed scales with radius / this (Nav2 RPP's regulated_linear_scaling_min_radius 0.9)"}
obstacle_scaling_dist_m: {default: 0.35, type: float, min: 0.0, doc: "obstacle-proximity regulation: closer than this to an obstacle along the next stretch of path (local costmap, distance from the inflation cost) the speed scales with distance / this [m]"}
obstacle_min_scale: {default: 0.4, type: float, min: 0.0, max: 1.0, doc: "obstacle-proximity regulation: lowest speed factor"}
approach_dist_m: {default: 0.6, type: float, min: 0.0, doc: "goal-approach regulation: within this of the path's end [m] the speed scales with the remaining distance (Nav2 RPP's approach_velocity_scaling_dist)"}
reverse_approach_dist_m: {default: 0.2, type: float, min: 0.0, doc: "goal-approach regulation when reversing [m]: reverse goals are at most reverse_max_distance_m long and, while the Rover backs away from a person who comes on (TR 5.5.2), replaced every few cm; regulating over approach_dist_m of each held it at a third of its speed (0.8 m backed in 7.7 s instead of 4.6 s at 0.22 m/s)"}
approach_min_speed_mps: {default: 0.04, type: float, min: 0.0, doc: "goal-approach regulation: lowest speed [m/s]"}
xy_goal_tolerance_m: {default: 0.05, type: float, min: 0.005, max: 2.0, doc: "the goal is reached within this distance [m] (or on passing the path's end within twice it)"}
yaw_goal_tolerance_rad: {default: 0.1, type: float, min: 0.005, max: 3.2, doc: "final heading tolerance [rad] of goals that have one (a zero quaternion = any heading)"}
max_accel_mps2: {default: 0.5, type: float, min: 0.01, doc: "speed-up limit of the commanded speed [m/s^2]; the Rover reaches top speed in ~0.2 s (motor time constant 0.08 s)"}
max_decel_mps2: {default: 1.0, type: float, min: 0.01, doc: "slow-down limit of the commanded speed [m/s^2]"}
max_yaw_accel_radps2: {default: 3.0, type: float, min: 0.01, doc: "limit of the change of the commanded yaw rate [rad/s^2]"}
allow_reverse: {default: true, type: bool, doc: "drive backwards to a short goal behind the Rover (TR 5.5.2: the followed person came too close): see reverse_max_distance_m and reverse_min_angle_rad"}
reverse_max_distance_m: {default: 1.0, type: float, min: 0.0, doc: "a goal behind the Rover closer than this [m] is driven to in reverse"}
reverse_min_angle_rad: {default: 2.0, type: float, min: 1.57, max: 3.15, doc: "a goal is behind when its bearing from the Rover's heading exceeds this [rad] (2.0 = 115 deg)"}
replan_period_s: {default: 5.0, type: float, min: 0.0, doc: "replan this often while following [s of ROS time] and take the new path if the planner succeeds (the map grows); 0 = only when blocked"}
blocked_cost: {default: 99, type: int, min: 1, max: 100, doc: "a path cell at or above this OccupancyGrid value (99 inscribed, 100 lethal) on either costmap blocks the path"}
blocked_check_distance_m: {default: 3.0, type: float, min: 0.1, doc: "how far ahead along the path the blocking check looks [m]"}
blocked_skip_m: {default: 0.3, type: float, min: 0.0, doc: "the check starts this far ahead of the Rover [m]: a Rover in inflation (or wedged) must still be able to drive out"}
stuck_timeout_s: {default: 4.0, type: float, min: 0.5, doc: "stuck: motion commanded for this long [s] with less than stuck_distance_m and stuck_angle_rad done"}
stuck_distance_m: {default: 0.05, type: float, min: 0.0, doc: "stuck: translation threshold [m] over stuck_timeout_s"}
stuck_angle_rad: {default: 0.2, type: float, min: 0.0, doc: "stuck: rotation threshold [rad] over stuck_timeout_s"}
oscillation_timeout_s: {default: 8.0, type: float, min: 1.0, doc: "oscillation: window [s] for the reversals of the commanded yaw rate or speed"}
oscillation_reversals: {default: 6, type: int, min: 2, doc: "oscillation: this many sign changes in the window ..."}
oscillation_distance_m: {default: 0.25, type: float, min: 0.0, doc: "... with less translation than this [m]"}
progress_timeout_s: {default: 30.0, type: float, min: 1.0, doc: "no progress: the way left along the path (across replans) shrank by less than progress_distance_m for this long [s]"}
progress_distance_m: {default: 0.2, type: float, min: 0.01, doc: "no progress: the shrinking of the way left that counts [m]"}
backup_distance_m: {default: 0.25, type: float, min: 0.0, doc: "back_up recovery: distance to drive backwards [m]"}
backup_speed_mps: {default: 0.1, type: float, min: 0.02, max: 0.39, doc: "back_up recovery: speed [m/s]"}
backup_timeout_s: {default: 6.0, type: float, min: 0.5, doc: "back_up recovery: give up after this long [s]"}
rotate_angle_rad: {default: 1.57, type: float, min: 0.0, doc: "rotate recovery: angle to turn in place towards the path [rad] (Nav2's spin: 1.57)"}
rotate_speed_radps: {default: 0.6, type: float, min: 0.05, max: 1.3, doc: "rotate recovery: yaw rate [rad/s]"}
rotate_timeout_s: {default: 10.0, type: float, min: 0.5, doc: "rotate recovery: give up after this long [s]"}
recovery_reset_m: {default: 0.5, type: float, min: 0.0, doc: "progress along the path [m] after which the recoveries start from the first again"}
inscribed_radius_m: {default: 0.15, type: float, min: 0.0, doc: "the costmaps' inscribed radius [m] (cpp_nodes/mapping/config/costmap.yaml), to turn inflation costs back into distances"}
cost_scaling_factor: {default: 10.0, type: float, min: 0.01, doc: "the costmaps' inflation decay [1/m] (same schema)"}
