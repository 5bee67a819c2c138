"""The mission's recorder (cpp_nodes/tools/recorder) against a master of its own under sim time: it
records exactly the topics its expression matches, also one advertised after it started and a
latched one published before it, stamps them with sim time from the first /clock on, keeps the
latched connection header, and on SIGINT closes the bag under its final name; bad arguments exit 2."""
import signal
import subprocess
import textwrap
import time

import pytest
import rosbag

from tests.support.procs import DEVEL_LIB, RosMaster, wait_for

PUBLISHER = textwrap.dedent("""
    import sys, time
    import rospy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    rospy.init_node("recorder_test_publisher")
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    latched = rospy.Publisher("/latched", String, queue_size=1, latch=True)
    latched.publish(String("latched before the recorder"))
    a = rospy.Publisher("/a", String, queue_size=10)
    ignored = rospy.Publisher("/b/ignored", String, queue_size=10)
    late = None
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < float(sys.argv[1]):
        sim = 1.0 + 0.01 * k
        clock.publish(Clock(rospy.Time.from_sec(sim)))
        a.publish(String(f"a {k}"))
        ignored.publish(String(f"b {k}"))
        if late is None and time.monotonic() - t0 > float(sys.argv[2]):
            late = rospy.Publisher("/late", String, queue_size=10)
        if late is not None:
            late.publish(String(f"late {k}"))
        k += 1
        time.sleep(0.01)
""")


def test_records_the_matching_topics_with_sim_time_and_closes_on_sigint(tmp_path):
    script = tmp_path / "publisher.py"
    script.write_text(PUBLISHER)
    bag_path = tmp_path / "out.bag"
    with RosMaster(tmp_path / "ros") as master:
        master.master().setParam("/use_sim_time", True)
        master.start_python("publisher", script, "12", "4")
        wait_for(lambda: master.topic_advertised("/a"), 20, "/a advertised")
        rec = master.start_cpp("recorder", "recorder", "--lz4", "-O", bag_path, "-e",
                               "^/a$|^/latched$|^/late$", "__name:=test_recorder")
        active = tmp_path / "out.bag.active"
        wait_for(active.exists, 20, "the recorder's BAG.active")
        def subscribed(topic):
            _, subs, _ = master.master().getSystemState()
            return any(t == topic and "/test_recorder" in nodes for t, nodes in subs)
        wait_for(lambda: subscribed("/late"), 30, "the recorder subscribed to /late")
        time.sleep(1.0)
        rec.send_signal(signal.SIGINT)
        assert rec.wait(timeout=15) == 0, master.procs.log("recorder")
        assert bag_path.exists() and not active.exists()
    with rosbag.Bag(str(bag_path)) as bag:
        msgs = list(bag.read_messages(return_connection_header=True))
        info = bag.get_type_and_topic_info()
        compression = bag.get_compression_info().compression
    assert set(info.topics) == {"/a", "/latched", "/late"}
    assert compression == "lz4"
    a = [m for m in msgs if m.topic == "/a"]
    assert len(a) > 100
    # the bag's times are sim time (1.0 + 0.01 k), not wall time, and in order
    times = [m.timestamp.to_sec() for m in msgs]
    assert all(1.0 <= t < 100.0 for t in times), (min(times), max(times))
    assert times == sorted(times)
    # the messages are intact and in their order
    ks = [int(m.message.data.split()[1]) for m in a]
    assert ks == sorted(ks) and len(set(ks)) == len(ks)
    latched = [m for m in msgs if m.topic == "/latched"]
    assert [m.message.data for m in latched] == ["latched before the recorder"]
    assert latched[0].connection_header["latching"] == b"1"
    assert any(m.topic == "/late" for m in msgs)


@pytest.mark.parametrize("args, why", [
    ([], "-O BAG and -e REGEX are required"),
    (["-O", "x.bag", "-e", "("], "bad regular expression"),
    (["-O", "x.bag", "-e", "^/a$", "--gzip"], "unknown argument --gzip"),
])
def test_bad_arguments_exit_2_saying_why(tmp_path, args, why):
    proc = subprocess.run([str(DEVEL_LIB / "recorder"), *args], cwd=tmp_path, capture_output=True, text=True,
                          timeout=30)
    assert proc.returncode == 2
    assert why in proc.stderr
