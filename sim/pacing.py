"""Locking sim time to wall time, and measuring the real-time factor (no rospy)."""
from __future__ import annotations

import time
from collections.abc import Callable


class Pacer:
    """Keeps sim time at `rate` x wall time (rate 0: as fast as possible). A lag of up to
    `max_lag_s` wall seconds is made up by running flat out; of a longer one (a stall) only the
    last `max_lag_s` is, the rest is given up (no long bursts). Giving up the whole lag instead
    would put the run's real-time factor below `rate` after every hiccup of a busy machine."""

    def __init__(self, rate: float, max_lag_s: float = 0.25, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):
        if rate < 0:
            raise ValueError("rate must be >= 0")
        self.rate = rate
        self.max_lag_s = max_lag_s
        self.clock, self.sleep = clock, sleep
        self._wall0 = clock()
        self._sim0 = 0.0
        self.behind = rate == 0   # the last wait() found `sim_s` already due (rate 0: always)

    def wait(self, sim_s: float) -> None:
        """Returns when wall time has reached the moment `sim_s` is due."""
        if self.rate == 0:
            return
        due = self._wall0 + (sim_s - self._sim0) / self.rate
        now = self.clock()
        self.behind = due <= now
        if due > now:
            self.sleep(due - now)
        elif now - due > self.max_lag_s:
            self._wall0, self._sim0 = now - self.max_lag_s, sim_s


class RtfMeter:
    """Real-time factor = sim seconds per wall second, over windows and overall."""

    def __init__(self, clock: Callable[[], float] = time.monotonic):
        self.clock = clock
        self._wall0 = self._wall_w = clock()
        self._sim_w = 0.0
        self.sim_s = 0.0

    def window(self, sim_s: float) -> float:
        """RTF since the previous call (or the start)."""
        now = self.clock()
        rtf = (sim_s - self._sim_w) / max(1e-9, now - self._wall_w)
        self._wall_w, self._sim_w = now, sim_s
        self.sim_s = sim_s
        return rtf

    def wall_since_window(self) -> float:
        return self.clock() - self._wall_w

    def overall(self, sim_s: float) -> float:
        return sim_s / max(1e-9, self.clock() - self._wall0)


class ClockSchedule:
    """When the simulator publishes /clock: every `1 / rate_hz` of sim time, and before any output
    stamped later than the last /clock published, so that no subscriber receives a message from
    its future. A camera frame, stamped at its capture and delivered later, needs none."""

    def __init__(self, rate_hz: float):
        self.period = 1.0 / rate_hz
        self.next_s = 0.0   # the next /clock at the rate
        self.last_s = 0.0   # the last /clock published

    def due(self, t_s: float, outputs) -> bool:
        """Whether /clock is published at `t_s`, before `outputs` (each with `stamp_s`); if it is,
        the schedule counts it as published."""
        if t_s + 1e-9 < self.next_s and all(out.stamp_s <= self.last_s + 1e-9 for out in outputs):
            return False
        self.last_s = t_s
        while self.next_s <= t_s + 1e-9:
            self.next_s += self.period
        return True
