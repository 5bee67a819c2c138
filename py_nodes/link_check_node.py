"""link_check: sends sar_msgs/LinkProbe on `ping` and waits for the echo on `pong` (from the C++
link_probe node, possibly on another host). Prints the round-trip times; exits 0 once `count`
echoes came back, 1 if `timeout_s` passed first."""
import statistics
import sys
import threading

import rospy
from sar_msgs.msg import LinkProbe

from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = __file__.rsplit("/", 1)[0] + "/config/link_check.yaml"


def main() -> int:
    init_node("link_check")
    p = read_node_params(SCHEMA)
    rtts: list[float] = []
    done = threading.Event()

    def on_pong(msg: LinkProbe) -> None:
        if msg.sender != rospy.get_name():
            return
        rtt = (rospy.Time.now() - msg.header.stamp).to_sec()
        rtts.append(rtt)
        print(f"echo {msg.seq} from {msg.echoed_by}: {rtt * 1e3:.2f} ms", flush=True)
        if len(rtts) >= p.count:
            done.set()

    pub = rospy.Publisher("ping", LinkProbe, queue_size=10)
    rospy.Subscriber("pong", LinkProbe, on_pong, queue_size=10)
    deadline = rospy.Time.now() + rospy.Duration(p.timeout_s)
    rate = rospy.Rate(p.rate_hz)
    seq = 0
    while not done.is_set() and not rospy.is_shutdown() and rospy.Time.now() < deadline:
        msg = LinkProbe(seq=seq, sender=rospy.get_name())
        msg.header.stamp = rospy.Time.now()
        pub.publish(msg)
        seq += 1
        rate.sleep()
    if not done.is_set():
        print(f"link_check: {len(rtts)} of {p.count} echoes within {p.timeout_s} s", flush=True)
        return 1
    print(f"link_check: {len(rtts)} echoes, round trip median {statistics.median(rtts) * 1e3:.2f} ms, "
          f"max {max(rtts) * 1e3:.2f} ms", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
