"""A 2D grid in the map frame as nav_msgs/OccupancyGrid holds it, and the searches on it that the
explorer and the follower share: which cells the Rover can reach, how far they are along the grid,
and the nearest cell a goal may be sent to. No rospy.

Cell values are OccupancyGrid's: -1 unknown, 0 free, 1..98 inflated cost, 99 inscribed, 100
lethal (the costmap's publisher table, docs/mapping.md). Cell (ix, iy) is `data[iy, ix]` and
covers [x0 + ix res, x0 + (ix + 1) res) x [y0 + iy res, y0 + (iy + 1) res); the grid is taken as not
rotated (the costmaps never are).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

UNKNOWN = -1
INSCRIBED = 99
LETHAL = 100
SQRT2 = math.sqrt(2.0)


@dataclass
class Grid:
    data: np.ndarray        # int8/int16 (height, width)
    resolution: float       # [m] per cell
    x0: float               # [m] map x of the corner of cell (0, 0)
    y0: float

    @classmethod
    def from_flat(cls, flat, width: int, height: int, resolution: float, x0: float, y0: float) -> Grid:
        return cls(np.asarray(flat, dtype=np.int16).reshape(height, width), resolution, x0, y0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """(ix, iy) of a map point (may lie outside the grid)."""
        r = self.resolution
        return int(math.floor((x - self.x0) / r)), int(math.floor((y - self.y0) / r))

    def inside(self, ix: int, iy: int) -> bool:
        h, w = self.data.shape
        return 0 <= ix < w and 0 <= iy < h

    def centre(self, ix, iy):
        """Map (x, y) of a cell's centre (scalars or arrays)."""
        r = self.resolution
        return self.x0 + (np.asarray(ix) + 0.5) * r, self.y0 + (np.asarray(iy) + 0.5) * r

    def value_at(self, x: float, y: float) -> int:
        """The cell value at a map point; UNKNOWN outside the grid."""
        ix, iy = self.cell(x, y)
        return int(self.data[iy, ix]) if self.inside(ix, iy) else UNKNOWN

    def known(self) -> np.ndarray:
        return self.data >= 0

    def line_of_sight(self, a: tuple[float, float], b: tuple[float, float], blocking: int = LETHAL) -> bool:
        """No cell of at least `blocking` on the segment a → b (sampled every half cell; cells
        outside the grid do not block)."""
        n = max(1, int(math.ceil(2.0 * math.hypot(b[0] - a[0], b[1] - a[1]) / self.resolution)))
        t = np.linspace(0.0, 1.0, n + 1)
        r = self.resolution
        ix = np.floor((a[0] + (b[0] - a[0]) * t - self.x0) / r).astype(int)
        iy = np.floor((a[1] + (b[1] - a[1]) * t - self.y0) / r).astype(int)
        h, w = self.data.shape
        ok = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        return not np.any(self.data[iy[ok], ix[ok]] >= blocking)

    def traversable(self) -> np.ndarray:
        """Cells the Rover's centre may cross: known and below the inscribed radius."""
        return (self.data >= 0) & (self.data < INSCRIBED)


def path_distances(traversable: np.ndarray, start: tuple[int, int], resolution: float) -> np.ndarray:
    """[m] 8-connected Dijkstra distances from `start` (ix, iy) over `traversable` cells; inf where
    not reached. A diagonal step needs both side cells traversable (no corner cutting).

    The grid is handed to scipy's compiled Dijkstra as a graph of its cells: ~30 ms on a 260 x 220
    costmap against ~230 ms for the same search in Python, which was most of the explorer's and
    the Rover agent's CPU."""
    h, w = traversable.shape
    dist = np.full((h, w), np.inf)
    sx, sy = start
    if not (0 <= sx < w and 0 <= sy < h) or not traversable[sy, sx]:
        return dist
    t = np.asarray(traversable, dtype=bool)
    idx = np.arange(h * w).reshape(h, w)
    a, b, step = [], [], []

    def edges(ok, src, dst, length):
        a.append(src[ok])
        b.append(dst[ok])
        step.append(np.full(int(ok.sum()), length))

    edges(t[:, :-1] & t[:, 1:], idx[:, :-1], idx[:, 1:], 1.0)        # x + 1
    edges(t[:-1, :] & t[1:, :], idx[:-1, :], idx[1:, :], 1.0)        # y + 1
    square = t[:-1, :-1] & t[1:, 1:] & t[:-1, 1:] & t[1:, :-1]       # a diagonal's four cells
    edges(square, idx[:-1, :-1], idx[1:, 1:], SQRT2)                 # x + 1, y + 1
    edges(square, idx[:-1, 1:], idx[1:, :-1], SQRT2)                 # x - 1, y + 1
    src, dst, length = np.concatenate(a + b), np.concatenate(b + a), np.concatenate(step + step)
    graph = csr_matrix((length, (src, dst)), shape=(h * w, h * w))
    return dijkstra(graph, directed=True, indices=sy * w + sx).reshape(h, w) * resolution


def nearest_cell(mask: np.ndarray, ix: int, iy: int, max_cells: int) -> tuple[int, int] | None:
    """The cell of `mask` nearest (Euclidean) to (ix, iy) within `max_cells`, or None."""
    h, w = mask.shape
    x_lo, x_hi = max(0, ix - max_cells), min(w, ix + max_cells + 1)
    y_lo, y_hi = max(0, iy - max_cells), min(h, iy + max_cells + 1)
    if x_lo >= x_hi or y_lo >= y_hi:
        return None
    sub = mask[y_lo:y_hi, x_lo:x_hi]
    ys, xs = np.nonzero(sub)
    if xs.size == 0:
        return None
    xs, ys = xs + x_lo, ys + y_lo
    d2 = (xs - ix) ** 2 + (ys - iy) ** 2
    k = int(np.argmin(d2))
    if d2[k] > max_cells * max_cells:
        return None
    return int(xs[k]), int(ys[k])


class Reachability:
    """Distances from the Rover over a costmap, and the cells goals may be sent to.

    A goal cell is known, reached from the Rover over traversable cells, and no costlier than
    `goal_max_cost` (0 = outside the inflation altogether: TR §8.2.1's goals "in an inflation
    layer close to a wall" that got the Rover stuck)."""

    def __init__(self, costmap: Grid, robot_xy: tuple[float, float], goal_max_cost: int = 0,
                 start_search_m: float = 0.5):
        self.grid = costmap
        trav = costmap.traversable()
        ix, iy = costmap.cell(*robot_xy)
        # the Rover's own cell may lie in the inscribed band (after pushing a wall) or be unknown
        # (just started): start from the nearest traversable cell
        start = nearest_cell(trav, ix, iy, max(1, int(round(start_search_m / costmap.resolution))))
        self.start = start
        self.dist = (path_distances(trav, start, costmap.resolution) if start is not None
                     else np.full(costmap.shape, np.inf))
        self.goal_ok = (np.isfinite(self.dist) & (costmap.data >= 0) & (costmap.data <= goal_max_cost))

    def reachable(self) -> np.ndarray:
        return np.isfinite(self.dist)

    def goal_near(self, x: float, y: float, radius_m: float) -> tuple[float, float] | None:
        """Map (x, y) of the goal cell nearest to a point within `radius_m`, or None."""
        ix, iy = self.grid.cell(x, y)
        c = nearest_cell(self.goal_ok, ix, iy, max(0, int(math.ceil(radius_m / self.grid.resolution))))
        if c is None:
            return None
        cx, cy = self.grid.centre(*c)
        return float(cx), float(cy)

    def distance_to(self, x: float, y: float) -> float:
        ix, iy = self.grid.cell(x, y)
        return float(self.dist[iy, ix]) if self.grid.inside(ix, iy) else math.inf
