# Parameters of py_nodes/uav_costmap_node.py: the UAV's costmap (docs/uav.md, Costmap).
no_fly_map: {type: str, doc: "map_server YAML of the no-fly zones (TR 6.7.2), provided by the operator; its extent is the arena (sim/world.py write_no_fly_map writes a world's this way)"}
topic: {default: "/uav1/costmap", type: str, doc: "nav_msgs/OccupancyGrid output, latched (costmap_2d's values: 100 lethal, 99 inscribed, 1..98 inflation, 0 free)"}
frame_id: {default: "map", type: str, doc: "frame of the costmap"}
wall_padding_m: {default: 0.5, type: float, min: 0.05, max: 5.0, doc: "[m] band around the arena marked lethal: the walls (0.1 m thick, docs/sim.md) and beyond; wide enough that the inflation reaches in from every side"}
inscribed_radius_m: {default: 0.35, type: float, min: 0.0, max: 2.0, doc: "[m] the UAV keeps this far from zones and walls: half the 0.25 m collision box's diagonal is 0.18 m (docs/flight_controller.md); the offboard node refuses setpoints within its arena_margin_m (0.3 m) of the arena's edge, + 0.05 m"}
inflation_radius_m: {default: 0.8, type: float, min: 0.0, max: 5.0, doc: "[m] costs decay to 0 at this distance from a zone or wall, so paths keep clear where there is room"}
cost_scaling_factor: {default: 6.0, type: float, min: 0.0, max: 100.0, doc: "[1/m] k of costmap_2d's decay 252 exp(-k (d - inscribed)); 6 gives cost ~30 of 100 at 0.45 m from a zone"}
publish_period_s: {default: 0.0, type: float, min: 0.0, max: 3600.0, doc: "[s] republish this often (the map is static); 0 = once, latched"}
