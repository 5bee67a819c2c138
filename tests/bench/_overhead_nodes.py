"""The processes of `./sar bench node_overhead` (tests/bench/node_overhead.py), not a benchmark.

    python tests/bench/_overhead_nodes.py clock HZ        /clock (and /tf) at HZ of wall time, and
                                                          /clock_coarse at a fifth of it (the simulator's
                                                          20 Hz beside 100 Hz)
    python tests/bench/_overhead_nodes.py idle            a rospy node that does nothing
    python tests/bench/_overhead_nodes.py idle /clock:=/clock_coarse   ... on the coarse clock
    python tests/bench/_overhead_nodes.py tf              ... with a tf2 listener
    python tests/bench/_overhead_nodes.py timers          ... with three rospy.Timers (10, 20, 20 Hz)
    python tests/bench/_overhead_nodes.py timers lean     ... the same with sar_common.simclock.lean_sim_time
"""
from __future__ import annotations

import sys
import time

import rospy

from sar_common.simclock import COARSE_CLOCK, lean_sim_time


def publish(hz: float) -> None:
    from geometry_msgs.msg import TransformStamped
    from rosgraph_msgs.msg import Clock
    from tf2_msgs.msg import TFMessage

    rospy.init_node("overhead_clock")
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    coarse = rospy.Publisher(COARSE_CLOCK, Clock, queue_size=10)
    tf = rospy.Publisher("/tf", TFMessage, queue_size=10)
    period, t, nxt, n = 1.0 / hz, 0.0, time.monotonic(), 0
    while not rospy.is_shutdown():
        t += 0.01   # sim time advances 10 ms per /clock, as the simulator's at 100 Hz
        stamp = rospy.Time.from_sec(t)
        clock.publish(Clock(stamp))
        if n % 5 == 0:
            coarse.publish(Clock(stamp))
        n += 1
        ts = TransformStamped()
        ts.header.stamp, ts.header.frame_id, ts.child_frame_id = stamp, "odom", "base_link"
        ts.transform.rotation.w = 1.0
        tf.publish(TFMessage([ts]))
        nxt += period
        time.sleep(max(0.0, nxt - time.monotonic()))


def main() -> int:
    kind = sys.argv[1]
    if kind == "clock":
        publish(float(sys.argv[2]))
        return 0
    rospy.init_node(f"overhead_{kind}")
    if "lean" in sys.argv[2:]:
        lean_sim_time()
    if kind == "timers":
        timers = [rospy.Timer(rospy.Duration(1.0 / hz), lambda _: None) for hz in (10.0, 20.0, 20.0)]  # noqa: F841
    if kind == "tf":
        import tf2_ros
        buffer = tf2_ros.Buffer()
        listener = tf2_ros.TransformListener(buffer)  # noqa: F841 (kept alive by the name)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
