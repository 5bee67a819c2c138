"""2D LIDAR like the RPLIDAR A2: a batch of Bullet rays in the scan plane (no rospy).

Beams are counter-clockwise from angle_min = -pi (REP-103 / LaserScan order), one instantaneous
sweep per scan. A range is the distance to the first collision shape along the beam plus Gaussian
noise (`noise_std_m`, seeded); no return within range_max gives +inf, a return closer than
range_min gives -inf (REP-117).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

_RAY_THREADS = min(2, os.cpu_count() or 1)   # Bullet's rayTestBatch threads per scan


@dataclass(frozen=True)
class LidarParams:
    beams: int = 400
    range_min_m: float = 0.15
    range_max_m: float = 12.0
    noise_std_m: float = 0.01

    @property
    def angle_min(self) -> float:
        return -math.pi

    @property
    def angle_increment(self) -> float:
        return 2 * math.pi / self.beams


class Lidar:
    def __init__(self, client, params: LidarParams, rng: np.random.Generator):
        self.client = client
        self.p = params
        self.rng = rng
        a = params.angle_min + params.angle_increment * np.arange(params.beams)
        self._cos, self._sin = np.cos(a), np.sin(a)

    def scan(self, origin, rot: np.ndarray) -> np.ndarray:
        """Ranges [m] (float32, len = beams) from a laser at `origin` whose frame has the
        rotation `rot` (3x3, columns = laser axes in the world; the scan plane is its x-y)."""
        p = self.p
        local = np.stack([self._cos, self._sin, np.zeros_like(self._cos)], axis=1) * p.range_max_m
        o = np.asarray(origin, float)
        ends = o + local @ rot.T
        starts = np.broadcast_to(o, ends.shape)
        # two threads: each ray's result is the same, the scan takes ~60 % of the wall time
        hits = self.client.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=_RAY_THREADS)
        frac = np.array([h[2] if h[0] >= 0 else np.inf for h in hits])
        ranges = frac * p.range_max_m
        hit = np.isfinite(ranges)
        if p.noise_std_m > 0:
            ranges[hit] += self.rng.normal(0.0, p.noise_std_m, int(hit.sum()))
        ranges[hit & (ranges < p.range_min_m)] = -np.inf
        ranges[hit & (ranges > p.range_max_m)] = np.inf
        return ranges.astype(np.float32)
