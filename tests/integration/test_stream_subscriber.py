"""sar_common.ros_subscribe: StreamSubscriber receives from every publisher of its topic (those
there before it and those that come later, as the master tells), the messages whole and in order,
is listed by the master and leaves it with the node; StreamTransformListener fills a tf2 buffer.
Read on demand, a stream's thread reads what came every `poll_s`, and a lookup of the buffer sees
the newest transform at once."""
import json
import time

from tests.support.procs import REPO, stop_process, wait_for

PROBE = REPO / "tests" / "support" / "stream_probe.py"
SOURCE = REPO / "tests" / "support" / "stream_source.py"


def lines(master, key: str) -> list:
    out = []
    for line in master.procs.log("probe").splitlines():
        if line.startswith("{"):
            d = json.loads(line)
            if key in d:
                out.append(d[key])
    return out


def counts(master, name: str) -> list[int]:
    return [int(d.split()[1]) for d in lines(master, "data") if d.split()[0] == name]


def subscribers(master, topic: str) -> list[str]:
    _pubs, subs, _srvs = master.master().getSystemState()
    return next((nodes for t, nodes in subs if t == topic), [])


def test_stream_subscriber_follows_the_publishers(ros_master):
    a = ros_master.start_python("a", SOURCE, "a")
    wait_for(lambda: ros_master.topic_advertised("/chatter"), 30.0, "/chatter")
    probe = ros_master.start_python("probe", PROBE, "a", "b")
    wait_for(lambda: len(counts(ros_master, "a")) >= 20, 30.0, "20 messages of a")
    assert "/stream_probe" in subscribers(ros_master, "/chatter")
    assert "/stream_probe" in subscribers(ros_master, "/tf")
    # whole and in order: consecutive counts, none repeated (20 Hz, nothing to drop)
    ka = counts(ros_master, "a")
    assert ka == list(range(ka[0], ka[0] + len(ka)))
    wait_for(lambda: any(d["a"] for d in lines(ros_master, "tf")), 10.0, "map -> a in the buffer")

    ros_master.start_python("b", SOURCE, "b")   # a publisher after the subscription: the master's update
    wait_for(lambda: len(counts(ros_master, "b")) >= 20, 30.0, "20 messages of b")
    wait_for(lambda: any(d["b"] for d in lines(ros_master, "tf")), 10.0, "map -> b in the buffer")
    kb = counts(ros_master, "b")
    assert kb == list(range(kb[0], kb[0] + len(kb)))

    stop_process(a)   # a publisher leaving: the other goes on
    n_a, n_b = len(counts(ros_master, "a")), len(counts(ros_master, "b"))
    wait_for(lambda: len(counts(ros_master, "b")) >= n_b + 20, 30.0, "b after a left")
    assert len(counts(ros_master, "a")) <= n_a + 1

    stop_process(probe)
    wait_for(lambda: "/stream_probe" not in subscribers(ros_master, "/chatter"), 10.0,
             "the subscription gone with the node")


def test_a_publisher_of_another_type_is_reported_and_the_others_go_on(ros_master):
    ros_master.start_python("a", SOURCE, "a")
    # a second /tf publisher of the wrong type (std_msgs/String): rospy's master accepts it
    ros_master.procs.start("wrong", ["rostopic", "pub", "-r", "10", "/tf", "std_msgs/String", "data: x"],
                           env=ros_master.env())
    wait_for(lambda: ros_master.topic_advertised("/tf"), 30.0, "/tf")
    ros_master.start_python("probe", PROBE, "a")
    warning = "topic types do not match: [tf2_msgs/TFMessage] vs. [std_msgs/String]; not tried again"
    wait_for(lambda: warning in ros_master.procs.log("probe"), 30.0,
             "the probe's warning about the publisher of another type")
    wait_for(lambda: any(d["a"] for d in lines(ros_master, "tf")), 20.0, "map -> a in the buffer")
    time.sleep(1.0)
    assert ros_master.procs.log("probe").count("topic types do not match") == 1   # once: no retries
    assert ros_master.procs.log("wrong").count("topic types do not match") == 1


def test_on_demand_the_lookup_reads_what_came_and_the_thread_every_poll(ros_master):
    ros_master.start_python("a", SOURCE, "a")   # 20 Hz
    wait_for(lambda: ros_master.topic_advertised("/tf"), 30.0, "/tf")
    ros_master.start_python("probe", PROBE, "a", "--poll", "1.0")
    wait_for(lambda: len(lines(ros_master, "age")) >= 30 and len(counts(ros_master, "a")) >= 60, 40.0,
             "30 lookups and 60 messages")
    # the thread's own reads: /chatter (not looked up) comes in batches a second apart, whole and in order
    ka = counts(ros_master, "a")
    assert ka == list(range(ka[0], ka[0] + len(ka)))
    walls = [d["wall"] for d in chatter(ros_master)]
    gaps = [b - a for a, b in zip(walls, walls[1:], strict=False)]
    assert max(gaps) > 0.7, "not read on demand: the messages came one by one"
    assert max(gaps) < 1.6, max(gaps)
    # the lookups every 0.1 s see the newest transform (20 Hz: at most ~0.05 s old, plus the
    # machine's delays), not one up to a poll period old
    ages = sorted(d["a"] for d in lines(ros_master, "age")[5:] if "a" in d)
    assert len(ages) >= 20
    assert ages[len(ages) // 2] < 0.1, ages


def chatter(master) -> list[dict]:
    return [json.loads(line) for line in master.procs.log("probe").splitlines()
            if line.startswith("{") and '"data"' in line]
