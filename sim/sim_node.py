"""The Bullet simulator as a ROS node: /clock, sensors, ground truth; input /<rover>/motor_cmd
(the only path to the motors; /sim/<person>/cmd_vel with an external person driver).

    /work/main/.venv/bin/python sim/sim_node.py [_world:=visionen] [_rate:=1.0] ...

Parameters: sim/config/sim.yaml. Topics and frames: docs/sim.md.
"""
from __future__ import annotations

import json
import math
import sys
import threading
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import rospy  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sar_msgs.msg import Collision  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image, Imu, LaserScan  # noqa: E402
from std_msgs.msg import Float64, Float64MultiArray, String  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from sar_common.ros_publish import FastPublisher  # noqa: E402
from sar_common.rosparams import read_node_params  # noqa: E402
from sar_common.simclock import COARSE_CLOCK, drop_clock_subscription  # noqa: E402
from sim import ros_convert  # noqa: E402
from sim.engine import SCHEMA_PATH, Simulator  # noqa: E402
from sim.outputs import CollisionOut, ImageOut, ImuOut, OdomOut, PosesOut, ScanOut  # noqa: E402
from sim.pacing import ClockSchedule, Pacer, RtfMeter  # noqa: E402
from sim.world import WorldError  # noqa: E402


class RosAdapter:
    """Publishes the core's outputs and collects commands from subscribers (thread-safe)."""

    def __init__(self):
        self._pubs: dict[str, rospy.Publisher] = {}
        self._lock = threading.Lock()
        self._pending: dict[tuple[str, str], tuple] = {}
        self.outbox: list = []
        self._msgs: dict[str, object] = {}   # per topic, the message object reused (ros_convert)
        self.clock_pub = FastPublisher("/clock", Clock)   # see pub()
        self.coarse_clock_pub = FastPublisher(COARSE_CLOCK, Clock)   # see run()
        self._fast: list[FastPublisher] = [self.clock_pub, self.coarse_clock_pub]
        self.rtf_pub = rospy.Publisher("/sim/rtf", Float64, queue_size=1, latch=True)
        self.profile_pub = rospy.Publisher("/sim/profile", String, queue_size=1, latch=True)
        self.tf_static_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        # advertised from the start, so that the first contact is not lost to a late connection
        self._pubs["/sim/collisions"] = rospy.Publisher("/sim/collisions", Collision, queue_size=100)

    def pub(self, topic: str, msg_type) -> FastPublisher:
        """The publisher of `topic`: every sensor message, images too, is written to the
        subscribers' sockets at once and never waits for one (sar_common.ros_publish.FastPublisher: a
        subscriber that stops reading loses messages, it never stalls the simulator). A queued
        rospy publisher would cost a wake-up of the connection's writer thread per message, which
        measured as much as the rest of the publication (docs/sim.md, benchmark)."""
        if topic not in self._pubs:
            self._pubs[topic] = p = FastPublisher(topic, msg_type)
            self._fast.append(p)
        return self._pubs[topic]

    def sink(self, out) -> None:
        self.outbox.append(out)

    def flush(self) -> None:
        """Converts the outbox into messages, into each publisher's batch (sent by `send`)."""
        for out in self.outbox:
            if isinstance(out, ImageOut):
                img, info = ros_convert.image(out, self._msgs.get(out.topic), pixels=False)
                self._msgs[out.topic] = (None, info)   # CameraInfo filled once, its stamp renewed
                self.pub(out.topic + "/image_raw", Image).publish_image(img, out.bgr)   # no copy
                self.pub(out.topic + "/camera_info", CameraInfo).publish(info)
            elif isinstance(out, ScanOut):
                self.pub(out.topic, LaserScan).publish(ros_convert.scan(out))
            elif isinstance(out, OdomOut):
                self._refill(out, Odometry, ros_convert.odometry)
            elif isinstance(out, PosesOut):
                self._refill(out, TFMessage, ros_convert.poses)
            elif isinstance(out, ImuOut):
                self._refill(out, Imu, ros_convert.imu)
            elif isinstance(out, CollisionOut):
                self.pub(out.topic, Collision).publish(ros_convert.collision(out))
        self.outbox.clear()

    def _refill(self, out, msg_type, convert) -> None:
        """One message object per topic, refilled by `convert(out, previous)` (rospy serialises
        at publish), and only while someone subscribes (the per-body ground truth is for tests:
        nobody listens to it in a mission)."""
        pub = self.pub(out.topic, msg_type)
        if pub.get_num_connections():
            msg = self._msgs[out.topic] = convert(out, self._msgs.get(out.topic))
            pub.publish(msg)

    def send(self) -> None:
        """Writes every publisher's batch to its subscribers, after what full sockets did not
        take of earlier messages (FastPublisher)."""
        for p in self._fast:
            if p.waiting:
                p.flush_pending()
            if p.batched:
                p.send()

    # ---- commands -------------------------------------------------------------------------
    def on_command(self, kind: str, name: str, values: tuple) -> None:
        with self._lock:
            self._pending[(kind, name)] = values

    def apply_commands(self, sim: Simulator) -> None:
        with self._lock:
            pending, self._pending = self._pending, {}
        for (kind, name), values in pending.items():
            if kind == "motor":
                sim.set_motor_cmd(name, *values)
            else:
                sim.set_person_cmd_vel(name, *values)

    def subscribe(self, sim: Simulator) -> None:
        for rover in sim.rovers:
            rospy.Subscriber(f"/{rover}/motor_cmd", Float64MultiArray, self._motor_cb, rover, queue_size=5)
        if sim.cfg["person_driver"] == "external":
            for person in sim.persons:
                rospy.Subscriber(f"/sim/{person}/cmd_vel", Twist, self._twist_cb, ("person", person),
                                 queue_size=5)

    def _motor_cb(self, msg: Float64MultiArray, rover: str) -> None:
        if len(msg.data) != 2:
            rospy.logwarn_throttle(5.0, f"/{rover}/motor_cmd needs [left, right], got {len(msg.data)} values")
            return
        self.on_command("motor", rover, (msg.data[0], msg.data[1]))

    def _twist_cb(self, msg: Twist, key) -> None:
        self.on_command(key[0], key[1], (msg.linear.x, msg.angular.z))


def run(sim: Simulator, adapter: RosAdapter) -> float:
    cfg = sim.cfg
    pacer, meter = Pacer(cfg["rate"]), RtfMeter()
    coarse_period = 1.0 / cfg["coarse_clock_rate_hz"] if cfg["coarse_clock_rate_hz"] > 0 else math.inf
    next_coarse = coarse_period   # after the one at t = 0 (below)
    rtf_period = 1.0 / cfg["rtf_rate_hz"]
    schedule = ClockSchedule(cfg["clock_rate_hz"])
    timer = sim.timer
    clock = timer.clock
    batch_s = cfg["publish_batch_ms"] * 1e-3
    batch_since = None   # wall time of the oldest message not sent yet
    adapter.clock_pub.publish(ros_convert.clock(0.0))
    if coarse_period < math.inf:
        adapter.coarse_clock_pub.publish(ros_convert.clock(0.0))
    adapter.send()
    # rospy subscribes every node to /clock under /use_sim_time, this one too: it would receive and
    # deserialise, on a thread of its own, every /clock it publishes (a hundred and more per sim s,
    # competing with the simulation for the interpreter lock). The simulator is the clock: it drops
    # that subscription and sets its rospy time itself, every 0.1 s of sim time (below; the node
    # uses rospy's time only in log messages).
    drop_clock_subscription()
    next_rostime = 0.0
    while not rospy.is_shutdown():
        t0 = clock()
        adapter.apply_commands(sim)
        t1 = clock()
        timer.add("ros_commands", t1 - t0)
        sim.step()
        t = sim.time_s
        pacer.wait(t)
        if adapter.outbox or t + 1e-9 >= schedule.next_s:
            t0 = clock()
            # not before a camera frame, stamped at its capture 50 ms earlier (pacing.ClockSchedule):
            # ~30 /clock a sim s fewer in a mission, each to 7 subscribers
            if schedule.due(t, adapter.outbox):
                msg = ros_convert.clock(t)
                adapter.clock_pub.publish(msg)
                if t + 1e-9 >= next_coarse:
                    adapter.coarse_clock_pub.publish(msg)
                    next_coarse = max(next_coarse + coarse_period, t)
                if t + 1e-9 >= next_rostime:   # this node's rospy time (drop_clock_subscription), 10 Hz sim
                    rospy.rostime._set_rostime(msg.clock)
                    next_rostime = t + 0.1
            adapter.flush()
            # keeping its rate, the node sends at once; running behind it (rate 0: always), it
            # sends the messages of several steps together, at most publish_batch_ms after the first
            now = clock()
            batch_since = now if batch_since is None else batch_since
            if not pacer.behind or now - batch_since >= batch_s:
                adapter.send()
                batch_since = None
            timer.add("ros_publish", clock() - t0)
        if meter.wall_since_window() >= rtf_period:
            adapter.rtf_pub.publish(Float64(meter.window(t)))
            adapter.profile_pub.publish(String(profile_json(sim)))
    return meter.overall(sim.time_s)


def profile_json(sim: Simulator) -> str:
    """/sim/profile: the wall time accumulated per component since the start (sim.timer), with
    the sim time, the wall clock (time.perf_counter), the process's and the main thread's CPU time
    it was taken at (called on the main thread) and the camera worker's CPU time; two of them give
    the cost of each component over any window (tests/bench/sim.py)."""
    snap = sim.timer.snapshot()
    worker = sim._camera_worker
    return json.dumps({"sim_s": sim.time_s, "clock_s": sim.timer.clock(), "cpu_s": time.process_time(),
                       "main_thread_cpu_s": time.thread_time(), "steps": sim.steps,
                       "camera_worker_cpu_s": worker.cpu_s() if worker is not None else 0.0, **snap})


def main() -> int:
    rospy.init_node("sim")
    cfg = vars(read_node_params(SCHEMA_PATH))
    adapter = RosAdapter()
    try:
        sim = Simulator(cfg, sink=adapter.sink, plugin_context=adapter)
    except WorldError as err:
        rospy.logfatal(f"bad world {cfg['world']!r}: {err}")
        print(f"sim: bad world {cfg['world']!r}: {err}", file=sys.stderr)
        return 2
    try:
        adapter.tf_static_pub.publish(ros_convert.static_tf(sim.static_transforms))
        adapter.subscribe(sim)
        rospy.loginfo(f"sim: world {sim.world.name}, seed {sim.seed}, rate {cfg['rate']}, "
                      f"physics {cfg['physics_rate_hz']:g} Hz")
        rtf = run(sim, adapter)
        print(f"sim: real-time factor {rtf:.2f} (sim s per wall s) over {sim.time_s:.1f} sim s", flush=True)
    finally:
        sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
