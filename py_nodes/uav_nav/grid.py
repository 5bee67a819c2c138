"""The UAV's planar maps: the operator's no-fly-zone map (map_server YAML + PNG, TR §6.7.2), and the
costmap built from it and the arena's walls with costmap_2d's inflation (Lu, Hershberger, Smart,
"Layered costmaps for context-sensitive navigation", IROS 2014). No rospy.

Cells are stored as nav_msgs/OccupancyGrid stores them: row 0 at the origin's y, column 0 at its x,
cell (i, j) covering [x0 + j res, x0 + (j + 1) res) x [y0 + i res, y0 + (i + 1) res).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# OccupancyGrid values of costmap_2d's publisher table (the C++ costmap publishes the same).
LETHAL = 100
INSCRIBED = 99
UNKNOWN = -1


@dataclass
class Grid:
    """A planar grid in the map frame; `data` int8 (or bool) [rows = y, cols = x]."""
    data: np.ndarray
    resolution: float
    origin: tuple[float, float]

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) [m]."""
        h, w = self.data.shape
        return (self.origin[0], self.origin[1], self.origin[0] + w * self.resolution,
                self.origin[1] + h * self.resolution)

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        j = math.floor((x - self.origin[0]) / self.resolution)
        i = math.floor((y - self.origin[1]) / self.resolution)
        h, w = self.data.shape
        return (i, j) if 0 <= i < h and 0 <= j < w else None

    def center(self, i: int, j: int) -> tuple[float, float]:
        return (self.origin[0] + (j + 0.5) * self.resolution, self.origin[1] + (i + 0.5) * self.resolution)

    def value(self, x: float, y: float, outside=None):
        c = self.cell(x, y)
        return outside if c is None else self.data[c]


def load_no_fly(yaml_path: str | Path) -> tuple[Grid, np.ndarray]:
    """The operator's no-fly map (map_server YAML + image, read by py_nodes/uav/nofly.py, which the
    offboard node's last-line check reads too) → (Grid of 0 free / 100 no-fly, bool `forbidden`).
    Its extent is the arena."""
    from py_nodes.uav.nofly import NoFlyMap

    m = NoFlyMap.load(yaml_path)
    forbidden = np.array(m.blocked, bool)
    return Grid(np.where(forbidden, LETHAL, 0).astype(np.int8), m.resolution, m.origin), forbidden


def inflate(lethal: np.ndarray, resolution: float, inscribed_radius_m: float, inflation_radius_m: float,
            cost_scaling_factor: float) -> np.ndarray:
    """costmap_2d's InflationLayer on a bool grid of lethal cells, with the exact Euclidean distance
    between cell centres, as OccupancyGrid values: 100 lethal, 99 inscribed, 1..98 decaying, 0."""
    from scipy.ndimage import distance_transform_edt

    if not lethal.any():
        return np.zeros(lethal.shape, np.int8)
    d = distance_transform_edt(~lethal) * resolution
    cost = np.zeros(lethal.shape, np.float64)
    band = (d > inscribed_radius_m) & (d <= inflation_radius_m)
    cost[band] = np.floor(252.0 * np.exp(-cost_scaling_factor * (d[band] - inscribed_radius_m)))
    out = np.where(cost > 0, 1 + np.floor(97.0 * (cost - 1) / 251.0), 0).astype(np.int8)
    out[(d > 0) & (d <= inscribed_radius_m)] = INSCRIBED
    out[lethal] = LETHAL
    return out


def build_costmap(no_fly: Grid, forbidden: np.ndarray, wall_padding_m: float, inscribed_radius_m: float,
                  inflation_radius_m: float, cost_scaling_factor: float) -> Grid:
    """The UAV's costmap: the no-fly map (which spans the arena) grown by `wall_padding_m` on every
    side; the zones (occupied or unknown cells) and the band outside the arena (the walls and
    beyond) lethal; all inflated."""
    pad = max(1, int(math.ceil(wall_padding_m / no_fly.resolution - 1e-9)))
    lethal = np.pad(forbidden, pad, mode="constant", constant_values=True)
    cost = inflate(lethal, no_fly.resolution, inscribed_radius_m, inflation_radius_m, cost_scaling_factor)
    origin = (no_fly.origin[0] - pad * no_fly.resolution, no_fly.origin[1] - pad * no_fly.resolution)
    return Grid(cost, no_fly.resolution, origin)


class Validity:
    """Where the UAV may be: inside the arena (the no-fly map's extent), outside the zones, and on
    a costmap cell cheaper than `max_cost` (outside the inscribed inflation by default)."""

    def __init__(self, no_fly: Grid, forbidden: np.ndarray, costmap: Grid | None = None,
                 max_cost: int = INSCRIBED - 1):
        self.no_fly, self.forbidden, self.costmap, self.max_cost = no_fly, forbidden, costmap, max_cost

    @property
    def arena(self) -> tuple[float, float, float, float]:
        return self.no_fly.extent

    def in_zone(self, x: float, y: float) -> bool:
        """Inside a no-fly zone (or outside the arena): the PNG's black pixels (TR §6.7.2)."""
        c = self.no_fly.cell(x, y)
        return c is None or bool(self.forbidden[c])

    def setpoint_ok(self, x: float, y: float, arena_margin_m: float) -> bool:
        """What the offboard node accepts as where a setpoint leads: inside the arena by the margin
        and outside the zones."""
        x0, y0, x1, y1 = self.arena
        m = arena_margin_m
        inside = x0 + m <= x <= x1 - m and y0 + m <= y <= y1 - m
        return inside and not self.in_zone(x, y)

    def __call__(self, x: float, y: float) -> bool:
        if self.in_zone(x, y):
            return False
        if self.costmap is None:
            return True
        v = self.costmap.value(x, y, outside=LETHAL)
        return 0 <= v <= self.max_cost

    def segment_free(self, a, b, step_m: float | None = None) -> bool:
        """Every point of the straight segment a → b is valid (sampled at half a cell)."""
        step = step_m or self.no_fly.resolution / 2
        n = max(1, int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / step)))
        return all(self(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n + 1))

    def nearest_valid(self, x: float, y: float, max_radius_m: float = 20.0) -> tuple[float, float] | None:
        """The valid cell centre nearest to (x, y) (the point itself if valid); None if none within
        max_radius_m. Searches the costmap's (or the no-fly map's) cells."""
        if self(x, y):
            return (x, y)
        g = self.costmap or self.no_fly
        ok = np.zeros(g.shape, bool)
        if self.costmap is not None:
            ok = (g.data >= 0) & (g.data <= self.max_cost)
        else:
            ok = ~self.forbidden
        ii, jj = np.nonzero(ok)
        if len(ii) == 0:
            return None
        cx = g.origin[0] + (jj + 0.5) * g.resolution
        cy = g.origin[1] + (ii + 0.5) * g.resolution
        d2 = (cx - x) ** 2 + (cy - y) ** 2
        for k in np.argsort(d2):
            if d2[k] > max_radius_m ** 2:
                return None
            if self(cx[k], cy[k]):
                return (float(cx[k]), float(cy[k]))
        return None
