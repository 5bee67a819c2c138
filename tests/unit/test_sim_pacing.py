"""Locking sim time to wall time and measuring the real-time factor, on a fake clock."""
import pytest

from sim.pacing import ClockSchedule, Pacer, RtfMeter


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


def test_rate_one_waits_for_wall_time():
    clock = FakeClock()
    pacer = Pacer(1.0, clock=clock, sleep=clock.sleep)
    pacer.wait(0.5)
    assert clock.now == pytest.approx(100.5)
    clock.now += 0.1  # the step itself took 0.1 s
    pacer.wait(1.0)
    assert clock.now == pytest.approx(101.0)


def test_rate_multiple_and_as_fast_as_possible():
    clock = FakeClock()
    Pacer(4.0, clock=clock, sleep=clock.sleep).wait(2.0)
    assert clock.now == pytest.approx(100.5)
    clock = FakeClock()
    Pacer(0.0, clock=clock, sleep=clock.sleep).wait(50.0)
    assert clock.slept == []


def test_a_stall_is_made_up_by_max_lag_only():
    clock = FakeClock()
    pacer = Pacer(2.0, max_lag_s=0.25, clock=clock, sleep=clock.sleep)
    clock.now += 2.0  # a long stall: 4 sim s due
    pacer.wait(0.01)  # re-anchors 0.25 s behind instead of running 2 s flat out
    assert clock.slept == [] and pacer.behind
    pacer.wait(0.4)   # 0.39 sim s later: 0.195 wall s due, still inside the 0.25 s being made up
    assert clock.slept == [] and pacer.behind
    pacer.wait(0.6)   # 0.59 sim s: 0.295 wall s after the anchor, 0.045 s after now
    assert clock.now == pytest.approx(102.045)
    assert not pacer.behind


def test_a_short_lag_is_made_up_in_full():
    clock = FakeClock()
    pacer = Pacer(1.0, max_lag_s=0.25, clock=clock, sleep=clock.sleep)
    pacer.wait(1.0)
    clock.now += 0.2  # a hiccup: the next 0.2 sim s are already due
    pacer.wait(1.2)
    assert clock.now == pytest.approx(101.2)
    pacer.wait(1.3)   # back on the original schedule
    assert clock.now == pytest.approx(101.3)


def test_rtf_meter():
    clock = FakeClock()
    meter = RtfMeter(clock=clock)
    clock.now += 2.0
    assert meter.window(10.0) == pytest.approx(5.0)
    clock.now += 1.0
    assert meter.window(12.0) == pytest.approx(2.0)
    assert meter.overall(12.0) == pytest.approx(4.0)
    with pytest.raises(ValueError):
        Pacer(-1.0)


# ------------------------------------------------------------------------------ /clock's schedule
class _Out:
    def __init__(self, stamp_s):
        self.stamp_s = stamp_s


def test_clock_at_its_rate_and_before_a_message_stamped_after_the_last_one():
    s = ClockSchedule(100.0)
    assert s.due(0.005, [])                       # the first step: the rate's first tick (t = 0)
    assert not s.due(0.0075, [])                  # between ticks, nothing to publish
    assert not s.due(0.0075, [_Out(0.004)])       # a frame stamped before the last /clock: none needed
    assert s.due(0.0085, [_Out(0.0085)])          # a message stamped now: /clock first
    assert not s.due(0.009, [_Out(0.0085)])
    assert s.due(0.010, [])                       # the rate's tick (0.01) is not moved by the extra one
    assert not s.due(0.015, [])
    assert s.due(0.020, [])


def test_the_simulator_never_sends_a_message_stamped_after_the_clock_and_no_extra_clock_for_frames():
    from sim.engine import Simulator, config
    outs = []
    with Simulator(config(), sink=outs.append) as sim:
        sched, clocks, last, off_grid_frames = ClockSchedule(sim.cfg["clock_rate_hz"]), 0, 0.0, 0
        for _ in range(600):   # 3 s
            outs.clear()
            sim.step()
            t = sim.time_s
            on_grid = t + 1e-9 >= sched.next_s
            if sched.due(t, outs):
                clocks, last = clocks + 1, t
            off_grid_frames += sum(1 for o in outs if not on_grid and o.topic.endswith("/camera"))
            assert all(o.stamp_s <= last + 1e-9 for o in outs), [(o.topic, o.stamp_s, last) for o in outs]
    assert off_grid_frames > 10        # frames were delivered between the rate's ticks ...
    assert clocks == 301               # ... and cost no /clock of their own (ticks 0, 0.01 ... 3.0)
