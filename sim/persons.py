"""Distressed persons: RC-car-sized boxes in saturated blue or yellow, driven by cmd_vel.

Each person is a dynamic Bullet box (0.30 x 0.20 x 0.15 m, 1 kg) with no friction against the
floor; a planar velocity servo applies, at the centre of mass, the force and yaw torque that
track the commanded (forward speed, yaw rate), limited to `max_force_n` / `max_torque_nm` so that
walls and boxes stop it through Bullet's contacts. Colours are pure primaries so that the hue is
exact under any shading (shading scales R, G and B together): blue (0, 0, 255) has OpenCV hue
120, yellow (255, 255, 0) hue 30, both saturation 255.
"""
from __future__ import annotations

import math

from sim.world import PERSON_SIZE_M, Person

RGBA = {"blue": (0.0, 0.0, 1.0, 1.0), "yellow": (1.0, 1.0, 0.0, 1.0)}
MASS_KG = 1.0


class PersonBody:
    def __init__(self, client, person: Person, max_force_n: float = 6.0, max_torque_nm: float = 0.5,
                 tau_s: float = 0.05):
        self.client = client
        self.person = person
        self.name = person.name
        half = [s / 2 for s in PERSON_SIZE_M]
        col = client.createCollisionShape(client.GEOM_BOX, halfExtents=half)
        vis = client.createVisualShape(client.GEOM_BOX, halfExtents=half, rgbaColor=RGBA[person.color])
        x, y, yaw = person.start
        self.body = client.createMultiBody(MASS_KG, col, vis, [x, y, half[2] + 1e-3],
                                           client.getQuaternionFromEuler([0, 0, yaw]))
        client.changeDynamics(self.body, -1, lateralFriction=0.0, spinningFriction=0.0,
                              rollingFriction=0.0, linearDamping=0.0, angularDamping=0.0)
        client.add_body(self.name, self.body)
        self.inertia_z = MASS_KG * (PERSON_SIZE_M[0] ** 2 + PERSON_SIZE_M[1] ** 2) / 12
        self.max_force_n, self.max_torque_nm, self.tau_s = max_force_n, max_torque_nm, tau_s
        self.cmd = (0.0, 0.0)

    def state(self) -> tuple[tuple, float]:
        """(position, yaw) now, read once for a step's driver and servo."""
        pos, orn = self.client.getBasePositionAndOrientation(self.body)
        return pos, self.client.getEulerFromQuaternion(orn)[2]

    def apply(self, dt_s: float, state: tuple[tuple, float] | None = None) -> None:
        """Applies this step's servo force and torque for the current `cmd` (v, w); `state`:
        `state()` of this step, if read already."""
        v_cmd, w_cmd = self.cmd
        pos, yaw = state if state is not None else self.state()
        lin, ang = self.client.getBaseVelocity(self.body)
        c, s = math.cos(yaw), math.sin(yaw)
        tau = max(self.tau_s, 2 * dt_s)
        fx = MASS_KG * (v_cmd * c - lin[0]) / tau
        fy = MASS_KG * (v_cmd * s - lin[1]) / tau
        norm = math.hypot(fx, fy)
        if norm > self.max_force_n:
            fx, fy = fx * self.max_force_n / norm, fy * self.max_force_n / norm
        tz = max(-self.max_torque_nm, min(self.max_torque_nm, self.inertia_z * (w_cmd - ang[2]) / tau))
        self.client.applyExternalForce(self.body, -1, [fx, fy, 0.0], pos, self.client.WORLD_FRAME)
        self.client.applyExternalTorque(self.body, -1, [0.0, 0.0, tz], self.client.WORLD_FRAME)
