"""The UAV's logic (no rospy): offboard control over MAVLink, mocap health, no-fly map."""
