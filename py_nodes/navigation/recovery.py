"""Stuck and oscillation detection, and the recoveries tried in order (as move_base's and Nav2's
recovery behaviours: back up, rotate, clear the local costmap, replan). No rospy."""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from py_nodes.navigation.geometry import Pose2D, angle_diff

RECOVERIES = ("back_up", "rotate", "clear_local_costmap", "replan")


@dataclass
class MonitorConfig:
    stuck_timeout_s: float = 4.0        # commanded motion, but less than this moved...
    stuck_distance_m: float = 0.05      # ... translation over stuck_timeout_s
    stuck_angle_rad: float = 0.2        # ... and rotation over stuck_timeout_s
    oscillation_timeout_s: float = 8.0  # window of the oscillation test
    oscillation_reversals: int = 6      # sign changes of the commanded yaw rate (or speed) ...
    oscillation_distance_m: float = 0.25  # ... with less translation than this in the window
    progress_timeout_s: float = 20.0    # the way left shrank by less than progress_distance_m for this long
    progress_distance_m: float = 0.2


class ProgressMonitor:
    """Watches the pose and the commands while following a path; `check` names what is wrong."""

    def __init__(self, cfg: MonitorConfig):
        self.cfg = cfg
        self.reset(0.0)

    def reset(self, now: float) -> None:
        self.samples: deque = deque()  # (t, x, y, yaw, v_cmd, w_cmd)
        self.progress_t = now
        self.progress_best = -math.inf
        self.t0 = now

    def add(self, now: float, pose: Pose2D, v_cmd: float, w_cmd: float, progress: float) -> None:
        self.samples.append((now, pose.x, pose.y, pose.yaw, v_cmd, w_cmd))
        horizon = max(self.cfg.stuck_timeout_s, self.cfg.oscillation_timeout_s)
        while self.samples and now - self.samples[0][0] > horizon:
            self.samples.popleft()
        if progress > self.progress_best + self.cfg.progress_distance_m:
            self.progress_best = progress
            self.progress_t = now

    def check(self, now: float) -> str:
        """"" if all is well, else "stuck: ...", "oscillating: ..." or "no progress: ..."."""
        c = self.cfg
        if not self.samples:
            return ""
        recent = [s for s in self.samples if now - s[0] <= c.stuck_timeout_s]
        if now - self.t0 >= c.stuck_timeout_s and len(recent) >= 3:
            moving = sum(1 for s in recent if abs(s[4]) > 1e-3 or abs(s[5]) > 1e-3) >= 0.8 * len(recent)
            d = math.hypot(recent[-1][1] - recent[0][1], recent[-1][2] - recent[0][2])
            turned = sum(abs(angle_diff(b[3], a[3])) for a, b in zip(recent, recent[1:], strict=False))
            if moving and d < c.stuck_distance_m and turned < c.stuck_angle_rad:
                return f"stuck: moved {d:.3f} m and turned {turned:.2f} rad in {c.stuck_timeout_s:.0f} s"
        if now - self.t0 >= c.oscillation_timeout_s:
            win = [s for s in self.samples if now - s[0] <= c.oscillation_timeout_s]
            flips = max(_sign_changes([s[5] for s in win]), _sign_changes([s[4] for s in win]))
            d = math.hypot(win[-1][1] - win[0][1], win[-1][2] - win[0][2])
            if flips >= c.oscillation_reversals and d < c.oscillation_distance_m:
                return f"oscillating: {flips} reversals and {d:.2f} m in {c.oscillation_timeout_s:.0f} s"
        if now - self.progress_t > c.progress_timeout_s:
            return f"no progress along the path for {now - self.progress_t:.0f} s"
        return ""


def _sign_changes(values, eps: float = 1e-3) -> int:
    signs = [1 if v > eps else -1 for v in values if abs(v) > eps]
    return sum(1 for a, b in zip(signs, signs[1:], strict=False) if a != b)


class RecoverySequence:
    """The recoveries in order; `next()` gives the next one to try (None when all were tried
    since the last `reset`, i.e. since the Rover last made progress). Counts every one tried."""

    def __init__(self, names=RECOVERIES):
        self.names = tuple(names)
        self.counts = {n: 0 for n in self.names}
        self._i = 0

    def reset(self) -> None:
        self._i = 0

    def next(self) -> str | None:
        if self._i >= len(self.names):
            return None
        name = self.names[self._i]
        self._i += 1
        self.counts[name] += 1
        return name

    @property
    def exhausted(self) -> bool:
        return self._i >= len(self.names)
