"""Test support: an 8-connected grid A* on an OccupancyGrid costmap (no rospy), the stand-in for the
Rover's planner in navigation tests. Cells at or above `lethal` (99 = inscribed) and unknown cells
(with `unknown_ok` false) are blocked; other cells cost 1 + cost_weight * value / 98 per metre. The
cell path is shortened by line-of-sight (a straight stretch is kept while every cell it crosses
costs no more than the path's own cells plus `los_slack`) and sampled every 5 cm."""
from __future__ import annotations

import heapq
import math

import numpy as np


def astar(cells: np.ndarray, start: tuple[int, int], goal: tuple[int, int], lethal: int = 99,
          cost_weight: float = 3.0, unknown_ok: bool = True) -> list[tuple[int, int]] | None:
    h, w = cells.shape
    blocked = (cells >= lethal) | ((cells < 0) & (not unknown_ok))
    penalty = 1.0 + cost_weight * np.clip(cells, 0, 98) / 98.0
    sx, sy = start
    gx, gy = goal
    if blocked[gy, gx]:
        return None
    g = np.full((h, w), np.inf)
    parent = {}
    g[sy, sx] = 0.0
    heap = [(math.hypot(gx - sx, gy - sy), 0.0, sx, sy)]
    r2 = math.sqrt(2)
    moves = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0), (1, 1, r2), (1, -1, r2), (-1, 1, r2),
             (-1, -1, r2)]
    while heap:
        _, gc, x, y = heapq.heappop(heap)
        if (x, y) == (gx, gy):
            out = [(x, y)]
            while (x, y) in parent:
                x, y = parent[(x, y)]
                out.append((x, y))
            return out[::-1]
        if gc > g[y, x]:
            continue
        for dx, dy, step in moves:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
                continue
            ng = gc + step * penalty[ny, nx]
            if ng < g[ny, nx]:
                g[ny, nx] = ng
                parent[(nx, ny)] = (x, y)
                heapq.heappush(heap, (ng + math.hypot(gx - nx, gy - ny), ng, nx, ny))
    return None


def free_nearest(cells: np.ndarray, c: tuple[int, int], lethal: int, radius: int) -> tuple[int, int] | None:
    """The nearest cell below `lethal` (unknown included) within `radius` cells (c itself if free)."""
    h, w = cells.shape
    best = None
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            x, y = c[0] + dx, c[1] + dy
            if 0 <= x < w and 0 <= y < h and cells[y, x] < lethal:
                d = dx * dx + dy * dy
                if best is None or d < best[0]:
                    best = (d, (x, y))
    return None if best is None else best[1]


def line_cells(a, b):
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    return {(int(round(a[0] + (b[0] - a[0]) * t)), int(round(a[1] + (b[1] - a[1]) * t)))
            for t in np.linspace(0.0, 1.0, n + 1)}


def shortcut(cells: np.ndarray, path: list[tuple[int, int]], max_cost: int) -> list[tuple[int, int]]:
    """Line-of-sight shortening: from each kept cell, the farthest later cell seen through cells
    of at most max_cost (unknown counts as free)."""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and any(cells[y, x] > max_cost for x, y in line_cells(path[i], path[j])):
            j -= 1
        out.append(path[j])
        i = j
    return out


def plan(cells, res, ox, oy, start_xy, goal_xy, lethal=99, los_max_cost=30):
    """A path [(x, y), ...] in metres from start to goal, or (None, reason)."""
    h, w = cells.shape

    def cell(p):
        return (min(max(int(math.floor((p[0] - ox) / res)), 0), w - 1),
                min(max(int(math.floor((p[1] - oy) / res)), 0), h - 1))
    s, g = cell(start_xy), cell(goal_xy)
    work = cells.copy()
    # the start may lie in inflation (a wedged Rover): let it leave through its neighbourhood
    sr = 3
    ys, xs = np.ogrid[:h, :w]
    near = (xs - s[0]) ** 2 + (ys - s[1]) ** 2 <= sr * sr
    work[near & (work < 100) & (work >= lethal)] = 98
    g2 = free_nearest(work, g, lethal, 5)
    if g2 is None:
        return None, "goal in an obstacle"
    cells_path = astar(work, s, g2, lethal)
    if cells_path is None:
        return None, "no path"
    short = shortcut(work, cells_path, max(los_max_cost, max(int(work[y, x]) for x, y in cells_path)))
    pts = [((x + 0.5) * res + ox, (y + 0.5) * res + oy) for x, y in short]
    pts[0] = tuple(start_xy)
    if g2 == g:
        pts[-1] = tuple(goal_xy)
    dense = [pts[0]]
    for a, b in zip(pts, pts[1:], strict=False):
        n = max(1, int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / 0.05)))
        dense += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(1, n + 1)]
    return dense, "adjusted goal" if g2 != g else ""
