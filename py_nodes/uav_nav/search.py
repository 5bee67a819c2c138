"""The UAV's search pattern (TR §6.8): an S-shaped sweep (boustrophedon) over the arena whose line
spacing follows from the downward camera's footprint at the flight altitude; a waypoint inside a
no-fly zone is moved 1 m at a time until it is valid (TR §6.7.2). The legs between waypoints are
planned by the grid planner, i.e. around the zones, not across them. Also the coverage of a
flown trajectory by the camera footprint (for reports and tests). No rospy.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Footprint:
    """The floor seen by a level downward camera, in the body frame: `along_x_m` along the body's
    x (the image's vertical: image top = front), `along_y_m` along its y (the image's width)."""
    along_x_m: float
    along_y_m: float

    def extents(self, angle_rad: float) -> tuple[float, float]:
        """(along, across) a line at `angle_rad` from the body's x: the footprint's projections.
        Swept along the line, the footprint covers a band as wide as its projection across it."""
        c, s = abs(math.cos(angle_rad)), abs(math.sin(angle_rad))
        return (self.along_x_m * c + self.along_y_m * s, self.along_x_m * s + self.along_y_m * c)


def camera_footprint(height_m: float, hfov_rad: float, vfov_rad: float) -> Footprint:
    """Footprint of a pinhole camera looking straight down from `height_m` above the floor, image
    top towards the body's front (the simulator's and the report's UAV camera)."""
    if height_m <= 0:
        raise ValueError("the camera must be above the floor")
    return Footprint(2 * height_m * math.tan(vfov_rad / 2), 2 * height_m * math.tan(hfov_rad / 2))


def fov_from_intrinsics(width: int, height: int, fx: float, fy: float) -> tuple[float, float]:
    """(hfov, vfov) [rad] of a pinhole camera_info: 2 atan(w / 2 f)."""
    return 2 * math.atan(width / (2 * fx)), 2 * math.atan(height / (2 * fy))


def push_out(point: tuple[float, float], valid: Callable[[float, float], bool], step_m: float = 1.0,
             directions: Iterable[tuple[float, float]] = ((1, 0), (-1, 0), (0, 1), (0, -1)),
             max_steps: int = 20) -> tuple[float, float] | None:
    """TR §6.7.2: a waypoint in a no-fly zone is tried again one metre away, and so on until it is
    valid. The k-th try is k * step_m from the original along each of `directions` in turn (the
    first direction first: the sweep passes the line's own direction, so a waypoint slides along
    its line before it leaves it); also the diagonals at that distance. None if none within
    max_steps."""
    if valid(*point):
        return point
    dirs = [np.asarray(d, float) / math.hypot(*d) for d in directions]
    dirs += [(a + b) / math.hypot(*(a + b)) for i, a in enumerate(dirs) for b in dirs[i + 1:]
             if math.hypot(*(a + b)) > 1e-9]
    for k in range(1, max_steps + 1):
        for d in dirs:
            q = (point[0] + d[0] * k * step_m, point[1] + d[1] * k * step_m)
            if valid(*q):
                return (float(q[0]), float(q[1]))
    return None


@dataclass(frozen=True)
class SweepConfig:
    overlap_m: float = 0.4          # [m] adjacent bands overlap by this (and reach this far past the walls)
    wall_clearance_m: float = 0.5   # [m] lines and line ends at least this far from the arena's edge
    push_step_m: float = 1.0        # [m] TR 6.7.2


def sweep_lines(arena: tuple[float, float, float, float], footprint: Footprint, yaw_rad: float,
                axis: str, config: SweepConfig) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The S-pattern's lines over the arena (x_min, y_min, x_max, y_max) along `axis` ('x' or 'y'),
    as (start, end) pairs in the order flown, alternating direction; no zone handling."""
    x0, y0, x1, y1 = arena
    angle = 0.0 if axis == "x" else math.pi / 2
    along, across = footprint.extents(yaw_rad - angle)
    # along the line: a line reaching u covers to u + along/2; across: a band of `across`
    (a0, a1), (c0, c1) = ((x0, x1), (y0, y1)) if axis == "x" else ((y0, y1), (x0, x1))
    edge_along = max(config.wall_clearance_m, along / 2 - config.overlap_m)
    edge_across = max(config.wall_clearance_m, across / 2 - config.overlap_m)
    u0, u1 = a0 + edge_along, a1 - edge_along
    if u1 < u0:
        u0 = u1 = (a0 + a1) / 2
    w0, w1 = c0 + edge_across, c1 - edge_across
    if w1 <= w0:
        ws = [(c0 + c1) / 2]
    else:
        spacing = max(across - config.overlap_m, 0.1)
        n = int(math.ceil((w1 - w0) / spacing - 1e-9)) + 1
        ws = list(np.linspace(w0, w1, n))
    lines = []
    for k, w in enumerate(ws):
        s, e = (u0, u1) if k % 2 == 0 else (u1, u0)
        lines.append(((s, w), (e, w)) if axis == "x" else ((w, s), (w, e)))
    return lines


def sweep_waypoints(arena, footprint: Footprint, yaw_rad: float, valid: Callable[[float, float], bool],
                    start: tuple[float, float] | None = None, axis: str = "auto",
                    config: SweepConfig = SweepConfig()) -> list[tuple[float, float]]:
    """The S-pattern as waypoints: each line's two ends, each moved out of no-fly zones by
    `push_out` (along its line first), dropped if no valid place is found. `axis` 'auto' sweeps
    along the arena's longer side; of the four ways to fly it (which corner first), the one
    starting nearest `start`."""
    x0, y0, x1, y1 = arena
    if axis == "auto":
        axis = "x" if (x1 - x0) >= (y1 - y0) else "y"
    lines = sweep_lines(arena, footprint, yaw_rad, axis, config)
    flipped = [(e, s) for s, e in lines]
    variants = [lines, flipped, lines[::-1], flipped[::-1]]  # the four corners to start from
    if start is not None:
        variants.sort(key=lambda seq: math.hypot(seq[0][0][0] - start[0], seq[0][0][1] - start[1]))
    seq = variants[0]
    out: list[tuple[float, float]] = []
    for s, e in seq:
        d = np.subtract(e, s)
        n = math.hypot(*d)
        u = (d / n) if n > 1e-9 else np.array([1.0, 0.0])
        # slide towards the line's other end first, then away, then across
        dirs_s = (tuple(u), tuple(-u), (-u[1], u[0]), (u[1], -u[0]))
        dirs_e = (tuple(-u), tuple(u), (-u[1], u[0]), (u[1], -u[0]))
        for p, dirs in ((s, dirs_s), (e, dirs_e)):
            q = push_out(p, valid, config.push_step_m, dirs)
            if q is not None and (not out or math.hypot(q[0] - out[-1][0], q[1] - out[-1][1]) > 1e-6):
                out.append((float(q[0]), float(q[1])))
    return out


class CoverageGrid:
    """The arena's cells outside the no-fly zones, and which of them a camera footprint has seen."""

    def __init__(self, arena, resolution_m: float, allowed: Callable[[float, float], bool]):
        x0, y0, x1, y1 = arena
        self.x0, self.y0, self.res = x0, y0, resolution_m
        self.nx = int(round((x1 - x0) / resolution_m))
        self.ny = int(round((y1 - y0) / resolution_m))
        xs = x0 + (np.arange(self.nx) + 0.5) * resolution_m
        ys = y0 + (np.arange(self.ny) + 0.5) * resolution_m
        self.cx, self.cy = np.meshgrid(xs, ys)
        self.allowed = np.vectorize(lambda x, y: bool(allowed(x, y)))(self.cx, self.cy)
        self.seen = np.zeros_like(self.allowed)

    def add_quad(self, corners) -> None:
        """Marks the cells whose centres lie in the convex quadrilateral `corners` (4 x 2, in order)."""
        q = np.asarray(corners, float)
        lo, hi = q.min(axis=0), q.max(axis=0)
        j0 = max(0, int((lo[0] - self.x0) / self.res))
        j1 = min(self.nx, int((hi[0] - self.x0) / self.res) + 1)
        i0 = max(0, int((lo[1] - self.y0) / self.res))
        i1 = min(self.ny, int((hi[1] - self.y0) / self.res) + 1)
        if j1 <= j0 or i1 <= i0:
            return
        px, py = self.cx[i0:i1, j0:j1], self.cy[i0:i1, j0:j1]
        inside = np.ones(px.shape, bool)
        sign = None
        for k in range(len(q)):
            a, b = q[k], q[(k + 1) % len(q)]
            cr = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
            if sign is None:
                sign = 1.0 if np.cross(q[1] - q[0], q[2] - q[1]) >= 0 else -1.0
            inside &= sign * cr >= 0
        self.seen[i0:i1, j0:j1] |= inside

    def add_view(self, x: float, y: float, z: float, yaw: float, hfov: float, vfov: float,
                 roll: float = 0.0, pitch: float = 0.0) -> None:
        """The floor a downward camera at (x, y, z) sees (image top = body front), with the body's
        attitude: its image corners' rays intersected with the floor."""
        if z <= 0.05:
            return
        from sar_common.frames import euler_to_matrix
        r = euler_to_matrix(roll, pitch, yaw)
        tx, ty = math.tan(vfov / 2), math.tan(hfov / 2)
        corners = []
        for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            ray = r @ np.array([sx * tx, sy * ty, -1.0])
            if ray[2] >= -1e-6:
                return
            t = z / -ray[2]
            corners.append((x + t * ray[0], y + t * ray[1]))
        self.add_quad(corners)

    @property
    def fraction(self) -> float:
        n = int(self.allowed.sum())
        return float((self.seen & self.allowed).sum()) / n if n else 1.0
