# What the Rover's navigator is doing (path following, TR 5.3), published on /rover1/navigation/status.
string IDLE=idle
string PLANNING=planning
string FOLLOWING=following
string RECOVERING=recovering
string SUCCEEDED=succeeded
string FAILED=failed
std_msgs/Header header
string state
geometry_msgs/PoseStamped goal
float64 distance_to_goal_m
float64 cross_track_error_m
uint32 replans
string[] recovery_names       # e.g. back_up, rotate, clear_local_costmap, replan
uint32[] recovery_counts
string detail
