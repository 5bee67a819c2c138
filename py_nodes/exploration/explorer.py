"""The explorer's state machine (TR §5.4, §8.2): scan by turning in place, then frontier goals
until no reachable frontier is left, then the camera sweep until stopped. No rospy: the node feeds
it costmaps, poses, the navigator's goal outcomes and the time, and executes what it returns
(send a goal, cancel the goal).

Phases (sar_msgs/ExplorationStatus): idle → scanning → frontiers → sweep (complete is reported by
`complete`, the latched event). A start with the map already explored goes straight to the sweep.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from py_nodes.exploration.frontiers import (
    Blacklist,
    CostWeights,
    Frontier,
    assign_goals,
    explored_fraction,
    find_frontiers,
)
from py_nodes.exploration.grid import Grid, Reachability
from py_nodes.exploration.sweep import CameraCoverage, CameraModel, choose_sweep_goal
from sar_common.frames import wrap_pi
from sar_common.params import ParamSchema

SCHEMA = Path(__file__).resolve().parents[1] / "config" / "explorer.yaml"

IDLE, SCANNING, FRONTIERS, SWEEP = "idle", "scanning", "frontiers", "sweep"


@dataclass(frozen=True)
class ExplorerConfig:
    """The explorer's parameters; their defaults and meanings are in config/explorer.yaml only."""
    min_frontier_size_m: float
    goal_max_cost: int
    goal_search_radius_m: float
    min_goal_distance_m: float
    distance_weight: float
    size_weight: float
    heading_weight: float
    blacklist_radius_m: float
    blacklist_change_cells: int
    blacklist_max_age_s: float
    progress_timeout_s: float
    progress_min_m: float
    goal_timeout_s: float
    scan_step_rad: float
    scan_turns: float
    scan_goal_timeout_s: float
    complete_confirm_s: float
    camera_hfov_rad: float
    camera_range_m: float
    camera_min_range_m: float
    camera_offset_m: float
    coverage_resolution_m: float
    sweep_spacing_m: float
    sweep_headings: int
    sweep_distance_decay_per_m: float
    sweep_min_gain_cells: int
    sweep_restart_fraction: float
    blacklist_retry_rounds: int

    @classmethod
    def from_params(cls, p: dict) -> ExplorerConfig:
        return cls(**{f.name: p[f.name] for f in fields(cls)})


def default_config(**overrides) -> ExplorerConfig:
    """The node's schema defaults, with `overrides`."""
    return ExplorerConfig.from_params(ParamSchema.from_yaml(SCHEMA).resolve(overrides))


@dataclass
class Goal:
    x: float
    y: float
    yaw: float | None      # None: any final heading
    purpose: str           # scan, frontier, sweep


@dataclass
class Command:
    kind: str              # send, cancel
    goal: Goal | None = None


@dataclass
class Status:
    phase: str = IDLE
    explored_fraction: float = 0.0
    known_free_cells: int = 0
    unknown_reachable_cells: int = 0
    frontiers_left: int = 0
    frontiers_blacklisted: int = 0
    exploration_complete: bool = False
    swept_fraction: float = 0.0
    sweep_rounds: int = 0
    goals_sent: int = 0
    goals_failed: int = 0
    detail: str = ""


@dataclass
class _Active:
    goal: Goal
    sent_at: float
    best_distance: float = math.inf
    best_at: float = 0.0
    frontier_point: tuple[float, float] | None = None


@dataclass
class Explorer:
    cfg: ExplorerConfig = field(default_factory=lambda: default_config())

    def __post_init__(self):
        c = self.cfg
        self.weights = CostWeights(c.distance_weight, c.size_weight, c.heading_weight)
        bl = (c.blacklist_radius_m, c.blacklist_change_cells, c.blacklist_max_age_s)
        self.blacklist = Blacklist(*bl)
        self.sweep_blacklist = Blacklist(*bl)
        self.coverage = CameraCoverage(CameraModel(c.camera_hfov_rad, c.camera_range_m, c.camera_min_range_m),
                                       c.coverage_resolution_m)
        self.status = Status()
        self.costmap: Grid | None = None
        self.reach: Reachability | None = None
        self.frontiers: list[Frontier] = []
        self.active: _Active | None = None
        self.pose: tuple[float, float, float] | None = None
        self.complete = False
        self._scanned = False
        self._scan_left = 0
        self._scan_yaw0: float | None = None
        self._no_frontier_since: float | None = None
        self._retries = 0
        self._fresh_costmap = False
        self._free_cells: set = set()
        self.sent: list[Goal] = []     # every goal sent (the node may log them; tests read them)

    # ------------------------------------------------------------------------------------ inputs
    def start(self, now: float) -> str:
        if self.status.phase != IDLE:
            return f"already {self.status.phase}"
        if self.complete:
            self.status.phase = SWEEP
        elif not self._scanned:
            self.status.phase = SCANNING
            self._scan_left = self._scan_goals()
            self._scan_yaw0 = None    # taken at the first scan goal
        else:
            self.status.phase = FRONTIERS
        self._no_frontier_since = None
        return f"started: {self.status.phase}"

    def _scan_goals(self) -> int:
        return int(math.ceil(self.cfg.scan_turns * 2 * math.pi / self.cfg.scan_step_rad - 1e-6))

    def stop(self) -> Command | None:
        self.status.phase = IDLE
        if self.active is not None:
            self.active = None
            return Command("cancel")
        return None

    def on_pose(self, pose: tuple[float, float, float]) -> None:
        self.pose = pose

    def on_costmap(self, grid: Grid, now: float) -> None:
        """A new global costmap: frontiers, reachability, blacklist expiry, explored fraction."""
        self.costmap = grid
        self._fresh_costmap = True
        self.blacklist.update(grid, now)
        self.sweep_blacklist.update(grid, now)
        if self.pose is None:
            return
        c = self.cfg
        self.reach = Reachability(grid, self.pose[:2], c.goal_max_cost)
        self.frontiers = find_frontiers(grid, c.min_frontier_size_m)
        assign_goals(self.frontiers, self.reach, self.pose, self.weights, c.goal_search_radius_m,
                     c.min_goal_distance_m)
        reachable_free = self.reach.reachable()
        frac, f_count, u_count = explored_fraction(grid, reachable_free)
        s = self.status
        s.explored_fraction, s.known_free_cells, s.unknown_reachable_cells = frac, f_count, u_count
        s.frontiers_left = sum(1 for f in self.frontiers
                               if f.goal is not None and not self.blacklist.covers(f))
        s.frontiers_blacklisted = len(self.blacklist)
        self._free_cells = self.coverage.free_cells(grid, reachable_free)
        s.swept_fraction = self.coverage.swept_fraction(self._free_cells)
        if self.active is not None:
            d = self.reach.distance_to(self.active.goal.x, self.active.goal.y)
            if d < self.active.best_distance - c.progress_min_m:
                self.active.best_distance, self.active.best_at = d, now

    def on_camera_pose(self, pose: tuple[float, float, float]) -> None:
        """The camera's pose in the map (x, y, yaw): marks what it sees."""
        if self.costmap is not None:
            self.coverage.observe(self.costmap, pose)

    def goal_done(self, now: float, outcome: str) -> None:
        """The navigator finished the active goal: succeeded, aborted, rejected, preempted, lost."""
        a, self.active = self.active, None
        if a is None:
            return
        if outcome != "succeeded":
            self.status.goals_failed += 1
        g = a.goal
        if g.purpose == "scan":
            self._scan_left -= 1
            if outcome in ("aborted", "rejected"):
                self._scan_left = 0   # the navigator cannot turn here: go on with the frontiers
            return
        if self.costmap is None:
            return
        if g.purpose == "frontier":
            # reached or not, a frontier still there afterwards is not worth the same goal again
            # until the map around it changes
            if outcome != "preempted":
                point = a.frontier_point or (g.x, g.y)
                self.blacklist.add(self.costmap, point[0], point[1], now)
                self.status.detail = f"frontier at ({point[0]:.2f}, {point[1]:.2f}) {outcome}"
        elif g.purpose == "sweep" and outcome in ("aborted", "rejected", "lost"):
            self.sweep_blacklist.add(self.costmap, g.x, g.y, now)

    # -------------------------------------------------------------------------------------- step
    def step(self, now: float) -> Command | None:
        """What to do now: a goal to send, a goal to cancel, or nothing."""
        s = self.status
        if s.phase == IDLE or self.pose is None:
            return None
        if self.active is not None:
            return self._watch(now)
        if s.phase == SCANNING:
            if self._scan_left <= 0:
                self._scanned = True
                s.phase = FRONTIERS
            else:
                if self._scan_yaw0 is None:
                    self._scan_yaw0 = self.pose[2]
                done = self._scan_goals() - self._scan_left + 1
                yaw = wrap_pi(self._scan_yaw0 + done * self.cfg.scan_step_rad)
                return self._send(Goal(self.pose[0], self.pose[1], yaw, "scan"), now)
        if s.phase == FRONTIERS:
            return self._next_frontier(now)
        if s.phase == SWEEP:
            return self._next_sweep(now)
        return None

    def _send(self, goal: Goal, now: float, frontier_point=None, distance=math.inf) -> Command:
        self.active = _Active(goal, now, distance, now, frontier_point)
        self.sent.append(goal)
        self.status.goals_sent += 1
        return Command("send", goal)

    def _watch(self, now: float) -> Command | None:
        a, c = self.active, self.cfg
        timeout = c.scan_goal_timeout_s if a.goal.purpose == "scan" else c.goal_timeout_s
        stalled = a.goal.purpose != "scan" and now - a.best_at > c.progress_timeout_s
        if now - a.sent_at > timeout or stalled:
            why = "no progress" if stalled else "timeout"
            self.goal_done(now, "aborted")
            self.status.detail = f"{a.goal.purpose} goal ({a.goal.x:.2f}, {a.goal.y:.2f}): {why}"
            return Command("cancel")
        if a.goal.purpose == "frontier" and self._fresh_costmap:
            self._fresh_costmap = False
            # the frontier this goal is for was explored on the way: on to the next one
            if not self._frontier_still_there(a.frontier_point):
                self.active = None
                self.status.detail = "frontier explored on the way"
                return self._next_frontier(now, replace=True)
        return None

    def _frontier_still_there(self, point) -> bool:
        if point is None or self.costmap is None:
            return True
        r2 = self.cfg.blacklist_radius_m ** 2
        for f in self.frontiers:
            mx, my = self.costmap.centre(f.cells[:, 0], f.cells[:, 1])
            if np.any((mx - point[0]) ** 2 + (my - point[1]) ** 2 <= r2):
                return True
        return False

    def _next_frontier(self, now: float, replace: bool = False) -> Command | None:
        candidates = [f for f in self.frontiers if f.goal is not None and not self.blacklist.covers(f)]
        if not candidates:
            if replace:
                return Command("cancel")
            if self._no_frontier_since is None:
                self._no_frontier_since = now
                self._fresh_costmap = False
            # complete only after a while and at least one fresh costmap without frontiers
            if now - self._no_frontier_since >= self.cfg.complete_confirm_s and self._fresh_costmap:
                if len(self.blacklist) and self._retries < self.cfg.blacklist_retry_rounds:
                    # the blacklisted frontiers get one more chance (the navigator may have
                    # recovered, a person may have stood in the way)
                    self._retries += 1
                    self.blacklist.entries.clear()
                    self._no_frontier_since = None
                    self.status.detail = f"retrying the blacklisted frontiers ({self._retries})"
                    return None
                self.complete = True
                self.status.exploration_complete = True
                self.status.phase = SWEEP
                self.status.detail = "exploration complete"
            return None
        self._no_frontier_since = None
        best = min(candidates, key=lambda f: f.cost)
        yaw = math.atan2(best.point[1] - best.goal[1], best.point[0] - best.goal[0])
        if math.hypot(best.point[0] - best.goal[0], best.point[1] - best.goal[1]) < 0.05:
            yaw = None
        return self._send(Goal(best.goal[0], best.goal[1], yaw, "frontier"), now, best.point, best.distance_m)

    def _next_sweep(self, now: float) -> Command | None:
        if self.reach is None or self.costmap is None:
            return None
        c = self.cfg
        if self.status.swept_fraction >= c.sweep_restart_fraction:
            self._new_round()
        goal = self._sweep_goal()
        if goal is None and self.coverage.seen:
            self._new_round()   # nothing left worth a goal: start the sweep over
            goal = self._sweep_goal()
        if goal is None:
            return None
        return self._send(Goal(goal.x, goal.y, goal.yaw, "sweep"), now, None, goal.distance_m)

    def _sweep_goal(self):
        c = self.cfg
        reach = self.reach
        if len(self.sweep_blacklist):
            ok = reach.goal_ok.copy()
            ys, xs = np.nonzero(ok)
            mx, my = self.costmap.centre(xs, ys)
            for e in self.sweep_blacklist.entries:
                near = (mx - e.x) ** 2 + (my - e.y) ** 2 <= c.blacklist_radius_m ** 2
                ok[ys[near], xs[near]] = False
            reach = _Masked(reach, ok)
        return choose_sweep_goal(self.coverage, self.costmap, reach, self._free_cells, c.sweep_spacing_m,
                                 c.sweep_headings, c.sweep_distance_decay_per_m, c.sweep_min_gain_cells,
                                 c.camera_offset_m)

    def _new_round(self) -> None:
        self.coverage.reset()
        self.status.sweep_rounds += 1
        self.status.swept_fraction = 0.0


class _Masked:
    """A Reachability with fewer goal cells."""

    def __init__(self, reach: Reachability, goal_ok: np.ndarray):
        self.grid, self.dist, self.goal_ok = reach.grid, reach.dist, goal_ok
