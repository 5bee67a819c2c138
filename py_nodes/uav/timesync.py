"""Companion clock ↔ flight-controller clock through MAVLink TIMESYNC (TR §8.3). No rospy.

Protocol (MAVLink TIMESYNC, as PX4 and MAVROS' sys_time plugin use it): a request carries tc1 = 0
and ts1 = the sender's time [ns]; the answer echoes ts1 and puts the responder's time in tc1. For
our request sent at t0 and answered at t1 (our clock), the FC's clock read tc1 at about the middle
of the round trip: offset = tc1 - (t0 + t1) / 2, uncertain by at most rtt / 2. Of the recent
samples the one with the shortest round trip is kept (NTP's clock filter, RFC 5905 §10: the
shortest delay has the least asymmetry). Until a first answer arrives, the offset comes from the
FC's `time_boot_ms` of received telemetry (what TR §8.3 describes: the last FC time seen), which
is late by the link delay. A sample more than `reset_jump_s` off the estimate (the FC rebooted,
the simulator restarted) starts the estimate over.
"""
from __future__ import annotations

from collections import deque


class TimeSync:
    def __init__(self, window: int = 20, max_rtt_s: float = 0.5, reset_jump_s: float = 1.0):
        self.window = deque(maxlen=window)            # (rtt_s, offset_s)
        self.max_rtt_s = max_rtt_s
        self.reset_jump_s = reset_jump_s
        self.coarse_offset_s: float | None = None
        self.resets = 0
        self._pending: dict[int, float] = {}

    # requests of ours --------------------------------------------------------------------
    def request(self, now_s: float) -> int:
        """ts1 [ns] for a request sent now (our clock); remember it to match the answer."""
        ts1 = int(round(now_s * 1e9))
        self._pending[ts1] = now_s
        if len(self._pending) > 50:
            for k in sorted(self._pending)[:-50]:
                del self._pending[k]
        return ts1

    def on_answer(self, tc1_ns: int, ts1_ns: int, now_s: float) -> bool:
        """An answer (tc1 != 0) to one of our requests; returns True if it was used."""
        t0 = self._pending.pop(ts1_ns, None)
        if t0 is None or tc1_ns <= 0:
            return False
        rtt = now_s - t0
        if rtt < 0 or rtt > self.max_rtt_s:
            return False
        offset = tc1_ns * 1e-9 - 0.5 * (t0 + now_s)
        est = self.offset_s()
        if est is not None and self.window and abs(offset - est) > self.reset_jump_s:
            self.window.clear()
            self.resets += 1
        self.window.append((rtt, offset))
        return True

    def on_fc_time(self, fc_time_s: float, now_s: float) -> None:
        """Any FC timestamp (time_boot_ms) received now: the coarse estimate before TIMESYNC."""
        offset = fc_time_s - now_s
        if self.coarse_offset_s is None or abs(offset - self.coarse_offset_s) > self.reset_jump_s:
            self.coarse_offset_s = offset
        else:                                          # the least-delayed (largest) reading wins
            self.coarse_offset_s = max(self.coarse_offset_s, offset)

    # the estimate -------------------------------------------------------------------------
    @property
    def synced(self) -> bool:
        return bool(self.window)

    def rtt_s(self) -> float | None:
        return min(self.window)[0] if self.window else None

    def offset_s(self) -> float | None:
        """FC time - our time [s], or None before any information."""
        if self.window:
            return min(self.window)[1]
        return self.coarse_offset_s

    def to_fc_us(self, our_time_s: float) -> int | None:
        """Our time → the FC's clock [µs] (ODOMETRY/VISION_POSITION_ESTIMATE time_usec)."""
        off = self.offset_s()
        if off is None:
            return None
        return max(0, int(round((our_time_s + off) * 1e6)))
