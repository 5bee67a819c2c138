"""Regulated pure pursuit (Macenski, Singh, Martín, Ginés, "Regulated pure pursuit for robot path
tracking", Autonomous Robots 47, 2023; Nav2's controller of that name), for a tracked Rover that
turns in place. No rospy.

Each step, for the robot pose on a path:
- the pose is projected onto the path in a window ahead of the last projection (progress only
  moves forward; cross-track error = the signed distance to the path);
- the look-ahead distance grows with the measured speed, L = clamp(t_L |v|, L_min, L_max), and the
  carrot is the path point L ahead of the projection (the path's end when closer);
- if the carrot's bearing is more than `rotate_to_heading_angle` off the heading (or, reversing,
  off the back), the Rover turns in place towards it: w = clamp(k_rot · error, ±w_rot);
- otherwise it drives the arc through the carrot, curvature κ = 2 y_L / L², at the speed
  v_max regulated by: the curvature (v · R / R_min when the radius R = 1/|κ| < R_min), the
  proximity of obstacles on the local costmap (v · d / d_scale when the nearest obstacle along the
  next stretch of path is closer than d_scale), and the approach to the goal (v · s_rem / s_approach,
  not below v_approach_min); then w = κ v, both within the acceleration limits;
- at the goal (within `xy_goal_tolerance_m` of the path's end) it turns in place to the final
  heading if the goal has one, and stops.
Reversing (a short goal behind the Rover, TR §5.5.2) runs the same law on the Rover's back: the
bearing is measured from its rear and v is negative, so the camera keeps facing forward. Its
approach regulation is shorter (`reverse_approach_dist_m`): reverse goals are at most 1 m long and,
backing away from a person who comes on, replaced every few centimetres; slowing over the last
0.6 m of each would hold the Rover at a fraction of its speed the whole time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from py_nodes.navigation.geometry import PathLine, Pose2D, angle_diff, to_body


@dataclass
class PursuitConfig:
    max_speed_mps: float = 0.22
    min_speed_mps: float = 0.04
    max_yaw_rate_radps: float = 1.0
    lookahead_time_s: float = 1.5
    min_lookahead_m: float = 0.25
    max_lookahead_m: float = 0.6
    rotate_to_heading_angle_rad: float = 0.6
    rotate_gain: float = 1.5
    rotate_max_radps: float = 0.8
    rotate_min_radps: float = 0.15
    regulated_min_radius_m: float = 0.6
    obstacle_scaling_dist_m: float = 0.35
    obstacle_min_scale: float = 0.4
    approach_dist_m: float = 0.6
    reverse_approach_dist_m: float = 0.2
    approach_min_speed_mps: float = 0.04
    xy_goal_tolerance_m: float = 0.05
    yaw_goal_tolerance_rad: float = 0.1
    max_accel_mps2: float = 0.5
    max_decel_mps2: float = 1.0
    max_yaw_accel_radps2: float = 3.0
    projection_window_m: float = 1.0


@dataclass
class PursuitCommand:
    v: float
    w: float
    phase: str             # drive | rotate | final_heading | arrived
    cross_track_m: float
    remaining_m: float     # along the path, plus the distance to its end from the projection
    progress_s: float


class RegulatedPurePursuit:
    def __init__(self, cfg: PursuitConfig):
        self.cfg = cfg
        self.path: PathLine | None = None
        self.s = 0.0
        self.reverse = False
        self.goal_yaw: float | None = None
        self._v = 0.0
        self._w = 0.0

    def set_path(self, path: PathLine, goal_yaw: float | None, reverse: bool,
                 pose: Pose2D | None = None) -> None:
        """A new path; the progress starts at the pose's projection on the whole path (a path
        that starts elsewhere than at the Rover is joined where it is nearest)."""
        self.path, self.goal_yaw, self.reverse = path, goal_yaw, reverse
        self.s = path.project(pose.x, pose.y).s if pose is not None else 0.0

    def reset_speed(self) -> None:
        self._v = self._w = 0.0

    def _limit(self, v: float, w: float, dt: float) -> tuple[float, float]:
        c = self.cfg
        if dt > 0.0:
            dv = v - self._v
            speeding_up = abs(v) > abs(self._v) and v * self._v >= 0
            up = (c.max_accel_mps2 if speeding_up else c.max_decel_mps2) * dt
            v = self._v + max(-up, min(up, dv))
            dw_max = c.max_yaw_accel_radps2 * dt
            w = self._w + max(-dw_max, min(dw_max, w - self._w))
        self._v, self._w = v, w
        return v, w

    def step(self, pose: Pose2D, v_meas: float, dt: float, obstacle_dist_fn=None) -> PursuitCommand:
        """One control step. `obstacle_dist_fn(points (k, 2)) -> float` gives the distance [m] to
        the nearest obstacle along the given path points (local costmap), or None to not regulate."""
        c, path = self.cfg, self.path
        proj = path.project(pose.x, pose.y, self.s - 0.05, self.s + c.projection_window_m)
        self.s = max(self.s, proj.s)
        ex, ey = path.end
        dist_end = math.hypot(ex - pose.x, ey - pose.y)
        remaining = max(path.length - self.s, dist_end)
        at_end = (self.s >= path.length - 1e-6 and dist_end <= 2 * c.xy_goal_tolerance_m
                  and self._passed_end(pose))  # it passed the end just beside it
        if dist_end <= c.xy_goal_tolerance_m or at_end:
            if self.goal_yaw is not None:
                err = angle_diff(self.goal_yaw, pose.yaw)
                if abs(err) > c.yaw_goal_tolerance_rad:
                    w = self._rotate_rate(err)
                    v, w = self._limit(0.0, w, dt)
                    return PursuitCommand(0.0, w, "final_heading", proj.cross_track, dist_end, self.s)
            self._v = self._w = 0.0
            return PursuitCommand(0.0, 0.0, "arrived", proj.cross_track, dist_end, self.s)

        lookahead = min(max(c.lookahead_time_s * abs(v_meas), c.min_lookahead_m), c.max_lookahead_m)
        s_carrot = self.s + lookahead
        if s_carrot >= path.length:
            cx, cy = path.end
        else:
            cx, cy = path.point_at(s_carrot)
        lx, ly = to_body(pose, cx, cy)
        if self.reverse:
            lx, ly = -lx, -ly  # the rear as the front
        dist_carrot = math.hypot(lx, ly)
        bearing = math.atan2(ly, lx) if dist_carrot > 1e-6 else 0.0
        if abs(bearing) > c.rotate_to_heading_angle_rad:
            w = self._rotate_rate(bearing)
            v, w = self._limit(0.0, w, dt)
            return PursuitCommand(0.0, w, "rotate", proj.cross_track, remaining, self.s)
        L2 = max(dist_carrot, 1e-3) ** 2
        kappa = 2.0 * ly / L2
        v = c.max_speed_mps
        if abs(kappa) > 1e-9:
            radius = 1.0 / abs(kappa)
            if radius < c.regulated_min_radius_m:
                v *= radius / c.regulated_min_radius_m
        if obstacle_dist_fn is not None:
            pts = path.sample(self.s, self.s + max(lookahead, 0.5), 0.05)
            d = obstacle_dist_fn(pts)
            if d is not None and d < c.obstacle_scaling_dist_m:
                v *= max(c.obstacle_min_scale, d / c.obstacle_scaling_dist_m)
        approach = c.reverse_approach_dist_m if self.reverse else c.approach_dist_m
        if remaining < approach:
            v = min(v, max(c.approach_min_speed_mps, c.max_speed_mps * remaining / approach))
        v = max(v, c.min_speed_mps)
        w = kappa * v
        if abs(w) > c.max_yaw_rate_radps:
            v *= c.max_yaw_rate_radps / abs(w)
            w = math.copysign(c.max_yaw_rate_radps, w)
        if self.reverse:
            v = -v  # curvature in the rear frame: body-frame w keeps its sign (x and y both flipped)
        v, w = self._limit(v, w, dt)
        return PursuitCommand(v, w, "drive", proj.cross_track, remaining, self.s)

    def _passed_end(self, pose: Pose2D) -> bool:
        """Whether the robot is beyond the path's end along its last segment's direction."""
        path = self.path
        ex, ey = path.end
        h = path.heading_at_index(len(path) - 2)
        return (pose.x - ex) * math.cos(h) + (pose.y - ey) * math.sin(h) >= 0.0

    def _rotate_rate(self, err: float) -> float:
        c = self.cfg
        w = max(c.rotate_min_radps, min(c.rotate_max_radps, c.rotate_gain * abs(err)))
        return math.copysign(w, err)
