"""The Rover's exploration (TR §5.4, §8.2): frontiers on the global costmap (Yamauchi 1997), their
choice and blacklist, the explored fraction, and the camera sweep of the explored space. No rospy;
py_nodes/explorer_node.py is the ROS adapter (docs/exploration.md)."""
