"""Test support: a node with a sar_common.ros_subscribe.StreamSubscriber on /chatter
(std_msgs/String) and a StreamTransformListener, printing what it received as JSON lines: each
message's text, and every 0.1 s of wall time whether map -> NAME resolves for the frames named on
the command line."""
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
    StreamSubscriber("/chatter", String, lambda m: say({"data": m.data}), queue_size=10)
    buffer = tf2_ros.Buffer()
    listener = StreamTransformListener(buffer)  # noqa: F841 (kept alive by the name)
    frames = [a for a in sys.argv[1:] if not a.startswith("__")]
    while not rospy.is_shutdown():
        say({"tf": {f: buffer.can_transform("map", f, rospy.Time(0)) for f in frames}})
        time.sleep(0.1)


if __name__ == "__main__":
    main()
