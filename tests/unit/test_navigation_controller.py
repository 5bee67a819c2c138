"""Path following on the kinematic model of the simulated Rover (tests/support/rover_kinematics.py:
0.39 m/s top speed, the turning dead-zone), closed through the mode mux's motor controller as on
the Rover: convergence to a path, cross-track error, turning in place, final heading, reversing,
stuck detection with recoveries in order, replanning of a blocked path, and the geometry."""
import math

import numpy as np
import pytest

from py_nodes.navigation.geometry import CostGrid, PathLine, Pose2D, distance_from_cost
from py_nodes.navigation.modes import SCHEMA as MUX_SCHEMA
from py_nodes.navigation.modes import build_mux
from py_nodes.navigation.navigator import FAILED, SUCCEEDED, Goal, Navigator, PlanResult, default_config
from sar_common.params import ParamSchema
from tests.support.rover_kinematics import RoverKinematics


class Run:
    """Navigator at ~16.7 Hz → mux at 50 Hz → plant, for up to T seconds."""

    def __init__(self, path_fn, plant, cfg=None, clear=None, grid=None):
        self.cfg = cfg or default_config()
        self.plans = []

        def planner(pose, goal):
            self.plans.append((pose, goal))
            return path_fn(pose, goal)
        self.logs = []
        self.nav = Navigator(self.cfg, planner, clear_local=clear, log=lambda lvl, m: self.logs.append(m))
        self.mux = build_mux(ParamSchema.from_yaml(MUX_SCHEMA).resolve({}))
        self.plant, self.grid = plant, grid
        self.t = 0.0
        self.xte, self.trace = [], []

    def go(self, goal, seconds=90.0):
        dt, k, cmd = 0.02, 0, (0.0, 0.0)
        self.nav.set_goal(goal, self.plant.pose, self.t)
        while self.t < seconds and self.nav.active:
            if k % 3 == 0:
                cmd = self.nav.step(self.t, self.plant.pose, self.plant.v, self.grid, None)
                self.mux.on_cmd_vel(self.t, *cmd)
                if self.nav.state == "following" and self.nav.detail == "drive":
                    proj = self.nav.pursuit.path.project(self.plant.x, self.plant.y)
                    self.xte.append(abs(proj.cross_track))
            self.mux.on_odometry(self.t, self.plant.v, self.plant.w)
            out = self.mux.step(self.t, self.t)
            self.plant.step(out.left, out.right, dt)
            self.trace.append((self.t, self.plant.x, self.plant.y, self.plant.yaw, self.plant.v))
            self.t += dt
            k += 1
        return self.nav


def fixed(path):
    return lambda pose, goal: PlanResult(True, path, "")


@pytest.mark.parametrize("scale,shift", [(1.0, 0.0), (0.85, 0.03), (1.15, -0.03)])
def test_follows_an_l_path_within_the_cross_track_bound_and_reaches_the_goal(scale, shift):
    plant = RoverKinematics(scale=scale, offset_shift=shift)
    run = Run(fixed([(0, 0), (3, 0), (3, 2), (1.5, 3.5)]), plant)
    nav = run.go(Goal(1.5, 3.5, None))
    assert nav.state == SUCCEEDED
    assert max(run.xte) <= 0.1
    assert math.hypot(plant.x - 1.5, plant.y - 3.5) <= 0.06
    assert max(abs(s[4]) for s in run.trace) <= 0.26  # cruise speed 0.22 m/s (the PID overshoots a little)


def test_converges_onto_a_path_from_an_offset_start():
    plant = RoverKinematics(y=0.4, yaw=0.3)
    run = Run(fixed([(0, 0), (5, 0)]), plant)
    run.nav.set_goal(Goal(5, 0, None), plant.pose, 0.0)
    nav = run.go(Goal(5, 0, None))
    assert nav.state == SUCCEEDED
    # within 2 m of travel the offset of 0.4 m is gone
    late = [abs(y) for t, x, y, yaw, v in run.trace if x > 2.0]
    assert max(late) < 0.05


def test_turns_in_place_when_the_path_starts_behind_and_takes_the_final_heading():
    plant = RoverKinematics(yaw=math.pi)
    run = Run(fixed([(0, 0), (2, 0)]), plant)
    nav = run.go(Goal(2, 0, math.pi / 2))
    assert nav.state == SUCCEEDED
    # it turned in place first: no translation until the heading is within the rotate threshold
    aligned_t = next(t for t, x, y, yaw, v in run.trace if abs(yaw) < 0.6)
    assert max(math.hypot(x, y) for t, x, y, yaw, v in run.trace if t < aligned_t) < 0.05
    assert abs(math.atan2(math.sin(plant.yaw - math.pi / 2), math.cos(plant.yaw - math.pi / 2))) <= 0.12


def test_a_short_goal_behind_is_driven_in_reverse():
    plant = RoverKinematics(x=2.0, y=1.0, yaw=0.0)
    run = Run(lambda pose, goal: PlanResult(True, [(pose.x, pose.y), (goal.x, goal.y)]), plant)
    nav = run.go(Goal(1.3, 1.05, None))
    assert nav.state == SUCCEEDED and nav.reverse
    assert all(abs(yaw) < 0.3 for _, _, _, yaw, _ in run.trace)  # it kept facing forward
    assert min(v for *_, v in run.trace) < -0.05
    assert math.hypot(plant.x - 1.3, plant.y - 1.05) <= 0.06
    # with reversing off, it turns round instead
    cfg = default_config()
    cfg.allow_reverse = False
    plant2 = RoverKinematics(x=2.0, y=1.0, yaw=0.0)
    run2 = Run(lambda pose, goal: PlanResult(True, [(pose.x, pose.y), (goal.x, goal.y)]), plant2, cfg)
    assert run2.go(Goal(1.3, 1.05, None)).state == SUCCEEDED and not run2.nav.reverse
    assert max(abs(yaw) for _, _, _, yaw, _ in run2.trace) > 2.5


def test_a_reverse_goal_is_backed_to_at_speed_slowing_only_at_its_end():
    # 0.8 m behind, as the Rover agent backs away from a person who came too close
    def backing(cfg):
        plant = RoverKinematics(x=2.0, y=1.0, yaw=0.0)
        run = Run(lambda pose, g: PlanResult(True, [(pose.x, pose.y), (g.x, g.y)]), plant, cfg)
        nav = run.go(Goal(1.2, 1.0, None), seconds=20.0)
        assert nav.state == SUCCEEDED and nav.reverse and abs(plant.x - 1.2) <= 0.06
        return run.trace[-1][0], min(v for *_, v in run.trace)

    cfg = default_config()
    took, fastest = backing(cfg)
    assert fastest < -0.9 * cfg.pursuit.max_speed_mps, fastest   # up to cruise speed backwards
    cfg.pursuit.reverse_approach_dist_m = cfg.pursuit.approach_dist_m
    took_long, _ = backing(cfg)   # the forward approach regulation over 0.6 of the 0.8 m: far slower
    assert took < 0.7 * took_long, (took, took_long)


def test_stuck_against_a_wall_recovers_in_order_and_fails_with_the_reason():
    plant = RoverKinematics(blocked=True)  # the tracks spin, the Rover does not move forward
    cleared = []
    run = Run(fixed([(0, 0), (3, 0)]), plant, clear=lambda: cleared.append(1) or True)
    nav = run.go(Goal(3, 0, None), seconds=120.0)
    assert nav.state == FAILED and "recoveries exhausted" in nav.result[1] and "stuck" in nav.result[1]
    assert nav.recoveries.counts == {"back_up": 1, "rotate": 1, "clear_local_costmap": 1, "replan": 1}
    assert cleared == [1]
    order = [m.split()[1] for m in run.logs if m.startswith("recovery ")]
    assert order == ["back_up", "rotate", "clear_local_costmap", "replan"]
    assert min(s[1] for s in run.trace) < -0.15  # it backed up (backwards is free)


def test_a_recovery_that_works_lets_the_goal_succeed():
    plant = RoverKinematics(blocked=True)
    run = Run(fixed([(0, 0), (3, 0)]), plant)
    nav = run.nav
    nav.set_goal(Goal(3, 0, None), plant.pose, 0.0)
    # unblock as soon as the first recovery starts (it backed away from what held it)
    original = nav._start_recovery

    def start(*a, **k):
        plant.blocked = False
        return original(*a, **k)
    nav._start_recovery = start
    assert run.go(Goal(3, 0, None)).state == SUCCEEDED
    assert nav.recoveries.counts["back_up"] == 1 and nav.recoveries.counts["rotate"] == 0


def test_a_blocked_path_is_replanned():
    grid = CostGrid(0.1, -1.0, -2.0, 60, 40, np.zeros(2400, dtype=np.int16))
    straight = [(0, 0), (4, 0)]
    detour = [(0, 0), (1.5, 0), (2.0, 0.8), (3.0, 0.8), (4, 0)]
    paths = iter([straight, detour])
    plant = RoverKinematics()
    run = Run(lambda pose, goal: PlanResult(True, next(paths, detour)), plant, grid=grid)
    cfg = run.cfg
    cfg.replan_period_s = 0.0
    run.nav.set_goal(Goal(4, 0, None), plant.pose, 0.0)
    grid.cells[20, 35] = 100  # a box appears at (2.5, 0) on the straight path
    nav = run.go(Goal(4, 0, None))
    assert nav.state == SUCCEEDED and nav.replans >= 1
    assert any("path blocked" in m for m in run.logs)
    assert min(math.hypot(x - 2.55, y - 0.05) for _, x, y, _, _ in run.trace) > 0.3


def test_oscillation_is_detected():
    from py_nodes.navigation.recovery import MonitorConfig, ProgressMonitor
    mon = ProgressMonitor(MonitorConfig())
    for k in range(200):
        t = k * 0.05
        mon.add(t, Pose2D(0.0, 0.0, 0.3 * math.sin(t * 3)), 0.0, 0.5 if int(t) % 2 else -0.5, 0.0)
    assert mon.check(10.0).startswith(("oscillating", "stuck"))
    mon = ProgressMonitor(MonitorConfig())
    for k in range(200):
        t = k * 0.05
        mon.add(t, Pose2D(0.2 * t, 0.0, 0.0), 0.2, 0.0, 0.2 * t)
    assert mon.check(10.0) == ""


def test_path_projection_and_cost_distance():
    p = PathLine([(0, 0), (2, 0), (2, 2)])
    pr = p.project(1.0, 0.3)
    assert pr.s == pytest.approx(1.0) and pr.cross_track == pytest.approx(0.3)
    assert p.project(2.2, 1.0).cross_track == pytest.approx(-0.2)  # right of the second leg
    assert p.point_at(3.0) == pytest.approx((2.0, 1.0)) and p.length == pytest.approx(4.0)
    # the window keeps the projection from jumping ahead
    dense = PathLine(p.sample(0.0, 4.0, 0.05))
    assert dense.project(2.0, 0.9, 0.0, 1.0).s <= 1.05
    assert distance_from_cost(100, 0.15, 10.0) == 0.0 and distance_from_cost(0, 0.15, 10.0) == math.inf
    # costmap_2d's cost 252 exp(-k (d - r)) published as 1 + floor(97 (c - 1) / 251): back within a cell
    for d in (0.2, 0.3, 0.45):
        c = int(252 * math.exp(-10.0 * (d - 0.15)))
        value = 1 + (97 * (c - 1)) // 251
        assert distance_from_cost(value, 0.15, 10.0) == pytest.approx(d, abs=0.03)


def test_a_new_goal_preempts_without_stopping_and_cancel_goes_idle():
    plant = RoverKinematics()
    run = Run(lambda pose, goal: PlanResult(True, [(pose.x, pose.y), (goal.x, goal.y)]), plant)
    nav = run.nav
    nav.set_goal(Goal(3, 0, None), plant.pose, 0.0)
    run.go(Goal(3, 0, None), seconds=5.0)
    v_before = plant.v
    nav.set_goal(Goal(3.0, 0.3, None), plant.pose, run.t)  # a follower's next goal
    v, w = nav.step(run.t + 0.07, plant.pose, plant.v)
    assert v_before > 0.15 and v > 0.15
    nav.cancel("preempted")
    assert nav.state == "idle" and nav.result == ("cancelled", "preempted")
    assert nav.step(run.t + 0.13, plant.pose, plant.v) == (0.0, 0.0)
