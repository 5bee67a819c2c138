"""What the UAV does, as tasks (TR §4.1.1, §6.6–6.10): take off, search, track, collect supplies,
deliver supplies, land (on the floor or on the Rover's deck), hover. No rospy.

A task is a generator run one step per control tick by `Executor`: each step it reads the world
through an `Io` and either sends one velocity setpoint or waits for a call it started (a service
of the offboard node or the planner), so that nothing blocks the tick; its return value is the
outcome `(ok, message)`. The node implements `Io` with ROS; the unit tests with a point-mass UAV.
"""
from __future__ import annotations

import math
import threading
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from py_nodes.uav_nav.grid import Validity
from py_nodes.uav_nav.pursuit import PurePursuit, PursuitConfig, hold_velocity
from py_nodes.uav_nav.safety import (
    SafetyConfig,
    landing_clear,
    safe_altitude,
    safe_low_altitude,
    tracking_goal,
)
from py_nodes.uav_nav.search import SweepConfig, camera_footprint, sweep_waypoints

Task = Generator[None, None, tuple[bool, str]]


class TaskFailed(Exception):
    """Ends a task with failure (e.g. the UAV is no longer flying: a failsafe landed it)."""


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class Estimate:
    """A person's estimate: position and velocity in map, its time stamp."""
    x: float
    y: float
    vx: float
    vy: float
    stamp: float
    visible: bool = True
    lost: bool = False

    def at(self, t: float, horizon_s: float) -> tuple[float, float]:
        """Position predicted to time t (at most horizon_s ahead of the stamp)."""
        dt = min(max(t - self.stamp, 0.0), horizon_s)
        return self.x + self.vx * dt, self.y + self.vy * dt


class Call(Protocol):
    done: bool
    ok: bool
    message: str
    value: Any


class Io(Protocol):
    """The world as the tasks see it (implemented by the node and by test doubles)."""
    validity: Validity

    def now(self) -> float: ...
    def pose(self) -> Pose | None: ...
    def velocity(self, vx: float, vy: float, vz: float) -> None: ...
    def person(self, color: str, source: str) -> Estimate | None: ...   # source: "uav" or "rover"
    def persons_xy(self) -> list[tuple[float, float]]: ...             # every known person (safety)
    def person_ways(self) -> list[tuple[float, float]]: ...            # where persons walked / head
    def rover_position(self) -> tuple[float, float, float] | None: ...   # mocap, map [m]
    def supply_point(self) -> tuple[float, float] | None: ...
    def camera_fov(self) -> tuple[float, float]: ...                   # (hfov, vfov) [rad]
    def airborne(self) -> bool: ...                                    # armed and in the air
    def call(self, name: str, **request) -> Call: ...                  # takeoff, land, supply_signal, plan


@dataclass(frozen=True)
class NavConfig:
    altitude_m: float = 2.0              # TR 6.7: constant flight altitude
    pursuit: PursuitConfig = PursuitConfig()
    search_speed_mps: float = 1.0
    follow_speed_mps: float = 1.0
    hold_gain: float = 1.0               # [1/s] position loop while hovering
    hold_speed_mps: float = 0.5
    replan_period_s: float = 2.0         # a moving goal's path is planned again this often
    replan_distance_m: float = 0.5       # ... or when the goal moved this far from the planned one
    estimate_horizon_s: float = 0.5      # [s] at most this far ahead is an estimate predicted
    estimate_timeout_s: float = 3.0      # [s] an older estimate is not followed
    site_tolerance_m: float = 0.1        # [m] above a landing site / the supply point before descending
    settle_s: float = 1.0                # [s] held there (within the tolerance) before descending
    settle_speed_mps: float = 0.15       # [m/s] ... at most this fast
    delivery_radius_m: float = 0.2       # TR 6.10
    delivery_aim_m: float = 0.08         # [m] the signal at once this close to the estimate, ...
    delivery_dwell_s: float = 1.5        # [s] ... or after this long within the radius
    collect_low_altitude_m: float = 1.0  # TR 6.10: descend to 1 m
    deliver_low_altitude_m: float = 1.0
    deliver_hover_s: float = 1.0         # TR 6.10: hover one second at the low altitude
    deliver_signal_follows: bool = True  # the deliver signal follows the person (else the offboard service)
    signal_tolerance_m: float = 0.05     # [m] a following signal's phase ends this close to its height
    signal_timeout_s: float = 15.0       # [s] ... or fails after this long
    low_altitude_margin_m: float = 0.1   # [m] above the safety floor, for the descent's overshoot
    land_clear_timeout_s: float = 20.0   # [s] wait this long for a person to leave the landing site
    land_on_site: bool = True            # offboard land with the site (straight above it) or `here`
    rover_deck_offset_m: float = 0.06    # [m] the Rover's deck above its mocap body origin
    rover_clearance_m: float = 0.8       # [m] a floor landing site at least this far from the Rover
    way_clearance_m: float = 0.8         # [m] ... a landing "here" this far from the persons' ways
    landing_search_m: float = 3.0        # [m] ... looked for this far from where the UAV is
    setpoint_lookahead_s: float = 1.0    # [s] the offboard node refuses a twist leading (in this time)
    setpoint_arena_margin_m: float = 0.35  # [m] ... closer to the arena's edge than its margin or into a zone
    search_axis: str = "auto"
    sweep: SweepConfig = SweepConfig()
    safety: SafetyConfig = SafetyConfig()


def nav_config(p) -> NavConfig:
    """NavConfig from the node's parameters (py_nodes/config/uav_agent.yaml, read into a struct)."""
    return NavConfig(
        altitude_m=p.altitude_m,
        pursuit=PursuitConfig(lookahead_m=p.lookahead_m, speed_mps=p.speed_mps, accel_mps2=p.accel_mps2,
                              goal_gain=p.goal_gain, goal_tolerance_m=p.goal_tolerance_m,
                              altitude_gain=p.altitude_gain, vz_max_mps=p.vz_max_mps),
        search_speed_mps=p.search_speed_mps, follow_speed_mps=p.follow_speed_mps, hold_gain=p.hold_gain,
        hold_speed_mps=p.hold_speed_mps, replan_period_s=p.replan_period_s,
        replan_distance_m=p.replan_distance_m, estimate_horizon_s=p.estimate_horizon_s,
        estimate_timeout_s=p.estimate_timeout_s, site_tolerance_m=p.site_tolerance_m, settle_s=p.settle_s,
        settle_speed_mps=p.settle_speed_mps, delivery_radius_m=p.delivery_radius_m,
        delivery_aim_m=p.delivery_aim_m, delivery_dwell_s=p.delivery_dwell_s,
        collect_low_altitude_m=p.collect_low_altitude_m, deliver_low_altitude_m=p.deliver_low_altitude_m,
        deliver_hover_s=p.deliver_hover_s, deliver_signal_follows=p.deliver_signal_follows,
        signal_tolerance_m=p.signal_tolerance_m, signal_timeout_s=p.signal_timeout_s,
        low_altitude_margin_m=p.low_altitude_margin_m, land_clear_timeout_s=p.land_clear_timeout_s,
        land_on_site=p.land_on_site, rover_deck_offset_m=p.rover_deck_offset_m,
        rover_clearance_m=p.rover_clearance_m, way_clearance_m=p.way_clearance_m,
        landing_search_m=p.landing_search_m,
        setpoint_lookahead_s=p.setpoint_lookahead_s, setpoint_arena_margin_m=p.setpoint_arena_margin_m,
        search_axis=p.search_axis,
        sweep=SweepConfig(overlap_m=p.sweep_overlap_m, wall_clearance_m=p.wall_clearance_m,
                          push_step_m=p.push_step_m),
        safety=SafetyConfig(floor_m=p.safety_floor_m, radius_m=p.safety_radius_m))


def wait(call: Call) -> Generator[None, None, Call]:
    while not call.done:
        yield
    return call


class Nav:
    """The tasks' shared machinery: hovering, planning, following a path or a moving goal."""

    def __init__(self, io: Io, config: NavConfig):
        self.io, self.c = io, config
        self.hold_point: tuple[float, float, float] | None = None
        self.last_velocity = (0.0, 0.0, 0.0)
        self.home: tuple[float, float] | None = None   # where the UAV last took off from the floor

    # ---- setpoints ---------------------------------------------------------------------------
    def send(self, pose: Pose, vx: float, vy: float, vz: float) -> None:
        """Sends a velocity, slowed down (halved until it is) so that the point it leads to within
        the offboard node's twist look-ahead stays allowed: the offboard node refuses the others."""
        la, v = self.c.setpoint_lookahead_s, self.io.validity
        if la > 0 and (vx or vy):
            scale = 1.0
            for _ in range(8):
                if v.setpoint_ok(pose.x + vx * scale * la, pose.y + vy * scale * la,
                                 self.c.setpoint_arena_margin_m):
                    break
                scale *= 0.5
            else:
                scale = 0.0
            vx, vy = vx * scale, vy * scale
        self.last_velocity = (vx, vy, vz)
        self.io.velocity(vx, vy, vz)

    def z_ref(self, pose: Pose, altitude_m: float | None = None) -> float:
        """The altitude to fly at (the flight altitude unless given), raised to the safety floor
        near a known person (TR 6.7.3)."""
        z = self.c.altitude_m if altitude_m is None else altitude_m
        return safe_altitude(z, pose.x, pose.y, self.io.persons_xy(), self.c.safety,
                             self.c.low_altitude_margin_m)

    def hover(self, pose: Pose, at: tuple[float, float] | None = None) -> None:
        """Holds `at` (or the point where hovering started) at the flight altitude."""
        if at is not None:
            self.hold_point = (at[0], at[1], self.z_ref(pose))
        elif self.hold_point is None:
            self.hold_point = (pose.x, pose.y, self.z_ref(pose))
        c = self.c
        self.send(pose, *hold_velocity(pose.x, pose.y, pose.z, self.hold_point, c.hold_gain, c.hold_speed_mps,
                                       c.pursuit.altitude_gain, c.pursuit.vz_max_mps))

    def current_pose(self) -> Generator[None, None, Pose]:
        """Waits for a pose (none yet: no setpoint is sent). Raises TaskFailed if the UAV is not
        flying: a flight task cannot go on after a failsafe landed it."""
        if not self.io.airborne():
            raise TaskFailed("not flying")
        while True:
            p = self.io.pose()
            if p is not None:
                return p
            yield

    # ---- planning ----------------------------------------------------------------------------
    def plan(self, start: tuple[float, float], goal: tuple[float, float],
             hover_at: Pose | None = None) -> Generator[None, None, list | None]:
        """The planner's path start → goal (list of (x, y)), hovering meanwhile; None on failure."""
        call = self.io.call("plan", start=start, goal=goal)
        while not call.done:
            if hover_at is not None:
                p = self.io.pose() or hover_at
                self.hover(p)
            yield
        if not call.ok or not call.value:
            return None
        return [tuple(q) for q in call.value]

    def follow_path(self, path, speed_mps: float, tolerance_m: float,
                    settle: bool = False) -> Generator[None, None, bool]:
        """Pure pursuit along `path` to its end; with `settle`, then held there until slow."""
        pp = PurePursuit(_with(self.c.pursuit, speed_mps=speed_mps, goal_tolerance_m=tolerance_m))
        pp.set_path(path)
        settled_since = None
        while True:
            pose = yield from self.current_pose()
            cmd = pp.step(pose.x, pose.y, pose.z, self.z_ref(pose))
            if cmd.reached and not settle:
                self.hold_point = (pp.goal[0], pp.goal[1], self.z_ref(pose))
                return True
            self.send(pose, cmd.vx, cmd.vy, cmd.vz)
            if cmd.reached:
                v = math.hypot(*self.last_velocity[:2])
                settled_since = settled_since if settled_since is not None else self.io.now()
                if v <= self.c.settle_speed_mps and self.io.now() - settled_since >= self.c.settle_s:
                    self.hold_point = (pp.goal[0], pp.goal[1], self.z_ref(pose))
                    return True
            else:
                settled_since = None
            yield

    def go_to(self, goal: tuple[float, float], speed_mps: float, tolerance_m: float,
              settle: bool = False) -> Generator[None, None, tuple[bool, str]]:
        """Planned flight to a fixed goal (moved to the nearest allowed point if it is not one)."""
        v = self.io.validity
        target = v.nearest_valid(*goal)
        if target is None:
            return False, f"no allowed point near ({goal[0]:.2f}, {goal[1]:.2f})"
        pose = yield from self.current_pose()
        path = yield from self.plan(self.start_of(pose), target, hover_at=pose)
        if path is None:
            return False, f"no path to ({target[0]:.2f}, {target[1]:.2f})"
        ok = yield from self.follow_path([(pose.x, pose.y), *path], speed_mps, tolerance_m, settle)
        moved = math.hypot(target[0] - goal[0], target[1] - goal[1])
        return ok, ("" if moved < 1e-6 else f"goal moved {moved:.2f} m to an allowed point")

    def start_of(self, pose: Pose) -> tuple[float, float]:
        """Where a plan starts: the UAV's position, or the nearest allowed point if it is in the
        inflation (after a take-off near a wall)."""
        q = self.io.validity.nearest_valid(pose.x, pose.y, max_radius_m=2.0)
        return q if q is not None else (pose.x, pose.y)

    def follow(self, target: Callable[[], tuple[float, float, float, float] | None],
                done: Callable[[Pose, tuple[float, float], bool], bool] | None = None,
                speed_mps: float | None = None,
                into_inflation: bool = False,
                altitude: Callable[[], float] | None = None) -> Generator[None, None, tuple[float, float]]:
        """Follows a moving goal target() = (x, y, vx, vy) (None: hover): straight at it while the
        straight line is allowed, else along a plan re-made every replan period or when the goal
        moved; a goal in a no-fly zone is replaced by the nearest allowed point (TR 6.6.2), where
        the UAV waits (with `into_inflation`, only a goal in a zone itself: a landing site next to a
        wall). `altitude()` (default: the flight altitude) is the height to fly at, read every step.
        Returns when done(pose, goal, waiting) says so (never if done is None)."""
        c, v = self.c, self.io.validity
        speed = speed_mps or c.follow_speed_mps
        pp = PurePursuit(_with(c.pursuit, speed_mps=speed, goal_tolerance_m=0.0))
        planned_goal, planned_at, path = None, -math.inf, None
        while True:
            pose = yield from self.current_pose()
            t = target()
            if t is None:
                if altitude is not None and self.hold_point is not None:
                    self.hold_point = (*self.hold_point[:2], self.z_ref(pose, altitude()))
                self.hover(pose)
                yield
                continue
            self.hold_point = None
            if into_inflation and not v.in_zone(t[0], t[1]):
                goal, waiting = (t[0], t[1]), False
            else:
                goal, waiting = tracking_goal((t[0], t[1]), v, v.nearest_valid)
            gvel = (0.0, 0.0) if waiting else (t[2], t[3])
            if done is not None and done(pose, goal, waiting):
                return goal
            if v.segment_free((pose.x, pose.y), goal):
                pp.set_path([goal])
                path = None
            else:
                now = self.io.now()
                moved = math.inf if planned_goal is None else math.hypot(goal[0] - planned_goal[0],
                                                                         goal[1] - planned_goal[1])
                if path is None or now - planned_at >= c.replan_period_s or moved > c.replan_distance_m:
                    new = yield from self.plan(self.start_of(pose), goal, hover_at=pose)
                    pose = self.io.pose() or pose
                    planned_at, planned_goal = now, goal
                    if new is not None:
                        path = [(pose.x, pose.y), *new]
                        if math.hypot(new[-1][0] - goal[0], new[-1][1] - goal[1]) > 1e-3:
                            path.append(goal)   # the planner moved a goal in the inflation
                        pp.set_path(path)
                    elif path is None:
                        self.hover(pose)
                        yield
                        continue
            cmd = pp.step(pose.x, pose.y, pose.z, self.z_ref(pose, altitude() if altitude else None), gvel)
            self.send(pose, cmd.vx, cmd.vy, cmd.vz)
            yield

    def estimate_target(self, color: str, sources: tuple[str, ...]):
        """target() for follow(): the freshest usable estimate of `color`, predicted to now — of the
        first source that sees the person at the moment, else of the first that has one at all (a
        prediction). `target.seen` says which it was at the last call."""
        def usable(e, now):
            return e is not None and not e.lost and now - e.stamp <= self.c.estimate_timeout_s

        def target():
            now = self.io.now()
            found = [e for e in (self.io.person(color, src) for src in sources) if usable(e, now)]
            e = next((e for e in found if e.visible), found[0] if found else None)
            target.seen = e is not None and e.visible
            if e is None:
                return None
            x, y = e.at(now, self.c.estimate_horizon_s)
            return x, y, e.vx, e.vy
        target.seen = False
        return target


def _with(cfg: PursuitConfig, **kw) -> PursuitConfig:
    from dataclasses import replace
    return replace(cfg, **kw)


# ---- the tasks ---------------------------------------------------------------------------------

def hover_task(nav: Nav) -> Task:
    """Holds the position where it started (forever)."""
    nav.hold_point = None
    while True:
        pose = yield from nav.current_pose()
        nav.hover(pose)
        yield


def take_off_task(nav: Nav, altitude_m: float) -> Task:
    """The offboard node's take-off; from the floor, its site becomes the UAV's home (the site a
    landing at the mission's end returns to, as PX4's return-to-launch does)."""
    pose = nav.io.pose()
    if pose is not None and not nav.io.airborne():
        nav.home = (pose.x, pose.y)
    call = yield from wait(nav.io.call("takeoff", altitude=altitude_m))
    nav.hold_point = None
    return call.ok, call.message


def search_task(nav: Nav, on_progress: Callable[[int, int], None] | None = None) -> Task:
    """The S-pattern over the arena at the flight altitude; each leg planned around the zones."""
    c, io = nav.c, nav.io
    pose = yield from nav.current_pose()
    hfov, vfov = io.camera_fov()
    fp = camera_footprint(c.altitude_m, hfov, vfov)
    wps = sweep_waypoints(io.validity.arena, fp, pose.yaw, io.validity, start=(pose.x, pose.y),
                          axis=c.search_axis, config=c.sweep)
    if not wps:
        return False, "no valid search waypoint"
    path: list[tuple[float, float]] = [(pose.x, pose.y)]
    start = nav.start_of(pose)
    skipped = 0
    for wp in wps:
        leg = yield from nav.plan(start, wp, hover_at=pose)
        if leg is None:
            skipped += 1
            continue
        path.extend(leg)
        start = wp
    if len(path) < 2:
        return False, "no search leg could be planned"
    total = len(wps)
    if on_progress:
        on_progress(0, total)
    ok = yield from nav.follow_path(path, c.search_speed_mps, c.pursuit.goal_tolerance_m * 3)
    msg = f"search complete: {total - skipped} of {total} waypoints"
    return ok, msg


def track_task(nav: Nav, color: str) -> Task:
    """Follows the person's estimate (the UAV's own, else the Rover's) until told otherwise,
    waiting at the nearest allowed point while the person is in a no-fly zone (TR §6.6.2)."""
    yield from nav.follow(nav.estimate_target(color, ("uav", "rover")))
    return True, ""


def collect_task(nav: Nav, point: tuple[float, float] | None,
                 feedback: Callable[[str, float], None] | None = None) -> Task:
    """TR §6.10: fly to the supply point, then the collect signal."""
    c, io = nav.c, nav.io
    point = point or io.supply_point()
    if point is None:
        return False, "no supply point"
    if feedback:
        feedback("navigating", math.nan)
    ok, msg = yield from nav.go_to(point, c.pursuit.speed_mps, c.site_tolerance_m, settle=True)
    if not ok:
        return False, msg
    if feedback:
        pose = io.pose()
        feedback("signalling", math.hypot(pose.x - point[0], pose.y - point[1]) if pose else math.nan)
    low = safe_low_altitude(c.collect_low_altitude_m, c.safety, c.low_altitude_margin_m) \
        if _person_near(nav, c.safety.radius_m) else c.collect_low_altitude_m
    call = yield from wait(io.call("supply_signal", kind="collect", low_altitude=low))
    nav.hold_point = None
    return call.ok, call.message or msg


def _person_near(nav: Nav, radius_m: float) -> bool:
    p = nav.io.pose()
    return p is not None and any(math.hypot(x - p.x, y - p.y) <= radius_m for x, y in nav.io.persons_xy())


def deliver_task(nav: Nav, color: str, radius_m: float = 0.0,
                 feedback: Callable[[str, float], None] | None = None) -> Task:
    """TR §6.10: follow the Rover's estimate of the person (the UAV's own while only it sees the
    person); within the radius of a person seen now, the deliver signal, never lower than the
    safety floor (TR §6.7.3)."""
    c, io = nav.c, nav.io
    radius = radius_m if radius_m > 0 else c.delivery_radius_m
    # the Rover's estimate while its camera sees the person, else the UAV's own while it does (it
    # is right above); the signal only where one of them sees the person now, never at a
    # prediction (a person who walked off out of the Rover's view got the supplies 1.25 m away)
    target = nav.estimate_target(color, ("rover", "uav"))
    if feedback:
        feedback("navigating", math.nan)

    within_since = [None]

    def close_enough(pose: Pose, goal, waiting: bool) -> bool:
        """Within the radius of a seen person, and either close to the estimate or there for a
        while: the signal starts well inside the radius, not at its edge."""
        d = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        if feedback:
            feedback("navigating", d)
        if waiting or d > radius or not target.seen:
            within_since[0] = None
            return False
        if within_since[0] is None:
            within_since[0] = io.now()
        return d <= min(c.delivery_aim_m, radius) or io.now() - within_since[0] >= c.delivery_dwell_s

    yield from nav.follow(target, close_enough)
    low = safe_low_altitude(c.deliver_low_altitude_m, c.safety, c.low_altitude_margin_m)
    if not c.deliver_signal_follows:
        if feedback:
            feedback("signalling", 0.0)
        call = yield from wait(io.call("supply_signal", kind="deliver", low_altitude=low))
        nav.hold_point = None
        return call.ok, call.message
    ok, msg = yield from following_signal(nav, color, low, feedback)
    nav.hold_point = None
    return ok, msg


def following_signal(nav: Nav, color: str, low_m: float,
                     feedback: Callable[[str, float], None] | None = None) -> Task:
    """The deliver signal (TR 6.10: down to the low altitude, hover, back up) flown on velocity
    setpoints while following the person: a person walks 1 m in the 4-5 s of a signal, and one
    flown at a fixed point ends beside the person rather than above. It follows the estimate of a
    camera that sees the person at the moment, the UAV's own (right above it) first; while
    neither does, it holds the last seen position — never a tracker's prediction (the Rover's ran
    on 1.4 m past a person who had turned round, and the UAV ended its signal beside the person).
    Phases end on the measured height (within signal_tolerance_m); each has signal_timeout_s."""
    c, io = nav.c, nav.io
    target = nav.estimate_target(color, ("uav", "rover"))
    phase = ["down", io.now()]
    worst = [0.0]

    def altitude() -> float:
        return low_m if phase[0] != "up" else c.altitude_m

    def done(pose: Pose, goal, waiting: bool) -> bool:
        now = io.now()
        d = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        if feedback:
            feedback("signalling", d)
        if phase[0] != "up":
            worst[0] = max(worst[0], d)
        if phase[0] == "down" and abs(pose.z - low_m) <= c.signal_tolerance_m:
            phase[:] = ["hover", now]
        elif phase[0] == "hover" and now - phase[1] >= c.deliver_hover_s:
            phase[:] = ["up", now]
        elif phase[0] == "up" and abs(pose.z - c.altitude_m) <= c.signal_tolerance_m:
            return True
        if now - phase[1] > c.signal_timeout_s:
            raise TaskFailed(f"deliver signal: {phase[0]} not done in {c.signal_timeout_s:.0f} s "
                             f"(at {pose.z:.2f} m)")
        return False

    last = [None]

    def goal():
        """A seen estimate; while there is none, the last seen one, held still (the phases and
        their time-outs go on)."""
        t = target()
        if t is not None and target.seen:
            last[0] = t
        elif last[0] is not None:
            last[0] = (*last[0][:2], 0.0, 0.0)
        else:
            p = io.pose()
            last[0] = (p.x, p.y, 0.0, 0.0) if p is not None else None
        return last[0]

    yield from nav.follow(goal, done, altitude=altitude)
    return True, (f"deliver signal following the person: down to {low_m:.2f} m, {c.deliver_hover_s:.1f} s, "
                  f"at most {worst[0]:.2f} m from the estimate, back at {c.altitude_m:.2f} m")


def clear_landing_site(site: tuple[float, float], rover, rover_clearance_m: float,
                       ways: list[tuple[float, float]], way_clearance_m: float, valid,
                       search_m: float = 3.0, step_m: float = 0.25) -> tuple[float, float]:
    """The site if it is clear: at least `rover_clearance_m` from the Rover (x, y, ...) and
    `way_clearance_m` from every point of `ways` (where persons walked and head: a landed UAV is an
    obstacle they walk into). Else the nearest clear allowed point on rings `step_m` apart around
    it, out to `search_m` (24 directions each); none clear: the allowed one of them farthest from
    the Rover and the ways (the site itself if none is allowed)."""
    pts = np.asarray(ways, float).reshape(-1, 2)

    def margin(x: float, y: float) -> float:
        """The smallest distance beyond a clearance (>= 0: clear)."""
        m = math.inf
        if len(pts):
            m = float(np.sqrt(np.min((pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2))) - way_clearance_m
        if rover is not None and rover_clearance_m > 0.0:
            m = min(m, math.hypot(rover[0] - x, rover[1] - y) - rover_clearance_m)
        return m

    if margin(*site) >= -1e-9:
        return site
    best, best_margin = site, -math.inf
    for ring in range(1, int(search_m / step_m + 1e-9) + 1):
        r = ring * step_m
        for k in range(24):
            a = math.radians(15.0) * k
            q = (site[0] + r * math.cos(a), site[1] + r * math.sin(a))
            if not valid(*q):
                continue
            m = margin(*q)
            if m >= -1e-9:
                return q
            if m > best_margin:
                best, best_margin = q, m
    return best


HOME = "home"   # a land command's site: where the UAV took off


def land_task(nav: Nav, site: tuple[float, float] | str | None, on_rover: bool) -> Task:
    """TR §6.9: fly above the site with the planner (on the Rover: above its deck, following it),
    hold there, then the offboard node's landing (descend, land, disarm). No descent while a
    known person is within the safety radius of the site (TR §6.7.3); a floor site next to the
    Rover is moved clear of it, and a landing "here" (None: where the UAV is) or at "home" (the
    mission's end: where it took off, "here" if it never did) also clear of the persons' ways."""
    c, io = nav.c, nav.io
    if not io.airborne():
        call = yield from wait(io.call("land", here=True, site=None))
        return call.ok, call.message
    if on_rover:
        def target():
            r = io.rover_position()
            return None if r is None else (r[0], r[1], 0.0, 0.0)
    else:
        ways = []
        if site == HOME:
            site, ways = nav.home, io.person_ways()
        if site is None:
            pose = yield from nav.current_pose()
            site, ways = (pose.x, pose.y), io.person_ways()
        fixed = clear_landing_site(site, io.rover_position(), c.rover_clearance_m, ways, c.way_clearance_m,
                                   io.validity, c.landing_search_m)

        def target():
            return (fixed[0], fixed[1], 0.0, 0.0)
    if target() is None:
        return False, "no Rover pose (/rover1/mocap/odom)"
    settled = {"since": None}

    def above(pose: Pose, goal, waiting: bool) -> bool:
        t = target()
        d = math.hypot(t[0] - pose.x, t[1] - pose.y)
        slow = math.hypot(*nav.last_velocity[:2]) <= c.settle_speed_mps
        if waiting or d > c.site_tolerance_m or not slow:
            settled["since"] = None
            return False
        settled["since"] = settled["since"] if settled["since"] is not None else io.now()
        return io.now() - settled["since"] >= c.settle_s

    t0 = target()
    if not io.validity(t0[0], t0[1]) and not on_rover:
        return False, f"landing site ({t0[0]:.2f}, {t0[1]:.2f}) is in a no-fly zone or too close to a wall"
    # a plan first if the straight line is not allowed (follow plans by itself)
    yield from nav.follow(target, above, into_inflation=on_rover)
    waited_from = io.now()
    while True:
        t = target()
        if landing_clear(t[0], t[1], io.persons_xy(), c.safety):
            break
        if io.now() - waited_from > c.land_clear_timeout_s:
            return False, "a person stays within the safety radius of the landing site"
        pose = yield from nav.current_pose()
        nav.hover(pose, at=(t[0], t[1]))
        yield
    t = target()
    r = io.rover_position() if on_rover else None
    ground = r[2] + c.rover_deck_offset_m if r is not None else 0.0   # the deck, or the floor
    call = yield from wait(io.call("land", here=not c.land_on_site, site=(t[0], t[1], ground)))
    nav.hold_point = None
    return call.ok, call.message


# ---- running them ------------------------------------------------------------------------------

@dataclass
class Handle:
    """One started task: its name, and its outcome once done."""
    name: str
    done: threading.Event = field(default_factory=threading.Event)
    ok: bool = False
    message: str = ""
    cancelled: bool = False


class Executor:
    """Runs one task at a time, one step per tick; starting another cancels the running one."""

    def __init__(self, on_done: Callable[[Handle], None] | None = None):
        self.lock = threading.RLock()
        self.on_done = on_done
        self._gen: Task | None = None
        self.handle: Handle | None = None

    def start(self, name: str, gen: Task) -> Handle:
        with self.lock:
            self.cancel("preempted by " + name)
            self._gen, self.handle = gen, Handle(name)
            return self.handle

    def cancel(self, reason: str = "cancelled") -> None:
        with self.lock:
            if self._gen is not None and self.handle is not None:
                self._gen.close()
                h = self.handle
                h.ok, h.message, h.cancelled = False, reason, True
                self._gen = None
                h.done.set()
                if self.on_done:
                    self.on_done(h)

    @property
    def running(self) -> str | None:
        with self.lock:
            return self.handle.name if self._gen is not None and self.handle else None

    def tick(self) -> None:
        with self.lock:
            if self._gen is None:
                return
            try:
                next(self._gen)
                return
            except StopIteration as stop:
                outcome = stop.value if stop.value is not None else (True, "")
            except TaskFailed as err:
                outcome = (False, str(err))
            h = self.handle
            h.ok, h.message = outcome
            self._gen = None
            h.done.set()
            if self.on_done:
                self.on_done(h)
