"""Sim time at the resolution a node needs.

Under /use_sim_time rospy and roscpp subscribe every node to /clock, which the simulator publishes
at 100 Hz of sim time and before every sensor message (~110 a sim s). A rospy node pays for each
one whether it needs the resolution or not: the receive thread wakes, deserialises, sets the time
and wakes every thread sleeping in a rospy.Timer (~130 us of CPU each on the 2-core machine, 1.5 %
of a core at real time, 3 % at twice real time; docs/mission.md). The simulator also publishes
COARSE_CLOCK, the same clock at `coarse_clock_rate_hz` (sim/config/sim.yaml, 20 Hz): a node whose
timers run at a few Hz and which stamps nothing finer than that gets `/clock:=COARSE_CLOCK` in the
simulated profiles (launch_py/profiles/mission.py); its ROS time then lags the simulator's by up to
one coarse period (50 ms). Without sim time (the real robots) nothing changes.
"""
from __future__ import annotations

COARSE_CLOCK = "/clock_coarse"
CLOCK_REMAP = {"/clock": COARSE_CLOCK}


def drop_clock_subscription() -> None:
    """For a process that needs no ROS time at all (the launcher, the simulator, which is the
    clock): drops the /clock subscription rospy.init_node made under /use_sim_time. Its ROS time
    then stays where it was (0 before the first /clock)."""
    from rospy.impl import simtime
    sub = getattr(simtime, "_clock_sub", None)   # set by rospy.init_node only with /use_sim_time
    if sub is not None:
        sub.unregister()
        simtime._clock_sub = None
