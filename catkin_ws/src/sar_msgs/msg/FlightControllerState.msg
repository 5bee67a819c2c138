# The flight controller's state as the offboard node reads it over MAVLink (TR 6.3).
string LANDED_UNDEFINED=undefined
string ON_GROUND=on_ground
string IN_AIR=in_air
string TAKEOFF=takeoff
string LANDING=landing
std_msgs/Header header
bool connected                # heartbeats arrive
bool armed
string mode                   # PX4 main/sub mode name, e.g. OFFBOARD, POSCTL, AUTO.LAND
string landed_state           # one of the constants above
float32 battery_voltage_v
float32 battery_remaining     # [0, 1]; negative if unknown
bool healthy                  # every required sensor present and healthy (SYS_STATUS)
string mocap_health           # ok, degraded or lost (the offboard node's own check, TR 6.1.2)
float32 mocap_rate_hz
string last_status_text       # latest STATUSTEXT
