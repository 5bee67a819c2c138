# Parameters of py_nodes/uav_agent_node.py: the UAV's navigation, search, supplies, tracking and agent (docs/uav.md).
no_fly_map: {type: str, doc: "map_server YAML of the no-fly zones (TR 6.7.2), the operator's; its extent is the arena (the search sweeps it, waypoints are checked on its image)"}
agent: {default: "uav1", type: str, doc: "the agent's name in AgentState and AgentCommand"}
map_frame: {default: "map", type: str, doc: "frame of setpoints, sites and estimates"}
base_frame: {default: "uav1/base_link", type: str, doc: "the UAV's body frame; its pose is TF map -> base_frame (the offboard node's)"}
twist_topic: {default: "/uav1/uav_trajectory_setpoint_twist", type: str, doc: "geometry_msgs/TwistStamped velocity setpoints to the offboard node (TR 6.4), in map_frame"}
costmap_topic: {default: "/uav1/costmap", type: str, doc: "nav_msgs/OccupancyGrid the planner plans on; a point is allowed where its cost is at most max_cost"}
planner_service: {default: "/uav1/planner/make_plan", type: str, doc: "sar_msgs/PlanPath service of the grid planner"}
planner: {default: "", type: str, doc: "PlanPath planner field; empty = the planner node's default (astar in the uav profile, TR 6.7: a grid search). Note: PlanPath's OMPL and ASTAR constants carry their trailing comments (ROS string constants take the rest of the line), so the plain names may not match them"}
plan_timeout_s: {default: 5.0, type: float, min: 0.1, max: 60.0, doc: "[s] wait for the planner's answer"}
takeoff_service: {default: "/uav1/offboard/takeoff", type: str, doc: "sar_msgs/TakeOff of the offboard node"}
offboard_land_service: {default: "/uav1/offboard/land", type: str, doc: "sar_msgs/Land of the offboard node (descend, land, disarm)"}
supply_service: {default: "/uav1/offboard/supply_signal", type: str, doc: "sar_msgs/SupplySignal of the offboard node"}
service_timeout_s: {default: 120.0, type: float, min: 1.0, max: 600.0, doc: "[s] wait for an offboard service to appear and answer"}
command_topic: {default: "/uav1/command", type: str, doc: "sar_msgs/AgentCommand input from the Base Station"}
state_topic: {default: "/uav1/agent_state", type: str, doc: "sar_msgs/AgentState output"}
land_service: {default: "/uav1/land", type: str, doc: "sar_msgs/Land offered here: with the planner to above the site, then the offboard landing"}
collect_action: {default: "/uav1/collect_supplies", type: str, doc: "sar_msgs/CollectSupplies action offered here (TR 6.10)"}
deliver_action: {default: "/uav1/deliver_supplies", type: str, doc: "sar_msgs/DeliverSupplies action offered here (TR 6.10)"}
uav_dp_topic: {default: "/uav1/dp_state", type: str, doc: "sar_msgs/DistressedPersonArray of the UAV's own tracker: person_found events, tracking"}
rover_dp_topic: {default: "/rover1/dp_state", type: str, doc: "sar_msgs/DistressedPersonArray of the Rover's tracker: delivery (TR 6.10), tracking when the UAV has none"}
rover_odom_topic: {default: "/rover1/mocap/odom", type: str, doc: "nav_msgs/Odometry of the Rover in map from motion capture (a real sensor): landing on its deck"}
fc_state_topic: {default: "/uav1/fc_state", type: str, doc: "sar_msgs/FlightControllerState: armed and in the air (hover after a task only then)"}
camera_info_topic: {default: "/uav1/camera/camera_info", type: str, doc: "sensor_msgs/CameraInfo of the downward camera: its fields of view from K (TR 6.8: the footprint)"}
camera_hfov_deg: {default: 62.2, type: float, min: 1.0, max: 170.0, doc: "[deg] horizontal field of view while no camera_info has come (RPi camera v2, docs/sim.md)"}
camera_vfov_deg: {default: 48.8, type: float, min: 1.0, max: 170.0, doc: "[deg] vertical field of view while no camera_info has come (RPi camera v2)"}
supply_point: {default: [], type: list, doc: "[x, y] of the supply point in map [m] (the profile fills in the world's supply_point); empty = none until one arrives on supply_point_topic"}
supply_point_topic: {default: "/uav1/supply_point", type: str, doc: "geometry_msgs/PointStamped (map) that changes the supply point (TR 6.10)"}
control_rate_hz: {default: 20.0, type: float, min: 2.0, max: 100.0, doc: "[Hz of ROS time] task steps and velocity setpoints; above the offboard node's 10 Hz stream and its 0.5 s setpoint timeout"}
state_rate_hz: {default: 2.0, type: float, min: 0.1, max: 50.0, doc: "[Hz] AgentState publication besides every event"}
altitude_m: {default: 2.0, type: float, min: 0.5, max: 3.0, doc: "[m] flight altitude (TR 6.7: constant 2 m)"}
lookahead_m: {default: 0.6, type: float, min: 0.1, max: 5.0, doc: "[m] pure pursuit look-ahead (TR 6.7.1): about the distance flown in the FC's 0.5 s velocity response at cruise speed; cuts 8-connected grid corners by less than half of it"}
speed_mps: {default: 1.0, type: float, min: 0.1, max: 2.0, doc: "[m/s] cruise speed to a site (PX4 MPC_XY_VEL_MAX is 2 m/s)"}
search_speed_mps: {default: 1.0, type: float, min: 0.1, max: 2.0, doc: "[m/s] speed along the sweep: the 1.8 m footprint along the line is crossed in 1.8 s, 27 images at 15 Hz"}
follow_speed_mps: {default: 1.0, type: float, min: 0.1, max: 2.0, doc: "[m/s] speed towards a moving person (plus its own velocity as feed-forward); persons walk 0.2-0.25 m/s"}
accel_mps2: {default: 1.0, type: float, min: 0.1, max: 5.0, doc: "[m/s^2] braking before a goal: v <= sqrt(2 a d), a third of PX4's MPC_ACC_HOR_MAX (3 m/s^2)"}
goal_gain: {default: 1.2, type: float, min: 0.1, max: 10.0, doc: "[1/s] v <= gain x distance on the last metre: a position loop of 0.8 s time constant"}
goal_tolerance_m: {default: 0.1, type: float, min: 0.01, max: 2.0, doc: "[m] a path's end is reached within this"}
altitude_gain: {default: 1.0, type: float, min: 0.1, max: 10.0, doc: "[1/s] vz = gain (altitude - z): the altitude held by a velocity term"}
vz_max_mps: {default: 0.8, type: float, min: 0.1, max: 2.0, doc: "[m/s] limit of that vertical velocity (PX4 MPC_Z_VEL_MAX_DN 1 m/s)"}
hold_gain: {default: 1.0, type: float, min: 0.1, max: 10.0, doc: "[1/s] position loop while hovering on velocity setpoints (zero velocity does not hold a position, TR 6.4)"}
hold_speed_mps: {default: 0.5, type: float, min: 0.05, max: 2.0, doc: "[m/s] limit of that loop"}
replan_period_s: {default: 2.0, type: float, min: 0.1, max: 60.0, doc: "[s] a moving goal's path (when the straight line is not allowed) is planned again this often"}
replan_distance_m: {default: 0.5, type: float, min: 0.05, max: 10.0, doc: "[m] ... or when the goal moved this far from where it was planned to"}
estimate_horizon_s: {default: 0.5, type: float, min: 0.0, max: 5.0, doc: "[s] a person's estimate is predicted with its velocity to now, at most this far past its stamp"}
estimate_timeout_s: {default: 3.0, type: float, min: 0.1, max: 60.0, doc: "[s] an estimate older than this is not followed (the UAV hovers)"}
safety_person_timeout_s: {default: 60.0, type: float, min: 0.0, max: 3600.0, doc: "[s] a person's estimate counts for the safety distance this long after its stamp (lost ones too: a person does not vanish)"}
site_tolerance_m: {default: 0.1, type: float, min: 0.02, max: 1.0, doc: "[m] above a landing site or the supply point within this before descending (the landing must end within 0.2 m)"}
settle_s: {default: 1.0, type: float, min: 0.0, max: 10.0, doc: "[s] ... and held there that long"}
settle_speed_mps: {default: 0.15, type: float, min: 0.01, max: 1.0, doc: "[m/s] ... at most this fast"}
delivery_radius_m: {default: 0.2, type: float, min: 0.05, max: 2.0, doc: "[m] the deliver signal within this horizontal distance of the Rover's estimate of the person (TR 6.10)"}
delivery_aim_m: {default: 0.08, type: float, min: 0.0, max: 2.0, doc: "[m] the deliver signal starts at once this close to the estimate (well inside the radius: the person moves on while the UAV descends) ..."}
delivery_dwell_s: {default: 1.5, type: float, min: 0.0, max: 60.0, doc: "[s] ... or after this long within delivery_radius_m"}
collect_low_altitude_m: {default: 1.0, type: float, min: 0.2, max: 3.0, doc: "[m] lowest point of the collect signal (TR 6.10: one metre)"}
deliver_low_altitude_m: {default: 1.0, type: float, min: 0.2, max: 3.0, doc: "[m] lowest point of the deliver signal (TR 6.10: one metre; never under safety_floor_m + low_altitude_margin_m)"}
deliver_hover_s: {default: 1.0, type: float, min: 0.0, max: 30.0, doc: "[s] hover at the deliver signal's lowest point (TR 6.10: one second)"}
deliver_signal_follows: {default: true, type: bool, doc: "the deliver signal is flown here on velocity setpoints, following the person down, through the hover and back up (a person walks ~1 m in a signal); false = the offboard node's supply_signal service at a fixed point"}
signal_tolerance_m: {default: 0.05, type: float, min: 0.01, max: 0.5, doc: "[m] a following signal's descent and climb end this close to their height"}
signal_timeout_s: {default: 15.0, type: float, min: 1.0, max: 120.0, doc: "[s] each phase of a following signal fails after this long"}
low_altitude_margin_m: {default: 0.1, type: float, min: 0.0, max: 1.0, doc: "[m] above the safety floor for a descent's overshoot (the FC's height loop overshoots by < 5 cm, docs/flight_controller.md)"}
safety_floor_m: {default: 0.7, type: float, min: 0.0, max: 3.0, doc: "[m] never below this within safety_radius_m of a person (TR 6.7.3)"}
safety_radius_m: {default: 0.5, type: float, min: 0.0, max: 5.0, doc: "[m] horizontal radius around a person of the safety floor (TR 6.7.3)"}
land_clear_timeout_s: {default: 20.0, type: float, min: 0.0, max: 600.0, doc: "[s] a landing waits this long for a person to leave the safety radius of the site, then fails"}
land_on_site: {default: true, type: bool, doc: "the offboard landing is given the site (straight above it, its ground height: the floor or the Rover's deck); false = `here` (the take-off floor)"}
rover_clearance_m: {default: 0.8, type: float, min: 0.0, max: 5.0, doc: "[m] a floor landing site nearer the Rover than this is moved to this distance from it (the Rover's 0.4 x 0.3 m hull and the UAV's 0.25 m frame with margin: the landing at mission end is above the person the Rover follows)"}
way_clearance_m: {default: 0.8, type: float, min: 0.0, max: 5.0, doc: "[m] a landing \"here\" or \"home\" (the mission's end, at the take-off site) is moved at least this far from every point where a person was seen and from each estimate's straight way ahead: a landed UAV is an obstacle the persons walk into (the safety radius 0.5 m plus the UAV's half-frame and the estimates' error)"}
landing_search_m: {default: 3.0, type: float, min: 0.0, max: 20.0, doc: "[m] such a site is looked for this far from the UAV (rings of 0.25 m, 24 directions); none clear: the one farthest from the ways"}
way_spacing_m: {default: 0.2, type: float, min: 0.05, max: 2.0, doc: "[m] a person's way is recorded as a seen point every this far"}
way_horizon_s: {default: 10.0, type: float, min: 0.0, max: 120.0, doc: "[s] a person's way ahead: its estimate's velocity for this long"}
rover_deck_offset_m: {default: 0.06, type: float, min: 0.0, max: 1.0, doc: "[m] the Rover's deck above its motion-capture origin (hull centre 0.06 m above the floor, deck 0.12 m: docs/sim.md)"}
setpoint_lookahead_s: {default: 1.0, type: float, min: 0.0, max: 10.0, doc: "[s] velocities are slowed so the point they lead to in this time is allowed: the offboard node's twist_lookahead_s, with which it refuses the others"}
setpoint_arena_margin_m: {default: 0.35, type: float, min: 0.0, max: 2.0, doc: "[m] ... inside the arena by this (the offboard node's arena_margin_m 0.3 plus 0.05)"}
max_cost: {default: 98, type: int, min: 0, max: 100, doc: "highest costmap value (0..100) of an allowed point: below the inscribed 99"}
search_axis: {default: "auto", type: str, choices: [auto, x, y], doc: "direction of the sweep lines; auto = along the arena's longer side (fewer turns)"}
sweep_overlap_m: {default: 0.4, type: float, min: 0.0, max: 2.0, doc: "[m] adjacent footprint bands overlap by this, and the outer bands reach this far past the walls: margin for the UAV's position and tilt"}
wall_clearance_m: {default: 0.5, type: float, min: 0.0, max: 3.0, doc: "[m] sweep lines at least this far from the arena's edge (the costmap's inscribed radius plus margin)"}
push_step_m: {default: 1.0, type: float, min: 0.05, max: 5.0, doc: "[m] a waypoint in a no-fly zone is moved this far at a time until valid (TR 6.7.2: one metre)"}
