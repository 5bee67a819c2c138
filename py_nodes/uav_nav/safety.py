"""Safety distance to persons (TR §6.7.3) and where to wait while a tracked person is in a no-fly
zone (TR §6.6); where persons walked, so that a landed UAV is not in their way. No rospy."""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class SafetyConfig:
    floor_m: float = 0.7          # [m] never lower than this ...
    radius_m: float = 0.5         # [m] ... within this horizontal distance of a person


def near_person(x: float, y: float, persons: Iterable[tuple[float, float]], radius_m: float) -> bool:
    return any(math.hypot(px - x, py - y) <= radius_m for px, py in persons)


def safe_altitude(z_ref: float, x: float, y: float, persons: Iterable[tuple[float, float]],
                  config: SafetyConfig, margin_m: float = 0.0) -> float:
    """The commanded altitude raised to the floor (+ margin) when a known person is within the
    radius of (x, y); otherwise unchanged."""
    floor = config.floor_m + margin_m
    if z_ref < floor and near_person(x, y, persons, config.radius_m):
        return floor
    return z_ref


def safe_low_altitude(requested_m: float, config: SafetyConfig, margin_m: float) -> float:
    """The lowest point of a supply signal above a person: never under the floor + margin (the
    flight controller's overshoot on a descent)."""
    return max(requested_m, config.floor_m + margin_m)


def landing_clear(x: float, y: float, persons: Iterable[tuple[float, float]], config: SafetyConfig) -> bool:
    """A descent below the floor at (x, y) keeps the radius to every known person."""
    return not near_person(x, y, persons, config.radius_m)


def tracking_goal(target: tuple[float, float], valid, nearest_valid) -> tuple[tuple[float, float], bool]:
    """TR §6.6.2: the goal is the person's estimate; while it lies in a no-fly zone (or its
    inflation) the goal is the nearest allowed point. Returns (goal, waiting)."""
    if valid(*target):
        return target, False
    q = nearest_valid(*target)
    return (q if q is not None else target), True


class PersonWays:
    """Where each person was seen, one point every `spacing_m` of its way (at most `max_points`
    per person, the oldest dropped), and where it heads: a landed UAV is an obstacle the persons
    walk into, so a landing site keeps clear of both (tasks.clear_landing_site)."""

    def __init__(self, spacing_m: float = 0.2, max_points: int = 2000):
        self.spacing_m, self.max_points = spacing_m, max_points
        self.seen: dict[str, list[tuple[float, float]]] = {}

    def add(self, color: str, x: float, y: float) -> None:
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        way = self.seen.setdefault(color, [])
        if way and math.hypot(x - way[-1][0], y - way[-1][1]) < self.spacing_m:
            return
        way.append((x, y))
        if len(way) > self.max_points:
            del way[0]

    def points(self, heading: Iterable[tuple[float, float, float, float]], horizon_s: float
               ) -> list[tuple[float, float]]:
        """Every seen point, and for each (x, y, vx, vy) in `heading` (the current estimates) its
        straight prediction out to `horizon_s`, a point every `spacing_m`."""
        out = [q for way in self.seen.values() for q in way]
        for x, y, vx, vy in heading:
            speed = math.hypot(vx, vy)
            if not (math.isfinite(speed) and math.isfinite(x) and math.isfinite(y)):
                continue
            out.append((x, y))
            n = int(speed * horizon_s / self.spacing_m)
            for k in range(1, n + 1):
                t = k * self.spacing_m / speed
                out.append((x + vx * t, y + vy * t))
        return out
