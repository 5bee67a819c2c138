# Parameters of py_nodes/rover_agent_node.py: the Rover's states of TR 4.1.1 and the person follower (TR 5.5.2; docs/exploration.md).
name: {default: "", type: str, doc: "agent name in AgentState and AgentCommand; empty = the node's namespace (rover1)"}
command_topic: {default: "/rover1/command", type: str, doc: "sar_msgs/AgentCommand input; commands for another agent are ignored"}
state_topic: {default: "/rover1/agent_state", type: str, doc: "sar_msgs/AgentState output"}
dp_topic: {default: "/rover1/dp_state", type: str, doc: "sar_msgs/DistressedPersonArray of the Rover's own camera (dp_tracker)"}
other_dp_topics: {default: ["/uav1/dp_state"], type: list, doc: "other agents' DistressedPersonArray: drive_to_dp follows their newest estimate of the colour, and track falls back on them while the own one is lost"}
mode_topic: {default: "/rover1/mode", type: str, doc: "std_msgs/String manual|autonomous of the mode mux, reported in AgentState.mode"}
costmap_topic: {default: "/rover1/global_costmap/costmap", type: str, doc: "nav_msgs/OccupancyGrid on which follow goals are moved to free, non-inflated, reachable cells"}
move_base_action: {default: "/rover1/move_base", type: str, doc: "move_base_msgs/MoveBaseAction server of the navigator"}
explorer_start_service: {default: "/rover1/explorer/start", type: str, doc: "std_srvs/Trigger that starts the explorer (map_area)"}
explorer_stop_service: {default: "/rover1/explorer/stop", type: str, doc: "std_srvs/Trigger that stops it (every other command)"}
explorer_complete_topic: {default: "/rover1/explorer/complete", type: str, doc: "std_msgs/Bool (latched) of the explorer: true = exploration complete"}
follow_goal_topic: {default: "/rover1/follower/goal", type: str, doc: "geometry_msgs/PoseStamped of every goal the agent sends (rviz, tests); empty = off"}
map_frame: {default: "map", type: str, doc: "frame of the pose, the goals and the estimates"}
base_frame: {default: "rover1/base_link", type: str, doc: "the Rover's body frame (TF map -> base_frame)"}
state_rate_hz: {default: 2.0, type: float, min: 0.1, max: 50.0, doc: "[Hz] AgentState publication (and on each event)"}
step_rate_hz: {default: 5.0, type: float, min: 0.5, max: 50.0, doc: "[Hz] state machine steps (goals are throttled further)"}
wanted_distance_m: {default: 1.0, type: float, min: 0.3, max: 4.0, doc: "[m] d_w of TR eq. 18, the distance kept from a tracked person: close enough for a 0.15 m person to be ~35 px high at 320x240 (depth error ~3 %, docs/vision.md), far enough that the whole person stays in the image (bottom at -6 deg of the -34 deg lower edge)"}
lead_s: {default: 2.0, type: float, min: 0.0, max: 5.0, doc: "[s] a visible person's estimate is predicted this far ahead with its EKF velocity before eq. 17-20: the navigator slows down over its last 0.6 m (approach_dist_m), so a goal only d_w from where the person is lags it; 2 s at 0.25 m/s puts the goal 0.5 m ahead, about where the Rover at ~0.3 m/s keeps pace, plus the goal period (0.5-0.6 s)"}
reverse_margin_m: {default: 0.15, type: float, min: 0.0, doc: "[m] a person (predicted lead_s ahead) nearer than d_w - this gives a reverse goal (TR 5.5.2: the Rover backs off to keep the person in the image); half the +-0.3 m the distance is to be kept within"}
reverse_lead_s: {default: 0.4, type: float, min: 0.0, max: 5.0, doc: "[s] backing off from a seen person (lead_s's prediction too close), the person predicted this far ahead decides whether to go on: nearer than d_w, reverse; else stop. Reversing straight back at full speed (0.35 m/s) the Rover outruns a person walking at it (0.25 m/s): judged lead_s ahead it backed off until 1.4 m away, 0.8 s ahead it kept 1.0-1.3 m (the goal period and the stop's latency add ~0.5 s)"}
max_reverse_m: {default: 0.9, type: float, min: 0.05, max: 2.0, doc: "[m] longest reverse goal: the navigator reverses for goals behind within 1 m (its reverse_max_distance_m) and slows over the last 0.2 m of one (its reverse_approach_dist_m), so a person walking at the Rover needs the longest one it takes"}
goal_search_radius_m: {default: 1.0, type: float, min: 0.0, doc: "[m] how far a follow goal may be moved to reach a free, non-inflated, reachable cell; none within it = no goal this time"}
resend_distance_m: {default: 0.15, type: float, min: 0.0, doc: "[m] a new follow goal is sent when it moved this much (a person at 0.25 m/s moves this in 0.6 s)"}
resend_period_s: {default: 2.0, type: float, min: 0.1, doc: "[s] ... or this long after the last one"}
min_period_s: {default: 0.5, type: float, min: 0.0, doc: "[s] follow goals at most every this long (2 Hz: each new goal makes the navigator replan)"}
hold_tolerance_m: {default: 0.15, type: float, min: 0.0, doc: "[m] within d_w +- this, the person ahead (inside a third of the field of view), no goal is sent"}
goal_max_cost: {default: 0, type: int, min: 0, max: 98, doc: "highest costmap value of a goal cell: 0 = outside the inflation (TR 8.2.1)"}
lost_timeout_s: {default: 12.0, type: float, min: 0.1, doc: "[s] track: with no live estimate (own or another agent's) for this long the person is lost (TR 5.5.2: the EKF keeps predicting 12 s)"}
estimate_stale_s: {default: 2.0, type: float, min: 0.1, doc: "[s] an estimate older than this is not used (the trackers publish at the camera's 15 Hz)"}
drive_timeout_s: {default: 300.0, type: float, min: 1.0, doc: "[s] drive_to_dp fails if the own camera has not seen the person within this"}
look_around_step_rad: {default: 2.0944, type: float, min: 0.2, max: 3.1, doc: "[rad] drive_to_dp at the target without seeing the person: turn-in-place goals of this"}
look_around_goals: {default: 3, type: int, min: 0, max: 20, doc: "how many such turns before waiting for a newer target (3 x 120 deg = a full turn)"}
camera_hfov_rad: {default: 1.0856, type: float, min: 0.05, max: 3.1, doc: "[rad] the forward camera's horizontal field of view (62.2 deg): holding requires the person inside its middle third"}
unseen_in_view_s: {default: 1.0, type: float, min: 0.1, doc: "[s] track: the own estimate in clear view of the camera (inside its field of view, unseen_in_view_min_m to unseen_in_view_max_m away, nothing on the costmap between) and no person seen there for this long contradicts it: the person left the view elsewhere, and the Rover turns to look past where it was last seen instead of chasing the prediction (TR 8.1.1)"}
unseen_in_view_min_m: {default: 0.4, type: float, min: 0.0, doc: "[m] nearer than this an unseen estimate is not contradicted (a person that close may be under or beside the image)"}
unseen_in_view_max_m: {default: 3.0, type: float, min: 0.1, doc: "[m] farther than this an unseen estimate is not contradicted (the detector's reliable range, docs/vision.md)"}
closing_window_s: {default: 0.5, type: float, min: 0.1, max: 5.0, doc: "[s] track: the own visible estimate's displacement over this long gives the person's velocity towards the Rover; when it comes at the Rover faster than the tracker's velocity says (a person turning back: the tracker's filter turns its velocity ~1.5 s late), the goal is predicted with it, so the Rover backs off at once"}
closing_min_mps: {default: 0.1, type: float, min: 0.0, max: 2.0, doc: "[m/s] ... only when that displacement comes at the Rover at least this fast (the estimate's jitter stays below it)"}
