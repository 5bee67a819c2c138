# planner parameters (private, ~name), in the format of sar_common/params.py.
# The node reads this file at start-up (sar_common/param_schema.h in cpp_nodes/common/); no other copy.
# Service ~make_plan (sar_msgs/PlanPath) on the latest costmap; publishes ~plan (nav_msgs/Path).
# Costmap values as costmap_2d's publisher: 0 free, 1..98 inflation, 99 inscribed, 100 lethal, -1 unknown.
costmap_topic: {default: "global_costmap/costmap", type: "str", doc: "nav_msgs/OccupancyGrid planned on (relative names in the node's namespace); the plans are in its frame"}
map_frame: {default: "map", type: "str", doc: "frame of the costmap when its header has none"}
base_frame: {default: "", type: "str", doc: "robot frame whose TF pose is the start of a request whose start has an empty frame_id; empty = <namespace>/base_link"}
planner: {default: "ompl", type: "str", choices: ["ompl", "astar"], doc: "default algorithm of a request that names none: ompl (SE(2) sampling, TR 5.3.1) or astar (8-connected grid A*, the UAV's, TR 6.7)"}
ompl_planner: {default: "grid_seed", type: "str", choices: ["rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prmstar", "grid_seed"], doc: "OMPL planner; grid_seed = the checked grid A* path (clearance-weighted) simplified and smoothed by OMPL's PathSimplifier under the objective, RRTConnect if it fails: in ./sar bench planning it alone planned every pair with every path shorter than the 8-connected optimum (docs/planning.md)"}
ompl_attempts: {default: 1, type: "int", min: 1, max: 50, doc: "independent OMPL solutions per request (each simplified; the lowest objective kept), as long as the time budget lasts: a second try often finds the shorter way round an obstacle (docs/planning.md)"}
time_budget_s: {default: 0.05, type: "float", min: 0.001, max: 30.0, doc: "[s] default time for one request (planning and simplification; a request may set its own): the bench's p95 plan time is well below it"}
goal_tolerance_m: {default: 0.5, type: "float", min: 0.0, max: 10.0, doc: "[m] a goal in an obstacle, inflation or (without allow_unknown) unknown space moves to the nearest free cell reachable from the start within this, else it is refused (a request may set its own)"}
start_tolerance_m: {default: 0.3, type: "float", min: 0.0, max: 5.0, doc: "[m] a start in inflation (the robot pushed near a wall) leaves towards the nearest free cell within this, as the path's first segment; farther: refused as start in obstacle"}
allow_unknown: {default: false, type: "bool", doc: "unknown cells (-1) count as free (exploring a partly mapped area)"}
inscribed_radius_m: {default: 0.15, type: "float", min: 0.0, max: 5.0, doc: "[m] every point of a path keeps this distance from the lethal cells' centres: the costmap's inscribed radius (half the Rover's 0.30 m hull width, cpp_nodes/mapping/config/costmap.yaml); 0 = only the cells' values count"}
clearance_weight: {default: 0.5, type: "float", min: 0.0, max: 100.0, doc: "OMPL objective: path length [m] + this x the integral of the cell value / 98 along the path [m]; trades length against clearance (0 = shortest)"}
astar_cost_weight: {default: 1.0, type: "float", min: 0.0, max: 100.0, doc: "A*: a step costs its length x (1 + this x the value / 98 of the cell entered); 0 = shortest 8-connected path"}
smooth: {default: true, type: "bool", doc: "B-spline smoothing of the simplified OMPL path (OMPL PathSimplifier::smoothBSpline), kept only if the whole smoothed path is valid"}
heading_weight: {default: 0.05, type: "float", min: 0.0, max: 10.0, doc: "[m/rad] weight of the heading in OMPL's SE(2) distance; small, as the Rover turns in place and the heading does not affect validity"}
pose_spacing_m: {default: 0.1, type: "float", min: 0.0, max: 10.0, doc: "[m] the path's poses at most this far apart (one global costmap cell, for the follower and blockage checks); 0 = corners only"}
tf_timeout_s: {default: 0.2, type: "float", min: 0.0, max: 5.0, doc: "[s] wait for the transforms of a request's start and goal"}
seed: {default: 0, type: "int", min: 0, max: 2147483647, doc: "seed of OMPL's random numbers (reproducible plans); 0 = random"}
