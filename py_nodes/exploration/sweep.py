"""The second search pattern (TR §8.2): once the map is explored, the Rover sweeps the explored
free space with its forward camera. A coverage lattice records which free cells the camera has
seen (within its horizontal field of view and useful range, with line of sight over the costmap);
the next goal is the pose (position and heading) that sees the most unseen free area per path
length, the next-best-view utility of González-Baños & Latombe ("Navigation strategies for
exploring indoor environments", IJRR 2002): gain · exp(−λ · path length). No rospy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from py_nodes.exploration.grid import LETHAL, Grid, Reachability


@dataclass(frozen=True)
class CameraModel:
    hfov_rad: float = math.radians(62.2)   # the simulator's and the RPi camera v2's
    range_m: float = 3.5                   # the tracker's useful range (docs/vision.md: < 0.3 m to ~4 m)
    min_range_m: float = 0.3               # closer, a person's bottom leaves the image


class CameraCoverage:
    """Seen free space on a lattice of `resolution` anchored at the map origin."""

    def __init__(self, camera: CameraModel, resolution: float = 0.2):
        self.camera = camera
        self.res = resolution
        self.seen: set[tuple[int, int]] = set()

    # --------------------------------------------------------------------------------- geometry
    def _disk(self, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
        """Lattice indices (i, j) of the cells whose centres lie within range of (x, y)."""
        r = self.camera.range_m
        i = np.arange(math.floor((x - r) / self.res), math.floor((x + r) / self.res) + 1)
        j = np.arange(math.floor((y - r) / self.res), math.floor((y + r) / self.res) + 1)
        ii, jj = np.meshgrid(i, j)
        ii, jj = ii.ravel(), jj.ravel()
        cx, cy = (ii + 0.5) * self.res, (jj + 0.5) * self.res
        d = np.hypot(cx - x, cy - y)
        keep = (d <= r) & (d >= self.camera.min_range_m)
        return ii[keep], jj[keep]

    def _line_of_sight(self, costmap: Grid, x: float, y: float, ii: np.ndarray, jj: np.ndarray) -> np.ndarray:
        """For each lattice cell, whether the straight line from (x, y) to its centre crosses no
        lethal costmap cell (and the centre itself is known and not lethal)."""
        cx, cy = (ii + 0.5) * self.res, (jj + 0.5) * self.res
        step = costmap.resolution * 0.5
        n = max(2, int(math.ceil(self.camera.range_m / step)) + 1)
        t = np.linspace(0.0, 1.0, n)[None, :]
        # sample only up to each target's own distance
        px = x + (cx - x)[:, None] * t
        py = y + (cy - y)[:, None] * t
        gx = np.floor((px - costmap.x0) / costmap.resolution).astype(np.int64)
        gy = np.floor((py - costmap.y0) / costmap.resolution).astype(np.int64)
        h, w = costmap.shape
        inside = (gx >= 0) & (gx < w) & (gy >= 0) & (gy < h)
        vals = np.full(gx.shape, -1, dtype=np.int16)
        vals[inside] = costmap.data[gy[inside], gx[inside]]
        blocked = np.any(vals >= LETHAL, axis=1)
        end = vals[:, -1]
        return ~blocked & (end >= 0)

    def visible_round(self, costmap: Grid, x: float, y: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lattice cells within range of (x, y) in line of sight, all round, with their bearings."""
        ii, jj = self._disk(x, y)
        if ii.size == 0:
            return ii, jj, np.zeros(0)
        los = self._line_of_sight(costmap, x, y, ii, jj)
        ii, jj = ii[los], jj[los]
        bearing = np.arctan2((jj + 0.5) * self.res - y, (ii + 0.5) * self.res - x)
        return ii, jj, bearing

    def visible(self, costmap: Grid, pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
        """Lattice cells the camera sees from `pose` (x, y, yaw of the camera)."""
        ii, jj, bearing = self.visible_round(costmap, pose[0], pose[1])
        keep = in_fov(bearing, pose[2], self.camera.hfov_rad)
        return ii[keep], jj[keep]

    def observe(self, costmap: Grid, pose: tuple[float, float, float]) -> int:
        """Marks what the camera sees from `pose`; returns the number of newly seen cells."""
        ii, jj = self.visible(costmap, pose)
        before = len(self.seen)
        self.seen.update(zip(ii.tolist(), jj.tolist(), strict=True))
        return len(self.seen) - before

    # ------------------------------------------------------------------------------- bookkeeping
    def free_cells(self, costmap: Grid, reachable: np.ndarray | None = None) -> set[tuple[int, int]]:
        """Lattice cells whose centre is a known, non-lethal costmap cell (persons walk there),
        optionally only those in `reachable` (a costmap-shaped mask)."""
        h, w = costmap.shape
        x1, y1 = costmap.x0 + w * costmap.resolution, costmap.y0 + h * costmap.resolution
        i = np.arange(math.ceil(costmap.x0 / self.res), math.floor(x1 / self.res))
        j = np.arange(math.ceil(costmap.y0 / self.res), math.floor(y1 / self.res))
        ii, jj = np.meshgrid(i, j)
        ii, jj = ii.ravel(), jj.ravel()
        gx = np.floor(((ii + 0.5) * self.res - costmap.x0) / costmap.resolution).astype(np.int64)
        gy = np.floor(((jj + 0.5) * self.res - costmap.y0) / costmap.resolution).astype(np.int64)
        ok = (gx >= 0) & (gx < w) & (gy >= 0) & (gy < h)
        ii, jj, gx, gy = ii[ok], jj[ok], gx[ok], gy[ok]
        v = costmap.data[gy, gx]
        keep = (v >= 0) & (v < LETHAL)
        if reachable is not None:
            keep &= reachable[gy, gx]
        return set(zip(ii[keep].tolist(), jj[keep].tolist(), strict=True))

    def swept_fraction(self, free: set[tuple[int, int]]) -> float:
        return len(free & self.seen) / len(free) if free else 0.0

    def reset(self) -> None:
        self.seen.clear()


def in_fov(bearing: np.ndarray, yaw: float, hfov_rad: float) -> np.ndarray:
    d = (bearing - yaw + math.pi) % (2 * math.pi) - math.pi
    return np.abs(d) <= hfov_rad / 2


@dataclass
class SweepGoal:
    x: float
    y: float
    yaw: float
    gain_cells: int
    distance_m: float
    utility: float


def choose_sweep_goal(coverage: CameraCoverage, costmap: Grid, reach: Reachability,
                      free: set[tuple[int, int]], spacing_m: float = 0.5, headings: int = 8,
                      distance_decay_per_m: float = 0.3, min_gain_cells: int = 3,
                      camera_offset_m: float = 0.19) -> SweepGoal | None:
    """The candidate pose with the highest gain · exp(−λ · path length), where gain is the number
    of unseen free lattice cells the camera would see there. Candidates: goal cells of `reach` on a
    `spacing_m` lattice, `headings` headings each. None if no candidate gains `min_gain_cells`."""
    unseen = free - coverage.seen
    if len(unseen) < min_gain_cells:
        return None
    g = costmap
    step = max(1, int(round(spacing_m / g.resolution)))
    ys, xs = np.nonzero(reach.goal_ok[::step, ::step])
    xs, ys = xs * step, ys * step
    best = None
    unseen_arr = np.array(sorted(unseen))
    reach_r = coverage.camera.range_m + camera_offset_m
    for ix, iy in zip(xs.tolist(), ys.tolist(), strict=True):
        cx, cy = (float(v) for v in g.centre(ix, iy))
        decay = math.exp(-distance_decay_per_m * float(reach.dist[iy, ix]))
        near = np.count_nonzero(np.hypot((unseen_arr[:, 0] + 0.5) * coverage.res - cx,
                                         (unseen_arr[:, 1] + 0.5) * coverage.res - cy) <= reach_r)
        if near < min_gain_cells or near * decay <= (best.utility if best else 0.0):
            continue   # even seeing every unseen cell in range would not beat the best
        # one line-of-sight pass from the position, then each heading's sector of it (the camera's
        # 0.19 m offset ahead of the position is neglected here)
        ii, jj, bearing = coverage.visible_round(g, cx, cy)
        if ii.size == 0:
            continue
        new = np.array([(i, j) in unseen for i, j in zip(ii.tolist(), jj.tolist(), strict=True)])
        if np.count_nonzero(new) < min_gain_cells:
            continue
        b_new = bearing[new]
        for k in range(headings):
            yaw = -math.pi + 2 * math.pi * k / headings
            gain = int(np.count_nonzero(in_fov(b_new, yaw, coverage.camera.hfov_rad)))
            utility = gain * decay
            if gain >= min_gain_cells and (best is None or utility > best.utility):
                best = SweepGoal(cx, cy, yaw, gain, float(reach.dist[iy, ix]), utility)
    return best
