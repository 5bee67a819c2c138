"""sar_common.simclock.clock_stream: a node's /clock through the project's own receiver (started by
init_node under /use_sim_time) instead of rospy's subscriber: the node's time follows the clock, the
master lists the subscription and drops it when the node ends, a remap moves it, a clock restarted
from 0 (a new simulator) is followed back, and ROS timers keep firing."""
import json
import subprocess

from tests.support.procs import REPO, stop_process, wait_for

PROBE = REPO / "tests" / "support" / "clock_probe.py"
CLOCK = REPO / "tests" / "bench" / "_overhead_nodes.py"   # /clock at 100 Hz of sim time per tick


def samples(master, name: str) -> list[dict]:
    out = []
    for line in master.procs.log(name).splitlines():
        if line.startswith("{"):
            out.append(json.loads(line))
    return out


def past_1s(master) -> bool:
    return any(s["t"] > 1.0 for s in samples(master, "probe"))


def subscribers(master, topic: str) -> list[str]:
    _pubs, subs, _srvs = master.master().getSystemState()
    return next((nodes for t, nodes in subs if t == topic), [])


def test_the_node_time_follows_clock_and_a_restarted_clock(ros_master):
    subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=ros_master.env(), check=True)
    clock = ros_master.start_python("clock", CLOCK, "clock", "100")   # 1 s of sim time per wall s
    probe = ros_master.start_python("probe", PROBE)
    wait_for(lambda: past_1s(ros_master), 30.0, "the probe's time past 1 s")
    assert "/clock_probe" in subscribers(ros_master, "/clock")
    assert all(s["stream"] for s in samples(ros_master, "probe") if s["t"] > 0)
    seen = [s["t"] for s in samples(ros_master, "probe")]
    assert all(b >= a for a, b in zip(seen, seen[1:], strict=False)), "time went back with a steady clock"
    wait_for(lambda: samples(ros_master, "probe")[-1]["fired"] >= 5, 10.0, "the probe's 10 Hz timer")

    # a new clock from 0 (as a restarted simulator): the node follows it back and on
    stop_process(clock)
    before = samples(ros_master, "probe")[-1]["t"]
    ros_master.start_python("clock2", CLOCK, "clock", "100")
    wait_for(lambda: samples(ros_master, "probe")[-1]["t"] < before - 0.5, 30.0, "the probe's time back")
    low = samples(ros_master, "probe")[-1]["t"]
    wait_for(lambda: samples(ros_master, "probe")[-1]["t"] > low + 0.5, 10.0, "the probe's time on again")
    fired = samples(ros_master, "probe")[-1]["fired"]
    wait_for(lambda: samples(ros_master, "probe")[-1]["fired"] > fired, 10.0, "the timer after the restart")

    stop_process(probe)
    wait_for(lambda: "/clock_probe" not in subscribers(ros_master, "/clock"), 10.0,
             "the subscription gone with the node")


def test_a_remapped_clock_is_the_one_received(ros_master):
    subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=ros_master.env(), check=True)
    ros_master.start_python("clock", CLOCK, "clock", "100")   # /clock_coarse at a fifth of /clock's rate
    ros_master.start_python("probe", PROBE, "/clock:=/clock_coarse")
    wait_for(lambda: past_1s(ros_master), 30.0, "the probe's time past 1 s")
    assert "/clock_probe" in subscribers(ros_master, "/clock_coarse")
    assert "/clock_probe" not in subscribers(ros_master, "/clock")
    # the coarse clock ticks every 50 ms of sim time, where the fine one ticks every 10 ms
    ts = sorted({round(s["t"], 3) for s in samples(ros_master, "probe") if s["t"] > 0})
    steps = [round((b - a) / 0.05, 3) for a, b in zip(ts, ts[1:], strict=False)]
    assert steps and all(k >= 1 and k == int(k) for k in steps), ts[:10]
