"""The Rover's navigator (TR §5.3): a goal → a plan from the planner → regulated pure pursuit along
it, replanning when the path becomes blocked and periodically, with stuck and oscillation
detection and recoveries. No rospy: the planner, the local costmap's clearing and the log are
callables given by the node (or a test).

States (sar_msgs/NavigationStatus): idle → planning → following ⇄ recovering → succeeded | failed.
- planning: `planner(pose, goal)` → PlanResult; a failure starts the recoveries (the start may be
  the problem: a Rover wedged in inflation), and the goal fails when they are exhausted.
- following: each step checks the path still ahead (from `blocked_skip_m` in front of the Rover
  to `blocked_check_distance_m`) on the global costmap and on the local costmap (whose scan layer
  sees a new obstacle at 10 Hz, before the map does); a cell at or above `blocked_cost` (99 =
  inscribed) replans. Every `replan_period_s` it replans too and takes the new path if the
  planner succeeds. Reversing: with `allow_reverse`, a goal behind the Rover (bearing beyond
  `reverse_min_angle_rad`) closer than `reverse_max_distance_m` is driven backwards (TR §5.5.2:
  the followed person came too close; the camera keeps facing it).
- recovering: `ProgressMonitor` says stuck, oscillating or no progress → the next recovery of
  back_up (unless the local costmap shows an obstacle behind), rotate (towards the path),
  clear_local_costmap, replan; each logged and counted. Progress of `recovery_reset_m` along the
  path makes the sequence start over; stuck again with all tried → failed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from py_nodes.navigation.geometry import CostGrid, PathLine, Pose2D, angle_diff, distance_from_cost, to_body
from py_nodes.navigation.pure_pursuit import PursuitConfig, RegulatedPurePursuit
from py_nodes.navigation.recovery import RECOVERIES, MonitorConfig, ProgressMonitor, RecoverySequence
from sar_common.params import ParamSchema

IDLE, PLANNING, FOLLOWING, RECOVERING, SUCCEEDED, FAILED = (
    "idle", "planning", "following", "recovering", "succeeded", "failed")


@dataclass(frozen=True)
class Goal:
    x: float
    y: float
    yaw: float | None  # None: any final heading


@dataclass
class PlanResult:
    ok: bool
    path_xy: list | np.ndarray = field(default_factory=list)
    message: str = ""


@dataclass
class NavigatorConfig:
    pursuit: PursuitConfig = field(default_factory=PursuitConfig)
    monitor: MonitorConfig = field(default_factory=MonitorConfig)
    allow_reverse: bool = True
    reverse_max_distance_m: float = 1.0
    reverse_min_angle_rad: float = 2.0
    replan_period_s: float = 5.0
    blocked_cost: int = 99
    blocked_check_distance_m: float = 3.0
    blocked_skip_m: float = 0.3
    blocked_replan_min_interval_s: float = 1.0
    backup_distance_m: float = 0.25
    backup_speed_mps: float = 0.1
    backup_timeout_s: float = 6.0
    rotate_angle_rad: float = 1.57
    rotate_speed_radps: float = 0.6
    rotate_timeout_s: float = 10.0
    recovery_reset_m: float = 0.5
    inscribed_radius_m: float = 0.15
    cost_scaling_factor: float = 10.0


@dataclass
class NavStatus:
    state: str
    goal: Goal | None
    distance_to_goal_m: float
    cross_track_error_m: float
    replans: int
    recovery_counts: dict
    detail: str


class Navigator:
    def __init__(self, cfg: NavigatorConfig, planner, clear_local=None, log=None):
        self.cfg = cfg
        self.planner = planner
        self.clear_local = clear_local or (lambda: False)
        self.log = log or (lambda level, msg: None)
        self.pursuit = RegulatedPurePursuit(cfg.pursuit)
        self.monitor = ProgressMonitor(cfg.monitor)
        self.recoveries = RecoverySequence(RECOVERIES)
        self.state = IDLE
        self.goal: Goal | None = None
        self.reverse = False
        self.replans = 0
        self.detail = ""
        self.result: tuple[str, str] | None = None  # (succeeded | failed, reason) of the last goal
        self.distance_to_goal = 0.0
        self.cross_track = 0.0
        self._need_plan = False
        self._last_plan_t = -math.inf
        self._last_blocked_t = -math.inf
        self._last_t: float | None = None
        self._rec: dict | None = None
        self._remaining_at_recovery = math.inf

    # goals ---------------------------------------------------------------------------------------
    def set_goal(self, goal: Goal, pose: Pose2D, now: float) -> None:
        """A new goal (preempts the current one)."""
        self.goal = goal
        c = self.cfg
        bx, by = to_body(pose, goal.x, goal.y)
        dist = math.hypot(bx, by)
        self.reverse = (c.allow_reverse and dist <= c.reverse_max_distance_m
                        and dist > c.pursuit.xy_goal_tolerance_m
                        and abs(math.atan2(by, bx)) > c.reverse_min_angle_rad)
        self.state, self.result, self.detail = PLANNING, None, ""
        self.replans = 0
        self.recoveries = RecoverySequence(RECOVERIES)
        self._remaining_at_recovery = math.inf
        self._need_plan = True
        self._rec = None
        self.monitor.reset(now)  # the commanded speed carries over: a new goal does not stop the Rover
        self.log("info", f"goal ({goal.x:.2f}, {goal.y:.2f})"
                 + (f" yaw {goal.yaw:.2f}" if goal.yaw is not None else "")
                 + (", reversing" if self.reverse else ""))

    def cancel(self, reason: str = "cancelled") -> None:
        """Stops pursuing the goal; the state becomes idle, the result ("cancelled", reason)."""
        if self.state in (PLANNING, FOLLOWING, RECOVERING):
            self._finish(IDLE, reason, level="info")
            self.result = ("cancelled", reason)

    def _finish(self, state: str, reason: str, level: str = "info") -> None:
        self.state, self.detail = state, reason
        self.result = (state, reason)
        self._rec = None
        self.pursuit.reset_speed()
        self.log(level, f"goal {'cancelled' if state == IDLE else state}: {reason}")

    # status --------------------------------------------------------------------------------------
    def status(self) -> NavStatus:
        return NavStatus(self.state, self.goal, self.distance_to_goal, self.cross_track, self.replans,
                         dict(self.recoveries.counts), self.detail)

    @property
    def active(self) -> bool:
        return self.state in (PLANNING, FOLLOWING, RECOVERING)

    # the control step ----------------------------------------------------------------------------
    def step(self, now: float, pose: Pose2D, v_meas: float, global_grid: CostGrid | None = None,
             local_grid: CostGrid | None = None) -> tuple[float, float]:
        """(v, w) for this step."""
        dt = 0.0 if self._last_t is None else max(0.0, now - self._last_t)
        self._last_t = now
        if not self.active:
            return 0.0, 0.0
        self.distance_to_goal = math.hypot(self.goal.x - pose.x, self.goal.y - pose.y)
        if self.state == RECOVERING:
            return self._recover(now, pose, local_grid)
        if self._need_plan and not self._plan(now, pose):
            return 0.0, 0.0
        if self.state != FOLLOWING:
            return 0.0, 0.0
        c = self.cfg
        # replan when the path ahead is blocked, or periodically
        blocked = self._blocked(global_grid, local_grid)
        if blocked and now - self._last_blocked_t >= c.blocked_replan_min_interval_s:
            self._last_blocked_t = now
            self.log("info", f"path blocked at ({blocked[0]:.2f}, {blocked[1]:.2f}): replanning")
            if not self._plan(now, pose, reason="blocked"):
                return 0.0, 0.0
        elif c.replan_period_s > 0 and now - self._last_plan_t >= c.replan_period_s:
            self._plan(now, pose, reason="periodic", keep_on_failure=True)
        if self.state != FOLLOWING:
            return 0.0, 0.0
        cmd = self.pursuit.step(pose, v_meas, dt, self._obstacle_distance_fn(local_grid))
        self.cross_track = cmd.cross_track_m
        self.distance_to_goal = math.hypot(self.goal.x - pose.x, self.goal.y - pose.y)
        if cmd.phase == "arrived":
            self._finish(SUCCEEDED, f"reached within {self.distance_to_goal:.3f} m")
            return 0.0, 0.0
        self.detail = cmd.phase
        self.monitor.add(now, pose, cmd.v, cmd.w, -cmd.remaining_m)  # progress: the way left shrinks
        if cmd.remaining_m <= self._remaining_at_recovery - c.recovery_reset_m:
            self.recoveries.reset()  # it got going again: the next trouble starts from back_up
            self._remaining_at_recovery = cmd.remaining_m
        problem = self.monitor.check(now)
        if problem:
            self.log("warn", problem)
            return self._start_recovery(now, pose, problem)
        return cmd.v, cmd.w

    # planning ------------------------------------------------------------------------------------
    def _plan(self, now: float, pose: Pose2D, reason: str = "", keep_on_failure: bool = False) -> bool:
        self._need_plan = False
        self._last_plan_t = now
        goal = self.goal
        if math.hypot(goal.x - pose.x, goal.y - pose.y) <= self.cfg.pursuit.xy_goal_tolerance_m:
            res = PlanResult(True, [(pose.x, pose.y), (goal.x, goal.y)], "already there")
        else:
            try:
                res = self.planner(pose, goal)
            except Exception as err:  # the planner's transport failed: as a failed plan
                res = PlanResult(False, [], f"planner call failed: {err}")
        if reason:
            self.replans += 1
        if not res.ok or len(res.path_xy) == 0:
            if keep_on_failure and self.state == FOLLOWING:
                self.log("info", f"periodic replan failed ({res.message}); keeping the current path")
                return True
            self.log("warn", f"planning failed: {res.message}")
            self._start_recovery(now, pose, f"planning failed: {res.message}")
            return False
        xy = np.asarray(res.path_xy, dtype=float).reshape(-1, 2)
        first = self.pursuit.path is None or self.state != FOLLOWING
        self.pursuit.set_path(PathLine(xy), self.goal.yaw, self.reverse, pose)
        if first or reason == "blocked":
            self.monitor.reset(now)
        self.state = FOLLOWING
        return True

    def _blocked(self, global_grid: CostGrid | None, local_grid: CostGrid | None):
        """The first path point ahead whose cell is blocked on either costmap, or None."""
        path = self.pursuit.path
        if path is None:
            return None
        c = self.cfg
        s0 = self.pursuit.s + c.blocked_skip_m
        if s0 >= path.length:
            return None
        pts = path.sample(s0, self.pursuit.s + c.blocked_check_distance_m, 0.05)
        for grid in (global_grid, local_grid):
            if grid is None:
                continue
            costs = grid.costs_at(pts)
            hit = np.nonzero(costs >= c.blocked_cost)[0]
            if len(hit):
                return tuple(pts[hit[0]])
        return None

    def _obstacle_distance_fn(self, local_grid: CostGrid | None):
        if local_grid is None:
            return None
        c = self.cfg

        def fn(pts):
            costs = local_grid.costs_at(pts)
            known = costs[costs >= 0]
            if len(known) == 0:
                return None
            return distance_from_cost(int(known.max()), c.inscribed_radius_m, c.cost_scaling_factor)
        return fn

    # recoveries ----------------------------------------------------------------------------------
    def _start_recovery(self, now: float, pose: Pose2D, problem: str) -> tuple[float, float]:
        name = self.recoveries.next()
        if name is None:
            self._finish(FAILED, f"{problem}; recoveries exhausted ({', '.join(RECOVERIES)})", level="warn")
            return 0.0, 0.0
        self.log("warn", f"recovery {name} (#{self.recoveries.counts[name]}) after: {problem}")
        self._remaining_at_recovery = min(self._remaining_at_recovery, self.distance_to_goal)
        self.state, self.detail = RECOVERING, f"{name}: {problem}"
        self._rec = {"name": name, "t0": now, "x0": pose.x, "y0": pose.y, "yaw_last": pose.yaw, "turned": 0.0,
                     "dir": self._rotate_direction(pose), "problem": problem}
        self.pursuit.reset_speed()
        return self._recover(now, pose, None)

    def _rotate_direction(self, pose: Pose2D) -> float:
        path = self.pursuit.path
        if path is not None and path.length > 0:
            x, y = path.point_at(self.pursuit.s + 0.5)
        else:
            x, y = self.goal.x, self.goal.y
        bx, by = to_body(pose, x, y)
        return 1.0 if math.atan2(by, bx) >= 0 else -1.0

    def _recover(self, now: float, pose: Pose2D, local_grid: CostGrid | None) -> tuple[float, float]:
        r, c = self._rec, self.cfg
        name, elapsed = r["name"], now - r["t0"]
        done = False
        out = (0.0, 0.0)
        if name == "back_up":
            moved = math.hypot(pose.x - r["x0"], pose.y - r["y0"])
            if elapsed == 0.0 and local_grid is not None and self._obstacle_behind(pose, local_grid):
                self.log("warn", "back_up skipped: obstacle behind on the local costmap")
                done = True
            elif moved >= c.backup_distance_m or elapsed > c.backup_timeout_s:
                done = True
            else:
                out = (-c.backup_speed_mps, 0.0)
        elif name == "rotate":
            r["turned"] += abs(angle_diff(pose.yaw, r["yaw_last"]))
            r["yaw_last"] = pose.yaw
            if r["turned"] >= c.rotate_angle_rad or elapsed > c.rotate_timeout_s:
                done = True
            else:
                out = (0.0, r["dir"] * c.rotate_speed_radps)
        elif name == "clear_local_costmap":
            ok = self.clear_local()
            self.log("info", "local costmap cleared" if ok else "local costmap clearing not available")
            done = True
        else:  # replan
            done = True
        if not done:
            return out
        self._rec = None
        self.monitor.reset(now)
        if name == "replan" or self.pursuit.path is None or r["problem"].startswith("planning failed"):
            self.state = PLANNING
            self._need_plan = True
            self.replans += 1 if self.pursuit.path is not None else 0
        else:
            self.state = FOLLOWING
        return 0.0, 0.0

    def _obstacle_behind(self, pose: Pose2D, grid: CostGrid) -> bool:
        d = self.cfg.backup_distance_m + 0.2  # half the hull's length behind base_link
        ss = np.linspace(0.1, d, 8)
        pts = np.stack([pose.x - ss * math.cos(pose.yaw), pose.y - ss * math.sin(pose.yaw)], axis=1)
        return bool(np.any(grid.costs_at(pts) >= 100))


SCHEMA = Path(__file__).resolve().parents[1] / "config" / "rover_navigator.yaml"


def config_from_params(p) -> NavigatorConfig:
    """The navigator's configuration from its node parameters (a namespace or dict of
    py_nodes/config/rover_navigator.yaml's names)."""
    p = p if isinstance(p, dict) else vars(p)

    def pick(cls):
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in p.items() if k in names})
    return NavigatorConfig(pursuit=pick(PursuitConfig), monitor=pick(MonitorConfig),
                           **{k: v for k, v in p.items()
                              if k in {f.name for f in fields(NavigatorConfig)} - {"pursuit", "monitor"}})


def default_config() -> NavigatorConfig:
    """The configuration of the schema's defaults."""
    return config_from_params(ParamSchema.from_yaml(SCHEMA).resolve({}))
