# A radio-control transmitter's sticks and switches as the Rover's receiver reads them (TR 5.6).
string MANUAL=manual
string AUTONOMOUS=autonomous
std_msgs/Header header
float32 throttle      # [-1, 1] forward stick
float32 steering      # [-1, 1] turn stick, positive turns left (counter-clockwise)
string mode_switch    # MANUAL or AUTONOMOUS
bool failsafe         # the receiver lost the transmitter
