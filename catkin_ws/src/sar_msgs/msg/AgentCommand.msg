# What the Base Station's state machine tells one agent to do (TR §4.1.1).
# The command names are the agent states of AgentState.
std_msgs/Header header
string agent                # "rover1", "uav1"
string command              # an AgentState constant, e.g. "search" or "track"
string target_color         # the person the command concerns, empty if none; of a land command:
                            # "rover1" = on the Rover's deck, "home" = where the UAV took off
geometry_msgs/Point target  # [m] in "map": goal of drive_to_dp / landing site, when relevant
