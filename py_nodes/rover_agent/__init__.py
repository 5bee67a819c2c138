"""The Rover agent (TR §4.1.1): its state machine and the person follower (TR §5.5.2, §8.2.1).
No rospy; py_nodes/rover_agent_node.py is the ROS adapter (docs/exploration.md)."""
