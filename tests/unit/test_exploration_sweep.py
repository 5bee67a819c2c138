"""The camera sweep (py_nodes/exploration/sweep.py): what the camera sees, and where the sweep sends
the Rover next."""
import math

import numpy as np
import pytest

from py_nodes.exploration.grid import Grid, Reachability
from py_nodes.exploration.sweep import CameraCoverage, CameraModel, choose_sweep_goal, in_fov

RES = 0.1


def room(width_m=6.0, height_m=4.0, wall_x=None) -> Grid:
    """A known room, walls round it, optionally a wall across at x = wall_x with a gap at the top."""
    w, h = int(width_m / RES), int(height_m / RES)
    data = np.zeros((h, w), dtype=np.int16)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    if wall_x is not None:
        data[: h - 8, int(wall_x / RES)] = 100
    return Grid(data, RES, 0.0, 0.0)


def test_fov_and_range():
    cam = CameraModel(hfov_rad=math.radians(60), range_m=2.0, min_range_m=0.3)
    cov = CameraCoverage(cam, resolution=0.2)
    ii, jj = cov.visible(room(), (3.0, 2.0, 0.0))
    cx, cy = (ii + 0.5) * 0.2, (jj + 0.5) * 0.2
    d = np.hypot(cx - 3.0, cy - 2.0)
    bearing = np.degrees(np.arctan2(cy - 2.0, cx - 3.0))
    assert ii.size > 20
    assert np.all(d <= 2.0) and np.all(d >= 0.3) and np.all(np.abs(bearing) <= 30.0 + 1e-9)
    # turning the camera by pi sees the other side, none of the same cells
    ii2, jj2 = cov.visible(room(), (3.0, 2.0, math.pi))
    front = set(zip(ii.tolist(), jj.tolist(), strict=True))
    assert not front & set(zip(ii2.tolist(), jj2.tolist(), strict=True))


def test_walls_block_the_view():
    g = room(wall_x=3.0)
    cov = CameraCoverage(CameraModel(hfov_rad=math.radians(60), range_m=3.0, min_range_m=0.0), 0.2)
    ii, jj = cov.visible(g, (1.5, 1.0, 0.0))
    cx = (ii + 0.5) * 0.2
    cy = (jj + 0.5) * 0.2
    assert np.all(cx[cy < 3.0 - 0.8] < 3.0)   # nothing behind the wall below its gap


def test_in_fov_wraps():
    assert in_fov(np.array([math.pi - 0.1]), -math.pi + 0.1, 0.5)[0]
    assert not in_fov(np.array([0.0]), math.pi, 0.5)[0]


def test_swept_fraction_and_reset():
    g = room()
    cov = CameraCoverage(CameraModel(range_m=3.0), 0.2)
    free = cov.free_cells(g)
    assert cov.swept_fraction(free) == 0.0
    for k in range(8):
        cov.observe(g, (3.0, 2.0, k * math.pi / 4))
    f = cov.swept_fraction(free)
    assert 0.5 < f <= 1.0
    cov.reset()
    assert cov.swept_fraction(free) == 0.0


def test_sweep_goal_looks_at_the_unseen_part():
    """Left half seen: the chosen pose sees unseen cells, most of them in the right half."""
    g = room(width_m=8.0)
    cov = CameraCoverage(CameraModel(range_m=3.0), 0.2)
    free = cov.free_cells(g)
    cov.seen = {c for c in free if (c[0] + 0.5) * 0.2 < 4.0}
    reach = Reachability(g, (2.0, 2.0), goal_max_cost=98)
    goal = choose_sweep_goal(cov, g, reach, free, spacing_m=0.5, headings=8, distance_decay_per_m=0.3)
    assert goal is not None and goal.gain_cells >= 3
    ii, jj = cov.visible(g, (goal.x, goal.y, goal.yaw))
    seen_now = set(zip(ii.tolist(), jj.tolist(), strict=True)) - cov.seen
    assert len(seen_now) == pytest.approx(goal.gain_cells, rel=0.25)   # the camera's offset is neglected
    right = sum(1 for c in seen_now if (c[0] + 0.5) * 0.2 >= 4.0)
    assert right == len(seen_now)
    assert g.value_at(goal.x, goal.y) < 99
    # everything seen: no goal
    cov.seen = set(free)
    assert choose_sweep_goal(cov, g, reach, free) is None


def test_sweep_goal_trades_gain_against_distance():
    """Two equal unseen patches, one near and one far: the near one wins with decay, and with
    no decay the two are worth the same."""
    g = room(width_m=12.0)
    cov = CameraCoverage(CameraModel(range_m=2.0), 0.2)
    free = cov.free_cells(g)
    cov.seen = {c for c in free if not (0.0 < (c[0] + 0.5) * 0.2 < 2.0 or 10.0 < (c[0] + 0.5) * 0.2 < 12.0)}
    reach = Reachability(g, (3.0, 2.0), goal_max_cost=98)
    goal = choose_sweep_goal(cov, g, reach, free, distance_decay_per_m=0.5)
    assert goal.x < 6.0
