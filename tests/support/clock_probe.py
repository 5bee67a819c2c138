"""Test support: a node started as every node of the project is (sar_common.simclock.init_node),
printing its ROS time, how often a 10 Hz rospy.Timer fired and whether its /clock comes through
sar_common.simclock.clock_stream's connection (rospy's subscriber dropped), as one JSON line every 50 ms of
wall time."""
from __future__ import annotations

import json
import threading
import time

import rospy

from sar_common.simclock import init_node


def main() -> None:
    init_node("clock_probe")
    fired = [0]

    def tick(_event) -> None:
        fired[0] += 1
    rospy.Timer(rospy.Duration(0.1), tick, reset=True)   # reset: on across a clock gone back
    while not rospy.is_shutdown():
        stream = any(t.name.endswith(" (stream)") and "clock" in t.name for t in threading.enumerate())
        line = {"t": rospy.get_rostime().to_sec(), "fired": fired[0], "stream": stream}
        print(json.dumps(line), flush=True)
        time.sleep(0.05)


if __name__ == "__main__":
    main()
