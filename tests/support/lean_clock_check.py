"""Test support: runs sar_common.simclock.lean_sim_time against a /clock driven by hand, in a process
of its own (it patches rospy's module state), and prints what happened as JSON. No ROS master:
rospy's time is set as its /clock subscription sets it."""
from __future__ import annotations

import json
import sys
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock
from rospy import rostime
from rospy.impl import simtime

from sar_common.simclock import lean_sim_time


def main() -> int:
    lean = sys.argv[1] == "lean"
    rostime._rostime_current = rostime.Time(0)   # sim time, before the first /clock
    rostime.set_rostime_initialized(True)
    cond = rostime.get_rostime_cond()
    notified = [0]
    plain = cond.notify_all

    def counting():
        notified[0] += 1
        plain()
    cond.notify_all = counting
    cond.notifyAll = counting
    if lean:
        lean_sim_time()
    fired, slept, errors = [], [], []
    rospy.Timer(rospy.Duration(0.1), lambda e: fired.append(rospy.get_rostime().to_sec()), reset=True)

    def sleeper():
        rospy.sleep(0.25)
        slept.append(rospy.get_rostime().to_sec())
        try:
            rospy.sleep(5.0)
        except rospy.exceptions.ROSTimeMovedBackwardsException:
            errors.append(rospy.get_rostime().to_sec())
    threading.Thread(target=sleeper, daemon=True).start()
    time.sleep(0.05)

    def tick(t: float) -> None:
        simtime._set_rostime_clock_wrapper(Clock(rospy.Time.from_sec(t)))
        time.sleep(0.003)
    for k in range(1, 201):   # 2 s of sim time at 100 Hz
        tick(k * 0.01)
    ticks_forward = notified[0]
    tick(0.1)                 # back in time, before the sleeper's start
    for _ in range(20):
        if errors:
            break
        time.sleep(0.01)
    print(json.dumps({"fired": fired, "slept": slept, "backwards": errors, "notified": ticks_forward}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
