"""Holonomic pure pursuit (TR §6.7.1) on a point-mass UAV with a first-order velocity response."""
import math

import numpy as np
import pytest

from py_nodes.uav_nav.pursuit import PurePursuit, PursuitConfig, altitude_rate, hold_velocity


def fly(pp, start, z0=1.5, z_ref=2.0, tau=0.3, dt=0.02, t_max=60.0, goal_velocity=None, goal=None):
    """Flies the point mass with pp; `goal(t)` (optional) moves a one-point path."""
    p, z, v = np.array(start, float), z0, np.zeros(3)
    trace = []
    t = 0.0
    while t < t_max:
        if goal is not None:
            pp.set_path([goal(t)])
        cmd = pp.step(p[0], p[1], z, z_ref, goal_velocity(t) if goal_velocity else (0.0, 0.0))
        trace.append((t, p[0], p[1], z, cmd))
        if goal is None and cmd.reached and math.hypot(v[0], v[1]) < 0.05:
            break
        v += dt / tau * (np.array([cmd.vx, cmd.vy, cmd.vz]) - v)
        p += v[:2] * dt
        z += v[2] * dt
        t += dt
    return trace


def cross_track(path, x, y):
    best = math.inf
    for a, b in zip(path, path[1:], strict=False):
        a, b, q = np.array(a), np.array(b), np.array([x, y])
        t = np.clip(np.dot(q - a, b - a) / np.dot(b - a, b - a), 0, 1)
        best = min(best, float(np.hypot(*(a + t * (b - a) - q))))
    return best


def test_follows_an_l_shaped_path_within_the_lookahead_and_stops_at_the_goal():
    cfg = PursuitConfig(lookahead_m=0.6, speed_mps=1.0, goal_tolerance_m=0.1)
    path = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0)]
    pp = PurePursuit(cfg)
    pp.set_path(path)
    trace = fly(pp, (0.0, 0.0))
    t, x, y, z, cmd = trace[-1]
    assert cmd.reached and math.hypot(x - 4.0, y - 3.0) <= 0.1
    assert t < (7.0 / 1.0) + 6.0     # cruise plus acceleration, corner and braking
    worst = max(cross_track(path, r[1], r[2]) for r in trace)
    assert worst < cfg.lookahead_m / 2, worst   # the corner is cut by less than half the look-ahead
    speeds = [math.hypot(r[4].vx, r[4].vy) for r in trace]
    assert max(speeds) <= cfg.speed_mps + 1e-9
    assert abs(z - 2.0) < 0.05       # the altitude term brought it to the flight altitude


def test_the_lookahead_point_lies_on_the_path_ahead_at_the_lookahead_distance():
    pp = PurePursuit(PursuitConfig(lookahead_m=1.0))
    pp.set_path([(0.0, 0.0), (10.0, 0.0)])
    cmd = pp.step(2.0, 0.5, 2.0, 2.0)
    lx, ly = cmd.lookahead
    assert ly == pytest.approx(0.0) and lx > 2.0
    assert math.hypot(lx - 2.0, ly - 0.5) == pytest.approx(1.0)
    # holonomic: the velocity points at the look-ahead point, no heading involved
    assert math.atan2(cmd.vy, cmd.vx) == pytest.approx(math.atan2(ly - 0.5, lx - 2.0))


def test_progress_never_goes_back_on_a_path_that_doubles_back():
    pp = PurePursuit(PursuitConfig(lookahead_m=0.5, speed_mps=1.0))
    path = [(0.0, 0.0), (5.0, 0.0), (5.0, 0.6), (0.0, 0.6)]
    pp.set_path(path)
    trace = fly(pp, (0.0, 0.0))
    assert trace[-1][4].reached
    assert math.hypot(trace[-1][1], trace[-1][2] - 0.6) <= 0.1   # it did not stop at the first leg's end


def test_a_moving_goal_is_caught_with_its_velocity_as_feed_forward():
    cfg = PursuitConfig(lookahead_m=0.6, speed_mps=1.0)
    pp = PurePursuit(cfg)
    gv = (0.2, 0.05)

    def goal(t):
        return (3.0 + gv[0] * t, 2.0 + gv[1] * t)

    trace = fly(pp, (0.0, 0.0), goal=goal, goal_velocity=lambda t: gv, t_max=30.0)
    late = [math.hypot(x - goal(t)[0], y - goal(t)[1]) for t, x, y, _, _ in trace if t > 20.0]
    assert max(late) < 0.1, max(late)


def test_altitude_and_hold_terms():
    assert altitude_rate(1.0, 2.0, 1.0, 0.8) == pytest.approx(0.8)
    assert altitude_rate(1.9, 2.0, 1.0, 0.8) == pytest.approx(0.1)
    vx, vy, vz = hold_velocity(0.0, 0.0, 2.0, (3.0, 4.0, 2.0), 1.0, 0.5, 1.0, 0.8)
    assert math.hypot(vx, vy) == pytest.approx(0.5) and vy / vx == pytest.approx(4 / 3) and vz == 0.0
