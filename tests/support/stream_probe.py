"""Test support: a node with a sar_common.ros_subscribe.StreamSubscriber on /chatter
(std_msgs/String) and a StreamTransformListener, printing what it received as JSON lines: each
message's text (with the wall time it came), and every 0.1 s of wall time whether map -> NAME
resolves for the frames named on the command line and how old the newest is. `--poll S`: both
read on demand, the threads' own reads every S s (sar_common.ros_subscribe)."""
from __future__ import annotations

import json
import sys
import threading
import time

import rospy
import tf2_ros
from std_msgs.msg import String

from sar_common.ros_subscribe import StreamSubscriber, StreamTransformListener


def main() -> None:
    rospy.init_node("stream_probe")
    lock = threading.Lock()

    def say(line: dict) -> None:
        with lock:
            print(json.dumps(line), flush=True)
    args = [a for a in sys.argv[1:] if not a.startswith("__")]
    poll_s = None
    if "--poll" in args:
        i = args.index("--poll")
        poll_s = float(args[i + 1])
        del args[i:i + 2]
    StreamSubscriber("/chatter", String, lambda m: say({"data": m.data, "wall": time.time()}),
                     queue_size=100, poll_s=poll_s)
    buffer = tf2_ros.Buffer()
    listener = (StreamTransformListener(buffer) if poll_s is None   # noqa: F841 (kept alive by the name)
                else StreamTransformListener(buffer, poll_s=poll_s))
    while not rospy.is_shutdown():
        found = {f: buffer.can_transform("map", f, rospy.Time(0)) for f in args}
        age = {f: (rospy.Time.now() - buffer.lookup_transform("map", f, rospy.Time(0)).header.stamp).to_sec()
               for f, ok in found.items() if ok}
        say({"tf": found, "age": age})
        time.sleep(0.1)


if __name__ == "__main__":
    main()
