"""The Base Station's mission (TR §4.1): state machine, agent-report decoding, report maths. No rospy."""
