"""Sim time at the resolution a node needs.

Under /use_sim_time rospy and roscpp subscribe every node to /clock, which the simulator publishes
at 100 Hz of sim time and before every sensor message (~110 a sim s). A rospy node pays for each
one whether it needs the resolution or not: the receive thread wakes, deserialises, sets the time
and wakes every thread sleeping in a rospy.Timer (~130 us of CPU each on the 2-core machine, 1.5 %
of a core at real time, 3 % at twice real time; docs/mission.md). The simulator also publishes
COARSE_CLOCK, the same clock at `coarse_clock_rate_hz` (sim/config/sim.yaml, 20 Hz): a node whose
timers run at a few Hz and which stamps nothing finer than that gets `/clock:=COARSE_CLOCK` in the
simulated profiles (launch_py/profiles/mission.py); its ROS time then lags the simulator's by up to
one coarse period (50 ms). Without sim time (the real robots) nothing changes.

Every Python node starts with `init_node` (rospy.init_node, then `lean_sim_time()`): rospy wakes
every thread sleeping in ROS time (each rospy.Timer, each Rate.sleep) on every /clock; with it
they are woken only when the clock reaches the earliest of their deadlines, and /clock arrives through
a receiver of its own (`clock_stream`) instead of rospy's generic subscriber: rospy's receive path (its
buffers, deserialisation, message queue and callback dispatch) cost ~90 us of Python per message on
top of the ~80 us a wake-up costs at all (the 2-core machine, an idle node at 130 Hz, `perf stat`).
"""
from __future__ import annotations

import struct

COARSE_CLOCK = "/clock_coarse"
CLOCK_REMAP = {"/clock": COARSE_CLOCK}


def _take_clock_subscription() -> str | None:
    """Unregisters the /clock subscription rospy.init_node made under /use_sim_time and returns its
    topic (/clock, or what it is remapped to); None without one."""
    from rospy.impl import simtime
    sub = getattr(simtime, "_clock_sub", None)   # set by rospy.init_node only with /use_sim_time
    if sub is None:
        return None
    topic = sub.resolved_name   # read first: unregister() clears it
    sub.unregister()
    simtime._clock_sub = None
    return topic


def drop_clock_subscription() -> None:
    """For a process that needs no ROS time at all (the launcher, the simulator, which is the
    clock): drops the /clock subscription rospy.init_node made under /use_sim_time (or the
    clock_stream lean_sim_time put in its place). Its ROS time then stays where it was (0 before
    the first /clock)."""
    _take_clock_subscription()
    if _stream is not None:
        _stream.unregister()


def clock_stream(topic: str, set_time):
    """A sar_common.ros_subscribe.TopicStream of a rosgraph_msgs/Clock topic (one recv and one
    unpack a message) handing each read's newest time to `set_time` (rospy's `_set_rostime`), in
    place of rospy's subscription to it. When the publisher goes (a restarted simulator) the time
    stays where it was until the next one."""
    from rosgraph_msgs.msg import Clock
    from rospy.rostime import Time

    from sar_common.ros_subscribe import TopicStream
    unpack = struct.Struct("<II").unpack
    return TopicStream(topic, Clock, lambda payloads: set_time(Time(*unpack(payloads[-1]))), queue_size=1)


_stream = None   # this process's clock_stream, once lean_sim_time started it


_lean = False   # lean_sim_time installed in this process


def lean_sim_time() -> None:
    """Under /use_sim_time, wakes the threads sleeping in ROS time only when the clock reaches the
    earliest of their deadlines (or goes back), instead of at every /clock message.

    rospy notifies every sleeper (each rospy.Timer's thread, each Rate.sleep) on every /clock; each
    wakes, takes the interpreter lock, finds its time not come and sleeps again. The sleep keeps
    rospy's rules (wait for the first /clock, ROSTimeMovedBackwardsException, ROSInterruptException
    at shutdown, a 0.5 s wall-clock re-check). Call after rospy.init_node; without sim time it does
    nothing."""
    global _lean
    import rospy
    from rospy import rostime
    from rospy.impl import simtime
    if rostime.is_wallclock() or _lean:
        return
    import genpy
    _lean = True
    deadlines: list[int] = []   # [ns] when each thread sleeping in ROS time wakes
    cond = rostime.get_rostime_cond()

    def set_rostime(t) -> None:
        if type(t) is not rostime.Time:
            t = rostime.Time(t.secs, t.nsecs)
        prev = rostime._rostime_current
        rostime._rostime_current = t
        first = min(deadlines, default=None)   # one C call: consistent while sleepers come and go
        if first is not None and (t.to_nsec() >= first or t < prev):
            with cond:
                cond.notify_all()

    def wait_until(key: int, done) -> None:
        """Waits on rospy's time condition until done() (re-checked at each notification and every
        0.5 s of wall time), with `key` [ns] among the deadlines meanwhile."""
        with cond:
            deadlines.append(key)
        try:
            while not done() and not rospy.core.is_shutdown():
                with cond:
                    cond.wait(0.5)
        finally:
            with cond:
                deadlines.remove(key)

    def sleep(duration) -> None:
        if rostime.is_wallclock():
            return original_sleep(duration)
        if not isinstance(duration, genpy.Duration):
            duration = genpy.Duration.from_sec(duration)
        zero = genpy.Time(0)
        if rostime.get_rostime() == zero:   # no /clock yet: the first one starts the sleep
            wait_until(0, lambda: rostime.get_rostime() != zero)
        initial = rostime.get_rostime()
        until = initial + duration
        wait_until(until.to_nsec(), lambda: not initial <= rostime.get_rostime() < until)
        now = rostime.get_rostime()
        if now < initial:
            raise rospy.exceptions.ROSTimeMovedBackwardsException((initial - now).to_sec())
        if rospy.core.is_shutdown():
            raise rospy.exceptions.ROSInterruptException("ROS shutdown request")

    original_sleep = rospy.timer.sleep
    simtime._set_rostime = set_rostime   # what the /clock subscription's callback calls
    rospy.timer.sleep = sleep            # Rate.sleep and so rospy.Timer
    rospy.sleep = sleep
    topic = _take_clock_subscription()   # rospy.init_node's, under /use_sim_time
    if topic is not None:
        global _stream
        _stream = clock_stream(topic, set_rostime)


def init_node(name: str, **kwargs) -> None:
    """rospy.init_node(name, **kwargs), then lean_sim_time(): how every node of the project starts."""
    import rospy
    rospy.init_node(name, **kwargs)
    lean_sim_time()
