"""Test support: figures of a navigation run recorded by tests/support/nav_probe.py (ground truth
against the plans the Rover followed)."""
from __future__ import annotations

import math

import numpy as np

from py_nodes.navigation.geometry import PathLine


def cross_track_errors(rec: dict, goal_index: int, settle_s: float = 1.0, away_from=None,
                       away_m: float = 0.0) -> np.ndarray:
    """|distance| of each ground-truth position during goal `goal_index` to the plan in force at
    that time (the latest published before it, `settle_s` after a new plan so that the Rover has
    taken it up: a replan's path starts where the Rover is, the old path is what it followed).
    With `away_from` (x, y), only from the first position `away_m` or farther from it on."""
    g = rec["goals"][goal_index]
    plans = [(t, PathLine(p)) for t, p in rec["plans"] if len(p) >= 2]
    out = []
    away = away_from is None
    for t, x, y, _ in rec["truth"]:
        if not (g["t0"] <= t <= g["t1"]):
            continue
        away = away or math.hypot(x - away_from[0], y - away_from[1]) >= away_m
        if not away:
            continue
        current = [pl for tp, pl in plans if tp <= t - settle_s and tp >= g["t0"]]
        if not current:
            continue
        out.append(abs(current[-1].project(x, y).cross_track))
    return np.asarray(out)


def goal_error(rec: dict, goal_index: int) -> tuple[float, float | None]:
    """(position error [m], heading error [rad] or None) of the ground truth at the result."""
    g = rec["goals"][goal_index]
    x, y, yaw = g["final"]
    gx, gy, gyaw = g["goal"]
    e_yaw = None if gyaw is None else abs(math.atan2(math.sin(yaw - gyaw), math.cos(yaw - gyaw)))
    return math.hypot(x - gx, y - gy), e_yaw


def min_clearance(rec: dict, box_center, box_size, t0: float = -math.inf, t1: float = math.inf) -> float:
    """Smallest distance between the Rover's centre and an axis-aligned box's outline."""
    cx, cy = box_center
    hx, hy = box_size[0] / 2, box_size[1] / 2
    best = math.inf
    for t, x, y, _ in rec["truth"]:
        if t0 <= t <= t1:
            dx, dy = max(abs(x - cx) - hx, 0.0), max(abs(y - cy) - hy, 0.0)
            best = min(best, math.hypot(dx, dy))
    return best


def path_crosses_box(path, box_center, box_size, margin_m: float = 0.0) -> bool:
    """Whether the path enters the axis-aligned box grown by margin_m on every side."""
    cx, cy = box_center
    hx, hy = box_size[0] / 2 + margin_m, box_size[1] / 2 + margin_m
    pts = PathLine(path).sample(0.0, math.inf, 0.02)
    return bool(np.any((np.abs(pts[:, 0] - cx) <= hx) & (np.abs(pts[:, 1] - cy) <= hy)))
