"""Planar geometry of path following: a polyline path with arc length, projection of a point onto
it, points at an arc length, and a costmap grid (nav_msgs/OccupancyGrid values) for look-ups. No
rospy."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sar_common.frames import wrap_pi


@dataclass(frozen=True)
class Pose2D:
    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Projection:
    s: float            # arc length of the closest point [m]
    index: int          # its segment (points index, index + 1)
    x: float
    y: float
    cross_track: float  # signed distance to the path [m], positive = the point is left of it
    heading: float      # the path's direction there [rad]


class PathLine:
    """A path as a polyline (N >= 1 points) with cumulative arc length."""

    def __init__(self, xy):
        pts = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            raise ValueError("a path needs at least one point")
        keep = [0]  # drop repeated points (zero-length segments)
        for i in range(1, len(pts)):
            if np.hypot(*(pts[i] - pts[keep[-1]])) > 1e-6:
                keep.append(i)
        self.xy = pts[keep]
        seg = np.diff(self.xy, axis=0)
        self.seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.length = float(self.s[-1])

    def __len__(self) -> int:
        return len(self.xy)

    @property
    def end(self) -> tuple[float, float]:
        return float(self.xy[-1, 0]), float(self.xy[-1, 1])

    def heading_at_index(self, i: int) -> float:
        n = len(self.xy)
        if n < 2:
            return 0.0
        i = min(max(i, 0), n - 2)
        d = self.xy[i + 1] - self.xy[i]
        return math.atan2(d[1], d[0])

    def project(self, x: float, y: float, s_from: float = 0.0, s_to: float = math.inf) -> Projection:
        """The closest point of the path within arc lengths [s_from, s_to] (the search window
        keeps the projection from jumping to another pass of a path that returns on itself)."""
        n = len(self.xy)
        if n == 1:
            px, py = self.end
            return Projection(0.0, 0, px, py, 0.0, 0.0)
        lo = max(0, int(np.searchsorted(self.s, s_from, side="right")) - 1)
        hi = min(n - 1, int(np.searchsorted(self.s, s_to, side="right")))
        a = self.xy[lo:hi]
        d = self.xy[lo + 1:hi + 1] - a
        ln2 = np.maximum(self.seg_len[lo:hi] ** 2, 1e-12)
        t = np.clip(((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / ln2, 0.0, 1.0)
        cx, cy = a[:, 0] + t * d[:, 0], a[:, 1] + t * d[:, 1]
        dist2 = (cx - x) ** 2 + (cy - y) ** 2
        k = int(np.argmin(dist2))
        i = lo + k
        heading = math.atan2(d[k, 1], d[k, 0])
        # sign: z of (path direction) x (point - closest)
        cross = d[k, 0] * (y - cy[k]) - d[k, 1] * (x - cx[k])
        dist = math.sqrt(float(dist2[k]))
        return Projection(float(self.s[i] + t[k] * self.seg_len[i]), i, float(cx[k]), float(cy[k]),
                          math.copysign(dist, cross) if dist > 0 else 0.0, heading)

    def point_at(self, s: float) -> tuple[float, float]:
        """The point at arc length s, clamped to the path's ends."""
        if s <= 0.0 or len(self.xy) == 1:
            return float(self.xy[0, 0]), float(self.xy[0, 1])
        if s >= self.length:
            return self.end
        i = int(np.searchsorted(self.s, s, side="right")) - 1
        t = (s - self.s[i]) / self.seg_len[i]
        p = self.xy[i] + t * (self.xy[i + 1] - self.xy[i])
        return float(p[0]), float(p[1])

    def sample(self, s_from: float, s_to: float, step: float) -> np.ndarray:
        """Points every `step` metres from s_from to s_to (both included), shape (k, 2)."""
        s_to = min(s_to, self.length)
        if s_to <= s_from:
            return np.array([self.point_at(s_from)])
        ss = np.append(np.arange(s_from, s_to, step), s_to)
        return np.array([self.point_at(s) for s in ss])


def to_body(pose: Pose2D, x: float, y: float) -> tuple[float, float]:
    """A map point in the robot's frame (x forward, y left)."""
    dx, dy = x - pose.x, y - pose.y
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return c * dx + s * dy, -s * dx + c * dy


def angle_diff(a: float, b: float) -> float:
    return wrap_pi(a - b)


class CostGrid:
    """A costmap as nav_msgs/OccupancyGrid gives it (0 free .. 98 inflated, 99 inscribed,
    100 lethal, -1 unknown), row-major from the origin corner, axis-aligned."""

    def __init__(self, resolution: float, origin_x: float, origin_y: float, width: int, height: int, data,
                 stamp: float = 0.0):
        self.res = float(resolution)
        self.ox, self.oy = float(origin_x), float(origin_y)
        self.w, self.h = int(width), int(height)
        self.cells = np.asarray(data, dtype=np.int16).reshape(self.h, self.w)
        self.stamp = stamp

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        cx, cy = math.floor((x - self.ox) / self.res), math.floor((y - self.oy) / self.res)
        if 0 <= cx < self.w and 0 <= cy < self.h:
            return cx, cy
        return None

    def cost(self, x: float, y: float) -> int | None:
        """The cell's value at (x, y); None outside the grid."""
        c = self.cell(x, y)
        return None if c is None else int(self.cells[c[1], c[0]])

    def costs_at(self, pts: np.ndarray) -> np.ndarray:
        """Values at points (k, 2); -2 for points outside the grid."""
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        cx = np.floor((pts[:, 0] - self.ox) / self.res).astype(int)
        cy = np.floor((pts[:, 1] - self.oy) / self.res).astype(int)
        inside = (cx >= 0) & (cx < self.w) & (cy >= 0) & (cy < self.h)
        out = np.full(len(pts), -2, dtype=np.int16)
        out[inside] = self.cells[cy[inside], cx[inside]]
        return out


def distance_from_cost(value: int, inscribed_radius_m: float, cost_scaling_factor: float) -> float:
    """Distance to the nearest obstacle [m] that an inflated OccupancyGrid value implies, by
    inverting costmap_2d's inflation and publisher tables (docs/mapping.md): 100 → 0, 99 → within
    the inscribed radius, 1..98 → inscribed + ln(252 / cost) / k, 0 (or unknown) → inf."""
    if value >= 100:
        return 0.0
    if value >= 99:
        return inscribed_radius_m
    if value <= 0:
        return math.inf
    cost = 1.0 + (value - 1) * 251.0 / 97.0  # the publisher's 1 + floor(97 (c - 1) / 251), inverted
    return inscribed_radius_m + math.log(252.0 / cost) / cost_scaling_factor
