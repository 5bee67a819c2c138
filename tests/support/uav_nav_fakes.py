"""Test doubles for py_nodes/uav_nav: a point-mass UAV whose horizontal and vertical velocities
follow the setpoint with a first-order lag (as a multicopter's velocity loop does, ~0.3 s), a grid
A* standing in for the planner node, and the offboard node's services as scripted manoeuvres.
Everything runs on a simulated clock advanced by `step`."""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from py_nodes.uav_nav.grid import INSCRIBED, Grid, Validity, build_costmap
from py_nodes.uav_nav.tasks import Estimate, Pose


def arena_maps(size=(10.0, 8.0), zones=(), resolution=0.05, inscribed=0.35, inflation=0.8):
    """(no-fly Grid, forbidden, costmap) of a rectangular arena with axis-aligned zones
    [(x0, y0, x1, y1)], as write_no_fly_map + the costmap node would give them."""
    w, h = int(round(size[0] / resolution)), int(round(size[1] / resolution))
    forbidden = np.zeros((h, w), bool)
    for x0, y0, x1, y1 in zones:
        forbidden[int(math.floor(y0 / resolution)):int(math.ceil(y1 / resolution)),
                  int(math.floor(x0 / resolution)):int(math.ceil(x1 / resolution))] = True
    nf = Grid(np.where(forbidden, 100, 0).astype(np.int8), resolution, (0.0, 0.0))
    cm = build_costmap(nf, forbidden, 0.5, inscribed, inflation, 10.0)
    return nf, forbidden, cm


def astar(costmap: Grid, start, goal, blocked=INSCRIBED):
    """8-connected A* on the costmap's cells (cells >= `blocked` or unknown are obstacles), cost
    = length x (1 + cost/100); returns cell centres from start to goal, or None."""
    s, g = costmap.cell(*start), costmap.cell(*goal)
    if s is None or g is None:
        return None
    data = costmap.data
    h, w = data.shape

    def free(c):
        return 0 <= c[0] < h and 0 <= c[1] < w and 0 <= data[c] < blocked

    if not free(g):   # as the planner's goal tolerance: the nearest free cell within 1 m
        r = int(round(1.0 / costmap.resolution))
        cands = [(math.hypot(di, dj), (g[0] + di, g[1] + dj))
                 for di in range(-r, r + 1) for dj in range(-r, r + 1)
                 if math.hypot(di, dj) <= r and free((g[0] + di, g[1] + dj))]
        if not cands:
            return None
        g = min(cands)[1]
        goal = costmap.center(*g)
    openq = [(0.0, s)]
    came, cost = {s: None}, {s: 0.0}
    nbrs = [(di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
    while openq:
        _, c = heapq.heappop(openq)
        if c == g:
            break
        for di, dj, d in nbrs:
            n = (c[0] + di, c[1] + dj)
            if not free(n) and n != g:
                continue
            nc = cost[c] + d * (1.0 + max(int(data[n]), 0) / 100.0)
            if nc < cost.get(n, math.inf):
                cost[n], came[n] = nc, c
                heapq.heappush(openq, (nc + math.hypot(g[0] - n[0], g[1] - n[1]), n))
    if g not in came:
        return None
    cells, c = [], g
    while c is not None:
        cells.append(c)
        c = came[c]
    pts = [costmap.center(*c) for c in reversed(cells)]
    pts[-1] = tuple(goal)
    return pts


@dataclass
class FakeCall:
    done: bool = False
    ok: bool = False
    message: str = ""
    value: object = None
    finish_at: float = 0.0
    action: object = None


@dataclass
class PointMassIo:
    """A point-mass UAV with the tasks' Io interface."""
    validity: Validity
    costmap: Grid
    x: float = 1.0
    y: float = 2.5
    z: float = 0.0
    yaw: float = 0.0
    tau_s: float = 0.3
    dt: float = 0.05
    t: float = 0.0
    v: np.ndarray = field(default_factory=lambda: np.zeros(3))
    cmd: np.ndarray = field(default_factory=lambda: np.zeros(3))
    armed: bool = False
    # (color, source) -> callable t -> (x, y, vx, vy[, visible]) or None (no estimate)
    persons: dict = field(default_factory=dict)
    rover: tuple | None = (5.0, 4.0)
    ways: list = field(default_factory=list)        # person_ways()
    supply: tuple | None = (1.0, 4.0)
    calls: list = field(default_factory=list)       # (t, name, request)
    trace: list = field(default_factory=list)       # (t, x, y, z)
    maneuver: object = None                         # generator moving the UAV during a service call
    plan_fails: bool = False

    # --- Io ---
    def now(self):
        return self.t

    def pose(self):
        return Pose(self.x, self.y, self.z, self.yaw)

    def velocity(self, vx, vy, vz):
        if self.maneuver is None:
            self.cmd = np.array([vx, vy, vz], float)

    def person(self, color, source):
        f = self.persons.get((color, source))
        if f is None:
            return None
        v = f(self.t)
        if v is None:
            return None
        x, y, vx, vy = v[:4]
        return Estimate(x, y, vx, vy, self.t, visible=v[4] if len(v) > 4 else True)

    def persons_xy(self):
        return [v[:2] for v in (f(self.t) for f in self.persons.values()) if v is not None]

    def person_ways(self):
        return list(self.ways)

    def rover_position(self):
        return None if self.rover is None else (self.rover[0], self.rover[1], 0.06)

    def supply_point(self):
        return self.supply

    def airborne(self):
        return self.z > 0.3

    def camera_fov(self):
        return math.radians(62.2), math.radians(48.8)

    def call(self, name, **req):
        self.calls.append((self.t, name, req))
        c = FakeCall()
        if name == "plan":
            path = None if self.plan_fails else astar(self.costmap, req["start"], req["goal"])
            c.done, c.ok, c.value = True, path is not None, path
            return c
        self.maneuver = self._maneuver(name, req, c)
        return c

    def _maneuver(self, name, req, c):
        """The offboard node's services: vertical moves at 0.7 m/s on position control."""
        def go_z(z_target):
            while abs(self.z - z_target) > 0.02:
                self.z += float(np.clip(z_target - self.z, -0.7 * self.dt, 0.7 * self.dt))
                yield
            self.z = z_target

        if name == "takeoff":
            self.armed = True
            yield from go_z(self.z + req.get("altitude", 2.0))
        elif name == "land":
            if not req.get("here", True) and req.get("site") is not None:
                self.x, self.y = req["site"][:2]
            yield from go_z(0.0)
            self.armed = False
        elif name == "supply_signal":
            z0 = self.z
            yield from go_z(req.get("low_altitude", 1.0))
            for _ in range(int(1.0 / self.dt)):
                yield
            yield from go_z(z0)
        c.done, c.ok = True, True

    # --- simulation ---
    def step(self):
        if self.maneuver is not None:
            self.v[:] = 0.0
            try:
                next(self.maneuver)
            except StopIteration:
                self.maneuver = None
                self.cmd[:] = 0.0
        else:
            a = self.dt / self.tau_s
            self.v += a * (self.cmd - self.v)
            self.x += self.v[0] * self.dt
            self.y += self.v[1] * self.dt
            self.z = max(0.0, self.z + self.v[2] * self.dt)
        self.t += self.dt
        self.trace.append((self.t, self.x, self.y, self.z))


def run(io: PointMassIo, executor, seconds: float, until=None) -> bool:
    """Ticks the executor and the model for up to `seconds` of simulated time."""
    for _ in range(int(seconds / io.dt)):
        executor.tick()
        io.step()
        if until is not None and until():
            return True
    return until() if until is not None else False
