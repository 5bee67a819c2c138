"""The offboard controller (TR §6.3–6.4, §6.9–6.10, §6.1.2): what to stream to the flight
controller and which commands to send, from its telemetry, the setpoint topics, the services and
the mocap health. No rospy and no sockets: `tick(now)` is called at the stream rate and returns
the map-frame setpoint to send (or None) and the commands; the node and the MAVLink link do the
rest. Everything is in the map frame (ENU), heights are map z (the floor is z = 0).

Services run as tasks (generators advanced one step per tick); one at a time, except that a land
request or a failsafe pre-empts any task. Topic setpoints are followed only while the UAV flies in
OFFBOARD and no task runs; a setpoint that is not finite, outside the arena or inside a no-fly zone
is refused (counted) and never becomes the target; without a fresh one for `setpoint_timeout_s`
the UAV holds the position it had then.
"""
from __future__ import annotations

import math
import threading
from collections.abc import Callable, Generator
from dataclasses import dataclass, field

from py_nodes.uav.conversions import MapSetpoint
from py_nodes.uav.mocap_health import DEGRADED, LOST, OK
from py_nodes.uav.nofly import NoFlyMap

NAN = math.nan
OFFBOARD, AUTO_LAND = "OFFBOARD", "AUTO.LAND"
ON_GROUND, IN_AIR, LANDING = "on_ground", "in_air", "landing"


@dataclass
class OffboardConfig:
    setpoint_timeout_s: float = 0.5
    arena_margin_m: float = 0.2
    min_altitude_m: float = 0.0
    max_altitude_m: float = 3.0
    twist_lookahead_s: float = 1.0
    twist_hold_altitude: bool = True
    takeoff_altitude_m: float = 2.0
    arrive_tolerance_m: float = 0.05
    arrive_speed_mps: float = 0.15
    climb_speed_mps: float = 1.0
    descent_speed_mps: float = 0.5
    fly_speed_mps: float = 1.0
    land_height_m: float = 0.15
    supply_altitude_m: float = 1.0
    supply_hover_s: float = 1.0
    takeoff_timeout_s: float = 20.0
    land_timeout_s: float = 60.0
    command_retry_s: float = 0.5
    command_retries: int = 6
    stream_before_offboard_s: float = 0.3
    disarm_after_landed_s: float = 4.0
    degraded_action: str = "land"

    @classmethod
    def from_params(cls, p: dict) -> OffboardConfig:
        names = cls.__dataclass_fields__
        return cls(**{k: v for k, v in p.items() if k in names})


@dataclass
class Telemetry:
    """What the core needs of the FC's state (map frame)."""

    connected: bool = False
    armed: bool = False
    mode: str = ""
    landed_state: str = "undefined"
    position_valid: bool = False
    position: tuple[float, float, float] = (NAN, NAN, NAN)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = NAN


@dataclass
class Output:
    setpoint: MapSetpoint | None
    commands: list[str] = field(default_factory=list)    # offboard | arm | land | disarm


class TaskFailed(Exception):
    pass


@dataclass
class TaskResult:
    done: threading.Event = field(default_factory=threading.Event)
    success: bool = False
    message: str = ""

    def finish(self, success: bool, message: str) -> None:
        self.success, self.message = success, message
        self.done.set()


REFUSALS = ("nan", "arena", "altitude", "nofly")


class OffboardCore:
    def __init__(self, cfg: OffboardConfig, nofly: NoFlyMap, log: Callable[[str, str], None] | None = None):
        self.cfg = cfg
        self.nofly = nofly
        self.log = log or (lambda level, text: None)
        self.lock = threading.RLock()
        self.tel = Telemetry()
        self.health = LOST
        self.now = 0.0
        self.refused = dict.fromkeys(REFUSALS, 0)
        self.ignored = 0
        self._cmd: tuple[str, MapSetpoint, float] | None = None    # (kind, setpoint, time)
        self._hold: MapSetpoint | None = None
        self._z_hold: float | None = None
        self._task: Generator | None = None
        self._task_name = ""
        self._task_result: TaskResult | None = None
        self._target: MapSetpoint | None = None
        self._commands: list[str] = []
        self._last_health = LOST

    # ------------------------------------------------------------------ state of the UAV
    @property
    def flying(self) -> bool:
        t = self.tel
        return t.armed and t.landed_state in (IN_AIR, "takeoff")

    @property
    def task_name(self) -> str:
        return self._task_name if self._task is not None else ""

    def _pos(self) -> tuple[float, float, float]:
        return self.tel.position

    def _here(self) -> MapSetpoint:
        p = self._pos()
        return MapSetpoint(position=p, yaw=self.tel.yaw)

    # ------------------------------------------------------------------ validation
    def check_point(self, x: float, y: float, z: float) -> str | None:
        """None if (x, y, z) may be flown to, else the refusal reason (one of REFUSALS)."""
        if not all(math.isfinite(v) for v in (x, y, z)):
            return "nan"
        if not self.nofly.inside(x, y, self.cfg.arena_margin_m):
            return "arena"
        if not self.cfg.min_altitude_m <= z <= self.cfg.max_altitude_m:
            return "altitude"
        if self.nofly.contains(x, y):
            return "nofly"
        return None

    def _refuse(self, reason: str, what: str) -> str:
        self.refused[reason] += 1
        self.log("warn", f"setpoint refused ({reason}): {what}")
        return reason

    # ------------------------------------------------------------------ topic setpoints
    def on_pose(self, now: float, position, yaw: float) -> str | None:
        """A pose setpoint in the map; yaw NaN = keep the heading. Returns the refusal reason."""
        with self.lock:
            if not all(math.isfinite(v) for v in position) or (yaw is not None and math.isinf(yaw)):
                return self._refuse("nan", f"pose {tuple(position)}")
            reason = self.check_point(*position)
            if reason:
                return self._refuse(reason, f"pose ({position[0]:.2f}, {position[1]:.2f}, {position[2]:.2f})")
            self._cmd = ("pose", MapSetpoint(position=tuple(position), yaw=yaw), now)
            self._count_ignored()
            return None

    def on_twist(self, now: float, velocity, yaw_rate: float) -> str | None:
        """A velocity setpoint in the map [m/s], yaw rate [rad/s]. Refused if not finite or if the
        point it leads to within `twist_lookahead_s` is outside the arena or in a no-fly zone."""
        with self.lock:
            vals = [*velocity, yaw_rate]
            if not all(math.isfinite(v) for v in vals):
                return self._refuse("nan", f"twist {tuple(vals)}")
            p = self._pos()
            if all(math.isfinite(v) for v in p):
                la = self.cfg.twist_lookahead_s
                ahead = [p[i] + velocity[i] * la for i in range(3)]
                reason = self.check_point(*ahead)
                if reason == "altitude" and self.cfg.twist_hold_altitude:
                    reason = self.check_point(ahead[0], ahead[1], min(max(ahead[2], self.cfg.min_altitude_m),
                                                                      self.cfg.max_altitude_m))
                if reason:
                    return self._refuse(reason, f"twist ({velocity[0]:.2f}, {velocity[1]:.2f}, "
                                        f"{velocity[2]:.2f}) leads to ({ahead[0]:.2f}, {ahead[1]:.2f})")
            if self._cmd is None or self._cmd[0] != "twist":
                self._z_hold = None
            self._cmd = ("twist", MapSetpoint(velocity=tuple(velocity), yaw_rate=yaw_rate), now)
            self._count_ignored()
            return None

    def _count_ignored(self) -> None:
        """A valid setpoint that is not followed now (on the ground, not in OFFBOARD, a service runs)."""
        if self._task is not None or not (self.flying and self.tel.mode == OFFBOARD):
            self.ignored += 1

    def _topic_setpoint(self, now: float) -> MapSetpoint:
        cmd = self._cmd
        if cmd is not None and now - cmd[2] <= self.cfg.setpoint_timeout_s:
            self._hold = None
            kind, sp, t_cmd = cmd
            if kind == "pose":
                return sp
            if not self.cfg.twist_hold_altitude:
                return sp
            # velocity on x, y; z held at a height that moves with the commanded climb rate
            if self._z_hold is None:
                self._z_hold = self._pos()[2]
            self._z_hold += sp.velocity[2] * self._dt
            self._z_hold = min(max(self._z_hold, self.cfg.min_altitude_m), self.cfg.max_altitude_m)
            return MapSetpoint(position=(NAN, NAN, self._z_hold), velocity=sp.velocity, yaw_rate=sp.yaw_rate)
        if cmd is not None:
            self._cmd = None
            self._z_hold = None
            self._hold = self._here()
            hx, hy, hz = self._hold.position
            self.log("info", f"no setpoint for {self.cfg.setpoint_timeout_s} s: holding "
                     f"({hx:.2f}, {hy:.2f}, {hz:.2f})")
        if self._hold is None:
            self._hold = self._here()
        return self._hold

    # ------------------------------------------------------------------ services
    def start(self, name: str, task: Callable[[], Generator], preempt: bool = False) -> TaskResult:
        """Starts a task; a running one is refused unless `preempt` (then it fails)."""
        with self.lock:
            result = TaskResult()
            if self._task is not None:
                if not preempt:
                    result.finish(False, f"busy: {self._task_name} in progress")
                    return result
                self._end_task(False, f"pre-empted by {name}")
            self._task, self._task_name, self._task_result = task(), name, result
            self.log("info", f"{name}: started")
            return result

    def takeoff(self, altitude: float) -> TaskResult:
        return self.start("takeoff", lambda: self._takeoff(altitude or self.cfg.takeoff_altitude_m))

    def land(self, site: tuple[float, float, float] | None) -> TaskResult:
        return self.start("land", lambda: self._land(site), preempt=True)

    def supply_signal(self, low_altitude: float, hover_s: float) -> TaskResult:
        return self.start("supply_signal", lambda: self._supply(low_altitude or self.cfg.supply_altitude_m,
                                                                hover_s or self.cfg.supply_hover_s))

    def _end_task(self, success: bool, message: str) -> None:
        name, result = self._task_name, self._task_result
        self._task, self._task_name, self._task_result = None, "", None
        self.log("info" if success else "warn", f"{name}: {'done' if success else 'failed'}: {message}")
        if result is not None:
            result.finish(success, message)

    # task building blocks ---------------------------------------------------------------------
    def _wait(self, cond: Callable[[], bool], timeout_s: float, what: str, check: Callable | None = None):
        t_end = self.now + timeout_s
        while not cond():
            if check is not None:
                check()
            if self.now > t_end:
                raise TaskFailed(f"timed out after {timeout_s:.0f} s waiting for {what}")
            yield

    def _ensure(self, command: str, cond: Callable[[], bool], what: str):
        """Sends `command` every command_retry_s until cond() holds (retries: command_retries)."""
        for _ in range(self.cfg.command_retries):
            if cond():
                return
            self._commands.append(command)
            t_next = self.now + self.cfg.command_retry_s
            while self.now < t_next:
                yield
                if cond():
                    return
        if not cond():
            raise TaskFailed(f"the flight controller did not {what}")

    def _in_offboard(self) -> None:
        if self.tel.mode != OFFBOARD or not self.tel.armed:
            raise TaskFailed(f"the flight controller left OFFBOARD (mode {self.tel.mode}, "
                             f"{'armed' if self.tel.armed else 'disarmed'})")

    def _arrived(self, target, tol: float | None = None) -> bool:
        p, v = self._pos(), self.tel.velocity
        tol = self.cfg.arrive_tolerance_m if tol is None else tol
        return (math.dist(p, target) <= tol and math.sqrt(sum(x * x for x in v)) <= self.cfg.arrive_speed_mps)

    def _move_to(self, target, speed: float, timeout_s: float, yaw: float):
        """Moves the position setpoint along the straight line to `target` at `speed`, then waits
        until the UAV is there (arrive_tolerance_m, arrive_speed_mps). Needs OFFBOARD."""
        start = self._target.position if self._target is not None and not any(
            math.isnan(v) for v in self._target.position) else self._pos()
        length = math.dist(start, target)
        t0 = self.now
        t_end = t0 + timeout_s + length / max(speed, 1e-3)
        while True:
            s = 1.0 if length < 1e-6 else min(1.0, (self.now - t0) * speed / length)
            point = tuple(start[i] + s * (target[i] - start[i]) for i in range(3))
            self._target = MapSetpoint(position=point, yaw=yaw)
            if s >= 1.0 and self._arrived(target):
                return
            self._in_offboard()
            if self.now > t_end:
                raise TaskFailed(f"did not reach ({target[0]:.2f}, {target[1]:.2f}, {target[2]:.2f}) "
                                 f"within {timeout_s:.0f} s (at {tuple(round(v, 2) for v in self._pos())})")
            yield

    def _ready_to_fly(self) -> None:
        if not self.tel.connected:
            raise TaskFailed("no flight controller")
        if not self.tel.position_valid:
            raise TaskFailed("the flight controller has no position estimate")
        if self.health != OK:
            raise TaskFailed(f"mocap {self.health}")

    # the tasks --------------------------------------------------------------------------------
    def _takeoff(self, altitude: float):
        try:
            self._ready_to_fly()
            if self.flying:
                raise TaskFailed("already flying")
            x, y, z = self._pos()
            target = (x, y, z + altitude)
            reason = self.check_point(*target)
            if reason:
                raise TaskFailed(f"take-off target {tuple(round(v, 2) for v in target)} refused ({reason})")
            yaw = self.tel.yaw
            self._target = MapSetpoint(position=(x, y, z), yaw=yaw)   # stream before OFFBOARD (PX4)
            t_stream = self.now + self.cfg.stream_before_offboard_s
            while self.now < t_stream:
                yield
            yield from self._ensure("offboard", lambda: self.tel.mode == OFFBOARD, "enter OFFBOARD")
            yield from self._ensure("arm", lambda: self.tel.armed, "arm")
            yield from self._move_to(target, self.cfg.climb_speed_mps, self.cfg.takeoff_timeout_s, yaw)
            self._hold = self._target
            self._end_task(True, f"at {target[2]:.2f} m (map z), {altitude:.2f} m above the take-off point")
        except TaskFailed as err:
            self._end_task(False, str(err))

    def _land(self, site):
        try:
            if not self.tel.connected:
                raise TaskFailed("no flight controller")
            if not self.tel.armed and self.tel.landed_state == ON_GROUND:
                self._end_task(True, "already landed and disarmed")
                return
            if self.tel.mode == OFFBOARD and self.flying and self.tel.position_valid:
                x, y, z = self._pos()
                ground = site[2] if site is not None else self._ground_z
                if site is not None:
                    reason = self.check_point(site[0], site[1], z)
                    reason = reason or (None if math.isfinite(site[2]) else "nan")
                    if reason:
                        raise TaskFailed(f"landing site ({site[0]:.2f}, {site[1]:.2f}) refused ({reason})")
                    if not self.nofly.segment_clear((x, y), (site[0], site[1])):
                        raise TaskFailed("the straight line to the landing site crosses a no-fly zone "
                                         "(plan around it first)")
                    yield from self._move_to((site[0], site[1], z), self.cfg.fly_speed_mps,
                                             self.cfg.land_timeout_s, self.tel.yaw)
                    x, y = site[0], site[1]
                yield from self._move_to((x, y, ground + self.cfg.land_height_m), self.cfg.descent_speed_mps,
                                         self.cfg.land_timeout_s, self.tel.yaw)
                yield from self._land_here()
            else:   # not flying in OFFBOARD (a pilot's mode, a failsafe): the FC's Land where it is
                mode = self.tel.mode
                note = "" if site is None else (f"not flying in OFFBOARD with a position (mode {mode}): "
                                                "landed where it was, not at the site; ")
                yield from self._land_here(ok=site is None, note=note)
        except TaskFailed as err:
            self._end_task(False, str(err))

    def _land_here(self, ok: bool = True, note: str = ""):
        yield from self._ensure("land", lambda: self.tel.mode == AUTO_LAND or not self.flying,
                                "switch to Land")
        yield from self._wait(lambda: self.tel.landed_state == ON_GROUND, self.cfg.land_timeout_s,
                              "touch-down")
        t_landed = self.now
        while self.tel.armed:
            if self.now - t_landed > self.cfg.disarm_after_landed_s:
                yield from self._ensure("disarm", lambda: not self.tel.armed, "disarm")
            yield
        p = self._pos()
        self._hold = None
        self._end_task(ok, f"{note}landed and disarmed at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f})")

    def _supply(self, low: float, hover_s: float):
        try:
            self._ready_to_fly()
            if not self.flying or self.tel.mode != OFFBOARD:
                raise TaskFailed("not flying in OFFBOARD")
            x, y, z = self._pos()
            reason = self.check_point(x, y, low)
            if reason:
                raise TaskFailed(f"low altitude {low:.2f} m refused ({reason})")
            yaw = self.tel.yaw
            self._target = MapSetpoint(position=(x, y, z), yaw=yaw)
            yield from self._move_to((x, y, low), self.cfg.descent_speed_mps, self.cfg.takeoff_timeout_s, yaw)
            t_end = self.now + hover_s
            while self.now < t_end:
                self._in_offboard()
                yield
            yield from self._move_to((x, y, z), self.cfg.climb_speed_mps, self.cfg.takeoff_timeout_s, yaw)
            self._hold = self._target
            self._end_task(True, f"down to {low:.2f} m, {hover_s:.1f} s, back at {z:.2f} m")
        except TaskFailed as err:
            self._end_task(False, str(err))

    def _failsafe_hold(self):
        self._target = self._here()
        while self.health != OK:
            yield
        self._hold = self._target
        self._end_task(True, "mocap healthy again")

    def _failsafe_land(self):
        try:
            yield from self._land_here()
        except TaskFailed as err:
            self._end_task(False, str(err))

    # ------------------------------------------------------------------ the tick
    _dt = 0.05
    _ground_z = 0.0

    def tick(self, now: float, tel: Telemetry, health: str) -> Output:
        with self.lock:
            self._dt = max(0.0, min(0.2, now - self.now)) if self.now else 0.05
            self.now, self.tel = now, tel
            self._commands = []
            if not tel.armed and tel.position_valid and tel.landed_state == ON_GROUND:
                self._ground_z = tel.position[2]
            self._on_health(health)
            if self._task is not None:
                try:
                    next(self._task)
                except StopIteration:
                    if self._task is not None:
                        self._end_task(True, "done")
            if not tel.connected or not tel.position_valid:
                return Output(None, self._commands)
            if self._task is not None and self._target is not None:
                sp = self._target
            elif self.flying and tel.mode == OFFBOARD:
                sp = self._topic_setpoint(now)
            else:
                self._hold = None
                self._cmd = None
                sp = self._here()
            self._target = sp if self._task is None else self._target
            return Output(sp, self._commands)

    def _on_health(self, health: str) -> None:
        prev, self.health = self.health, health
        if health == prev:
            return
        self.log("warn" if health != OK else "info", f"mocap {prev} -> {health}")
        if health == OK or not self.flying:
            return
        if health == LOST or (health == DEGRADED and self.cfg.degraded_action == "land"):
            if self._task is None or self._task_name != "failsafe_land":
                self.start("failsafe_land", self._failsafe_land, preempt=True)
        elif health == DEGRADED and (self._task is None or self._task_name in ("takeoff", "supply_signal")):
            self.start("failsafe_hold", self._failsafe_hold, preempt=True)
