"""Frontier-based exploration (Yamauchi, "A frontier-based approach for autonomous exploration",
CIRA 1997; TR §5.4): frontier cells are known free cells next to unknown ones; 8-connected
frontier cells form a frontier, kept if it is at least `min_size_m` long; a frontier is chosen by
a cost of the path distance to it, its size and the heading change to face it; unreachable ones
are blacklisted until the map around them changes. No rospy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from py_nodes.exploration.grid import INSCRIBED, UNKNOWN, Grid, Reachability
from sar_common.frames import wrap_pi

_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = ndimage.generate_binary_structure(2, 2)


def frontier_mask(grid: Grid) -> np.ndarray:
    """Known cells below the inscribed cost with an unknown 4-neighbour (cells at the grid's edge
    count the outside as unknown)."""
    unknown = np.pad(grid.data == UNKNOWN, 1, constant_values=True)
    near_unknown = ndimage.binary_dilation(unknown, structure=_CROSS)[1:-1, 1:-1]
    free = (grid.data >= 0) & (grid.data < INSCRIBED)
    return free & near_unknown


@dataclass
class Frontier:
    cells: np.ndarray            # (n, 2) ix, iy
    size_m: float                # [m] extent: number of cells × resolution
    centroid: tuple[float, float]
    point: tuple[float, float]   # the frontier cell nearest to its centroid (on the frontier itself)
    goal: tuple[float, float] | None = None   # where the Rover is sent for it
    distance_m: float = math.inf              # path distance of the goal
    cost: float = math.inf
    unknown_cells: int = 0       # unknown cells of the map next to this frontier's own cells


def find_frontiers(grid: Grid, min_size_m: float) -> list[Frontier]:
    """The frontiers of `grid` of at least `min_size_m`, largest first."""
    mask = frontier_mask(grid)
    labels, n = ndimage.label(mask, structure=_SQUARE)
    if n == 0:
        return []
    out = []
    ys, xs = np.nonzero(labels)
    lab = labels[ys, xs]
    order = np.argsort(lab, kind="stable")
    xs, ys, lab = xs[order], ys[order], lab[order]
    bounds = np.searchsorted(lab, np.arange(1, n + 2))
    for k in range(n):
        cx, cy = xs[bounds[k]:bounds[k + 1]], ys[bounds[k]:bounds[k + 1]]
        size_m = cx.size * grid.resolution
        if size_m < min_size_m:
            continue
        mx, my = grid.centre(cx, cy)
        centroid = (float(mx.mean()), float(my.mean()))
        j = int(np.argmin((mx - centroid[0]) ** 2 + (my - centroid[1]) ** 2))
        out.append(Frontier(cells=np.stack([cx, cy], axis=1), size_m=size_m, centroid=centroid,
                            point=(float(mx[j]), float(my[j]))))
    out.sort(key=lambda f: -f.size_m)
    return out


@dataclass(frozen=True)
class CostWeights:
    """cost = distance_weight · path distance [m] − size_weight · size [m] + heading_weight ·
    |heading change| [rad]: near first (Yamauchi's nearest frontier), large ones preferred
    (more to see), and straight ahead before behind (a tracked Rover pays for each turn)."""
    distance: float = 1.0
    size: float = 0.5
    heading: float = 0.3


def frontier_cost(distance_m: float, size_m: float, heading_change_rad: float, w: CostWeights) -> float:
    return w.distance * distance_m - w.size * size_m + w.heading * abs(heading_change_rad)


def assign_goals(frontiers: list[Frontier], reach: Reachability, robot_pose: tuple[float, float, float],
                 weights: CostWeights, goal_radius_m: float, min_goal_distance_m: float = 0.0) -> None:
    """Gives each frontier its goal (the nearest goal cell to the frontier's point within
    `goal_radius_m`, else to any of its cells), path distance and cost; a frontier without a goal
    keeps cost inf. Goals closer to the Rover than `min_goal_distance_m` are refused: reaching them
    would not change the view."""
    rx, ry, ryaw = robot_pose
    for f in frontiers:
        goal = reach.goal_near(*f.point, goal_radius_m)
        if goal is None:
            # a long, curved frontier: try a few of its cells spread along it
            step = max(1, len(f.cells) // 8)
            for ix, iy in f.cells[::step]:
                x, y = reach.grid.centre(ix, iy)
                goal = reach.goal_near(float(x), float(y), goal_radius_m)
                if goal is not None:
                    break
        if goal is None:
            continue
        d = reach.distance_to(*goal)
        if not math.isfinite(d) or math.hypot(goal[0] - rx, goal[1] - ry) < min_goal_distance_m:
            continue
        heading = math.atan2(f.point[1] - ry, f.point[0] - rx)
        f.goal, f.distance_m = goal, d
        f.cost = frontier_cost(d, f.size_m, wrap_pi(heading - ryaw), weights)


@dataclass
class BlacklistEntry:
    x: float
    y: float
    known_cells: int     # known cells in the entry's window when it was made
    stamp: float


@dataclass
class Blacklist:
    """Frontiers the Rover failed to reach. An entry covers `radius_m` round the frontier's point;
    it expires when the number of known cells in its window has changed by `change_cells` (the map
    around it changed: a new view may have opened a way) or after `max_age_s` (0 = never)."""
    radius_m: float = 0.5
    change_cells: int = 10
    max_age_s: float = 0.0
    entries: list[BlacklistEntry] = field(default_factory=list)

    def _known(self, grid: Grid, x: float, y: float) -> int:
        r = max(1, int(math.ceil(self.radius_m / grid.resolution)))
        ix, iy = grid.cell(x, y)
        h, w = grid.shape
        sub = grid.data[max(0, iy - r):min(h, iy + r + 1), max(0, ix - r):min(w, ix + r + 1)]
        return int(np.count_nonzero(sub >= 0))

    def add(self, grid: Grid, x: float, y: float, stamp: float) -> None:
        self.entries.append(BlacklistEntry(x, y, self._known(grid, x, y), stamp))

    def update(self, grid: Grid, stamp: float) -> list[BlacklistEntry]:
        """Drops the entries whose surroundings changed (or that aged out); returns them."""
        keep, gone = [], []
        for e in self.entries:
            changed = abs(self._known(grid, e.x, e.y) - e.known_cells) >= self.change_cells
            old = self.max_age_s > 0 and stamp - e.stamp > self.max_age_s
            (gone if changed or old else keep).append(e)
        self.entries = keep
        return gone

    def covers(self, f: Frontier) -> bool:
        """A frontier is blacklisted if its point or goal lies within radius of an entry."""
        for e in self.entries:
            for p in (f.point, f.goal):
                if p is not None and math.hypot(p[0] - e.x, p[1] - e.y) <= self.radius_m:
                    return True
        return False

    def __len__(self) -> int:
        return len(self.entries)


def explored_fraction(grid: Grid, reachable_free: np.ndarray) -> tuple[float, int, int]:
    """Explored fraction of reachable space from the map alone: F / (F + U), with F the known
    free cells the Rover reaches (`reachable_free`) and U the unknown cells that can be reached
    through their frontiers: the unknown cells 4-connected (through unknown cells) to an unknown
    neighbour of a reachable frontier cell, counted only inside the bounding box of the known
    cells (the unknown beyond what any ray has touched is not counted: the arena is bounded,
    and before its walls are seen nothing says how far it goes). Returns (fraction, F, U)."""
    f_count = int(np.count_nonzero(reachable_free))
    if f_count == 0:
        return 0.0, 0, 0
    unknown = grid.data == UNKNOWN
    known_rows = np.nonzero(np.any(~unknown, axis=1))[0]
    known_cols = np.nonzero(np.any(~unknown, axis=0))[0]
    y_lo, y_hi, x_lo, x_hi = known_rows[0], known_rows[-1] + 1, known_cols[0], known_cols[-1] + 1
    box_unknown = np.zeros_like(unknown)
    box_unknown[y_lo:y_hi, x_lo:x_hi] = unknown[y_lo:y_hi, x_lo:x_hi]
    # seeds: unknown 4-neighbours of reachable free cells
    seeds = ndimage.binary_dilation(reachable_free, structure=_CROSS) & box_unknown
    if not seeds.any():
        return 1.0, f_count, 0
    labels, _ = ndimage.label(box_unknown, structure=_CROSS)
    hit = np.unique(labels[seeds])
    hit = hit[hit > 0]
    u_count = int(np.count_nonzero(np.isin(labels, hit)))
    return f_count / (f_count + u_count), f_count, u_count
