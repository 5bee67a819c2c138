"""Health of the position feedback (TR §6.1.2, §8.3): the rate of plausible samples, not only
their absence. No rospy.

- A sample is **rejected** if a value is not finite, its quaternion is not a rotation, its stamp
  is not after the previous accepted one, older than `max_age_s` or more than `max_future_s` in
  the future, or it is farther from the previous accepted sample than the UAV can fly in the
  time between their stamps (`max_speed_mps` × dt + `jump_margin_m`).
- The **rate** is the number of accepted samples that arrived in the last `rate_window_s`,
  divided by it. Below `min_rate_hz` for `degraded_after_s` → `degraded`; no accepted sample for
  `lost_after_s` → `lost`; back to `ok` after `recover_s` above the rate.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

OK, DEGRADED, LOST = "ok", "degraded", "lost"


@dataclass
class HealthConfig:
    min_rate_hz: float = 50.0
    rate_window_s: float = 0.5
    degraded_after_s: float = 0.3
    lost_after_s: float = 2.0
    recover_s: float = 1.0
    max_age_s: float = 0.2
    max_future_s: float = 0.05
    max_speed_mps: float = 4.0
    jump_margin_m: float = 0.05


class MocapHealth:
    def __init__(self, cfg: HealthConfig | None = None):
        self.cfg = cfg or HealthConfig()
        self.arrivals: deque[float] = deque()
        self.first_arrival: float | None = None
        self.last_accepted: tuple[float, tuple[float, float, float]] | None = None   # (stamp, pos)
        self.last_arrival: float | None = None
        self.state = LOST                # nothing yet
        self._below_since: float | None = None
        self._ok_since: float | None = None
        self.rejected: dict[str, int] = {"nan": 0, "quaternion": 0, "order": 0, "stale": 0, "future": 0,
                                         "jump": 0}
        self.accepted = 0

    # samples -------------------------------------------------------------------------------
    def check(self, stamp_s: float, pos, quat, now_s: float) -> str | None:
        """None if the sample is plausible (and records it), else the reason it is rejected."""
        c = self.cfg
        values = [stamp_s, *pos, *quat]
        reason = None
        if not all(math.isfinite(v) for v in values):
            reason = "nan"
        elif abs(math.sqrt(sum(q * q for q in quat)) - 1.0) > 0.05:
            reason = "quaternion"
        elif self.last_accepted is not None and stamp_s <= self.last_accepted[0]:
            reason = "order"
        elif now_s - stamp_s > c.max_age_s:
            reason = "stale"
        elif stamp_s - now_s > c.max_future_s:
            reason = "future"
        elif self.last_accepted is not None:
            t_prev, p_prev = self.last_accepted
            if math.dist(pos, p_prev) > c.max_speed_mps * (stamp_s - t_prev) + c.jump_margin_m:
                reason = "jump"
        if reason is not None:
            self.rejected[reason] += 1
            return reason
        self.last_accepted = (stamp_s, tuple(float(v) for v in pos))
        self.arrivals.append(now_s)
        self.last_arrival = now_s
        if self.first_arrival is None:
            self.first_arrival = now_s
        self.accepted += 1
        return None

    # rate and state ------------------------------------------------------------------------
    def rate_hz(self, now_s: float) -> float:
        w = self.cfg.rate_window_s
        while self.arrivals and self.arrivals[0] <= now_s - w:
            self.arrivals.popleft()
        return len(self.arrivals) / w

    def update(self, now_s: float) -> str:
        """The state at now_s (call it periodically; transitions are timed by these calls)."""
        c = self.cfg
        rate = self.rate_hz(now_s)
        if self.last_arrival is None or now_s - self.last_arrival >= c.lost_after_s:
            self.state, self._below_since, self._ok_since = LOST, None, None
            return self.state
        # the window means something only once it has been filled
        full = self.first_arrival is not None and now_s - self.first_arrival >= c.rate_window_s
        if rate >= c.min_rate_hz or not full:
            self._below_since = None
            if self.state != OK:
                self._ok_since = now_s if self._ok_since is None else self._ok_since
                if now_s - self._ok_since >= c.recover_s:
                    self.state, self._ok_since = OK, None
        else:
            self._ok_since = None
            self._below_since = now_s if self._below_since is None else self._below_since
            if self.state == LOST or now_s - self._below_since >= c.degraded_after_s:
                self.state = DEGRADED
        return self.state
