"""A kinematic model of the simulated tracked Rover for unit tests of the navigation (no Bullet): track
commands → steady forward speed and yaw rate by the simulator's measured relations (docs/sim.md,
docs/navigation.md: 0.393 m/s top speed, 1.31 rad/s turning in place at ±1, no turning in place
below a differential command of ~0.37, driving an offset that fades with the turning radius: d =
0.37 |w| / (|w| + 0.85 |v|) + w / 2.07), reached with a first-order lag, integrated as a unicycle.
`scale` and `offset_shift` make the plant differ from the motor controller's feed-forward model, so
that the PIDs have something to correct."""
from __future__ import annotations

import math
from dataclasses import dataclass

from py_nodes.navigation.geometry import Pose2D


@dataclass
class RoverKinematics:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    v: float = 0.0
    w: float = 0.0
    speed_gain: float = 0.434
    speed_offset: float = 0.095
    yaw_gain: float = 2.07
    turn_offset_still: float = 0.37
    turn_offset_speed: float = 0.85
    tau_s: float = 0.1
    scale: float = 1.0          # multiplies both gains
    offset_shift: float = 0.0   # added to every offset
    blocked: bool = False       # pushing a wall: no translation forward (tracks spin)

    @property
    def pose(self) -> Pose2D:
        return Pose2D(self.x, self.y, self.yaw)

    def steady(self, left: float, right: float) -> tuple[float, float]:
        left, right = max(-1.0, min(1.0, left)), max(-1.0, min(1.0, right))
        c, d = (left + right) / 2, (right - left) / 2
        v = self.scale * self.speed_gain * max(0.0, abs(c) - self.speed_offset - self.offset_shift)
        v = math.copysign(v, c)
        # d = off |w| / (|w| + s |v|) + |w| / g solved for |w| >= 0: a quadratic
        off = self.turn_offset_still + self.offset_shift
        g, sv, dd = self.scale * self.yaw_gain, self.turn_offset_speed * abs(v), abs(d)
        b = sv + g * off - g * dd
        w = (math.sqrt(b * b + 4.0 * g * dd * sv) - b) / 2.0 if sv > 0.0 else g * max(0.0, dd - off)
        w = math.copysign(w, d)
        return v, w

    def step(self, left: float, right: float, dt: float) -> None:
        v_ss, w_ss = self.steady(left, right)
        a = min(1.0, dt / self.tau_s)
        self.v += (v_ss - self.v) * a
        self.w += (w_ss - self.w) * a
        if self.blocked and self.v > 0:
            self.v = 0.0
        self.x += self.v * math.cos(self.yaw) * dt
        self.y += self.v * math.sin(self.yaw) * dt
        self.yaw = math.atan2(math.sin(self.yaw + self.w * dt), math.cos(self.yaw + self.w * dt))
