"""The Rover agent's state machine (TR §4.1.1): *map_area* (explore), *track* (follow a colour),
*drive_to_dp* (go to another agent's estimate until the Rover's own camera sees the person, then
report it and track), *idle*. No rospy: the node feeds it commands, person estimates, the pose, the
costmap, the explorer's completion and the navigator's outcomes, and implements `Ports` (the
explorer's start/stop, goals to the navigator).

Events (each published at once in AgentState.detail): "person_found <color>" (the own camera sees
a colour not seen since the command began or since it was lost), "arrived <color>" (drive_to_dp:
the own camera sees the person), "person_lost <color>" (track: no live estimate of it for
`lost_timeout_s`), "exploration_complete".
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Protocol

from py_nodes.exploration.grid import Grid, Reachability
from py_nodes.rover_agent.follow import FollowConfig, FollowGoal, GoalThrottle, follow_goal, holding
from sar_common.frames import wrap_pi
from sar_common.params import ParamSchema

SCHEMA = Path(__file__).resolve().parents[1] / "config" / "rover_agent.yaml"

IDLE, MAP_AREA, TRACK, DRIVE_TO_DP, FAILED = "idle", "map_area", "track", "drive_to_dp", "failed"
COMMANDS = (IDLE, MAP_AREA, TRACK, DRIVE_TO_DP)
FAR_M = 30.0   # [m] farther than any arena: the search radius of "the reachable place nearest to"


class Ports(Protocol):
    def explorer_start(self) -> bool: ...
    def explorer_stop(self) -> bool: ...
    def send_goal(self, x: float, y: float, yaw: float | None, purpose: str) -> None: ...
    def cancel_goal(self) -> None: ...


@dataclass(frozen=True)
class Estimate:
    """One person as one agent's tracker estimates it (sar_msgs/DistressedPerson)."""
    color: str
    agent: str
    x: float
    y: float
    vx: float
    vy: float
    visible: bool
    lost: bool
    stamp: float          # [s] time of the estimate


@dataclass(frozen=True)
class AgentConfig:
    """The agent's parameters; defaults and meanings in config/rover_agent.yaml only."""
    wanted_distance_m: float
    lead_s: float
    reverse_margin_m: float
    reverse_lead_s: float
    max_reverse_m: float
    goal_search_radius_m: float
    resend_distance_m: float
    resend_period_s: float
    min_period_s: float
    hold_tolerance_m: float
    goal_max_cost: int
    lost_timeout_s: float
    estimate_stale_s: float
    drive_timeout_s: float
    look_around_step_rad: float
    look_around_goals: int
    camera_hfov_rad: float
    unseen_in_view_s: float
    unseen_in_view_min_m: float
    unseen_in_view_max_m: float
    closing_window_s: float
    closing_min_mps: float

    @classmethod
    def from_params(cls, p: dict) -> AgentConfig:
        return cls(**{f.name: p[f.name] for f in fields(cls)})

    def follow(self) -> FollowConfig:
        return FollowConfig(**{f.name: getattr(self, f.name) for f in fields(FollowConfig)})


def default_config(**overrides) -> AgentConfig:
    return AgentConfig.from_params(ParamSchema.from_yaml(SCHEMA).resolve(overrides))


class RoverAgent:
    def __init__(self, cfg: AgentConfig, ports: Ports):
        self.cfg = cfg
        self.ports = ports
        self.follow_cfg = cfg.follow()
        self.throttle = GoalThrottle(self.follow_cfg)
        self.state = IDLE
        self.busy = False
        self.task_succeeded = False
        self.detail = ""
        self.color = ""
        self.target: tuple[float, float] | None = None
        self.pose: tuple[float, float, float] | None = None
        self.costmap: Grid | None = None
        self._reach_cached: Reachability | None = None
        self.own: dict[str, Estimate] = {}
        self.others: dict[tuple[str, str], Estimate] = {}
        self.events: list[str] = []          # not yet published
        self.goals: list[tuple[float, float, float | None, str]] = []   # every goal sent
        self._announced: set[str] = set()
        self._last_live = -math.inf
        self._started = 0.0
        self._lost_reported = False
        self._look_left = 0
        self._seen: tuple[float, float, float] | None = None  # last sighting: x, y, bearing off heading
        self._sightings: deque = deque()   # (stamp, x, y) of the own visible estimate, closing_window_s
        self._unseen_since: float | None = None   # since when the estimate is in clear view, unseen
        self._looking = False                     # contradicted: looking past the last sighting
        self._nav_active = False
        self._exploring = False

    # ------------------------------------------------------------------------------------ inputs
    def on_command(self, command: str, color: str, target: tuple[float, float] | None, now: float) -> str:
        """Returns "" if accepted, else the reason it was refused."""
        if command not in COMMANDS:
            return f"unknown command {command!r}; known: {', '.join(COMMANDS)}"
        if command in (TRACK, DRIVE_TO_DP) and not color:
            return f"{command} needs a target_color"
        self._stop_all()
        self.state, self.color, self.detail = command, color, ""
        self.target = target if command == DRIVE_TO_DP else None
        self.busy = command != IDLE
        self.task_succeeded = False
        self._started = self._last_live = now
        self._lost_reported = False
        self._look_left = self.cfg.look_around_goals
        self._seen = self._unseen_since = None
        self._looking = False
        self._sightings.clear()
        self._announced = {c for c, e in self.own.items() if e.visible and not e.lost}
        self.throttle.reset()
        if command == MAP_AREA:
            if self.ports.explorer_start():
                self._exploring = True
                self.detail = "exploring"
            else:
                self._fail("the explorer did not start")
        return ""

    def on_pose(self, pose: tuple[float, float, float]) -> None:
        self.pose = pose

    def on_costmap(self, grid: Grid) -> None:
        self.costmap = grid

    def on_own_estimates(self, estimates: list[Estimate], now: float) -> None:
        self.own = {e.color: e for e in estimates}
        for e in estimates:
            if e.visible and not e.lost and e.color not in self._announced:
                self._announced.add(e.color)
                self._event(f"person_found {e.color}")
        for c in list(self._announced):
            e = self.own.get(c)
            if e is None or e.lost:
                self._announced.discard(c)

    def on_other_estimates(self, estimates: list[Estimate], now: float) -> None:
        for e in estimates:
            self.others[(e.agent, e.color)] = e
            if self.state == DRIVE_TO_DP and e.color == self.color and not e.lost:
                self.target = (e.x, e.y)

    def on_exploration_complete(self) -> None:
        if self.state == MAP_AREA and self.busy:
            self.busy, self.task_succeeded = False, True
            self._event("exploration_complete")

    def on_nav_done(self, outcome: str) -> None:
        self._nav_active = False

    # -------------------------------------------------------------------------------------- step
    def step(self, now: float) -> None:
        if self.pose is None:
            return
        if self.state == TRACK:
            self._track(now)
        elif self.state == DRIVE_TO_DP:
            self._drive(now)

    def _live(self, now: float) -> Estimate | None:
        """The estimate of the colour to follow: the own camera's while it is not lost, else the
        freshest of another agent's (the UAV sees from above)."""
        c = self.cfg
        e = self.own.get(self.color)
        if e is not None and not e.lost and now - e.stamp <= c.estimate_stale_s:
            return e
        others = [o for (_, col), o in self.others.items()
                  if col == self.color and not o.lost and now - o.stamp <= c.estimate_stale_s]
        return max(others, key=lambda o: o.stamp) if others else None

    def _reach(self) -> Reachability | None:
        """The goal cells reachable from the Rover. Only the set is used (goal_near), and it is the
        same from anywhere inside it: computed again when a new costmap comes (1 Hz) or the Rover is
        outside the last one's set, not at every step (the Python Dijkstra was most of this node's
        CPU)."""
        if self.costmap is None:
            return None
        r = self._reach_cached
        if r is not None and r.grid is self.costmap and math.isfinite(r.distance_to(*self.pose[:2])):
            return r
        self._reach_cached = Reachability(self.costmap, self.pose[:2], self.cfg.goal_max_cost)
        return self._reach_cached

    def _track(self, now: float) -> None:
        e = self._live(now)
        if e is None:
            if not self._lost_reported and now - self._last_live > self.cfg.lost_timeout_s:
                self._lost_reported = True
                self.busy, self.task_succeeded = False, False
                self._cancel()
                self._event(f"person_lost {self.color}")
            return
        self._last_live = now
        if self._lost_reported:      # found again (the own camera's person_found says so)
            self._lost_reported = False
            self.busy = True
        visible = self.own.get(self.color) is e and e.visible
        if self._contradicted(e, visible, now):
            # the camera looks at the estimate and sees nobody: the person left the view on the side
            # where it was last seen; turn past that sighting by half the field of view to look
            rx, ry, yaw = self.pose
            sx, sy, side = self._seen
            look = math.atan2(sy - ry, sx - rx) + math.copysign(self.cfg.camera_hfov_rad / 2, side)
            goal = FollowGoal(rx, ry, look, "look", (rx, ry), 0.0)
            if self.throttle.due(goal, now):
                self.throttle.sent(goal, now)
                self._send(rx, ry, look, "follow_look")
                self.detail = f"following {self.color}: look"
            return
        v = self._closing_velocity(e, visible)
        # holding only while the person stays in the band: where it is and where it will be lead_s
        # ahead (one walking at the Rover must make it back off before it is too close)
        ahead = (e.x + v[0] * self.cfg.lead_s, e.y + v[1] * self.cfg.lead_s)
        if visible and all(holding(self.pose, q, self.follow_cfg, self.cfg.camera_hfov_rad)
                           for q in ((e.x, e.y), ahead)):
            return
        goal = follow_goal(self.pose, (e.x, e.y), v, visible, self.follow_cfg, self._reach(),
                           self.throttle.last)
        if goal is None:
            self.detail = f"no free cell near the goal for {self.color}"
            return
        if self.throttle.due(goal, now):
            self.throttle.sent(goal, now)
            if goal.kind == "stop":       # backed off far enough: the navigator's goal cancelled
                self._cancel()
            else:
                self._send(goal.x, goal.y, goal.yaw, f"follow_{goal.kind}")
            self.detail = f"following {self.color}: {goal.kind}"

    def _closing_velocity(self, e: Estimate, visible: bool) -> tuple[float, float]:
        """The velocity the goal is predicted with: the tracker's, or, while the person comes at
        the Rover faster than it says, the estimate's displacement over the last closing_window_s.
        A person turning back turns the tracker's velocity only after ~1.5 s (its filter), and the
        Rover crept on towards it meanwhile; the displacement turns within the window."""
        c = self.cfg
        hist = self._sightings
        if not visible:
            hist.clear()
            return e.vx, e.vy
        if not hist or e.stamp > hist[-1][0]:
            hist.append((e.stamp, e.x, e.y))
        while len(hist) > 1 and hist[1][0] <= e.stamp - c.closing_window_s:
            hist.popleft()
        t0, x0, y0 = hist[0]
        if e.stamp - t0 < 0.8 * c.closing_window_s:
            return e.vx, e.vy
        vm = ((e.x - x0) / (e.stamp - t0), (e.y - y0) / (e.stamp - t0))
        rx, ry, _ = self.pose
        d = math.hypot(e.x - rx, e.y - ry)
        if d < 1e-6:
            return e.vx, e.vy
        ux, uy = (rx - e.x) / d, (ry - e.y) / d      # from the person towards the Rover
        towards_m, towards_e = vm[0] * ux + vm[1] * uy, e.vx * ux + e.vy * uy
        if towards_m > c.closing_min_mps and towards_m > towards_e:
            return vm
        return e.vx, e.vy

    def _contradicted(self, e: Estimate, visible: bool, now: float) -> bool:
        """Whether the own estimate has been in clear view of the camera for unseen_in_view_s without
        the person being seen; then it stays contradicted until the person is seen again or
        another agent's estimate takes over. Keeps the last sighting."""
        c = self.cfg
        rx, ry, yaw = self.pose
        bearing = wrap_pi(math.atan2(e.y - ry, e.x - rx) - yaw)
        if visible:
            self._seen = (e.x, e.y, bearing)
            self._unseen_since = None
            self._looking = False
            return False
        own = self.own.get(self.color) is e
        if self._looking and own:
            return True
        dist = math.hypot(e.x - rx, e.y - ry)
        in_view = (own and self._seen is not None
                   and abs(bearing) < c.camera_hfov_rad / 2 * 0.8
                   and c.unseen_in_view_min_m <= dist <= c.unseen_in_view_max_m
                   and (self.costmap is None or self.costmap.line_of_sight((rx, ry), (e.x, e.y))))
        if not in_view:
            self._unseen_since = None
            return False
        if self._unseen_since is None:
            self._unseen_since = now
        self._looking = now - self._unseen_since >= c.unseen_in_view_s
        return self._looking

    def _drive(self, now: float) -> None:
        c = self.cfg
        own = self.own.get(self.color)
        if own is not None and own.visible and not own.lost and now - own.stamp <= c.estimate_stale_s:
            self._event(f"arrived {self.color}")
            self.state, self.busy, self.task_succeeded = TRACK, True, True
            self._last_live = now
            self.throttle.reset()
            return
        if now - self._started > c.drive_timeout_s:
            self._fail(f"{self.color} not seen within {c.drive_timeout_s:.0f} s")
            return
        if self.target is None:
            return
        rx, ry, ryaw = self.pose
        dist = math.hypot(self.target[0] - rx, self.target[1] - ry)
        # in sight of the place: no wall between (a target across a wall is near in a straight
        # line only; the Rover would wait there with the person out of view)
        in_sight = self.costmap is None or self.costmap.line_of_sight((rx, ry), self.target)
        if dist <= c.wanted_distance_m + c.hold_tolerance_m and in_sight:
            # at the place but not seeing the person: look round, then wait for a newer target
            if not self._nav_active and self._look_left > 0:
                self._look_left -= 1
                self._send(rx, ry, wrap_pi(ryaw + c.look_around_step_rad), "look_around")
            return
        # in sight: stop at d_w on the line to the place; out of sight: the place itself (as a
        # chase round a corner), so the Rover ends on the person's side of the wall
        reach = self._reach()
        goal = follow_goal(self.pose, self.target, (0.0, 0.0), in_sight, self.follow_cfg, reach)
        if goal is None and reach is not None:
            # nothing reachable and mapped near the target yet (another agent saw the person in a
            # part of the arena the Rover has not mapped): the reachable place nearest to it, from
            # where the LIDAR maps on towards it
            g = reach.goal_near(*self.target, radius_m=FAR_M)
            if g is not None:
                goal = FollowGoal(g[0], g[1], math.atan2(g[1] - ry, g[0] - rx), "towards", self.target,
                                  math.hypot(g[0] - self.target[0], g[1] - self.target[1]))
        if goal is None:
            self.detail = "no free cell near the target"
            return
        if self.throttle.due(goal, now):
            self.throttle.sent(goal, now)
            self._send(goal.x, goal.y, goal.yaw, "drive_to_dp")
            self.detail = f"driving to {self.color} at ({self.target[0]:.2f}, {self.target[1]:.2f})"

    # ---------------------------------------------------------------------------------- helpers
    def _send(self, x: float, y: float, yaw: float | None, purpose: str) -> None:
        self.goals.append((x, y, yaw, purpose))
        self._nav_active = True
        self.ports.send_goal(x, y, yaw, purpose)

    def _cancel(self) -> None:
        if self._nav_active:
            self.ports.cancel_goal()
            self._nav_active = False

    def _stop_all(self) -> None:
        if self._exploring:
            self.ports.explorer_stop()
            self._exploring = False
        self._cancel()

    def _fail(self, why: str) -> None:
        self._stop_all()
        self.state, self.busy, self.task_succeeded = FAILED, False, False
        self.detail = why
        self.events.append(why)

    def _event(self, text: str) -> None:
        self.detail = text
        self.events.append(text)

    def take_events(self) -> list[str]:
        out, self.events = self.events, []
        return out
