"""The nodes' stream publisher (sar_common.ros_publish.StreamPublisher): messages published from two
threads at once reach a subscriber whole and, per thread, in order; a subscriber that stops
reading (SIGSTOP) never blocks the publishing threads, and continued it receives whole messages
again."""
import os
import signal
import time

from tests.support.json_state import read
from tests.support.procs import wait_for

PUBLISHER = r'''
import sys, threading, time
import rospy
from std_msgs.msg import String
from sar_common.ros_publish import StreamPublisher
from tests.support.json_state import write_every
rospy.init_node("stream_publisher")
pub = StreamPublisher("/stream", String)
out, sent = sys.argv[1], {"a": 0, "b": 0}
pad = "x" * 2000   # 2 kB a message: a stopped reader's socket fills within a second
def run(name):
    while not rospy.is_shutdown():
        pub.publish(String(f"{name} {sent[name]} {pad}"))
        sent[name] += 1
        time.sleep(0.0002 if sent[name] % 8 == 0 else 0)
for name in sent:
    threading.Thread(target=run, args=(name,), daemon=True).start()
write_every(out, lambda: dict(sent, connections=pub.get_num_connections(), dropped=pub.dropped),
            lambda: not rospy.is_shutdown())
'''

SUBSCRIBER = r'''
import sys
import rospy
from std_msgs.msg import String
from tests.support.json_state import write_every
out = sys.argv[1]
state = {"got": 0, "bad": 0, "back": 0, "last": {"a": -1, "b": -1}}
def on(m):
    parts = m.data.split(" ")
    if len(parts) != 3 or parts[0] not in ("a", "b") or parts[2] != "x" * 2000:
        state["bad"] += 1
        return
    n = int(parts[1])
    state["back"] += n <= state["last"][parts[0]]
    state["last"][parts[0]] = n
    state["got"] += 1
rospy.init_node(sys.argv[2])
rospy.Subscriber("/stream", String, on, queue_size=10000)
write_every(out, lambda: state, lambda: not rospy.is_shutdown())
'''


def test_two_threads_one_stopped_subscriber(ros_master, tmp_path):
    (tmp_path / "pub.py").write_text(PUBLISHER)
    (tmp_path / "sub.py").write_text(SUBSCRIBER)
    pub_state, good_state, slow_state = tmp_path / "pub.json", tmp_path / "good.json", tmp_path / "slow.json"
    good = ros_master.start_python("good", tmp_path / "sub.py", str(good_state), "good")
    slow = ros_master.start_python("slow", tmp_path / "sub.py", str(slow_state), "slow")
    pub = ros_master.start_python("pub", tmp_path / "pub.py", str(pub_state))
    wait_for(lambda: (s := read(pub_state)) is not None and s["connections"] == 2 or pub.poll() is not None,
             30.0, "both subscribers connected")
    assert pub.poll() is None, ros_master.procs.log("pub")
    wait_for(lambda: (s := read(slow_state)) is not None and s["got"] > 100, 30.0,
             "the slow subscriber receiving")

    os.kill(slow.pid, signal.SIGSTOP)
    try:
        time.sleep(1.0)   # its socket buffers fill
        before = read(pub_state)
        time.sleep(2.0)
        after = read(pub_state)
    finally:
        os.kill(slow.pid, signal.SIGCONT)
    # both threads kept publishing while a reader was stopped, and its messages were dropped
    assert after["a"] - before["a"] > 200 and after["b"] - before["b"] > 200, (before, after)
    assert after["dropped"] > 0
    stopped_got = read(slow_state)["got"]
    wait_for(lambda: read(slow_state)["got"] > stopped_got + 100, 30.0, "messages after SIGCONT")
    for path in (good_state, slow_state):
        s = read(path)
        assert s["bad"] == 0 and s["back"] == 0, (path.name, s)
        assert s["last"]["a"] > 0 and s["last"]["b"] > 0
    assert read(good_state)["got"] > read(slow_state)["got"]
    for p in (pub, good, slow):
        assert p.poll() is None
