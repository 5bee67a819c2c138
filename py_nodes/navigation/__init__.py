"""The Rover's navigation logic (no rospy): path following by regulated pure pursuit, stuck and
oscillation detection with recoveries, the navigator's goal state machine, the motor controller
(two PIDs with feed-forward, dead-zone compensation and track mixing) and the mode mux
(docs/navigation.md)."""
