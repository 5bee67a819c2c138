# Parameters of py_nodes/explorer_node.py: frontier exploration and the camera sweep (TR 5.4, 8.2; docs/exploration.md).
costmap_topic: {default: "/rover1/global_costmap/costmap", type: str, doc: "nav_msgs/OccupancyGrid the frontiers, reachability and goal cells are taken from: the global costmap (10 cm, -1 unknown, 99 inscribed, 100 lethal) is the map resampled with the inflation the planner plans on, so a goal chosen on it is one the planner accepts"}
move_base_action: {default: "/rover1/move_base", type: str, doc: "move_base_msgs/MoveBaseAction server the goals go to (the navigator)"}
status_topic: {default: "/rover1/explorer/status", type: str, doc: "sar_msgs/ExplorationStatus output"}
complete_topic: {default: "/rover1/explorer/complete", type: str, doc: "std_msgs/Bool, latched: true once no reachable frontier is left"}
goals_topic: {default: "/rover1/explorer/goal", type: str, doc: "geometry_msgs/PoseStamped of every goal sent (for rviz and for tests that check the goals); empty = off"}
map_frame: {default: "map", type: str, doc: "frame of the goals and of the costmap"}
base_frame: {default: "rover1/base_link", type: str, doc: "the Rover's body frame (TF map -> base_frame gives its pose)"}
camera_frame: {default: "rover1/camera", type: str, doc: "the forward camera's frame in TF; its pose marks the camera coverage; while TF lacks it, base_frame + camera_offset_m is used"}
camera_frame_is_optical: {default: true, type: bool, doc: "camera_frame is an optical frame (z forward), as the simulator's: its heading is that of its z axis"}
autostart: {default: false, type: bool, doc: "start exploring as soon as the node runs; false = wait for ~start (the Rover agent calls it for map_area)"}
rate_hz: {default: 2.0, type: float, min: 0.2, max: 50.0, doc: "[Hz] state machine steps and status messages (sim time); frontiers are recomputed on each costmap (1 Hz)"}
camera_rate_hz: {default: 2.0, type: float, min: 0.1, max: 30.0, doc: "[Hz] camera coverage updates: at 0.39 m/s and 1.3 rad/s the view moves 0.2 m / 37 deg in 0.5 s, less than the 62 deg field of view"}
min_frontier_size_m: {default: 0.3, type: float, min: 0.0, doc: "[m] smallest frontier (cells x resolution) kept: Yamauchi 1997 kept frontiers at least the robot's size; 0.3 m is the Rover's hull width (sim/rover.py)"}
goal_max_cost: {default: 0, type: int, min: 0, max: 98, doc: "highest costmap value (0..98 of the published table) of a goal cell: 0 = outside the inflation (>= inflation_radius_m 0.55 m from every obstacle), so no goal is ever sent into inflation (TR 8.2.1: goals in the inflation layer got the Rover stuck)"}
goal_search_radius_m: {default: 1.0, type: float, min: 0.0, doc: "[m] a frontier's goal is the goal cell nearest to the frontier within this: the inflation radius 0.55 m plus room for the frontier's own width"}
min_goal_distance_m: {default: 0.3, type: float, min: 0.0, doc: "[m] frontier goals closer to the Rover than this are not sent (reaching them shows nothing new; the navigator's goal tolerance is 0.1 m)"}
distance_weight: {default: 1.0, type: float, min: 0.0, doc: "cost per metre of path to the frontier's goal (Yamauchi's nearest-frontier rule)"}
size_weight: {default: 0.5, type: float, min: 0.0, doc: "cost credit per metre of frontier size: a large frontier is worth a detour of half its size"}
heading_weight: {default: 0.3, type: float, min: 0.0, doc: "cost per radian of heading change to face the frontier: turning in place (1.3 rad/s) costs time like 0.3 m of driving per radian at ~0.39 m/s"}
blacklist_radius_m: {default: 0.5, type: float, min: 0.05, doc: "[m] a blacklisted frontier covers this radius round its point; its expiry looks at the known cells in this window"}
blacklist_change_cells: {default: 10, type: int, min: 1, doc: "a blacklist entry expires when the known cells in its window changed by this many (10 cells = 0.1 m^2 at 10 cm: a new view of the place)"}
blacklist_max_age_s: {default: 0.0, type: float, min: 0.0, doc: "[s] a blacklist entry expires after this long anyway; 0 = only by a map change"}
progress_timeout_s: {default: 20.0, type: float, min: 1.0, doc: "[s] a goal whose path distance has not shrunk by progress_min_m for this long is cancelled and its frontier blacklisted (the navigator's own recoveries take up to ~10 s)"}
progress_min_m: {default: 0.2, type: float, min: 0.0, doc: "[m] shrink of the path distance that counts as progress"}
goal_timeout_s: {default: 120.0, type: float, min: 1.0, doc: "[s] longest a frontier or sweep goal may take (a 10 x 8 m arena is crossed in ~40 s at 0.39 m/s)"}
scan_step_rad: {default: 2.0944, type: float, min: 0.2, max: 3.1, doc: "[rad] each turn-in-place goal of the first scan turns by this (120 deg: less than pi, so the direction is unambiguous)"}
scan_turns: {default: 1.0, type: float, min: 0.0, max: 3.0, doc: "full turns of the scan at the first start (TR 8.2: no fixed first goal; the LIDAR sees all round, the turn lets the camera see too); 0 = no scan"}
scan_goal_timeout_s: {default: 15.0, type: float, min: 1.0, doc: "[s] longest one scan turn may take (120 deg at ~1 rad/s is ~2 s)"}
complete_confirm_s: {default: 3.0, type: float, min: 0.0, doc: "[s] exploration is complete when no reachable, non-blacklisted frontier has been left for this long and a fresh costmap confirms it (the costmap comes at 1 Hz)"}
camera_hfov_rad: {default: 1.0856, type: float, min: 0.05, max: 3.1, doc: "[rad] horizontal field of view of the forward camera: 62.2 deg (RPi camera v2, sim.yaml camera_hfov_deg)"}
camera_range_m: {default: 3.5, type: float, min: 0.5, doc: "[m] useful range of the camera for finding a person: the tracker's errors stay under 0.3 m to ~4 m (docs/vision.md), a person is ~10 px high there"}
camera_min_range_m: {default: 0.3, type: float, min: 0.0, doc: "[m] nearer than this a person's bottom is below the image (camera 0.11 m up, tilted 10 deg down, vertical FOV 48.8 deg)"}
camera_offset_m: {default: 0.19, type: float, min: 0.0, doc: "[m] camera ahead of base_link (sim/rover.py), for candidate sweep poses and when TF has no camera frame"}
coverage_resolution_m: {default: 0.2, type: float, min: 0.05, doc: "[m] cell of the camera coverage lattice (a person is 0.2-0.3 m across)"}
sweep_spacing_m: {default: 0.5, type: float, min: 0.1, doc: "[m] spacing of the candidate sweep positions"}
sweep_headings: {default: 8, type: int, min: 1, max: 64, doc: "candidate headings per sweep position (8: 45 deg apart, less than the 62 deg field of view)"}
sweep_distance_decay_per_m: {default: 0.3, type: float, min: 0.0, doc: "[1/m] lambda of the utility gain * exp(-lambda * path length) (Gonzalez-Banos & Latombe 2002): a view 2.3 m further must see twice as much"}
sweep_min_gain_cells: {default: 3, type: int, min: 1, doc: "a sweep pose must see at least this many unseen coverage cells; when none does, the sweep starts a new round"}
sweep_restart_fraction: {default: 0.95, type: float, min: 0.1, max: 1.0, doc: "when this fraction of the reachable free space has been seen, the coverage is cleared and the sweep starts a new round (the persons move)"}
blacklist_retry_rounds: {default: 1, type: int, min: 0, max: 10, doc: "when only blacklisted frontiers are left, the blacklist is cleared and they are tried again this many times before exploration counts as complete (a frontier failed while the navigator recovered, or a person stood in the way)"}
