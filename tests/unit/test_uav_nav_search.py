"""The search pattern (TR §6.8): footprint, S-sweep geometry, waypoint push-out (TR §6.7.2), and the
coverage of the sweep flown by a point-mass UAV along planned legs."""
import math

import pytest

from py_nodes.uav_nav.grid import Validity
from py_nodes.uav_nav.search import (
    CoverageGrid,
    Footprint,
    SweepConfig,
    camera_footprint,
    fov_from_intrinsics,
    push_out,
    sweep_lines,
    sweep_waypoints,
)
from py_nodes.uav_nav.tasks import Executor, Nav, NavConfig, search_task
from tests.support.uav_nav_fakes import PointMassIo, arena_maps, run

HFOV, VFOV = math.radians(62.2), math.radians(48.8)


def test_footprint_of_the_rpi_camera_at_2_m():
    fp = camera_footprint(2.0, HFOV, VFOV)
    assert fp.along_x_m == pytest.approx(2 * 2 * math.tan(VFOV / 2))   # 1.81 m, image height = body x
    assert fp.along_y_m == pytest.approx(2 * 2 * math.tan(HFOV / 2))   # 2.41 m
    # rotated by 90 deg the extents swap; at 45 deg each is the sum of the projections
    assert fp.extents(math.pi / 2) == pytest.approx((fp.along_y_m, fp.along_x_m))
    s = math.sqrt(0.5)
    assert fp.extents(math.pi / 4) == pytest.approx(((fp.along_x_m + fp.along_y_m) * s,) * 2)
    # the simulator's intrinsics (docs/sim.md) give back its fields of view
    h, v = fov_from_intrinsics(320, 240, 265.1, 264.6)
    assert math.degrees(h) == pytest.approx(62.2, abs=0.05)
    assert math.degrees(v) == pytest.approx(48.8, abs=0.05)


def test_sweep_lines_spacing_follows_the_footprint():
    fp = camera_footprint(2.0, HFOV, VFOV)
    cfg = SweepConfig(overlap_m=0.4, wall_clearance_m=0.5)
    lines = sweep_lines((0, 0, 10, 8), fp, 0.0, "x", cfg)
    ys = [s[1] for s, _ in lines]
    gaps = [b - a for a, b in zip(ys, ys[1:], strict=False)]
    assert all(g <= fp.along_y_m - cfg.overlap_m + 1e-9 for g in gaps)
    # bands reach the walls: the first/last band edge at or beyond the arena's edge
    assert ys[0] - fp.along_y_m / 2 <= 0.0 and ys[-1] + fp.along_y_m / 2 >= 8.0
    # one fewer line would leave a gap: the spacing is not wasteful
    assert (ys[-1] - ys[0]) / (len(ys) - 2) > fp.along_y_m - cfg.overlap_m
    # S-shape: alternating directions, consecutive lines joined at the same end
    for (_s0, e0), (s1, _e1) in zip(lines, lines[1:], strict=False):
        assert e0[0] == pytest.approx(s1[0])
    # a narrower camera (yaw 90 deg: the short side across) needs more lines
    assert len(sweep_lines((0, 0, 10, 8), fp, math.pi / 2, "x", cfg)) > len(lines)


def test_push_out_moves_one_metre_at_a_time_until_valid():
    def valid(x, y):
        return 0.0 <= x <= 10.0 and not (0.0 <= x <= 2.3 and 6.0 <= y <= 8.0)
    tried = []

    def recording(x, y):
        tried.append((x, y))
        return valid(x, y)

    q = push_out((0.6, 7.0), recording, 1.0, directions=((1, 0), (-1, 0), (0, 1), (0, -1)))
    assert q == pytest.approx((2.6, 7.0))
    # the tries are whole metres away from the original, the first direction first
    dists = [math.hypot(x - 0.6, y - 7.0) for x, y in tried[1:]]
    assert all(abs(d - round(d)) < 1e-9 for d in dists)
    assert tried[1] == pytest.approx((1.6, 7.0))
    assert push_out((5.0, 5.0), recording) == (5.0, 5.0)   # a valid point stays
    assert push_out((1.0, 7.0), lambda x, y: False, max_steps=3) is None


def test_sweep_waypoints_avoid_the_zones_and_start_near_the_uav():
    nf, forb, cm = arena_maps(zones=[(0.3, 6.2, 2.0, 7.7)])
    v = Validity(nf, forb, cm)
    fp = camera_footprint(2.0, HFOV, VFOV)
    wps = sweep_waypoints(v.arena, fp, 0.0, v, start=(1.0, 2.5))
    assert all(v(x, y) for x, y in wps)
    assert math.hypot(wps[0][0] - 1.0, wps[0][1] - 2.5) < 2.0   # the corner nearest the start
    # the line through the zone keeps its y: its west end slid east, out of the inflated zone
    north = [p for p in wps if abs(p[1] - wps[-1][1]) < 1e-6]
    assert len(north) == 2 and min(p[0] for p in north) > 2.0


@pytest.mark.parametrize("zones", [[(0.3, 6.2, 2.0, 7.7)], [(7.0, 3.5, 9.5, 6.0), (3.0, 1.0, 4.0, 2.0)]])
def test_sweep_flown_along_planned_legs_covers_95_percent_and_never_enters_a_zone(zones):
    nf, forb, cm = arena_maps(zones=zones)
    v = Validity(nf, forb, cm)
    io = PointMassIo(validity=v, costmap=cm, x=1.0, y=2.5, z=2.0)
    nav = Nav(io, NavConfig())
    ex = Executor()
    h = ex.start("search", search_task(nav))
    assert run(io, ex, 400.0, until=lambda: h.done.is_set())
    assert h.ok, h.message
    cov = CoverageGrid(v.arena, 0.1, lambda x, y: not v.in_zone(x, y))
    for _, x, y, z in io.trace:
        cov.add_view(x, y, z, 0.0, HFOV, VFOV)
    assert cov.fraction >= 0.95, cov.fraction
    assert not any(v.in_zone(x, y) for _, x, y, _ in io.trace)
    plans = [c for c in io.calls if c[1] == "plan"]
    assert len(plans) >= 6


def test_coverage_grid_counts_a_rotated_view():
    nf, forb, cm = arena_maps()
    v = Validity(nf, forb, cm)
    cov = CoverageGrid(v.arena, 0.1, lambda x, y: True)
    cov.add_view(5.0, 4.0, 2.0, 0.0, HFOV, VFOV)
    fp = Footprint(2 * 2 * math.tan(VFOV / 2), 2 * 2 * math.tan(HFOV / 2))
    assert cov.fraction * 80.0 == pytest.approx(fp.along_x_m * fp.along_y_m, rel=0.05)
    cov2 = CoverageGrid(v.arena, 0.1, lambda x, y: True)
    cov2.add_view(5.0, 4.0, 2.0, 0.7, HFOV, VFOV)
    assert cov2.fraction == pytest.approx(cov.fraction, rel=0.05)
