"""No-fly zones and arena bounds from a map_server map (YAML + image, TR §6.7.2). No rospy.

The map is ROS map_server's format (http://wiki.ros.org/map_server, "YAML format"): `image`
(relative to the YAML), `resolution` [m/cell], `origin` [x, y, yaw] of the lower-left pixel,
`negate`, `occupied_thresh`, `free_thresh`. A pixel's occupancy is p = (255 - v) / 255 (v with
`negate` 0; v' = 255 - v with `negate` 1); p > `occupied_thresh` is a no-fly cell. Row 0 of the
image is the top (largest y), as map_server reads it. `sim/world.py write_no_fly_map` writes a
world's no-fly zones this way over the whole arena, so the map's extent is the arena.

Used by the offboard node (the last line: a setpoint inside a zone or outside the arena never
reaches the flight controller) and by the UAV's navigation (costmap, search waypoints).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml


class MapError(ValueError):
    """A map file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class Bounds:
    """Axis-aligned rectangle in the map frame [m]."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (self.x_min + margin <= x <= self.x_max - margin
                and self.y_min + margin <= y <= self.y_max - margin)


class NoFlyMap:
    """Occupancy of no-fly cells on a grid; `blocked` is [row, col] with row 0 at y_min (the image
    flipped), True for a no-fly cell."""

    def __init__(self, blocked: np.ndarray, resolution: float, origin_xy: tuple[float, float],
                 source: str = ""):
        if resolution <= 0 or not math.isfinite(resolution):
            raise MapError(f"{source}: resolution must be > 0")
        self.blocked = np.asarray(blocked, dtype=bool)
        self.resolution = float(resolution)
        self.origin = (float(origin_xy[0]), float(origin_xy[1]))
        self.source = source
        h, w = self.blocked.shape
        self.bounds = Bounds(self.origin[0], self.origin[1], self.origin[0] + w * self.resolution,
                             self.origin[1] + h * self.resolution)

    @classmethod
    def empty(cls, bounds: Bounds, resolution: float = 0.1) -> NoFlyMap:
        """No zones, over `bounds`."""
        w = max(1, int(math.ceil((bounds.x_max - bounds.x_min) / resolution - 1e-9)))
        h = max(1, int(math.ceil((bounds.y_max - bounds.y_min) / resolution - 1e-9)))
        return cls(np.zeros((h, w), bool), resolution, (bounds.x_min, bounds.y_min), "empty")

    @classmethod
    def load(cls, yaml_path: str | Path) -> NoFlyMap:
        """Reads a map_server YAML and its image; raises MapError naming what is wrong."""
        import cv2

        path = Path(yaml_path)
        try:
            meta = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError) as err:
            raise MapError(f"{path}: cannot read: {err}") from err
        if not isinstance(meta, dict):
            raise MapError(f"{path}: not a map_server YAML mapping")
        for key in ("image", "resolution", "origin"):
            if key not in meta:
                raise MapError(f"{path}: {key}: missing")
        origin = meta["origin"]
        if not (isinstance(origin, list) and len(origin) >= 2):
            raise MapError(f"{path}: origin: expected [x, y, yaw]")
        if len(origin) > 2 and abs(float(origin[2])) > 1e-9:
            raise MapError(f"{path}: origin: a rotated map (yaw {origin[2]}) is not supported")
        image = Path(meta["image"])
        if not image.is_absolute():
            image = path.parent / image
        img = cv2.imread(str(image), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise MapError(f"{path}: image: cannot read {image}")
        v = img.astype(float)
        if int(meta.get("negate", 0)):
            v = 255.0 - v
        occ = (255.0 - v) / 255.0
        blocked = occ > float(meta.get("occupied_thresh", 0.65))
        return cls(blocked[::-1, :], float(meta["resolution"]), (float(origin[0]), float(origin[1])),
                   str(path))

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        """(row, col) of the cell holding (x, y), None outside the map."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        col = int(math.floor((x - self.origin[0]) / self.resolution))
        row = int(math.floor((y - self.origin[1]) / self.resolution))
        h, w = self.blocked.shape
        if 0 <= row < h and 0 <= col < w:
            return row, col
        return None

    def contains(self, x: float, y: float) -> bool:
        """True if (x, y) [m, map] lies in a no-fly cell. Outside the map: False (see `inside`)."""
        c = self.cell(x, y)
        return c is not None and bool(self.blocked[c])

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """True if (x, y) is within the map's extent (the arena), `margin` [m] from its edges."""
        return math.isfinite(x) and math.isfinite(y) and self.bounds.contains(x, y, margin)

    def segment_clear(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """True if no point of the straight segment a → b (sampled at half a cell) is in a zone."""
        n = max(1, int(math.ceil(math.dist(a, b) / (0.5 * self.resolution))))
        for i in range(n + 1):
            s = i / n
            if self.contains(a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])):
                return False
        return True

    def area_m2(self) -> float:
        return float(np.count_nonzero(self.blocked)) * self.resolution ** 2
