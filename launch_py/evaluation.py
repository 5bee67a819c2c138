"""Evaluation maths of a mission report (ground truth is used here and in tests only, never by
autonomy): map precision/recall against the world, no-fly incursions, estimate errors.

Map accuracy: occupied cells of an OccupancyGrid compared with the cells that the arena's inner
wall faces and the boxes' faces cross, within one cell (the 8-neighbourhood). Precision: the share
of occupied cells near a face cell; recall: the share of face cells near an occupied cell. The
world's persons are not in the truth (the same measure as docs/mapping.md's figures)."""
from __future__ import annotations

import bisect
import math

import numpy as np


def truth_cells(world, res: float, ox: float, oy: float) -> set[tuple[int, int]]:
    sx, sy = world.arena.size
    segments = [((0, 0), (sx, 0)), ((sx, 0), (sx, sy)), ((sx, sy), (0, sy)), ((0, sy), (0, 0))]
    for box in world.obstacles:
        c = box.corners_xy()
        segments += [(c[i], c[(i + 1) % 4]) for i in range(4)]
    cells = set()
    for (x0, y0), (x1, y1) in segments:
        n = int(math.hypot(x1 - x0, y1 - y0) / (res / 4)) + 1
        for t in np.linspace(0.0, 1.0, n + 1):
            x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
            cells.add((int(math.floor((x - ox) / res)), int(math.floor((y - oy) / res))))
    return cells


def _near(cells: set[tuple[int, int]], x: int, y: int) -> bool:
    return any((x + dx, y + dy) in cells for dx in (-1, 0, 1) for dy in (-1, 0, 1))


def map_precision_recall(world, grid: np.ndarray, res: float, ox: float, oy: float) -> dict:
    """`grid`: occupancy values (height × width, row 0 at y = oy), 100 = occupied."""
    ys, xs = np.nonzero(grid == 100)
    occ = {(int(x), int(y)) for x, y in zip(xs, ys, strict=True)}
    truth = truth_cells(world, res, ox, oy)
    precision = sum(_near(truth, x, y) for x, y in occ) / max(1, len(occ))
    recall = sum(_near(occ, x, y) for x, y in truth) / max(1, len(truth))
    return {"precision": round(precision, 4), "recall": round(recall, 4), "occupied_cells": len(occ)}


def inside_polygon(x: float, y: float, polygon) -> bool:
    """Even-odd rule."""
    inside = False
    n = len(polygon)
    for i in range(n):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % n]
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def nofly_incursions(track, zones, min_height_m: float = 0.3) -> list[dict]:
    """Entries of a flying body (z above `min_height_m`) into a no-fly zone. `track`: [(t, x, y, z)]
    in time order; `zones`: polygons. Returns one entry per incursion (start time, zone index)."""
    out, inside = [], [False] * len(zones)
    for t, x, y, z in track:
        for k, poly in enumerate(zones):
            now = z > min_height_m and inside_polygon(x, y, poly)
            if now and not inside[k]:
                out.append({"t_s": round(t, 3), "zone": k, "x": round(x, 3), "y": round(y, 3)})
            inside[k] = now
    return out


def position_at(track, t: float):
    """Linear interpolation of [(t, x, y, ...)] (time ordered) at t; None if the track is empty."""
    if not track:
        return None
    times = [p[0] for p in track]
    i = bisect.bisect_left(times, t)
    if i <= 0:
        return track[0][1:3]
    if i >= len(track):
        return track[-1][1:3]
    (t0, x0, y0), (t1, x1, y1) = track[i - 1][:3], track[i][:3]
    f = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0)
