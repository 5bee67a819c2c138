"""The UAV's navigation, search, supplies, tracking and agent logic (TR §4.1.1, §6.6–6.10); no rospy.
The node py_nodes/uav_agent_node.py adapts it to ROS (docs/uav.md)."""
