"""A world's walls and boxes as the occupancy map a mapper would make of it (tests and benchmarks
only): the arena's inside free, its wall faces and a 0.1 m band behind them occupied, every box
(a cell it touches) occupied, the rest (outside the walls) unknown; written as a map_server map."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml


def raster(world, resolution: float = 0.05, margin: float = 0.5) -> tuple[np.ndarray, tuple[float, float]]:
    """(grid, origin): int8 rows from y = origin_y up, values 0 free, 100 occupied, -1 unknown."""
    import cv2

    sx, sy = world.arena.size
    w = int(math.ceil((sx + 2 * margin) / resolution - 1e-9))
    h = int(math.ceil((sy + 2 * margin) / resolution - 1e-9))
    ox = oy = -margin
    xs = ox + (np.arange(w) + 0.5) * resolution
    ys = oy + (np.arange(h) + 0.5) * resolution
    cx, cy = np.meshgrid(xs, ys)
    grid = np.full((h, w), -1, np.int8)
    inside = (cx > 0) & (cx < sx) & (cy > 0) & (cy < sy)
    grid[inside] = 0
    band = 0.1 + resolution
    wall = ~inside & (cx > -band) & (cx < sx + band) & (cy > -band) & (cy < sy + band)
    grid[wall] = 100
    # cells a wall face runs through (a cell straddling the face is occupied)
    half = resolution / 2
    face = inside & ((cx < half) | (cx > sx - half) | (cy < half) | (cy > sy - half))
    grid[face] = 100
    mask = np.zeros((h, w), np.uint8)
    for box in world.obstacles:
        pts = np.array([[(x - ox) / resolution - 0.5, (y - oy) / resolution - 0.5]
                        for x, y in box.corners_xy()])
        cv2.fillPoly(mask, [np.round(pts * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
        cv2.polylines(mask, [np.round(pts * 16).astype(np.int32)], True, 1, lineType=cv2.LINE_8, shift=4)
    grid[mask > 0] = 100
    return grid, (ox, oy)


def write_map_server(world, out_dir: str | Path, resolution: float = 0.05, name: str = "world",
                     edit=None) -> Path:
    """The raster as NAME.pgm + NAME.yaml (map_saver's values: occupied 0, free 254, unknown 205);
    `edit(grid, origin, resolution)` may change the grid in place first."""
    import cv2

    grid, (ox, oy) = raster(world, resolution)
    if edit is not None:
        edit(grid, (ox, oy), resolution)
    img = np.full(grid.shape, 205, np.uint8)
    img[grid == 0] = 254
    img[grid == 100] = 0
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pgm = out_dir / f"{name}.pgm"
    if not cv2.imwrite(str(pgm), img[::-1]):  # row 0 of the image is the top (largest y)
        raise OSError(f"could not write {pgm}")
    meta = {"image": pgm.name, "resolution": float(resolution), "origin": [ox, oy, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}
    yml = out_dir / f"{name}.yaml"
    yml.write_text(yaml.safe_dump(meta, sort_keys=False))
    return yml
