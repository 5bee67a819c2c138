"""Holonomic pure pursuit (TR §6.7.1): the look-ahead point is where a circle of radius
`lookahead_m` around the UAV leaves the path ahead of the UAV's progress along it, and the UAV is
given a horizontal velocity towards it (no heading: a multicopter moves in any direction), slowing
down on the last metres; the altitude is held by a proportional velocity term. No rospy.

Pure pursuit after R. C. Coulter, "Implementation of the pure pursuit path tracking algorithm",
CMU-RI-TR-92-01 (1992), without its curvature step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PursuitConfig:
    lookahead_m: float = 0.6        # [m] look-ahead distance
    speed_mps: float = 1.0          # [m/s] cruise speed
    accel_mps2: float = 1.0         # [m/s^2] braking towards the goal: v <= sqrt(2 a d)
    goal_gain: float = 1.2          # [1/s] v <= gain * d near the goal (a position loop at the end)
    goal_tolerance_m: float = 0.1   # [m] the goal is reached within this
    altitude_gain: float = 1.0      # [1/s] vz = gain * (z_ref - z)
    vz_max_mps: float = 0.8         # [m/s]


@dataclass(frozen=True)
class Command:
    vx: float
    vy: float
    vz: float
    remaining_m: float          # path length left from the UAV's projection on the path
    goal_distance_m: float      # straight distance to the goal
    reached: bool
    lookahead: tuple[float, float]


def altitude_rate(z: float, z_ref: float, gain: float, vz_max: float) -> float:
    return float(np.clip(gain * (z_ref - z), -vz_max, vz_max))


class PurePursuit:
    """Follows one path (a polyline in the map frame) at a time."""

    def __init__(self, config: PursuitConfig):
        self.c = config
        self.path = np.zeros((0, 2))
        self._seg = 0            # segment index of the UAV's progress: never goes back
        self._cum = np.zeros(1)  # path length at each vertex

    def set_path(self, points) -> None:
        pts = np.asarray(points, float).reshape(-1, 2)
        if len(pts) == 0:
            raise ValueError("empty path")
        if len(pts) > 1:  # drop repeated vertices
            keep = np.r_[True, np.hypot(*np.diff(pts, axis=0).T) > 1e-9]
            pts = pts[keep]
        self.path = pts
        self._seg = 0
        seg_len = np.hypot(*np.diff(pts, axis=0).T) if len(pts) > 1 else np.zeros(0)
        self._cum = np.r_[0.0, np.cumsum(seg_len)]

    @property
    def goal(self) -> tuple[float, float]:
        return tuple(self.path[-1])

    def _project(self, p: np.ndarray) -> tuple[int, float]:
        """Closest point to p on the segments from the current one on (a short window ahead, so a
        path that doubles back is not skipped); returns (segment, parameter t in [0, 1])."""
        best = (self._seg, 0.0, math.inf)
        n = len(self.path) - 1
        for s in range(self._seg, n):
            a, b = self.path[s], self.path[s + 1]
            ab = b - a
            t = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-18), 0.0, 1.0))
            d = float(np.hypot(*(a + t * ab - p)))
            if d < best[2] - 1e-9:
                best = (s, t, d)
            # look no further than a few look-aheads of path beyond the first close segment
            if self._cum[s] - self._cum[self._seg] > 3 * self.c.lookahead_m + best[2]:
                break
        return best[0], best[1]

    def _lookahead_point(self, p: np.ndarray, seg: int, t: float) -> np.ndarray:
        """The first point beyond the projection where the path leaves the circle of radius L
        around p; the goal if the rest of the path is inside the circle."""
        L = self.c.lookahead_m
        for s in range(seg, len(self.path) - 1):
            a, b = self.path[s], self.path[s + 1]
            d = b - a
            f = a - p
            A = float(np.dot(d, d))
            B = 2.0 * float(np.dot(f, d))
            C = float(np.dot(f, f)) - L * L
            disc = B * B - 4 * A * C
            if disc < 0 or A < 1e-18:
                continue
            u = (-B + math.sqrt(disc)) / (2 * A)  # the exit of the circle
            lo = t if s == seg else 0.0
            if lo - 1e-12 <= u <= 1.0:
                return a + u * d
        return self.path[-1].copy()

    def step(self, x: float, y: float, z: float, z_ref: float,
             goal_velocity: tuple[float, float] = (0.0, 0.0)) -> Command:
        """Velocity command at the UAV's position (x, y, z). `goal_velocity` (of a moving goal) is
        added as feed-forward near the goal."""
        c = self.c
        p = np.array([x, y], float)
        vz = altitude_rate(z, z_ref, c.altitude_gain, c.vz_max_mps)
        goal = self.path[-1]
        goal_dist = float(np.hypot(*(goal - p)))
        if len(self.path) == 1:
            seg, t, remaining = 0, 0.0, goal_dist
            target = goal.copy()
        else:
            seg, t = self._project(p)
            self._seg = seg
            a, b = self.path[seg], self.path[seg + 1]
            along = self._cum[seg] + t * float(np.hypot(*(b - a)))
            remaining = max(float(self._cum[-1] - along), 0.0)
            # near the end, the distance left is at least the straight one
            remaining = max(remaining, goal_dist if remaining < c.lookahead_m else 0.0)
            target = self._lookahead_point(p, seg, t)
        d_target = float(np.hypot(*(target - p)))
        speed = min(c.speed_mps, math.sqrt(2.0 * c.accel_mps2 * remaining), c.goal_gain * remaining)
        if d_target > 1e-9:
            v = (target - p) / d_target * speed
        else:
            v = np.zeros(2)
        gv = np.asarray(goal_velocity, float)
        if np.any(gv):
            # moving goal: its velocity fades in over the last 2 look-aheads
            w = float(np.clip(1.0 - remaining / (2 * c.lookahead_m), 0.0, 1.0))
            v = v + w * gv
        n = float(np.hypot(*v))
        vmax = c.speed_mps + float(np.hypot(*gv))
        if n > vmax:
            v *= vmax / n
        reached = goal_dist <= c.goal_tolerance_m
        return Command(float(v[0]), float(v[1]), vz, remaining, goal_dist, reached, (float(target[0]),
                                                                                     float(target[1])))


def hold_velocity(x: float, y: float, z: float, hold: tuple[float, float, float], gain: float,
                  speed_max: float, altitude_gain: float, vz_max: float) -> tuple[float, float, float]:
    """A position loop on velocity setpoints (the FC's velocity mode does not hold a position by
    itself, TR §6.4): v = gain * (hold - p), clipped."""
    dx, dy = hold[0] - x, hold[1] - y
    vx, vy = gain * dx, gain * dy
    n = math.hypot(vx, vy)
    if n > speed_max:
        vx, vy = vx * speed_max / n, vy * speed_max / n
    return vx, vy, altitude_rate(z, hold[2], altitude_gain, vz_max)
