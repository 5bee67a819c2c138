"""Ground truth of a world for the exploration tests and benchmark (tests only: it reads the world
file, which no autonomy node does), and a synthetic stand-in for the mapper and costmap so that the
explorer's logic can run a whole exploration without the simulator.

- `truth_occupancy`: the arena's walls and boxes rasterised on a lattice anchored at the map
  origin; `reachable_truth`: the free cells a 0.15 m inscribed radius can reach from the Rover's
  start (the "reachable free space" the explored fraction is measured against).
- `SyntheticMapper`: a 360° LIDAR on that truth revealing free and occupied cells;
  `costmap_of`: the costmap's publisher table with costmap_2d's inflation (docs/mapping.md).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from py_nodes.exploration.grid import Grid, path_distances

INSCRIBED_M = 0.15      # half the Rover's 0.30 m hull width (docs/mapping.md)
INFLATION_M = 0.55
COST_SCALING = 10.0


def _inside_polygon(px: np.ndarray, py: np.ndarray, poly) -> np.ndarray:
    inside = np.zeros(px.shape, dtype=bool)
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        cond = (y0 > py) != (y1 > py)
        xi = x0 + (py - y0) * (x1 - x0) / np.where(y1 != y0, y1 - y0, 1e-12)
        inside ^= cond & (px < xi)
    return inside


def truth_occupancy(world, res: float, margin_m: float = 0.5) -> Grid:
    """Occupied (100) / free (0) cells over the arena and `margin_m` round it: walls 0.1 m thick
    just outside the arena (docs/sim.md), boxes by their footprints, beyond the walls occupied."""
    sx, sy = world.arena.size
    x0 = y0 = -math.ceil(margin_m / res) * res
    w, h = int(math.ceil((sx - 2 * x0) / res)), int(math.ceil((sy - 2 * y0) / res))
    cx = x0 + (np.arange(w) + 0.5) * res
    cy = y0 + (np.arange(h) + 0.5) * res
    px, py = np.meshgrid(cx, cy)
    occ = ~((px > 0) & (px < sx) & (py > 0) & (py < sy))
    for box in world.obstacles:
        occ |= _inside_polygon(px, py, box.corners_xy())
    return Grid(np.where(occ, 100, 0).astype(np.int16), res, x0, y0)


def reachable_truth(world, res: float = 0.05) -> Grid:
    """Truth grid with the reachable free cells 0, everything else 100: cells whose centre is more
    than the inscribed radius from every obstacle, connected to the Rover's start."""
    t = truth_occupancy(world, res)
    clearance = ndimage.distance_transform_edt(t.data == 0) * res
    ok = clearance > INSCRIBED_M
    sx, sy, _ = world.agents["rover1"].start
    dist = path_distances(ok, t.cell(sx, sy), res)
    return Grid(np.where(np.isfinite(dist), 0, 100).astype(np.int16), res, t.x0, t.y0)


def explored_truth_fraction(truth: Grid, known_free) -> float:
    """Share of the truth's reachable free cells whose centre lies on a known free cell of the
    grid `known_free` (an OccupancyGrid-like Grid: 0 <= value < 50 counts as free)."""
    ys, xs = np.nonzero(truth.data == 0)
    mx, my = truth.centre(xs, ys)
    g = known_free
    gx = np.floor((mx - g.x0) / g.resolution).astype(int)
    gy = np.floor((my - g.y0) / g.resolution).astype(int)
    h, w = g.shape
    inside = (gx >= 0) & (gx < w) & (gy >= 0) & (gy < h)
    v = np.full(xs.shape, -1)
    v[inside] = g.data[gy[inside], gx[inside]]
    return float(np.count_nonzero((v >= 0) & (v < 50))) / max(1, xs.size)


class SyntheticMapper:
    """A map that a 360° LIDAR reveals on the truth: each scan marks the cells along each beam
    free and its end cell occupied (no noise)."""

    def __init__(self, truth: Grid, beams: int = 360, range_m: float = 6.0):
        self.truth = truth
        self.known = np.full(truth.shape, -1, dtype=np.int16)
        self.beams, self.range_m = beams, range_m

    def scan(self, x: float, y: float) -> None:
        t = self.truth
        step = t.resolution * 0.5
        r = np.arange(0.0, self.range_m, step)
        a = np.linspace(-math.pi, math.pi, self.beams, endpoint=False)
        px = x + np.cos(a)[:, None] * r[None, :]
        py = y + np.sin(a)[:, None] * r[None, :]
        gx = np.floor((px - t.x0) / t.resolution).astype(int)
        gy = np.floor((py - t.y0) / t.resolution).astype(int)
        h, w = t.shape
        inside = (gx >= 0) & (gx < w) & (gy >= 0) & (gy < h)
        gx, gy = np.clip(gx, 0, w - 1), np.clip(gy, 0, h - 1)
        occ = (t.data[gy, gx] >= 100) | ~inside
        first = np.where(occ.any(axis=1), occ.argmax(axis=1), r.size)
        for b in range(self.beams):
            k = first[b]
            self.known[gy[b, :k], gx[b, :k]] = np.maximum(self.known[gy[b, :k], gx[b, :k]], 0)
            if k < r.size and inside[b, k]:
                self.known[gy[b, k], gx[b, k]] = 100

    def grid(self) -> Grid:
        return Grid(self.known.copy(), self.truth.resolution, self.truth.x0, self.truth.y0)


def costmap_of(known: Grid) -> Grid:
    """The costmap's published values for a known/unknown/occupied grid: 100 lethal, 99 within the
    inscribed radius, costmap_2d's exponential decay to the inflation radius mapped to 1..98,
    0 beyond, -1 unknown (unknown cells take no inflated cost, as costmap_2d)."""
    res = known.resolution
    lethal = known.data >= 100
    d = ndimage.distance_transform_edt(~lethal) * res if lethal.any() else np.full(known.shape, np.inf)
    out = np.zeros(known.shape, dtype=np.int16)
    band = (d > INSCRIBED_M) & (d <= INFLATION_M)
    cost = np.floor(252 * np.exp(-COST_SCALING * (d - INSCRIBED_M)))
    out[band] = (1 + np.floor(97 * (cost[band] - 1) / 251)).astype(np.int16)
    out[(d > 0) & (d <= INSCRIBED_M)] = 99
    out[lethal] = 100
    out[known.data < 0] = -1
    return Grid(out, res, known.x0, known.y0)


def synthetic_exploration(world, explorer, lidar_range_m: float = 4.0, max_steps: int = 400,
                          sweep_goals: int = 5, outcome=None) -> dict:
    """Runs `explorer` on `world` without the simulator: a SyntheticMapper at 10 cm, costmap_of it
    at each step, goals executed by moving the Rover straight to them (scanning every 0.5 m on the
    way) and reported as `outcome(goal)` (default: succeeded). Stops `sweep_goals` goals into the
    sweep. Returns the goals with the costmap value at each when sent, the truth fraction (against
    reachable_truth at 5 cm) after each goal, and the explorer."""
    truth = truth_occupancy(world, 0.1)
    rt = reachable_truth(world, 0.05)
    mapper = SyntheticMapper(truth, range_m=lidar_range_m)
    x, y, yaw = world.agents["rover1"].start
    now = 0.0
    explorer.on_pose((x, y, yaw))
    mapper.scan(x, y)
    explorer.on_costmap(costmap_of(mapper.grid()), now)
    explorer.start(now)
    goals, fractions = [], []
    completed_at = None

    def swept_enough() -> bool:
        return completed_at is not None and len(goals) - completed_at >= sweep_goals

    for _ in range(max_steps):
        now += 1.0
        cm = costmap_of(mapper.grid())
        explorer.on_costmap(cm, now)
        cmd = explorer.step(now)
        if explorer.complete and completed_at is None:
            completed_at = len(goals)
        if swept_enough():
            break
        if cmd is None or cmd.kind != "send":
            continue
        g = cmd.goal
        goals.append((g, cm.value_at(g.x, g.y)))
        result = outcome(g) if outcome else "succeeded"
        if result == "succeeded":
            n = max(1, int(math.hypot(g.x - x, g.y - y) / 0.5))
            for k in range(1, n + 1):
                mapper.scan(x + (g.x - x) * k / n, y + (g.y - y) * k / n)
            x, y = g.x, g.y
            yaw = g.yaw if g.yaw is not None else yaw
        explorer.on_pose((x, y, yaw))
        explorer.on_camera_pose((x, y, yaw))
        now += 5.0
        explorer.on_costmap(costmap_of(mapper.grid()), now)
        explorer.goal_done(now, result)
        fractions.append(explored_truth_fraction(rt, mapper.grid()))
    return {"goals": goals, "fractions": fractions, "completed_at_goal": completed_at,
            "truth_fraction": explored_truth_fraction(rt, mapper.grid()), "explorer": explorer,
            "map": mapper.grid()}
