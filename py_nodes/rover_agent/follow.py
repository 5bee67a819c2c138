"""Following a distressed person (TR §5.5.2, eq. 17–20, with the further work of §8.2.1). No rospy.

While the person is visible the goal lies on the line Rover → person at the wanted distance d_w
from the person (eq. 17–20: move = d (1 − d_w / |d|), goal = rover + move), taken from the person
predicted `lead_s` ahead (the planner and controller need a moment to act on a goal); while the
person is out of view the goal is the estimate itself, so the Rover catches up round corners
(TR §5.5.2). The person is below the LIDAR's plane, so the distance is kept by the camera's
estimate alone. Every goal is then moved to the nearest cell that is known, outside the inflation
and reachable from the Rover (TR §8.2.1: goals in the inflation layer got the Rover stuck); a
person predicted nearer than d_w − `reverse_margin_m` gives a short goal straight behind the Rover
along its heading (the navigator reverses for short goals behind), facing the person, so a person
walking towards the Rover makes it back off in time, until the person a moment ahead
(`reverse_lead_s`) is no nearer than d_w: then the Rover stops.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from py_nodes.exploration.grid import Reachability


@dataclass(frozen=True)
class FollowConfig:
    """Follower parameters (declared with their meanings in config/rover_agent.yaml)."""
    wanted_distance_m: float          # d_w of eq. 18
    lead_s: float                     # predict the visible person this far ahead
    reverse_margin_m: float           # nearer than d_w − this: back off
    reverse_lead_s: float             # ... while the person this far ahead is nearer than d_w
    max_reverse_m: float              # longest reverse goal
    goal_search_radius_m: float       # how far a goal may be moved to a free cell
    resend_distance_m: float          # re-send when the goal moved this much
    resend_period_s: float            # ... or this long after the last one
    min_period_s: float               # never faster than this
    hold_tolerance_m: float           # within d_w ± this and facing the person: no new goal


@dataclass
class FollowGoal:
    x: float
    y: float
    yaw: float            # facing the person (visible) or the direction of travel
    kind: str             # approach, chase (out of view: the estimate itself), reverse, stop
    raw: tuple[float, float]   # before the move to a free cell
    moved_m: float        # how far it was moved


def raw_goal(rover_xy: tuple[float, float], person_xy: tuple[float, float],
             d_w: float) -> tuple[float, float]:
    """TR eq. 17–20: the point at d_w from the person on the line from the Rover (behind the
    Rover when it is nearer than d_w)."""
    dx, dy = person_xy[0] - rover_xy[0], person_xy[1] - rover_xy[1]
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return rover_xy
    k = 1.0 - d_w / n
    return rover_xy[0] + dx * k, rover_xy[1] + dy * k


def follow_goal(rover: tuple[float, float, float], person_xy: tuple[float, float],
                person_v: tuple[float, float], visible: bool, cfg: FollowConfig,
                reach: Reachability | None, prev: FollowGoal | None = None) -> FollowGoal | None:
    """The goal for this instant, moved to a goal cell of `reach` (None: no such cell near).
    `prev`, the last goal sent: a reverse goal keeps to its side of straight back while that side
    is nearly as good (`_reverse_goal`)."""
    rx, ry, ryaw = rover
    near_unseen = not visible and math.hypot(person_xy[0] - rx, person_xy[1] - ry) < \
        cfg.wanted_distance_m - cfg.reverse_margin_m
    def ahead(t_s: float) -> tuple[float, float]:       # the person predicted t_s on
        return person_xy[0] + person_v[0] * t_s, person_xy[1] + person_v[1] * t_s

    if visible or near_unseen:
        # out of view but nearer than d_w: under the camera's view or beside the Rover (it walked
        # into it), not round a corner; back off from the estimate rather than chase into it
        px, py = ahead(cfg.lead_s)
        dist = math.hypot(px - rx, py - ry)
        if dist < cfg.wanted_distance_m - cfg.reverse_margin_m or near_unseen:
            # too close (or coming closer): the longest reverse goal each time (the navigator slows
            # over a goal's last part; a goal only as long as the distance missing was driven
            # slower than the person walks), re-sent as the Rover moves. Seen (so ahead, in the
            # camera's view): straight back along the Rover's own heading, which needs no
            # steering (the line from the predicted person, a few decimetres ahead, swung by tens
            # of degrees with the estimate's jitter), and only while the person reverse_lead_s
            # ahead is nearer than d_w, else "stop" (the caller cancels the goal): at full speed
            # the Rover outruns a person walking at it. Unseen and near: away from the estimate.
            back = cfg.max_reverse_m
            if visible:
                qx, qy = ahead(cfg.reverse_lead_s)
                if math.hypot(qx - rx, qy - ry) >= cfg.wanted_distance_m:
                    return FollowGoal(rx, ry, math.atan2(qy - ry, qx - rx), "stop", (rx, ry), 0.0)
                ux, uy = -math.cos(ryaw), -math.sin(ryaw)
            else:
                ux, uy = (rx - px) / max(dist, 1e-6), (ry - py) / max(dist, 1e-6)
            gx, gy, kind = rx + ux * back, ry + uy * back, "reverse"
        else:
            gx, gy = raw_goal((rx, ry), (px, py), cfg.wanted_distance_m)
            kind = "approach"
        yaw_of = (px, py)
    else:
        gx, gy, kind = person_xy[0], person_xy[1], "chase"
        yaw_of = None
    raw = (gx, gy)
    if reach is not None:
        prev_xy = (prev.x, prev.y) if prev is not None and prev.kind == "reverse" else None
        g = _reverse_goal(reach, rx, ry, gx, gy, (person_xy, yaw_of), cfg.wanted_distance_m,
                          prev_xy) if kind == "reverse" else None
        g = g or reach.goal_near(gx, gy, cfg.goal_search_radius_m)
        if g is None:
            return None
        gx, gy = g
    if yaw_of is not None:
        yaw = math.atan2(yaw_of[1] - gy, yaw_of[0] - gx)
    else:
        yaw = math.atan2(gy - ry, gx - rx)
    return FollowGoal(gx, gy, yaw, kind, raw, math.hypot(gx - raw[0], gy - raw[1]))


REVERSE_FANS_RAD = (0.0, 0.35, -0.35, 0.7, -0.7, 1.05, -1.05)   # the navigator reverses within 65 deg
SIDE_TIE_M = 0.15   # a reverse goal keeps its side of straight back while that side is this nearly as far
STRAIGHT_TIE_M = 0.1   # straight back wins while it ends this nearly as far from the person's way


def _reverse_goal(reach: Reachability, rx: float, ry: float, gx: float, gy: float,
                  person_path: tuple[tuple[float, float], tuple[float, float]],
                  d_w: float, prev_xy: tuple[float, float] | None = None) -> tuple[float, float] | None:
    """A reverse goal: of the rays straight back and 20, 40, 60 deg to either side (the navigator
    reverses within 65 deg of straight back), the farthest goal cell on each, the one farthest from
    the person's way from now to `lead_s` ahead (up to d_w; then the straighter). Straight back
    when there is room; to the side when a wall is behind (a corridor's end, a junction) or when
    the person will pass beside the Rover rather than at it (backing straight away from the
    predicted point then leads across the person's way, or into the corridor's wall). Straight
    back wins while it is within STRAIGHT_TIE_M of the best: a side ray asks the Rover to steer
    or turn in place first (beyond the pursuit's 34 deg), slower than the person walks, and the
    sides' scores differ by centimetres of the estimate's jitter. A person walking straight at
    the Rover scores both sides alike, and the jitter would switch between them goal by goal, the
    Rover turning from one to the other while the person comes on: after a reverse goal `prev_xy`
    the ray is kept on its side while it is within SIDE_TIE_M of the best."""
    if math.hypot(gx - rx, gy - ry) < 1e-6:
        return None
    (ax, ay), (bx, by) = person_path
    scored = []
    for a in REVERSE_FANS_RAD:
        c, s_ = math.cos(a), math.sin(a)
        ex = rx + (gx - rx) * c - (gy - ry) * s_
        ey = ry + (gx - rx) * s_ + (gy - ry) * c
        g = _straight_back(reach, rx, ry, ex, ey)
        if g is not None:
            scored.append(((round(min(_segment_distance(g, (ax, ay), (bx, by)), d_w), 2), -abs(a)), a, g))
    if not scored:
        return None
    key, a_best, best = max(scored, key=lambda k: k[0])
    straight = next((k for k in scored if k[1] == 0.0), None)
    if straight is not None and straight[0][0] >= key[0] - STRAIGHT_TIE_M:
        return straight[2]
    if prev_xy is not None and a_best != 0.0:
        side = (gx - rx) * (prev_xy[1] - ry) - (gy - ry) * (prev_xy[0] - rx)   # > 0: prev to the left
        kept = [k for k in scored if k[1] * side >= 0.0 and k[0][0] >= key[0] - SIDE_TIE_M]
        if kept and a_best * side < 0.0:
            best = max(kept, key=lambda k: k[0])[2]
    return best


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 < 1e-12 else min(max(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / n2, 0.0), 1.0)
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def _straight_back(reach: Reachability, rx: float, ry: float, gx: float, gy: float,
                   min_fraction: float = 0.25) -> tuple[float, float] | None:
    """A reverse goal on the line straight back: the farthest goal cell along it (down to a
    quarter of its length). The nearest free cell to the full-length point may lie to the side
    (next to a wall or a corner), and the navigator turns for such a goal instead of backing off."""
    n = 8
    for i in range(n, int(n * min_fraction) - 1, -1):
        f = i / n
        g = reach.goal_near(rx + (gx - rx) * f, ry + (gy - ry) * f, 0.0)
        if g is not None and math.hypot(g[0] - rx, g[1] - ry) > 0.1:
            return g
    return None


class GoalThrottle:
    """Re-sends follow goals at a moderate rate: when the goal moved `resend_distance_m`, or
    `resend_period_s` after the last one, never faster than `min_period_s`."""

    def __init__(self, cfg: FollowConfig):
        self.cfg = cfg
        self.last: FollowGoal | None = None
        self.last_t = -math.inf

    def due(self, goal: FollowGoal, now: float) -> bool:
        c = self.cfg
        if now - self.last_t < c.min_period_s:
            return False
        if self.last is None or goal.kind != self.last.kind:
            return True
        moved = math.hypot(goal.x - self.last.x, goal.y - self.last.y)
        turned = abs(math.remainder(goal.yaw - self.last.yaw, 2 * math.pi))
        return moved >= c.resend_distance_m or turned >= 0.35 or now - self.last_t >= c.resend_period_s

    def sent(self, goal: FollowGoal, now: float) -> None:
        self.last, self.last_t = goal, now

    def reset(self) -> None:
        self.last, self.last_t = None, -math.inf


def holding(rover: tuple[float, float, float], person_xy: tuple[float, float], cfg: FollowConfig,
            fov_rad: float) -> bool:
    """At the wanted distance within the tolerance and the person inside the field of view:
    nothing to do."""
    dx, dy = person_xy[0] - rover[0], person_xy[1] - rover[1]
    bearing = abs(math.remainder(math.atan2(dy, dx) - rover[2], 2 * math.pi))
    return abs(math.hypot(dx, dy) - cfg.wanted_distance_m) <= cfg.hold_tolerance_m and bearing < fov_rad / 3
