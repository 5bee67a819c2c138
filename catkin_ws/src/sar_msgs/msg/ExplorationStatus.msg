# Progress of the Rover's explorer (TR 5.4), published on /rover1/explorer/status.
string IDLE=idle
# turning in place to see round itself
string SCANNING=scanning
# driving to frontiers (Yamauchi 1997)
string FRONTIERS=frontiers
# second pattern: sweeping explored free space with the camera (TR 8.2)
string SWEEP=sweep
string COMPLETE=complete
std_msgs/Header header
string phase
float64 explored_fraction     # known free cells / reachable free cells estimated so far
uint32 frontiers_left
uint32 frontiers_blacklisted
bool exploration_complete
float64 swept_fraction        # fraction of explored free space seen by the camera in the sweep
