"""Frontiers, reachability, goal cells, blacklist and the explored fraction (py_nodes/exploration)
on hand-made grids."""

import heapq
import math

import numpy as np
import pytest

from py_nodes.exploration.frontiers import (
    Blacklist,
    CostWeights,
    assign_goals,
    explored_fraction,
    find_frontiers,
    frontier_cost,
    frontier_mask,
)
from py_nodes.exploration.grid import Grid, Reachability, nearest_cell, path_distances
from tests.support.exploration_world import costmap_of

RES = 0.1


def grid(rows: list[str]) -> Grid:
    """A grid from text, top row = highest y: '.' free, '#' lethal, '?' unknown, 'i' inflated (50)."""
    values = {".": 0, "#": 100, "?": -1, "i": 50}
    data = np.array([[values[c] for c in row] for row in reversed(rows)], dtype=np.int16)
    return Grid(data, RES, 0.0, 0.0)


def test_frontier_cells_are_free_cells_next_to_unknown():
    g = grid(["######",
              "#????#",
              "#..#?#",
              "#....#",
              "#....#",
              "######"])
    m = frontier_mask(g)
    assert m[3, 1] and m[3, 2] and not m[3, 3]   # lethal cells are never frontiers
    assert m[2, 4]                               # below the unknown (4, 3)
    assert not m[1].any() and m.sum() == 3       # diagonal contact does not count
    # cells at the grid's edge count the outside as unknown
    edge = frontier_mask(grid(["...", "...", "..."]))
    assert edge.sum() == 8 and not edge[1, 1]


def test_frontiers_are_8_connected_and_small_ones_dropped():
    rows = ["############",
            "#??????????#",
            "#..........#",
            "############",
            "#..........#",
            "#.......?..#",
            "############"]
    fs = find_frontiers(grid(rows), min_size_m=0.0)
    assert sorted(round(f.size_m / RES) for f in fs) == [3, 10]   # the lone cell's left, top, right join
    big = find_frontiers(grid(rows), min_size_m=0.5)
    assert len(big) == 1 and round(big[0].size_m / RES) == 10
    f = big[0]
    assert f.centroid == pytest.approx((0.6, 0.45))
    ix, iy = int(f.point[0] / RES), int(f.point[1] / RES)
    assert frontier_mask(grid(rows))[iy, ix]     # the point lies on the frontier itself


def test_path_distances_go_round_walls_and_do_not_cut_corners():
    rows = [".....",
            ".###.",
            ".#...",
            ".#.#.",
            "....."]
    g = grid(rows)
    d = path_distances(g.traversable(), (0, 0), RES)
    assert d[0, 4] == pytest.approx(0.4)
    # (2, 1) in the pocket: along the bottom row and up (0.3 m); the diagonal (1, 0) → (2, 1)
    # would cut the corner of the wall at (1, 1) (0.24 m) and is refused
    assert d[1, 2] == pytest.approx(0.3)
    assert d[4, 4] == pytest.approx(0.4 + 0.4)   # round the outside (0.8 m), not through walls
    # a lone diagonal gap between two walls is no passage
    gap = grid(["#.", ".#"])
    assert not np.isfinite(path_distances(gap.traversable(), (0, 0), RES)[1, 1])


def _dijkstra_reference(trav, start, res):
    """Cell-by-cell Dijkstra in Python with the same rules (the oracle)."""
    h, w = trav.shape
    dist = np.full((h, w), np.inf)
    dist[start[1], start[0]] = 0.0
    heap = [(0.0, start[0], start[1])]
    while heap:
        d, x, y = heapq.heappop(heap)
        if d > dist[y, x]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nx, ny = x + dx, y + dy
                if (dx, dy) == (0, 0) or not (0 <= nx < w and 0 <= ny < h) or not trav[ny, nx]:
                    continue
                if dx and dy and not (trav[y, nx] and trav[ny, x]):
                    continue
                nd = d + math.hypot(dx, dy)
                if nd < dist[ny, nx]:
                    dist[ny, nx] = nd
                    heapq.heappush(heap, (nd, nx, ny))
    return dist * res


@pytest.mark.parametrize("seed", range(5))
def test_path_distances_equal_a_cell_by_cell_dijkstra(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(20, 60, size=2)
    trav = rng.random((h, w)) > 0.25
    for _ in range(6):   # walls with gaps
        y = rng.integers(0, h)
        trav[y, :] = False
        trav[y, rng.integers(0, w, size=3)] = True
    sx, sy = int(rng.integers(0, w)), int(rng.integers(0, h))
    trav[sy, sx] = True
    d = path_distances(trav, (sx, sy), RES)
    ref = _dijkstra_reference(trav, (sx, sy), RES)
    assert np.array_equal(np.isfinite(d), np.isfinite(ref))
    assert np.isfinite(ref).sum() > 10
    np.testing.assert_allclose(d[np.isfinite(d)], ref[np.isfinite(ref)], atol=1e-9)
    trav[sy, sx] = False   # a start off the traversable cells reaches nothing
    assert not np.isfinite(path_distances(trav, (sx, sy), RES)).any()


def test_goals_avoid_inflation_and_unreachable_cells():
    rows = ["???????",
            "iiiiiii",
            "i.....i",
            "i.....i",
            "iiii###",
            "???i.#.",
            "iiii.#."]
    g = grid(rows)
    reach = Reachability(g, (0.25, 4.5 * RES), goal_max_cost=0)
    # the free cell right of the wall (x = 6) is not reachable: never a goal
    assert reach.goal_near(0.65, 0.05, 0.1) is None
    gx, gy = reach.goal_near(0.35, 0.55, 0.5)   # an inflated cell: moved to the nearest free one
    assert g.value_at(gx, gy) == 0 and (gx, gy) == pytest.approx((0.35, 0.45))
    assert reach.goal_near(0.35, 0.65, 0.1) is None     # unknown, and no free cell within 0.1 m
    loose = Reachability(g, (0.25, 4.5 * RES), goal_max_cost=50)
    assert loose.goal_near(0.35, 0.55, 0.0) == pytest.approx((0.35, 0.55))


def test_nearest_cell_is_euclidean_and_bounded():
    mask = np.zeros((9, 9), dtype=bool)
    mask[4, 8] = mask[8, 4] = mask[7, 7] = True
    assert nearest_cell(mask, 4, 4, 4) in ((8, 4), (4, 8))
    assert nearest_cell(mask, 4, 4, 3) is None


def test_cost_prefers_near_large_and_ahead():
    w = CostWeights(distance=1.0, size=0.5, heading=0.3)
    assert frontier_cost(1.0, 1.0, 0.0, w) < frontier_cost(2.0, 1.0, 0.0, w)
    assert frontier_cost(1.0, 2.0, 0.0, w) < frontier_cost(1.0, 1.0, 0.0, w)
    assert frontier_cost(1.0, 1.0, 0.1, w) < frontier_cost(1.0, 1.0, 3.0, w)


def test_assign_goals_ranks_the_nearer_frontier_first():
    # a free corridor 1.5 m wide with unknown at both ends; the Rover near the left end
    data = np.full((17, 60), -1, dtype=np.int16)
    data[1:16, 10:50] = 0
    data[0, :] = data[16, :] = 100
    known = Grid(data, RES, 0.0, 0.0)
    cm = costmap_of(known)
    reach = Reachability(cm, (1.5, 0.85), goal_max_cost=0)
    fs = find_frontiers(cm, 0.3)
    assert len(fs) == 2
    assign_goals(fs, reach, (1.5, 0.85, 0.0), CostWeights(), goal_radius_m=1.0)
    best = min(fs, key=lambda f: f.cost)
    assert best.point[0] < 2.0                    # the left end, 0.5 m away, not the right one 3.5 m away
    for f in fs:
        if f.goal is not None:
            assert cm.value_at(*f.goal) == 0      # every goal outside the inflation
            assert f.distance_m == pytest.approx(reach.distance_to(*f.goal))


def test_blacklist_entry_expires_when_the_map_around_it_changes():
    data = np.full((20, 20), -1, dtype=np.int16)
    data[:, :10] = 0
    g = Grid(data.copy(), RES, 0.0, 0.0)
    bl = Blacklist(radius_m=0.5, change_cells=10)
    bl.add(g, 1.0, 1.0, stamp=0.0)
    fs = find_frontiers(g, 0.3)
    covered = [f for f in fs if bl.covers(f)]
    assert covered                                         # the frontier at x = 1.0 m
    assert not bl.update(g, 5.0) and len(bl) == 1          # unchanged map: stays
    # a few cells far away change: stays
    data[0:3, 19] = 0
    assert not bl.update(Grid(data.copy(), RES, 0.0, 0.0), 6.0) and len(bl) == 1
    # the window round the entry gains 5 x 5 known cells: expires
    data[8:13, 10:15] = 0
    assert len(bl.update(Grid(data.copy(), RES, 0.0, 0.0), 7.0)) == 1 and len(bl) == 0


def test_blacklist_max_age():
    g = grid(["...", "..."])
    bl = Blacklist(radius_m=0.2, change_cells=1000, max_age_s=10.0)
    bl.add(g, 0.1, 0.1, 0.0)
    assert not bl.update(g, 9.0)
    assert bl.update(g, 11.0)


def test_explored_fraction_counts_unknown_reached_through_frontiers():
    # a room: 10 x 10 free inside a wall, with a gap into a 5 x 4 unknown pocket enclosed by walls
    data = np.full((14, 20), -1, dtype=np.int16)
    data[0, :13] = data[11, :13] = 100
    data[:12, 0] = data[:12, 11] = 100
    data[1:11, 1:11] = 0
    data[4, 11] = 0                            # the gap
    data[2:8, 17] = 100                        # the pocket's far wall
    data[2, 12:18] = data[7, 12:18] = 100      # its walls (unknown 12..16 x 3..6 inside)
    data[3:7, 11] = np.where(np.arange(3, 7) == 4, 0, 100)
    g = Grid(data, RES, 0.0, 0.0)
    reach = Reachability(g, (0.55, 0.55), goal_max_cost=98)
    free = reach.reachable() & (g.data >= 0)
    frac, f, u = explored_fraction(g, free)
    assert f == 101                            # 100 inside + the gap
    assert u == 5 * 4                          # the pocket, not the unknown outside the walls
    assert frac == pytest.approx(101 / 121)
    # once the pocket is seen, the fraction is 1
    data2 = data.copy()
    data2[3:7, 12:17] = 0
    g2 = Grid(data2, RES, 0.0, 0.0)
    reach2 = Reachability(g2, (0.55, 0.55), goal_max_cost=98)
    frac2, _, u2 = explored_fraction(g2, reach2.reachable() & (g2.data >= 0))
    assert u2 == 0 and frac2 == 1.0
